#include "tests/surfaces/surface_test_util.h"

#include <cmath>

namespace biomorph {
namespace testing_surfaces {

ChartDerivatives HelicalCylinder::Chart(const Vec2& alpha) const {
  const double r = radius_, k = 1.0 / std::sqrt(2.0);
  const double theta = k * (alpha.x() - alpha.y()) / r;
  const double ct = std::cos(theta), st = std::sin(theta);
  ChartDerivatives d;
  d.c = Vec3(r * ct, r * st, k * (alpha.x() + alpha.y()));
  d.c_u = k * Vec3(-st, ct, 1.0);
  d.c_v = k * Vec3(st, -ct, 1.0);
  d.c_uu = Vec3(-ct, -st, 0.0) / (2 * r);
  d.c_uv = Vec3(ct, st, 0.0) / (2 * r);
  d.c_vv = Vec3(-ct, -st, 0.0) / (2 * r);
  return d;
}

ChartDomain HelicalCylinder::Domain() const {
  ChartDomain domain;
  domain.lower = Vec2(-1.0, -1.0);
  domain.upper = Vec2(1.0, 1.0);
  return domain;
}

std::vector<Case> AllCases() {
  return {
      {"plane", std::make_shared<Plane>(2.0, 3.0)},
      {"sphere", std::make_shared<Sphere>(0.7)},
      {"cylinder", std::make_shared<Cylinder>(0.4, 1.0)},
      {"ellipsoid_prolate", std::make_shared<Ellipsoid>(0.5, 0.8)},
      {"ellipsoid_oblate", std::make_shared<Ellipsoid>(0.9, 0.3)},
      {"ellipsoid_prolate_conformal", std::make_shared<SpheroidConformalChart>(0.5, 0.8)},
      {"ellipsoid_oblate_conformal", std::make_shared<SpheroidConformalChart>(0.9, 0.3)},
      {"saddle", std::make_shared<Saddle>(0.3, 2.0, 0.6)},
      {"saddle_barrel", std::make_shared<Saddle>(0.5, -0.6, 1.2)},
      {"helical_cylinder", std::make_shared<HelicalCylinder>(0.4)},
  };
}

std::vector<Vec2> DomainGrid(const Surface& surface, int n_u, int n_v, double fraction) {
  const ChartDomain domain = surface.Domain();
  std::vector<Vec2> points;
  for (int i = 0; i < n_u; ++i) {
    double u;
    if (domain.u_periodic) {
      u = domain.lower.x() + (domain.upper.x() - domain.lower.x()) * (i + 0.5) / n_u;
    } else {
      const double mid = 0.5 * (domain.lower.x() + domain.upper.x());
      const double half = 0.5 * (domain.upper.x() - domain.lower.x()) * fraction;
      u = mid - half + 2.0 * half * i / (n_u - 1);
    }
    for (int j = 0; j < n_v; ++j) {
      const double mid = 0.5 * (domain.lower.y() + domain.upper.y());
      const double half = 0.5 * (domain.upper.y() - domain.lower.y()) * fraction;
      points.emplace_back(u, mid - half + 2.0 * half * j / (n_v - 1));
    }
  }
  return points;
}

ChartDerivatives FiniteDifferenceChart(const Surface& surface, const Vec2& alpha) {
  const double h1 = 1e-6;  // first derivatives
  const double h2 = 1e-4;  // second derivatives
  const Vec2 eu = Vec2::UnitX(), ev = Vec2::UnitY();
  auto c = [&surface](const Vec2& a) { return surface.Point(a); };
  ChartDerivatives d;
  d.c = c(alpha);
  d.c_u = (c(alpha + h1 * eu) - c(alpha - h1 * eu)) / (2 * h1);
  d.c_v = (c(alpha + h1 * ev) - c(alpha - h1 * ev)) / (2 * h1);
  d.c_uu = (c(alpha + h2 * eu) - 2 * d.c + c(alpha - h2 * eu)) / (h2 * h2);
  d.c_vv = (c(alpha + h2 * ev) - 2 * d.c + c(alpha - h2 * ev)) / (h2 * h2);
  d.c_uv = (c(alpha + h2 * (eu + ev)) - c(alpha + h2 * (eu - ev)) - c(alpha - h2 * (eu - ev)) +
            c(alpha - h2 * (eu + ev))) /
           (4 * h2 * h2);
  return d;
}

}  // namespace testing_surfaces
}  // namespace biomorph
