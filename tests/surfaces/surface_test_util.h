// Shared fixtures for the surface tests: a catalogue of surfaces and sample points in their
// domains.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "plugin/surfaces/surfaces.h"

namespace biomorph {
namespace testing_surfaces {

// A test-only orthogonal chart whose lines are not lines of curvature (K has off-diagonal
// terms): the cylinder of radius R about z covered by two families of 45-degree helices,
//   theta = (s - t) / (sqrt2 R), z = (s + t) / sqrt2,  c = (R cos theta, R sin theta, z),
// unit-speed and orthogonal; K = [[1, -1], [-1, 1]] / (2R) (principal curvatures 0 and 1/R).
class HelicalCylinder final : public Surface {
 public:
  explicit HelicalCylinder(double radius) : radius_(radius) {}
  std::string Kind() const override { return "helical_cylinder"; }
  ChartDerivatives Chart(const Vec2& alpha) const override;
  ChartDomain Domain() const override;
  double radius() const { return radius_; }

 private:
  double radius_;
};

struct Case {
  std::string label;
  std::shared_ptr<Surface> surface;
};

// Every kind, with some of them twice (prolate and oblate spheroid, saddle and barrel), the
// spheroids' conformal charts (their atlas, spheroid_conformal.h) and the HelicalCylinder.
std::vector<Case> AllCases();

// An n_u x n_v grid covering `fraction` of the domain (periodic u: the whole period).
std::vector<Vec2> DomainGrid(const Surface& surface, int n_u, int n_v, double fraction = 0.95);

// Central finite differences of the chart point c (independent of the analytic derivatives).
ChartDerivatives FiniteDifferenceChart(const Surface& surface, const Vec2& alpha);

}  // namespace testing_surfaces
}  // namespace biomorph
