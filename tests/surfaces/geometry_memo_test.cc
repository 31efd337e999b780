// GeometryMemo (plugin/surfaces/geometry_memo.h): a remembered point returns bitwise what
// Surface::Geometry returns without evaluating the chart again; the key is the surface and the
// coordinates' bits; two points are kept, the older one goes first; a throw keeps what was kept.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>

#include "plugin/surfaces/geometry_memo.h"
#include "plugin/surfaces/surfaces.h"

namespace biomorph {
namespace {

// A sphere that counts its chart evaluations.
class CountingSphere final : public Surface {
 public:
  explicit CountingSphere(double radius) : sphere_(radius) {}
  std::string Kind() const override { return "sphere"; }
  ChartDerivatives Chart(const Vec2& alpha) const override {
    ++calls;
    return sphere_.Chart(alpha);
  }
  ChartDomain Domain() const override { return sphere_.Domain(); }
  mutable int calls = 0;

 private:
  Sphere sphere_;
};

bool BitwiseEqual(const SurfaceGeometry& a, const SurfaceGeometry& b) {
  return std::memcmp(a.point.data(), b.point.data(), sizeof(double) * 3) == 0 &&
         std::memcmp(a.gauss_frame.data(), b.gauss_frame.data(), sizeof(double) * 9) == 0 &&
         std::memcmp(a.metric.data(), b.metric.data(), sizeof(double) * 4) == 0 &&
         std::memcmp(a.curvature.data(), b.curvature.data(), sizeof(double) * 4) == 0 &&
         std::memcmp(a.torsion.data(), b.torsion.data(), sizeof(double) * 2) == 0;
}

TEST(GeometryMemo, ARememberedPointIsBitwiseTheGeometryWithoutANewChartEvaluation) {
  CountingSphere sphere(0.02);
  GeometryMemo memo;
  const Vec2 a(0.3, -0.7), b(-1.1, 0.4);
  const SurfaceGeometry first = memo.Get(sphere, a);
  EXPECT_EQ(sphere.calls, 1);
  EXPECT_TRUE(BitwiseEqual(first, sphere.Geometry(a)));
  EXPECT_EQ(sphere.calls, 2);
  EXPECT_TRUE(BitwiseEqual(memo.Get(sphere, a), first));
  EXPECT_EQ(sphere.calls, 2);
  // Two points alternating (RK4's stages between a step's start and its end) both stay.
  memo.Get(sphere, b);
  EXPECT_EQ(sphere.calls, 3);
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(BitwiseEqual(memo.Get(sphere, i % 2 ? a : b), sphere.Geometry(i % 2 ? a : b)));
  }
  EXPECT_EQ(sphere.calls, 3 + 4);  // only the four direct Geometry calls evaluated the chart
}

TEST(GeometryMemo, AThirdPointReplacesTheOlderOfTheTwo) {
  CountingSphere sphere(0.02);
  GeometryMemo memo;
  const Vec2 a(0.3, -0.7), b(-1.1, 0.4), c(2.0, 0.1);
  memo.Get(sphere, a);
  memo.Get(sphere, b);
  memo.Get(sphere, c);  // replaces a
  EXPECT_EQ(sphere.calls, 3);
  memo.Get(sphere, b);
  memo.Get(sphere, c);
  EXPECT_EQ(sphere.calls, 3);
  memo.Get(sphere, a);
  EXPECT_EQ(sphere.calls, 4);
}

TEST(GeometryMemo, TheKeyIsTheSurfaceAndTheCoordinatesBits) {
  CountingSphere small(0.02), large(0.05);
  GeometryMemo memo;
  const Vec2 a(0.3, -0.7);
  memo.Get(small, a);
  const SurfaceGeometry g = memo.Get(large, a);  // another surface: evaluated
  EXPECT_EQ(large.calls, 1);
  EXPECT_NEAR(g.point.norm(), 0.05, 1e-17);
  memo.Get(small, Vec2(0.3, std::nextafter(-0.7, 0.0)));  // one ulp away: evaluated
  EXPECT_EQ(small.calls, 2);
  memo.Get(small, Vec2(0.0, 0.0));
  memo.Get(small, Vec2(-0.0, 0.0));  // -0 has other bits: evaluated
  EXPECT_EQ(small.calls, 4);
}

TEST(GeometryMemo, AThrowingEvaluationKeepsWhatWasRemembered) {
  CountingSphere sphere(0.02);
  GeometryMemo memo;
  const Vec2 a(0.3, -0.7), b(-1.1, 0.4);
  memo.Get(sphere, a);
  memo.Get(sphere, b);
  EXPECT_THROW(memo.Get(sphere, Vec2(0.0, 0.5 * kPi)), SurfaceError);  // the pole: c_u = 0
  const int calls = sphere.calls;
  EXPECT_TRUE(BitwiseEqual(memo.Get(sphere, a), sphere.Geometry(a)));
  EXPECT_TRUE(BitwiseEqual(memo.Get(sphere, b), sphere.Geometry(b)));
  EXPECT_EQ(sphere.calls, calls + 2);  // the two direct calls only
}

}  // namespace
}  // namespace biomorph
