// Charts: analytic derivatives against finite differences, orthogonality, outward normals,
// domains and the chart singularities.
#include <gtest/gtest.h>

#include <cmath>

#include "plugin/surfaces/surfaces.h"
#include "tests/surfaces/surface_test_util.h"

namespace biomorph {
namespace {

using testing_surfaces::AllCases;
using testing_surfaces::DomainGrid;
using testing_surfaces::FiniteDifferenceChart;

constexpr double kPi = 3.141592653589793238462643383279502884;

TEST(Chart, DerivativesMatchCentralFiniteDifferences) {
  for (const auto& test_case : AllCases()) {
    SCOPED_TRACE(test_case.label);
    const Surface& s = *test_case.surface;
    for (const Vec2& alpha : DomainGrid(s, 5, 4, 0.9)) {
      SCOPED_TRACE(::testing::Message() << "alpha = " << alpha.transpose());
      const ChartDerivatives d = s.Chart(alpha);
      const ChartDerivatives fd = FiniteDifferenceChart(s, alpha);
      EXPECT_LT((d.c_u - fd.c_u).norm(), 1e-8);
      EXPECT_LT((d.c_v - fd.c_v).norm(), 1e-8);
      EXPECT_LT((d.c_uu - fd.c_uu).norm(), 1e-5);
      EXPECT_LT((d.c_uv - fd.c_uv).norm(), 1e-5);
      EXPECT_LT((d.c_vv - fd.c_vv).norm(), 1e-5);
      EXPECT_EQ(d.c, s.Point(alpha));
    }
  }
}

TEST(Chart, IsOrthogonalOverTheDomain) {
  for (const auto& test_case : AllCases()) {
    SCOPED_TRACE(test_case.label);
    const Surface& s = *test_case.surface;
    for (const Vec2& alpha : DomainGrid(s, 41, 41, 1.0)) {
      const ChartDerivatives d = s.Chart(alpha);
      EXPECT_LE(std::abs(d.c_u.dot(d.c_v)), 1e-12 * d.c_u.norm() * d.c_v.norm())
          << "alpha = " << alpha.transpose();
    }
  }
}

// The outward side: away from the centre (sphere, ellipsoid), from the axis (cylinder, saddle),
// +z for the plane.
Vec3 OutwardReference(const Surface& s, const Vec2& alpha) {
  const Vec3 c = s.Point(alpha);
  const std::string kind = s.Kind();
  if (kind == "plane") return Vec3::UnitZ();
  if (kind == "sphere" || kind == "ellipsoid") return c;
  return Vec3(c.x(), c.y(), 0.0);  // cylinder, saddle: radial
}

TEST(Chart, NormalPointsOutward) {
  for (const auto& test_case : AllCases()) {
    SCOPED_TRACE(test_case.label);
    const Surface& s = *test_case.surface;
    for (const Vec2& alpha : DomainGrid(s, 21, 21, 1.0)) {
      const Vec3 n = s.Normal(alpha);
      EXPECT_NEAR(n.norm(), 1.0, 1e-14);
      const Vec3 outward = OutwardReference(s, alpha);
      EXPECT_GT(n.dot(outward), 0.1 * outward.norm()) << "alpha = " << alpha.transpose();
    }
  }
  EXPECT_LT((Plane().Normal(Vec2(3.0, -7.0)) - Vec3::UnitZ()).norm(), 1e-15);
}

TEST(Chart, GaussFrameIsARightHandedRotation) {
  for (const auto& test_case : AllCases()) {
    SCOPED_TRACE(test_case.label);
    const Surface& s = *test_case.surface;
    for (const Vec2& alpha : DomainGrid(s, 9, 9, 1.0)) {
      const SurfaceGeometry g = s.Geometry(alpha);
      EXPECT_LT((g.gauss_frame.transpose() * g.gauss_frame - Mat3::Identity()).norm(), 1e-13);
      EXPECT_NEAR(g.gauss_frame.determinant(), 1.0, 1e-13);
      EXPECT_LT((g.gauss_frame.col(2) - s.Normal(alpha)).norm(), 1e-15);
      EXPECT_EQ(g.point, s.Point(alpha));
    }
  }
}

TEST(ChartDomain, PeriodicWrapAndContains) {
  const Sphere sphere(1.0);
  const ChartDomain d = sphere.Domain();
  EXPECT_TRUE(d.u_periodic);
  for (double u : {-10.0, -kPi, -1.0, 0.0, 2.0, kPi, 3 * kPi, 25.0}) {
    const Vec2 w = d.Wrap(Vec2(u, 0.3));
    EXPECT_GE(w.x(), -kPi);
    EXPECT_LT(w.x(), kPi);
    EXPECT_NEAR(std::remainder(w.x() - u, 2 * kPi), 0.0, 1e-12);
    EXPECT_EQ(w.y(), 0.3);
    // Same point on the surface.
    EXPECT_LT((sphere.Point(w) - sphere.Point(Vec2(u, 0.3))).norm(), 1e-12);
  }
  EXPECT_TRUE(d.Contains(Vec2(100.0, 0.0)));  // periodic u
  EXPECT_FALSE(d.Contains(Vec2(0.0, 0.5 * kPi)));  // the pole is outside
  EXPECT_FALSE(d.Contains(Vec2(0.0, std::nan(""))));

  const Plane plane(1.0, 2.0);
  const ChartDomain p = plane.Domain();
  EXPECT_FALSE(p.u_periodic);
  EXPECT_TRUE(p.Contains(Vec2(1.0, -2.0)));
  EXPECT_FALSE(p.Contains(Vec2(1.1, 0.0)));
  EXPECT_FALSE(p.Contains(Vec2(0.0, 2.1)));
  EXPECT_EQ(p.Wrap(Vec2(5.0, 7.0)), Vec2(5.0, 7.0));

  const Saddle saddle(0.3, 2.0, 0.6);
  EXPECT_TRUE(saddle.Domain().Contains(Vec2(0.0, 0.3)));
  EXPECT_FALSE(saddle.Domain().Contains(Vec2(0.0, 0.31)));
}

TEST(Chart, PolesAreSingularAndReportedNotNaN) {
  const Sphere sphere(0.5);
  const Ellipsoid ellipsoid(0.5, 0.7);
  for (double v : {0.5 * kPi, -0.5 * kPi}) {
    EXPECT_THROW(sphere.Geometry(Vec2(0.3, v)), SurfaceError);
    EXPECT_THROW(sphere.Normal(Vec2(0.3, v)), SurfaceError);
    EXPECT_THROW(ellipsoid.Geometry(Vec2(0.3, v)), SurfaceError);
  }
  try {
    sphere.Geometry(Vec2(0.0, 0.5 * kPi));
  } catch (const SurfaceError& e) {
    EXPECT_NE(std::string(e.what()).find("sphere"), std::string::npos) << e.what();
  }
  // The domain's edge is still regular and finite.
  const SurfaceGeometry g = sphere.Geometry(Vec2(0.3, sphere.Domain().upper.y()));
  EXPECT_TRUE(g.curvature.allFinite());
  EXPECT_TRUE(g.torsion.allFinite());
  EXPECT_LT((g.curvature - Mat2::Identity() / 0.5).norm(), 1e-6);
}

}  // namespace
}  // namespace biomorph
