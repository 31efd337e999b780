// Geometric parameters M, K, T (eqs. 1.39-1.41): closed forms and finite-difference identities.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <memory>
#include <utility>
#include <vector>

#include "plugin/surfaces/surfaces.h"
#include "tests/surfaces/surface_test_util.h"

namespace biomorph {
namespace {

using testing_surfaces::AllCases;
using testing_surfaces::DomainGrid;
using testing_surfaces::FiniteDifferenceChart;

Vec2 SortedEigenvalues(const Mat2& k) {
  Eigen::SelfAdjointEigenSolver<Mat2> solver(k);
  return solver.eigenvalues();  // ascending
}

TEST(Geometry, MetricIsTheChartSpeeds) {
  for (const auto& test_case : AllCases()) {
    SCOPED_TRACE(test_case.label);
    const Surface& s = *test_case.surface;
    for (const Vec2& alpha : DomainGrid(s, 7, 7, 0.9)) {
      const SurfaceGeometry g = s.Geometry(alpha);
      const ChartDerivatives fd = FiniteDifferenceChart(s, alpha);
      EXPECT_NEAR(g.metric(0, 0), fd.c_u.norm(), 1e-8);
      EXPECT_NEAR(g.metric(1, 1), fd.c_v.norm(), 1e-8);
      EXPECT_EQ(g.metric(0, 1), 0.0);
      EXPECT_EQ(g.metric(1, 0), 0.0);
    }
  }
}

TEST(Geometry, CurvatureIsSymmetric) {
  for (const auto& test_case : AllCases()) {
    SCOPED_TRACE(test_case.label);
    const Surface& s = *test_case.surface;
    for (const Vec2& alpha : DomainGrid(s, 11, 11, 1.0)) {
      const Mat2 k = s.Geometry(alpha).curvature;
      EXPECT_LE(std::abs(k(0, 1) - k(1, 0)), 1e-14 * (1.0 + k.norm()));
    }
  }
}

TEST(Geometry, SphereCurvatureIsIdentityOverRadius) {
  for (double R : {0.01, 0.7, 3.0}) {
    const Sphere sphere(R);
    for (const Vec2& alpha : DomainGrid(sphere, 9, 9, 0.99)) {
      const SurfaceGeometry g = sphere.Geometry(alpha);
      EXPECT_LT((g.curvature - Mat2::Identity() / R).norm(), 1e-9 / R) << alpha.transpose();
      EXPECT_NEAR(g.metric(0, 0), R * std::cos(alpha.y()), 1e-14 * R);
      EXPECT_NEAR(g.metric(1, 1), R, 1e-14 * R);
      // Torsion of the latitude-longitude chart: (tan v / R, 0).
      EXPECT_NEAR(g.torsion(0), std::tan(alpha.y()) / R, 1e-9 * (1 + std::abs(g.torsion(0))));
      EXPECT_NEAR(g.torsion(1), 0.0, 1e-12 / R);
    }
  }
}

TEST(Geometry, CylinderCurvatureIsDiagInverseRadiusZero) {
  const double R = 0.4;
  const Cylinder cylinder(R, 1.0);
  for (const Vec2& alpha : DomainGrid(cylinder, 9, 9, 1.0)) {
    const SurfaceGeometry g = cylinder.Geometry(alpha);
    Mat2 expected;
    expected << 1.0 / R, 0.0, 0.0, 0.0;
    EXPECT_LT((g.curvature - expected).norm(), 1e-13);
    EXPECT_LT(g.torsion.norm(), 1e-15);
  }
}

TEST(Geometry, HelicalChartHasOffDiagonalCurvature) {
  const double R = 0.4;
  const testing_surfaces::HelicalCylinder helical(R);
  for (const Vec2& alpha : DomainGrid(helical, 5, 5, 1.0)) {
    const SurfaceGeometry g = helical.Geometry(alpha);
    Mat2 expected;
    expected << 1.0, -1.0, -1.0, 1.0;
    expected /= 2 * R;
    EXPECT_LT((g.curvature - expected).norm(), 1e-13);
    const Vec2 eig = SortedEigenvalues(g.curvature);
    EXPECT_NEAR(eig(0), 0.0, 1e-13);
    EXPECT_NEAR(eig(1), 1.0 / R, 1e-13);
    EXPECT_LT(g.torsion.norm(), 1e-14);
  }
}

TEST(Geometry, PlaneIsFlatWithoutTorsion) {
  const Plane plane(2.0, 3.0);
  const SurfaceGeometry g = plane.Geometry(Vec2(0.5, -1.0));
  EXPECT_EQ(g.curvature, Mat2::Zero());
  EXPECT_EQ(g.torsion, RowVec2::Zero());
  EXPECT_EQ(g.gauss_frame, Mat3::Identity());
  EXPECT_EQ(g.point, Vec3(0.5, -1.0, 0.0));
}

// Surface of revolution with profile r(v) = r_c + a v^2 (closed forms for a meridian surface
// (r(v) cos u, r(v) sin u, v)): around 1/(r sqrt(1+r'^2)), along -r''/(1+r'^2)^(3/2).
TEST(Geometry, SaddlePrincipalCurvaturesMatchClosedForms) {
  for (const auto& params : {Vec3(0.3, 2.0, 0.6), Vec3(0.5, -0.6, 1.2), Vec3(0.02, 40.0, 0.05)}) {
    const Saddle saddle(params.x(), params.y(), params.z());
    const double a = params.y();
    for (const Vec2& alpha : DomainGrid(saddle, 7, 9, 1.0)) {
      const double v = alpha.y();
      const double r = params.x() + a * v * v, r1 = 2 * a * v, r2 = 2 * a;
      const double around = 1.0 / (r * std::sqrt(1 + r1 * r1));
      const double along = -r2 / std::pow(1 + r1 * r1, 1.5);
      const SurfaceGeometry g = saddle.Geometry(alpha);
      const double tol = 1e-12 * (std::abs(around) + std::abs(along));
      EXPECT_NEAR(g.curvature(0, 0), around, tol);
      EXPECT_NEAR(g.curvature(1, 1), along, tol);
      EXPECT_NEAR(g.curvature(0, 1), 0.0, tol);
      const Vec2 eig = SortedEigenvalues(g.curvature);
      EXPECT_NEAR(eig(0), std::min(around, along), tol);
      EXPECT_NEAR(eig(1), std::max(around, along), tol);
      // The orientation claimed by the header: convex around the axis; concave along it iff a > 0.
      EXPECT_GT(g.curvature(0, 0), 0.0);
      if (a > 0) {
        EXPECT_LT(g.curvature(1, 1), 0.0);
      } else {
        EXPECT_GT(g.curvature(1, 1), 0.0);
      }
      EXPECT_NEAR(saddle.ProfileRadius(v), std::hypot(g.point.x(), g.point.y()), 1e-15);
    }
  }
}

// Spheroid x = a cos v, z = c sin v (parametric latitude v): meridian curvature
// a c / w^3 and prime-vertical curvature c / (a w), w = sqrt(a^2 sin^2 v + c^2 cos^2 v).
TEST(Geometry, EllipsoidPrincipalCurvaturesMatchSpheroidClosedForms) {
  for (const auto& axes : {Vec2(0.5, 0.8), Vec2(0.9, 0.3), Vec2(1.0, 1.0)}) {
    const double a = axes.x(), c = axes.y();
    const Ellipsoid ellipsoid(a, c);
    for (const Vec2& alpha : DomainGrid(ellipsoid, 7, 11, 0.98)) {
      const double v = alpha.y();
      const double w =
          std::sqrt(a * a * std::sin(v) * std::sin(v) + c * c * std::cos(v) * std::cos(v));
      const double meridian = a * c / (w * w * w);
      const double parallel = c / (a * w);
      const SurfaceGeometry g = ellipsoid.Geometry(alpha);
      const double tol = 1e-10 * (meridian + parallel);
      EXPECT_NEAR(g.curvature(0, 0), parallel, tol);
      EXPECT_NEAR(g.curvature(1, 1), meridian, tol);
      EXPECT_NEAR(g.curvature(0, 1), 0.0, tol);
      const Vec2 eig = SortedEigenvalues(g.curvature);
      EXPECT_NEAR(eig(0), std::min(meridian, parallel), tol);
      EXPECT_NEAR(eig(1), std::max(meridian, parallel), tol);
      // Torsion closed form (tan v / w, 0): non-zero off the equator.
      EXPECT_NEAR(g.torsion(0), std::tan(v) / w, 1e-9 * (1 + std::abs(g.torsion(0))));
      EXPECT_NEAR(g.torsion(1), 0.0, 1e-12);
    }
  }
}

// Eq. 1.41 evaluated independently: K = [x y]^T [n_u / |c_u|, n_v / |c_v|] with n_u, n_v central
// finite differences of the unit normal.
TEST(Geometry, CurvatureMatchesFiniteDifferenceOfTheNormal) {
  const double h = 1e-6;
  for (const auto& test_case : AllCases()) {
    SCOPED_TRACE(test_case.label);
    const Surface& s = *test_case.surface;
    for (const Vec2& alpha : DomainGrid(s, 6, 6, 0.9)) {
      const SurfaceGeometry g = s.Geometry(alpha);
      const Vec3 n_u = (s.Normal(alpha + Vec2(h, 0)) - s.Normal(alpha - Vec2(h, 0))) / (2 * h);
      const Vec3 n_v = (s.Normal(alpha + Vec2(0, h)) - s.Normal(alpha - Vec2(0, h))) / (2 * h);
      Eigen::Matrix<double, 3, 2> dn;
      dn.col(0) = n_u / g.metric(0, 0);
      dn.col(1) = n_v / g.metric(1, 1);
      const Mat2 k_fd = g.gauss_frame.leftCols<2>().transpose() * dn;
      EXPECT_LT((k_fd - g.curvature).norm(), 1e-6 * (1 + g.curvature.norm()))
          << "alpha = " << alpha.transpose() << "\nK =\n"
          << g.curvature << "\nK_fd =\n"
          << k_fd;
    }
  }
}

// The torsion form: T_1 = y^T (dx/du) / |c_u|, T_2 = y^T (dx/dv) / |c_v| (how the Gauss frame's x
// turns toward y along the chart lines), with dx finite differences of the Gauss frame, agrees
// with eq. 1.39 T = [c_v^T c_uu / (|c_u|^2 |c_v|), c_v^T c_uv / (|c_u| |c_v|^2)] evaluated
// from finite-difference chart derivatives, and with Geometry.
TEST(Geometry, TorsionMatchesFiniteDifferenceOfTheGaussFrame) {
  const double h = 1e-6;
  for (const auto& test_case : AllCases()) {
    SCOPED_TRACE(test_case.label);
    const Surface& s = *test_case.surface;
    for (const Vec2& alpha : DomainGrid(s, 6, 6, 0.9)) {
      const SurfaceGeometry g = s.Geometry(alpha);
      auto x_of = [&s](const Vec2& a) -> Vec3 { return s.Geometry(a).gauss_frame.col(0); };
      const Vec3 x_u = (x_of(alpha + Vec2(h, 0)) - x_of(alpha - Vec2(h, 0))) / (2 * h);
      const Vec3 x_v = (x_of(alpha + Vec2(0, h)) - x_of(alpha - Vec2(0, h))) / (2 * h);
      const Vec3 y = g.gauss_frame.col(1);
      const RowVec2 t_frame(y.dot(x_u) / g.metric(0, 0), y.dot(x_v) / g.metric(1, 1));

      const ChartDerivatives fd = FiniteDifferenceChart(s, alpha);
      const double nu = fd.c_u.norm(), nv = fd.c_v.norm();
      const RowVec2 t_eq139(fd.c_v.dot(fd.c_uu) / (nu * nu * nv),
                            fd.c_v.dot(fd.c_uv) / (nu * nv * nv));

      const double scale = 1 + g.torsion.norm();
      EXPECT_LT((t_frame - g.torsion).norm(), 1e-6 * scale)
          << "alpha = " << alpha.transpose() << " T = " << g.torsion << " T_fd = " << t_frame;
      EXPECT_LT((t_eq139 - t_frame).norm(), 1e-5 * scale)
          << "alpha = " << alpha.transpose() << " T_eq1.39 = " << t_eq139 << " T_fd = " << t_frame;
    }
  }
}

// With the unit y in place of c_v (a tempting reading of eq. 1.39), T would carry an extra
// 1/|c_v| and disagree with the frame rotation wherever |c_v| != 1: the ellipsoid shows it.
TEST(Geometry, TorsionWithUnitYInsteadOfCvWouldBeWrong) {
  const Ellipsoid ellipsoid(0.5, 0.8);
  const Vec2 alpha(0.4, 0.6);
  const SurfaceGeometry g = ellipsoid.Geometry(alpha);
  const ChartDerivatives d = ellipsoid.Chart(alpha);
  const double nu = d.c_u.norm(), nv = d.c_v.norm();
  const Vec3 y = d.c_v / nv;
  const double t1_with_unit_y = y.dot(d.c_uu) / (nu * nu * nv);
  ASSERT_GT(std::abs(nv - 1.0), 0.1);
  EXPECT_GT(std::abs(t1_with_unit_y - g.torsion(0)), 0.1 * std::abs(g.torsion(0)));
  EXPECT_NEAR(t1_with_unit_y * nv, g.torsion(0), 1e-12);
}

// The closed forms (sphere, cylinder, saddle, a placed chart) give the chart-derivative
// formulas' values (ChartGeometry) to round-off, over the domain and beyond it (a sphere past its
// poles, where cos v < 0; a barrel saddle past the end where its profile radius turns negative),
// and throw where those throw.
void ExpectClosedFormIsTheChartGeometry(const Surface& s, const Vec2& alpha) {
  SCOPED_TRACE(::testing::Message() << s.Kind() << " at " << alpha.transpose());
  const SurfaceGeometry closed = s.Geometry(alpha), generic = s.ChartGeometry(alpha);
  const double scale = 1.0 + generic.curvature.norm() + generic.torsion.norm() + generic.metric.norm();
  EXPECT_LT((closed.point - generic.point).norm(), 1e-15 * (1.0 + generic.point.norm()));
  EXPECT_LT((closed.gauss_frame - generic.gauss_frame).norm(), 1e-15);
  EXPECT_LT((closed.metric - generic.metric).norm(), 1e-15 * scale);
  EXPECT_LT((closed.curvature - generic.curvature).norm(), 1e-14 * scale);
  EXPECT_LT((closed.torsion - generic.torsion).norm(), 1e-14 * scale);
}

TEST(Geometry, ClosedFormsAreTheChartDerivativesGeometry) {
  const Sphere sphere(0.7);
  const std::shared_ptr<const Surface> placed = sphere.AlternativeCharts().at(0);
  const Cylinder cylinder(0.4, 1.0);
  const Saddle saddle(0.3, 2.0, 0.6), barrel(0.5, -0.6, 1.2);
  for (const Surface* s : {static_cast<const Surface*>(&sphere), placed.get(), static_cast<const Surface*>(&cylinder),
                           static_cast<const Surface*>(&saddle), static_cast<const Surface*>(&barrel)}) {
    for (const Vec2& alpha : DomainGrid(*s, 9, 9, 1.0)) ExpectClosedFormIsTheChartGeometry(*s, alpha);
  }
  for (double v : {1.7, 2.5, -2.0, 3.0}) ExpectClosedFormIsTheChartGeometry(sphere, Vec2(0.3, v));
  for (double v : {1.0, -1.2}) ExpectClosedFormIsTheChartGeometry(barrel, Vec2(-2.0, v));  // r < 0 there
  for (double v : {0.9, 1.5}) ExpectClosedFormIsTheChartGeometry(saddle, Vec2(2.0, v));   // beyond the ends
}

TEST(Geometry, ClosedFormsThrowWhereTheChartGeometryThrows) {
  const Sphere sphere(0.7);
  const std::shared_ptr<const Surface> placed = sphere.AlternativeCharts().at(0);
  const Saddle barrel(0.5, -0.6, 1.2);
  const double nan = std::nan(""), inf = INFINITY;
  const double neck = std::sqrt(0.5 / 0.6);  // the barrel's profile radius vanishes there
  const std::vector<std::pair<const Surface*, Vec2>> singular = {
      {&sphere, Vec2(0.3, 0.5 * kPi)}, {&sphere, Vec2(nan, 0.1)},       {&sphere, Vec2(0.1, inf)},
      {placed.get(), Vec2(1.0, -0.5 * kPi)}, {&barrel, Vec2(0.2, neck)}, {&barrel, Vec2(nan, 0.0)}};
  for (const auto& [s, alpha] : singular) {
    SCOPED_TRACE(::testing::Message() << s->Kind() << " at " << alpha.transpose());
    EXPECT_THROW(s->ChartGeometry(alpha), SurfaceError);
    EXPECT_THROW(s->Geometry(alpha), SurfaceError);
  }
  const Cylinder cylinder(0.4, 1.0);
  EXPECT_THROW(cylinder.ChartGeometry(Vec2(inf, 0.0)), SurfaceError);
  EXPECT_THROW(cylinder.Geometry(Vec2(inf, 0.0)), SurfaceError);
}

}  // namespace
}  // namespace biomorph
