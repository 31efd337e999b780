// The plane z = 0 of its surface frame: c = (u, v, 0), n = +z (thesis 1.3.1).
#pragma once

#include <limits>
#include <string>

#include "plugin/surfaces/surface.h"

namespace biomorph {

// Domain |u| <= half_u, |v| <= half_v (infinite halves allowed). K = 0, T = 0.
class Plane final : public Surface {
 public:
  explicit Plane(double half_u = std::numeric_limits<double>::infinity(),
                 double half_v = std::numeric_limits<double>::infinity());
  std::string Kind() const override { return "plane"; }
  ChartDerivatives Chart(const Vec2& alpha) const override;
  ChartDomain Domain() const override;
  // Closed form: the orthogonal projection (x, y), clamped to the domain.
  Vec2 Project(const Vec3& p_S, const Vec2& alpha_guess) const override;

 private:
  double half_u_, half_v_;
};

}  // namespace biomorph
