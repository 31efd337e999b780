// The bounds of chapter 3 evaluated on one set of forces, as margins (positive inside, negative
// violated, in newtons), exactly (no smoothing) — the same constraints the barrier optimizer
// keeps (eqs. 3.20-3.24), here for checking forces after the fact: the plant's own spring forces
// and tendon tensions over a whole simulation, or a commanded fbar.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "plugin/geometry/types.h"

namespace biomorph {

struct ContactBounds {
  double f_min = 0.0;                                      // N
  double f_max = std::numeric_limits<double>::infinity();  // N
  double mu = 1.0;                                         // friction coefficient
};

struct ContactMargins {
  double normal = 0.0;    // p_n - f_min                     (eq. 3.21)
  double friction = 0.0;  // mu p_n - |p_t|                   (eq. 3.22: the cone, in N)
  double module = 0.0;    // f_max - |p|                      (eq. 3.20)
  double Smallest() const;
};

struct TendonBounds {
  double t_min = 0.0;
  double t_max = std::numeric_limits<double>::infinity();
};

struct TendonMargins {
  double lower = 0.0;  // t - t_min (eq. 3.24)
  double upper = 0.0;  // t_max - t (eq. 3.23)
  double Smallest() const;
};

// p = (p_tx, p_ty, p_n) in the contact frame, normal z, compression positive.
ContactMargins EvaluateContactMargins(const Vec3& p, const ContactBounds& bounds);
TendonMargins EvaluateTendonMargins(double tension, const TendonBounds& bounds);

// The smallest margin over many evaluations and where it occurred.
struct WorstMargin {
  double value = std::numeric_limits<double>::infinity();
  std::string where;  // e.g. "contact tip1 friction" or "tendon flex1 lower"
  double time = 0.0;
  void Consider(double margin, const std::string& what, double t);
  // Allocation-free variant for per-step use: `what` is only copied when it becomes the worst.
  void Consider(double margin, const char* kind, const std::string& name, const char* bound, double t);
};

}  // namespace biomorph
