// The ellipsoid's atlas (ellipsoid.h, spheroid_conformal.h): the conformal chart F(q) lies on the
// spheroid, is orthogonal and conformal (|c_u| = cos v' |c_v|), matches finite differences, has the
// latitude chart's outward normal and curvature at the same point (frames turned about n), covers
// the latitude chart's poles so that every point has a chart within 45 degrees of its equator, is
// inverted by its Project (also at the spheroid's poles), and for a = c is the sphere's second chart.
// The derivation itself (isometric latitudes, B's closed forms) is checked against its series.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <ostream>
#include <random>
#include <vector>

#include "plugin/geometry/se3.h"
#include "plugin/kinematics/contact_kinematics.h"
#include "plugin/surfaces/surfaces.h"
#include "tests/surfaces/surface_test_util.h"

namespace biomorph {
namespace {


struct SpheroidCase {
  const char* name;
  double a, c;
};

void PrintTo(const SpheroidCase& c, std::ostream* os) { *os << c.name; }

const SpheroidCase kSpheroids[] = {
    {"oblate", 0.05, 0.03},
    {"prolate", 0.03, 0.05},
    {"round", 0.04, 0.04},
    {"flat_oblate", 0.05, 0.008},
    {"long_prolate", 0.01, 0.05},
};

// Round-off bound of RoundOffUnits (measured: see the tests' output).
constexpr double kRoundOff = 3e-15;

class SpheroidAtlas : public ::testing::TestWithParam<SpheroidCase> {
 protected:
  void TearDown() override {
    if (worst_round_off_ > 0.0) {
      std::printf("%s: point round-off <= %.2e (max(a, c) + |c_v|)\n", GetParam().name, worst_round_off_);
    }
  }
  double a() const { return GetParam().a; }
  double c() const { return GetParam().c; }
  double scale() const { return std::max(a(), c()); }
  std::shared_ptr<const Ellipsoid> ellipsoid() const { return std::make_shared<Ellipsoid>(a(), c()); }
  std::shared_ptr<const Surface> conformal() const {
    const auto charts = ellipsoid()->AlternativeCharts();
    EXPECT_EQ(charts.size(), 1u);
    return charts.at(0);
  }
  // The spheroid's point in direction n from its centre.
  Vec3 PointInDirection(const Vec3& n) const {
    return n / std::sqrt((n.x() * n.x() + n.y() * n.y()) / (a() * a()) + n.z() * n.z() / (c() * c()));
  }
  // The spheroid's implicit function x^2/a^2 + y^2/a^2 + z^2/c^2 - 1 and its outward unit normal.
  double Implicit(const Vec3& p) const {
    return (p.x() * p.x() + p.y() * p.y()) / (a() * a()) + p.z() * p.z() / (c() * c()) - 1.0;
  }
  // Round-off of a point found through chart coordinates: relative to the spheroid's size plus the
  // chart's scale |c_v| (m/rad) there, since its coordinates carry an absolute round-off (1e-16 rad).
  double RoundOffUnits(const Surface& chart, const Vec2& alpha, const Vec3& error) const {
    const double units = error.norm() / (scale() + chart.Chart(alpha).c_v.norm());
    worst_round_off_ = std::max(worst_round_off_, units);
    return units;
  }
  mutable double worst_round_off_ = 0.0;
  Vec3 ExactNormal(const Vec3& p) const {
    return Vec3(p.x() / (a() * a()), p.y() / (a() * a()), p.z() / (c() * c())).normalized();
  }
};

// Chart coordinates over the conformal chart: a grid of the whole domain plus the spheroid's poles
// (u' = +-pi/2, v' = 0) and points next to them.
std::vector<Vec2> ConformalSamples(const Surface& chart) {
  std::vector<Vec2> alphas = testing_surfaces::DomainGrid(chart, 24, 21, 0.999);
  for (double u : {0.5 * kPi, -0.5 * kPi}) {
    for (double du : {0.0, 1e-9, -1e-5, 0.01}) {
      for (double v : {0.0, 1e-8, -0.003, 0.2}) alphas.emplace_back(u + du, v);
    }
  }
  return alphas;
}

TEST_P(SpheroidAtlas, TheConformalChartLiesOnTheSpheroid) {
  const auto chart = conformal();
  double worst = 0.0;
  for (const Vec2& alpha : ConformalSamples(*chart)) {
    // The distance to the spheroid, |f| / |grad f| to first order, in units of the larger axis.
    const Vec3 p = chart->Point(alpha);
    const double gradient = 2.0 * Vec3(p.x() / (a() * a()), p.y() / (a() * a()), p.z() / (c() * c())).norm();
    const double distance = std::abs(Implicit(p)) / gradient / scale();
    worst = std::max(worst, distance);
    EXPECT_LT(distance, 1e-15) << "alpha = " << alpha.transpose();
  }
  std::printf("%s: the distance to x^2/a^2 + y^2/a^2 + z^2/c^2 = 1 <= %.2e max(a, c)\n", GetParam().name, worst);
  // Its poles are the spheroid's equator points +-x_S; the spheroid's poles are on its equator.
  EXPECT_LT((chart->Point(Vec2(0.0, 0.5 * kPi)) - a() * Vec3::UnitX()).norm(), 1e-17);
  EXPECT_LT((chart->Point(Vec2(0.0, -0.5 * kPi)) + a() * Vec3::UnitX()).norm(), 1e-17);
  // (to round-off in the coordinates: cos(pi/2) = 6e-17 rad on the unit sphere, times the chart's
  // scale |c_v| there, 1.6 m/rad for the long prolate spheroid)
  const double pole_scale = chart->Geometry(Vec2(0.5 * kPi, 0.0)).metric(1, 1);
  EXPECT_LT((chart->Point(Vec2(0.5 * kPi, 0.0)) - c() * Vec3::UnitZ()).norm(), 1e-16 * pole_scale + 1e-17);
  EXPECT_LT((chart->Point(Vec2(-0.5 * kPi, 0.0)) + c() * Vec3::UnitZ()).norm(), 1e-16 * pole_scale + 1e-17);
}

// Orthogonal (what Surface needs) and conformal (the unit sphere's chart has |q_u| = cos v' |q_v|,
// and F scales every direction alike): both hold to round-off, also at the spheroid's poles.
TEST_P(SpheroidAtlas, TheConformalChartIsOrthogonalAndScalesBothDirectionsAlike) {
  const auto chart = conformal();
  double worst_dot = 0.0, worst_ratio = 0.0;
  for (const Vec2& alpha : ConformalSamples(*chart)) {
    const ChartDerivatives d = chart->Chart(alpha);
    const double dot = std::abs(d.c_u.dot(d.c_v)) / (d.c_u.norm() * d.c_v.norm());
    const double ratio = std::abs(d.c_u.norm() - std::cos(alpha.y()) * d.c_v.norm()) / d.c_v.norm();
    worst_dot = std::max(worst_dot, dot);
    worst_ratio = std::max(worst_ratio, ratio);
    EXPECT_LT(dot, 1e-14) << "alpha = " << alpha.transpose();
    EXPECT_LT(ratio, 1e-14) << "alpha = " << alpha.transpose();
  }
  std::printf("%s: |c_u . c_v| / (|c_u| |c_v|) <= %.2e, ||c_u| - cos v' |c_v|| / |c_v| <= %.2e\n",
              GetParam().name, worst_dot, worst_ratio);
}

// Fourth-order central differences of the chart point with steps scaled by the chart's own length
// scale L = |c'| / |c''| (rad): the long prolate spheroid's conformal scale changes within 1e-3 rad
// of its pole (its pole cap is the image of a small cap of the sphere), too fast for the fixed
// steps of surface_test_util.h.
ChartDerivatives FourthOrderDifferences(const Surface& s, const Vec2& alpha) {
  auto d1 = [](const auto& f, double h) { return Vec3((8.0 * (f(h) - f(-h)) - (f(2 * h) - f(-2 * h))) / (12.0 * h)); };
  auto d2 = [](const auto& f, double h) {
    return Vec3((-f(2 * h) + 16.0 * f(h) - 30.0 * f(0.0) + 16.0 * f(-h) - f(-2 * h)) / (12.0 * h * h));
  };
  const ChartDerivatives exact = s.Chart(alpha);
  const double first = std::max(exact.c_u.norm(), exact.c_v.norm());
  const double L = std::min(1.0, first / std::max({exact.c_uu.norm(), exact.c_uv.norm(), exact.c_vv.norm()}));
  const double h1 = 1e-4 * L, h2 = 1e-3 * L;
  auto along_u = [&](const Vec2& at) { return [&s, at](double t) { return s.Point(at + Vec2(t, 0.0)); }; };
  auto along_v = [&](const Vec2& at) { return [&s, at](double t) { return s.Point(at + Vec2(0.0, t)); }; };
  ChartDerivatives d;
  d.c = s.Point(alpha);
  d.c_u = d1(along_u(alpha), h1);
  d.c_v = d1(along_v(alpha), h1);
  d.c_uu = d2(along_u(alpha), h2);
  d.c_vv = d2(along_v(alpha), h2);
  d.c_uv = d1([&](double t) { return d1(along_u(alpha + Vec2(0.0, t)), h2); }, h2);
  return d;
}

TEST_P(SpheroidAtlas, TheConformalChartsDerivativesMatchFiniteDifferences) {
  const auto chart = conformal();
  double worst1 = 0.0, worst2 = 0.0;
  for (const Vec2& alpha : ConformalSamples(*chart)) {
    if (std::abs(alpha.y()) > 0.5 * kPi - 1e-2) continue;  // the stencil would cross the chart's pole
    const ChartDerivatives d = chart->Chart(alpha);
    const ChartDerivatives fd = FourthOrderDifferences(*chart, alpha);
    const double first = std::max(d.c_u.norm(), d.c_v.norm());
    const double second = std::max({d.c_uu.norm(), d.c_uv.norm(), d.c_vv.norm(), first});
    const double e1 = std::max((d.c_u - fd.c_u).norm(), (d.c_v - fd.c_v).norm()) / first;
    const double e2 = std::max({(d.c_uu - fd.c_uu).norm(), (d.c_uv - fd.c_uv).norm(), (d.c_vv - fd.c_vv).norm()}) /
                      second;
    worst1 = std::max(worst1, e1);
    worst2 = std::max(worst2, e2);
    EXPECT_LT(e1, 3e-9) << "alpha = " << alpha.transpose();
    EXPECT_LT(e2, 1e-6) << "alpha = " << alpha.transpose();
  }
  std::printf("%s: finite differences, relative error first %.2e second %.2e\n", GetParam().name, worst1, worst2);
}

// At random points of the spheroid where both charts are regular: the same point, the spheroid's
// outward normal in both, the same curvature (K_1 = R^T K_0 R with R the turn theta about n of the
// Gauss frames, ChangeChart), so the same det K, trace K and principal curvatures, which are the
// spheroid's closed forms.
TEST_P(SpheroidAtlas, BothChartsGiveTheSameNormalAndCurvatureWithFramesTurnedAboutTheNormal) {
  const auto latitude = ellipsoid();
  const auto chart = conformal();
  std::mt19937 random(5);
  std::normal_distribution<double> normal;
  double worst_k = 0.0;
  int compared = 0;
  for (int i = 0; i < 600; ++i) {
    const Vec3 p = PointInDirection(Vec3(normal(random), normal(random), normal(random)).normalized());
    const Vec2 alpha0 = latitude->Project(p, Vec2::Zero());
    if (latitude->Regularity(alpha0) < 0.05) continue;
    const ChartChange change = ChangeChart(*latitude, alpha0, *chart);
    if (change.regularity < 0.05) continue;
    ++compared;
    const SurfaceGeometry g0 = latitude->Geometry(alpha0), g1 = chart->Geometry(change.alpha);
    EXPECT_LT(RoundOffUnits(*latitude, alpha0, g0.point - p), kRoundOff);
    EXPECT_LT(RoundOffUnits(*chart, change.alpha, g1.point - p), kRoundOff);
    EXPECT_LT((g1.gauss_frame.col(2) - ExactNormal(p)).norm(), 1e-14);
    EXPECT_LT((g0.gauss_frame.col(2) - ExactNormal(p)).norm(), 1e-14);
    EXPECT_LT((g1.gauss_frame - g0.gauss_frame * ExpSO3(Vec3(0, 0, change.theta))).norm(), 1e-13);
    Mat2 turn;
    turn << std::cos(change.theta), -std::sin(change.theta), std::sin(change.theta), std::cos(change.theta);
    const Mat2 K0 = g0.curvature, K1 = g1.curvature;
    const double k_scale = K0.norm();
    worst_k = std::max(worst_k, (K1 - turn.transpose() * K0 * turn).norm() / k_scale);
    EXPECT_LT((K1 - turn.transpose() * K0 * turn).norm(), 1e-12 * k_scale);
    EXPECT_NEAR(K1.determinant(), K0.determinant(), 1e-12 * k_scale * k_scale);
    EXPECT_NEAR(K1.trace(), K0.trace(), 1e-12 * k_scale);
    const Eigen::SelfAdjointEigenSolver<Mat2> e0(K0), e1(K1);
    EXPECT_LT((e1.eigenvalues() - e0.eigenvalues()).norm(), 1e-12 * k_scale);
    // The spheroid's principal curvatures at parametric latitude v: c / (a w) and a c / w^3.
    const double v = alpha0.y();
    const double w = std::hypot(a() * std::sin(v), c() * std::cos(v));
    Vec2 closed(c() / (a() * w), a() * c() / (w * w * w));
    if (closed.x() > closed.y()) std::swap(closed.x(), closed.y());
    EXPECT_LT((e1.eigenvalues() - closed).norm(), 1e-12 * k_scale);
  }
  EXPECT_GT(compared, 300);
  std::printf("%s: %d points, |K_1 - R^T K_0 R| / |K_0| <= %.2e\n", GetParam().name, compared, worst_k);
}

// Random directions, the poles and +-x, +-y: one of the two charts has Regularity >= cos 45 deg,
// and wherever a chart is regular its Project and Point are inverse with the spheroid's normal.
TEST_P(SpheroidAtlas, EveryPointHasAChartWithin45DegreesOfItsEquator) {
  const auto latitude = ellipsoid();
  const auto chart = conformal();
  const std::vector<std::shared_ptr<const Surface>> charts = {latitude, chart};
  std::vector<Vec3> directions = {Vec3::UnitX(), -Vec3::UnitX(), Vec3::UnitY(), -Vec3::UnitY(), Vec3::UnitZ(),
                                  -Vec3::UnitZ()};
  std::mt19937 random(3);
  std::normal_distribution<double> normal;
  for (int i = 0; i < 2000; ++i) {
    directions.push_back(Vec3(normal(random), normal(random), normal(random)).normalized());
  }
  double lowest_best = 1.0;
  for (const Vec3& n : directions) {
    const Vec3 p = PointInDirection(n);
    double best = 0.0;
    double regularity[2];
    for (int k = 0; k < 2; ++k) {
      const Vec2 alpha = charts[k]->Project(p, Vec2::Zero());
      regularity[k] = charts[k]->Regularity(alpha);
      best = std::max(best, regularity[k]);
      if (regularity[k] > 1e-3) {
        EXPECT_LT(RoundOffUnits(*charts[k], alpha, charts[k]->Point(alpha) - p), kRoundOff)
            << k << ": " << n.transpose();
        // (at the chart's own point: its coordinates' round-off moves the point, 1.6e-16 m at the long
        // prolate spheroid's pole, where the normal turns by 500 rad/m)
        EXPECT_LT((charts[k]->Normal(alpha) - ExactNormal(charts[k]->Point(alpha))).norm(), 1e-14 / regularity[k])
            << k << ": " << n.transpose();
      }
    }
    // Both are cos(latitude) of one unit-sphere point q in the frames (x, y, z) and (y, z, x):
    // r_0^2 = 1 - q_z^2 and r_1^2 = 1 - q_x^2, so r_0^2 + r_1^2 = 1 + q_y^2 >= 1.
    EXPECT_GE(regularity[0] * regularity[0] + regularity[1] * regularity[1], 1.0 - 1e-12) << n.transpose();
    EXPECT_GE(best, std::cos(kPi / 4.0) - 1e-12) << n.transpose();
    lowest_best = std::min(lowest_best, best);
  }
  std::printf("%s: the best chart's regularity >= %.4f (cos 45 deg = %.4f)\n", GetParam().name, lowest_best,
              std::cos(kPi / 4.0));
  // At the poles: the latitude chart's regularity is 0, the conformal chart's 1, and its Project
  // and Point are inverse there.
  for (double sign : {1.0, -1.0}) {
    const Vec3 pole = sign * c() * Vec3::UnitZ();
    EXPECT_NEAR(latitude->Regularity(latitude->Project(pole, Vec2::Zero())), 0.0, 2e-6);
    const Vec2 alpha = chart->Project(pole, Vec2(1.0, 1.0));
    EXPECT_NEAR(alpha.x(), sign * 0.5 * kPi, 1e-15);
    EXPECT_NEAR(alpha.y(), 0.0, 1e-15);
    EXPECT_EQ(chart->Regularity(alpha), 1.0);
    EXPECT_LT(RoundOffUnits(*chart, alpha, chart->Point(alpha) - pole), kRoundOff);
    EXPECT_LT((chart->Normal(alpha) - ExactNormal(chart->Point(alpha))).norm(), 1e-15);
    EXPECT_LT((chart->Normal(alpha) - sign * Vec3::UnitZ()).norm(), 1e-13);
  }
  // Regularity is cos(latitude) of the unit sphere: the latitude chart's at parametric latitude v
  // is cos chi(v), 1 on the equator, 0 at the pole; the conformal chart's cos v'.
  EXPECT_DOUBLE_EQ(latitude->Regularity(Vec2(0.4, 0.0)), 1.0);
  EXPECT_NEAR(latitude->Regularity(Vec2(0.4, 0.5 * kPi)), 0.0, 1e-15);
  EXPECT_NEAR(chart->Regularity(Vec2(0.4, 1.0)), std::cos(1.0), 1e-15);
}

// Off the surface too: a point at distance d along the normal (inside or outside, d within a
// third of the smallest radius of curvature) projects back to the foot point, in both charts,
// including over the poles and in the equatorial plane (the 1-D search's special ends).
TEST_P(SpheroidAtlas, ProjectFindsTheFootPointInBothCharts) {
  const auto latitude = ellipsoid();
  const auto chart = conformal();
  const double smallest_radius = std::min({c() * c() / a(), a() * a() / c(), a()});
  std::mt19937 random(9);
  std::normal_distribution<double> normal;
  std::vector<Vec3> directions = {Vec3::UnitZ(), -Vec3::UnitZ(), Vec3::UnitX(), Vec3(1, 1, 0).normalized(),
                                  Vec3(1e-9, 0, 1).normalized()};
  for (int i = 0; i < 300; ++i) directions.push_back(Vec3(normal(random), normal(random), normal(random)).normalized());
  for (const Vec3& n : directions) {
    const Vec3 foot = PointInDirection(n);
    for (double d : {0.3, -0.3, 1e-3}) {
      const Vec3 p = foot + d * smallest_radius * ExactNormal(foot);
      for (const auto& s : std::vector<std::shared_ptr<const Surface>>{latitude, chart}) {
        const Vec2 alpha = s->Project(p, Vec2(0.2, -0.1));
        const double regularity = s->Regularity(alpha);
        if (regularity < 1e-3) continue;  // at the chart's pole: clamped to the domain
        EXPECT_LT(RoundOffUnits(*s, alpha, s->Point(alpha) - foot), kRoundOff)
            << s->Kind() << " n = " << n.transpose() << " d = " << d;
      }
    }
  }
}

std::string SpheroidName(const ::testing::TestParamInfo<SpheroidCase>& info) { return info.param.name; }

INSTANTIATE_TEST_SUITE_P(Spheroids, SpheroidAtlas, ::testing::ValuesIn(kSpheroids), SpheroidName);

// For a = c the map F is the identity times R and the conformal chart is the sphere's second chart.
TEST(SpheroidAtlas, ARoundSpheroidsConformalChartIsTheSpheresSecondChart) {
  const double R = 0.04;
  const Ellipsoid round(R, R);
  const Sphere sphere(R);
  const auto conformal = round.AlternativeCharts().at(0);
  const auto placed = sphere.AlternativeCharts().at(0);
  for (const Vec2& alpha : testing_surfaces::DomainGrid(*conformal, 12, 11, 0.99)) {
    const ChartDerivatives d = conformal->Chart(alpha), e = placed->Chart(alpha);
    // To a few ulps of R = 0.04 (7e-18).
    EXPECT_LT((d.c - e.c).norm(), 4e-17);
    EXPECT_LT((d.c_u - e.c_u).norm() + (d.c_v - e.c_v).norm(), 4e-17);
    EXPECT_LT((d.c_uu - e.c_uu).norm() + (d.c_uv - e.c_uv).norm() + (d.c_vv - e.c_vv).norm(), 6e-17);
    EXPECT_EQ(conformal->Regularity(alpha), placed->Regularity(alpha));
    EXPECT_NEAR(round.Regularity(alpha), sphere.Regularity(alpha), 1e-16);
    const Vec3 p = sphere.Point(alpha) * 1.3;
    EXPECT_LT((conformal->Project(p, Vec2::Zero()) - placed->Project(p, Vec2::Zero())).norm(), 1e-14);
  }
}

// The derivation: the unit sphere's isometric latitude atanh(sin chi) equals the spheroid's
// atanh(sin phi) - B(sin phi) with B as the series sum_k e^{2k} sigma^{2k-1} / (2k-1) (summed
// here; the map uses B's closed forms e atanh(e sigma) and -e' atan(e' sigma)), and the map keeps
// longitude: the chart's point at sphere latitude chi has geodetic latitude phi.
TEST(SpheroidAtlas, TheMapMatchesIsometricLatitudesAsTheirSeriesSays) {
  for (const Vec2& axes : {Vec2(0.05, 0.03), Vec2(0.04, 0.05), Vec2(0.05, 0.04)}) {  // the series converges: |e^2| < 1
    const double a = axes.x(), c = axes.y();
    const double e2 = 1.0 - c * c / (a * a);
    const SpheroidConformalMap map(a, c);
    for (double phi = -1.2; phi <= 1.2; phi += 0.1) {
      const double sigma = std::sin(phi);
      double B = 0.0, term = sigma;
      for (int k = 1; k < 400; ++k) {
        term *= e2;  // e^{2k} sigma^{2k-1}
        B += term / (2 * k - 1);
        term *= sigma * sigma;
      }
      const double s = map.SOfSigma(sigma);
      EXPECT_NEAR(std::atanh(s), std::atanh(sigma) - B, 1e-14) << a << " " << c << " phi = " << phi;
      EXPECT_NEAR(map.SigmaOfS(s), sigma, 1e-14);
      // F at the unit-sphere point of latitude chi = asin(s): the spheroid's point whose normal
      // has latitude phi.
      const SpheroidConformalMap::Profile profile = map.At(s);
      const Vec3 point(a * profile.G * std::sqrt(1.0 - s * s), 0.0, c * profile.H);
      const Vec3 n = Vec3(point.x() / (a * a), 0.0, point.z() / (c * c)).normalized();
      EXPECT_NEAR(std::atan2(n.z(), n.x()), phi, 1e-14);
      // And the point is the one SphereLatitudeOf maps back to s.
      const double v = std::atan2(point.z() / c, point.x() / a);
      double sin_chi = 0.0, cos_chi = 0.0;
      map.SphereLatitudeOf(v, &sin_chi, &cos_chi);
      EXPECT_NEAR(sin_chi, s, 1e-15);
      EXPECT_NEAR(cos_chi, std::sqrt(1.0 - s * s), 1e-15);
    }
    EXPECT_EQ(map.SigmaOfS(1.0), 1.0);
    EXPECT_EQ(map.SOfSigma(-1.0), -1.0);
  }
}

}  // namespace
}  // namespace biomorph
