// The atlas (surfaces/surface.h): the sphere's two charts cover it with a regular chart everywhere,
// a placed chart has its inner chart's geometry carried into the frame, and a change of chart
// (kinematics ChangeChart) keeps the point and the normal and turns psi so that an ideal contact's
// frames stay related by R_psi.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "plugin/geometry/se3.h"
#include "plugin/kinematics/contact_kinematics.h"
#include "plugin/surfaces/surfaces.h"

namespace biomorph {
namespace {

std::vector<std::shared_ptr<const Surface>> AtlasOf(const std::shared_ptr<const Surface>& surface) {
  std::vector<std::shared_ptr<const Surface>> charts = {surface};
  for (const std::shared_ptr<const Surface>& chart : surface->AlternativeCharts()) charts.push_back(chart);
  return charts;
}

std::vector<Vec3> UnitDirections(int n, unsigned seed) {
  std::mt19937 random(seed);
  std::normal_distribution<double> normal;
  std::vector<Vec3> directions = {Vec3::UnitX(), -Vec3::UnitX(), Vec3::UnitY(), -Vec3::UnitY(), Vec3::UnitZ(),
                                  -Vec3::UnitZ()};
  for (int i = 0; i < n; ++i) directions.push_back(Vec3(normal(random), normal(random), normal(random)).normalized());
  return directions;
}

TEST(Atlas, EveryPointOfTheSphereIsWithin45DegreesOfOneChartsEquator) {
  const double R = 0.03;
  const auto charts = AtlasOf(std::make_shared<Sphere>(R));
  ASSERT_EQ(charts.size(), 2u);
  for (const Vec3& n : UnitDirections(2000, 3)) {
    const Vec3 p = R * n;
    double best = 0.0;
    for (const auto& chart : charts) {
      const Vec2 alpha = chart->Project(p, Vec2::Zero());
      const double regularity = chart->Regularity(alpha);
      best = std::max(best, regularity);
      // Where the chart is regular, it reaches the point: Project and Point are inverse.
      if (regularity > 1e-3) {
        EXPECT_LT((chart->Point(alpha) - p).norm(), 1e-16 / regularity + 1e-17) << n.transpose();
        EXPECT_LT((chart->Normal(alpha) - n).norm(), 1e-14 / regularity) << n.transpose();
      }
    }
    EXPECT_GE(best, std::cos(M_PI / 4.0) - 1e-12) << n.transpose();
  }
  // Regularity is cos(latitude): 1 on the equator, 0 at the pole.
  EXPECT_DOUBLE_EQ(charts[0]->Regularity(Vec2(0.4, 0.0)), 1.0);
  EXPECT_NEAR(charts[0]->Regularity(Vec2(0.4, 1.0)), std::cos(1.0), 1e-15);
  EXPECT_NEAR(charts[0]->Regularity(Vec2(0.4, 0.5 * M_PI)), 0.0, 1e-15);
  // Chart 1's poles are chart 0's equator points +-x_S.
  EXPECT_LT((charts[1]->Point(Vec2(0.0, 0.5 * M_PI)) - R * Vec3::UnitX()).norm(), 1e-17);
}

TEST(Atlas, SurfacesWithRegularChartsDeclareNoAlternatives) {
  for (const auto& surface : std::vector<std::shared_ptr<const Surface>>{
           std::make_shared<Plane>(), std::make_shared<Cylinder>(0.02), std::make_shared<Saddle>(0.01, 10.0, 0.02)}) {
    EXPECT_TRUE(surface->AlternativeCharts().empty()) << surface->Kind();
    EXPECT_EQ(surface->Regularity(Vec2(0.1, 0.005)), 1.0) << surface->Kind();
  }
}

TEST(Atlas, APlacedChartHasItsInnerChartsGeometryCarriedIntoTheFrame) {
  const auto inner = std::make_shared<Ellipsoid>(0.05, 0.03);
  RigidTransform X_S_Si = RigidTransform::Identity();
  X_S_Si.linear() = ExpSO3(Vec3(0.4, -1.2, 0.7));
  X_S_Si.translation() = Vec3(0.01, -0.02, 0.03);
  const PlacedChart placed(inner, X_S_Si);
  for (const Vec2& alpha : {Vec2(0.3, -0.4), Vec2(-2.0, 1.1), Vec2(3.0, 0.0)}) {
    const SurfaceGeometry a = placed.Geometry(alpha), b = inner->Geometry(alpha);
    EXPECT_LT((a.point - X_S_Si * b.point).norm(), 1e-17);
    EXPECT_LT((a.gauss_frame - X_S_Si.linear() * b.gauss_frame).norm(), 1e-15);
    EXPECT_LT((a.metric - b.metric).norm(), 1e-16);
    EXPECT_LT((a.curvature - b.curvature).norm(), 1e-12);
    EXPECT_LT((a.torsion - b.torsion).norm(), 1e-12);
    EXPECT_LT((placed.Project(a.point, Vec2::Zero()) - alpha).norm(), 1e-9);
    EXPECT_EQ(placed.Regularity(alpha), inner->Regularity(alpha));
  }
}

// A change of chart of either side of an ideal sphere-sphere contact: the point and the normal
// stay, x turns by theta about the normal (R_to = R_from Rz(theta)), and with psi + theta the new
// frames are still related by R_psi (checked on the frames: R_Cf'^T R_Co' = R_psi').
TEST(Atlas, AChangeOfChartKeepsThePointAndTurnsPsiWithTheFrame) {
  const auto f = AtlasOf(std::make_shared<Sphere>(0.03));
  const auto o = AtlasOf(std::make_shared<Sphere>(0.05));
  std::mt19937 random(11);
  std::uniform_real_distribution<double> u(-M_PI, M_PI), v(-1.3, 1.3), psi(-M_PI, M_PI);
  for (int i = 0; i < 200; ++i) {
    const int side = i % 2;
    const auto& charts = side == 0 ? f : o;
    const Vec2 alpha(u(random), v(random));
    const ChartChange change = ChangeChart(*charts[0], alpha, *charts[1]);
    const SurfaceGeometry g0 = charts[0]->Geometry(alpha), g1 = charts[1]->Geometry(change.alpha);
    const double scale = side == 0 ? 0.03 : 0.05;
    EXPECT_LT((g1.point - g0.point).norm(), 1e-15 * scale);
    EXPECT_LT((g1.gauss_frame.col(2) - g0.gauss_frame.col(2)).norm(), 1e-14);
    EXPECT_LT((g1.gauss_frame - g0.gauss_frame * ExpSO3(Vec3(0, 0, change.theta))).norm(), 1e-14);
    EXPECT_NEAR(change.regularity, charts[1]->Regularity(change.alpha), 0.0);
    // An ideal contact at that point with angle psi0: the other side's frame follows from
    // R_Cf^T R_Co = R_psi (an involution, so also R_Co^T R_Cf = R_psi).
    const double psi0 = psi(random);
    const Mat3 R_other = g0.gauss_frame * PsiRotation(psi0);
    const Mat3 relation = side == 0 ? Mat3(g1.gauss_frame.transpose() * R_other)   // f switched
                                    : Mat3(R_other.transpose() * g1.gauss_frame);  // o switched
    EXPECT_LT((relation - PsiRotation(psi0 + change.theta)).norm(), 1e-13);
  }
}

}  // namespace
}  // namespace biomorph
