#include "controller/checks/force_margins.h"

#include <algorithm>
#include <cmath>

namespace biomorph {

double ContactMargins::Smallest() const { return std::min({normal, friction, module}); }
double TendonMargins::Smallest() const { return std::min(lower, upper); }

ContactMargins EvaluateContactMargins(const Vec3& p, const ContactBounds& bounds) {
  ContactMargins margins;
  const double p_n = p.z();
  const double p_t = std::hypot(p.x(), p.y());
  margins.normal = p_n - bounds.f_min;
  margins.friction = std::isinf(bounds.mu) ? p_n : bounds.mu * p_n - p_t;
  margins.module = bounds.f_max - p.norm();
  return margins;
}

TendonMargins EvaluateTendonMargins(double tension, const TendonBounds& bounds) {
  return {tension - bounds.t_min, bounds.t_max - tension};
}

void WorstMargin::Consider(double margin, const std::string& what, double t) {
  if (margin < value || std::isnan(margin)) {
    value = std::isnan(margin) ? -std::numeric_limits<double>::infinity() : margin;
    where = what;
    time = t;
  }
}

void WorstMargin::Consider(double margin, const char* kind, const std::string& name, const char* bound,
                           double t) {
  if (margin < value || std::isnan(margin)) {
    Consider(margin, std::string(kind) + " " + name + " " + bound, t);
  }
}

}  // namespace biomorph
