// The atlas (surfaces/surface.h, mujoco/contact_plugin.h): a sphere's (a spheroid's) contact point
// that comes within 40 degrees of its chart's pole moves to the surface's other chart, with no user
// choice of frame. MuJoCo in the loop, the ball (F, free, heavy; rolling_test_util.h) driven
// through exact rolling motions in closed form:
//  - over a pole and along the equator: the same closed loop on the floor (the centre on a circle
//    of radius R, one turn in 1 s, no spin) from two initial orientations of the ball, one whose
//    contact trace on the ball runs through chart 0's pole, one that stays within 45 degrees of its
//    equator: no step is clamped or singular, the first switches charts, and both are equally
//    accurate, at second order;
//  - long random paths on a plane and on a fixed sphere: piecewise-constant rolling velocities,
//    random directions, for 20 s: many switches on both surfaces, no clamped step, the error bounded;
//  - one contact state written in either chart gives the same wrench and contact point.
// The ellipsoid (a spheroid, its second chart the conformal one of surfaces/spheroid_conformal.h),
// oblate and prolate, driven through exact rolling motions on the floor:
//  - along a meridian over its pole: no clamped step, two switches, and the accuracy (order 2) of
//    the same roll run on the conformal chart's equator from the start;
//  - long random rolls (piecewise-constant horizontal angular velocity, 20 s; the floor point by
//    quadrature): many switches, no clamped step, the error bounded, order 2;
//  - one contact state written in either chart gives the same wrench and contact point.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "plugin/geometry/se3.h"
#include "plugin/kinematics/contact_kinematics.h"
#include "plugin/mujoco/contact_state.h"
#include "plugin/surfaces/surfaces.h"
#include "tests/plugin/plugin_test_util.h"
#include "tests/plugin/rolling_test_util.h"

namespace biomorph {
namespace {

constexpr double kPi = 3.141592653589793238462643383279502884;
namespace cs = contact_state;

Mat3 Rz(double a) { return ExpSO3(Vec3(0, 0, a)); }

// The ball (radius R, its frame at its centre) rolling on the floor z = 0 with its centre on the
// circle of radius rho about the origin, Omega rad/s, without spin: w(t) = z x v_c(t) / R =
// Rz(Omega t) w0 with w0 = (-V / R, 0, 0), V = rho Omega; the orientation solves R' = w^ R:
// R(t) = Rz(Omega t) Exp(t (w0 - Omega z)) R0 (in the frame turning with the centre the angular
// velocity is the constant w0 - Omega z).
RigidTransform LoopPose(double R, double rho, double omega, const Mat3& R0, double t) {
  const Vec3 w0(-rho * omega / R, 0.0, 0.0);
  RigidTransform X = RigidTransform::Identity();
  X.linear() = Rz(omega * t) * ExpSO3(t * (w0 - Vec3(0, 0, omega))) * R0;
  X.translation() = Vec3(rho * std::cos(omega * t), rho * std::sin(omega * t), R);
  return X;
}

struct LoopRun {
  test::AnchorError error;
  int switches = 0;    // changes of the ball's chart
  bool clean = true;   // every evaluation's status kOk
};

// Drives the body through pose(t) over 1 s in the model's n steps (test::DriveTo, mj_step), then
// an mj_forward at t = 1: counts the ball's chart switches from `chart` and any evaluation whose
// status is not kOk. The caller takes the anchors' error from the final contact.
template <typename PoseAt>
LoopRun DriveCountingSwitches(const mjModel* m, mjData* d, const Plant& plant, int n, int chart, const PoseAt& pose) {
  LoopRun run;
  for (int i = 0; i < n; ++i) {
    test::DriveTo(m, d, pose((i + 1) * m->opt.timestep));
    mj_step(m, d);
    const ContactView c = plant.contact(d, 0);
    if (c.status() != ContactStatus::kOk) run.clean = false;
    if (c.chart(0) != chart) ++run.switches;
    chart = c.chart(0);
  }
  mj_forward(m, d);
  const ContactView c = plant.contact(d, 0);
  if (c.status() != ContactStatus::kOk) run.clean = false;
  if (c.chart(0) != chart) ++run.switches;
  return run;
}

// One loop (1 s) at n steps from orientation R0; the contact starts on the ball at R0^T (-z) R.
LoopRun RunLoop(const Mat3& R0, int n) {
  const double R = 0.02, rho = 0.02, omega = 2.0 * kPi;
  const std::vector<double> inf = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  const std::string path = test::WriteModel(
      "atlas_loop.xml", test::DrivenContactXml("sphere", {R}, "plane", inf, RigidTransform::Identity(),
                                               LoopPose(R, rho, omega, R0, 0.0), nullptr));
  ModelPtr model = LoadModel(path);
  mjModel* m = model.get();
  m->opt.timestep = 1.0 / n;
  const Plant plant(m);
  DataPtr data = MakeData(m);
  mjData* d = data.get();
  mj_forward(m, d);
  LoopRun run = DriveCountingSwitches(m, d, plant, n, plant.contact(d, 0).chart(0),
                                      [&](double t) { return LoopPose(R, rho, omega, R0, t); });
  const ContactView c = plant.contact(d, 0);
  const RigidTransform X = LoopPose(R, rho, omega, R0, 1.0);
  const Vec3 bottom_W(X.translation().x(), X.translation().y(), 0.0);
  run.error = test::AnchorErrorOf(c, X.linear(), Mat3::Identity(), X.inverse() * bottom_W, bottom_W);
  return run;
}

TEST(Atlas, ABallRolledOverAPoleIsAsAccurateAsOnTheEquator) {
  // R0^T maps the world axes to the ball's: the contact starts at x_S on chart 0's equator, and the
  // trace (a 45 degree circle about R0^T (w0 - Omega z)) passes through the pole z_S ...
  Mat3 over_pole;
  over_pole << 0, 0, -1, 0, -1, 0, -1, 0, 0;
  // ... or through y_S, never beyond 45 degrees of latitude.
  Mat3 equator;
  equator << 0, 0, -1, -1, 0, 0, 0, 1, 0;
  const std::vector<int> steps = {128, 256, 512};
  std::vector<LoopRun> pole, flat;
  for (int n : steps) {
    pole.push_back(RunLoop(over_pole.transpose(), n));
    flat.push_back(RunLoop(equator.transpose(), n));
    std::printf("n=%d  over the pole: drift %.3e m twist %.3e rad (%d switches)  equator: drift %.3e m twist %.3e rad "
                "(%d switches)\n",
                n, pole.back().error.drift, pole.back().error.twist, pole.back().switches, flat.back().error.drift,
                flat.back().error.twist, flat.back().switches);
  }
  for (size_t i = 0; i < steps.size(); ++i) {
    EXPECT_TRUE(pole[i].clean) << "n=" << steps[i];
    EXPECT_TRUE(flat[i].clean) << "n=" << steps[i];
    EXPECT_GE(pole[i].switches, 2) << "n=" << steps[i];  // into chart 1 near the pole, and back
    EXPECT_EQ(flat[i].switches, 0) << "n=" << steps[i];
    // The accuracy of the equator's: measured 1.69-1.78x the equator loop's error, which stays in
    // one chart all along; with a switching threshold high enough that the equator loop switches
    // too (regularity 0.95) both errors agree within 10%, so that factor is the two charts' own
    // error pattern along the path, not the crossing. Bound: 2.5x.
    EXPECT_LT(pole[i].error.drift, 2.5 * flat[i].error.drift) << "n=" << steps[i];
    EXPECT_LT(pole[i].error.twist, 2.5 * flat[i].error.twist) << "n=" << steps[i];
  }
  for (size_t i = 0; i + 1 < steps.size(); ++i) {
    EXPECT_GT(std::log2(pole[i].error.drift / pole[i + 1].error.drift), 1.8) << "n=" << steps[i];
    EXPECT_GT(std::log2(pole[i].error.twist / pole[i + 1].error.twist), 1.8) << "n=" << steps[i];
  }
}

// A ball of radius R_f rolling without spin on a fixed surface o (the floor z = 0, or a sphere of
// radius R_o at the origin), with a rolling velocity w constant over each segment of 1/64 s and
// tangent to o at the segment's start: its centre c then moves exactly by the rotation
// Exp(h w R_f / (R_o + R_f)) about the origin (on the floor: by h R_f w x z), its orientation by
// Exp(h w). Segments: |w| uniform in [2, 12] rad/s, its direction turned from the last one's by
// a random kick (0.3 per axis, then put back into the tangent plane): long curved rolls that cross
// the charts' caps again and again.
struct RandomPath {
  std::vector<RigidTransform> X_W_F;  // at the segment ends (segments + 1)
};

RandomPath MakeRandomPath(double R_f, double R_o, int segments, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> speed(2.0, 12.0);
  std::normal_distribution<double> kick(0.0, 0.3);
  const double h = 1.0 / 64.0;
  const bool floor = !std::isfinite(R_o);
  RandomPath path;
  RigidTransform X = RigidTransform::Identity();
  X.translation() = floor ? Vec3(0, 0, R_f) : Vec3(0, 0, R_o + R_f);
  path.X_W_F.push_back(X);
  Vec3 direction(1, 0, 0);
  for (int i = 0; i < segments; ++i) {
    const Vec3 n = floor ? Vec3(0, 0, 1) : Vec3(X.translation().normalized());
    direction += Vec3(kick(random), kick(random), kick(random));
    direction -= direction.dot(n) * n;
    direction.normalize();
    const Vec3 w = speed(random) * direction;
    if (floor) {
      X.translation() += h * R_f * w.cross(n);
    } else {
      X.translation() = ExpSO3(h * R_f / (R_o + R_f) * w) * X.translation();
    }
    X.linear() = ExpSO3(h * w) * X.linear();
    path.X_W_F.push_back(X);
  }
  return path;
}

struct RandomRun {
  test::AnchorError error;
  int switches_f = 0, switches_o = 0;
  bool clean = true;
};

RandomRun RunRandomPath(const RandomPath& path, double R_f, double R_o, int substeps) {
  const bool floor = !std::isfinite(R_o);
  const std::vector<double> inf = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  const std::string file = test::WriteModel(
      "atlas_random.xml", test::DrivenContactXml("sphere", {R_f}, floor ? "plane" : "sphere",
                                                 floor ? inf : std::vector<double>{R_o}, RigidTransform::Identity(),
                                                 path.X_W_F.front(), nullptr));
  ModelPtr model = LoadModel(file);
  mjModel* m = model.get();
  m->opt.timestep = 1.0 / (64.0 * substeps);
  const Plant plant(m);
  DataPtr data = MakeData(m);
  mjData* d = data.get();
  mj_forward(m, d);
  RandomRun run;
  int chart[2] = {plant.contact(d, 0).chart(0), plant.contact(d, 0).chart(1)};
  for (size_t i = 1; i < path.X_W_F.size(); ++i) {
    // Within a segment the motion is one screw: the substeps sample it exactly.
    const RigidTransform& X0 = path.X_W_F[i - 1];
    const Vec6 xi = LogSE3(X0.inverse() * path.X_W_F[i]);
    for (int k = 1; k <= substeps; ++k) {
      test::DriveTo(m, d, X0 * ExpSE3((static_cast<double>(k) / substeps) * xi));
      mj_step(m, d);
      const ContactView c = plant.contact(d, 0);
      if (c.status() != ContactStatus::kOk) run.clean = false;
      run.switches_f += c.chart(0) != chart[0];
      run.switches_o += c.chart(1) != chart[1];
      chart[0] = c.chart(0);
      chart[1] = c.chart(1);
    }
  }
  mj_forward(m, d);
  const ContactView c = plant.contact(d, 0);
  if (c.status() != ContactStatus::kOk) run.clean = false;
  const RigidTransform& X = path.X_W_F.back();
  const Vec3 n = floor ? Vec3(0, 0, 1) : Vec3(X.translation().normalized());
  const Vec3 contact_W = X.translation() - R_f * n;
  run.error = test::AnchorErrorOf(c, X.linear(), Mat3::Identity(), X.inverse() * contact_W, contact_W);
  return run;
}

struct RandomCase {
  const char* name;
  double R_o;
  double max_drift, max_twist;  // at 4 substeps: measured, 1.5x headroom
};

TEST(Atlas, LongRandomPathsSwitchChartsWithoutAClampedStep) {
  const double R_f = 0.02;
  const int segments = 20 * 64;  // 20 s
  // Measured at 4 substeps (dt = 1/256 s): floor 1.07e-4 m / 4.7e-4 rad with 42 switches; on the
  // sphere 3.4e-6 m / 3.2e-4 rad with 26 switches of the ball and 8 of the fixed sphere.
  const std::vector<RandomCase> cases = {{"floor", std::numeric_limits<double>::infinity(), 1.6e-4, 7.1e-4},
                                         {"sphere", 0.05, 5.0e-6, 4.8e-4}};
  for (const RandomCase& rc : cases) {
    const RandomPath path = MakeRandomPath(R_f, rc.R_o, segments, 7);
    std::vector<RandomRun> runs;
    for (int substeps : {1, 2, 4}) {
      runs.push_back(RunRandomPath(path, R_f, rc.R_o, substeps));
      const RandomRun& r = runs.back();
      std::printf("%s, %d substeps: drift %.3e m twist %.3e rad, switches f %d o %d\n", rc.name, substeps,
                  r.error.drift, r.error.twist, r.switches_f, r.switches_o);
      EXPECT_TRUE(r.clean) << rc.name << " " << substeps;
      EXPECT_GT(r.switches_f, 20) << rc.name << " " << substeps;
      if (std::isfinite(rc.R_o)) {
        EXPECT_GT(r.switches_o, 5) << rc.name << " " << substeps;
      }
    }
    EXPECT_LT(runs.back().error.drift, rc.max_drift) << rc.name;
    EXPECT_LT(runs.back().error.twist, rc.max_twist) << rc.name;
    // Second order in the step (the path is the same at every step: exact screws per segment).
    EXPECT_GT(std::log2(runs[1].error.drift / runs[2].error.drift), 1.8) << rc.name;
    EXPECT_GT(std::log2(runs[1].error.twist / runs[2].error.twist), 1.8) << rc.name;
  }
}

// One physical contact state written in chart 0 and in chart 1 of the rolling body f (the
// coordinates converted here from the frames: alpha_1 = Project of the chart-0 point, psi_1 from
// R_Cf1^T R_Cf0 R_psi0) evaluates to the same contact point, world wrench, world deflection,
// energy and generalized forces, to round-off; only C's tangent axes turn about the same normal.
// The body (surface f_kind, size `length`) is driven along `pose` (t in [0, 1] s) on the floor.
template <class Pose>
void CheckAContactStateInEitherChartGivesTheSameWrench(const std::string& f_kind, const std::vector<double>& f_params,
                                                       double length, double min_force, const Pose& pose) {
  const std::vector<double> inf = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  // Stiffer springs than the driven scenes, so that the wrench is not tiny.
  std::string xml =
      test::DrivenContactXml(f_kind, f_params, "plane", inf, RigidTransform::Identity(), pose(0.0), nullptr);
  xml = test::Substitute(xml, "value=\"10,0.01\"", "value=\"1e4,0.1\"");
  // (one file per case: ctest runs the cases in parallel processes)
  ModelPtr model = LoadModel(test::WriteModel("atlas_state_" + f_kind + "_" + std::to_string(length) + ".xml", xml));
  mjModel* m = model.get();
  m->opt.timestep = 1.0 / 256;
  const Plant plant(m);
  DataPtr data = MakeData(m);
  mjData* d = data.get();
  mj_forward(m, d);
  const Surface& chart0 = *plant.contact(d, 0).constants->charts[0][0];
  const Surface& chart1 = *plant.contact(d, 0).constants->charts[0][1];
  // Roll (with a deliberately coarse step, so that the springs are deflected) until the body's
  // contact point is in chart 0 and between 20 and 40 degrees of latitude in both charts.
  bool found = false;
  for (int i = 0; i < 256 && !found; ++i) {
    test::DriveTo(m, d, pose((i + 1) * m->opt.timestep));
    mj_step(m, d);
    mj_forward(m, d);
    const ContactView c = plant.contact(d, 0);
    if (c.chart(0) != 0) continue;
    const Vec3 p = chart0.Point(c.coordinates().alpha_f);
    const double r0 = chart0.Regularity(c.coordinates().alpha_f);
    const double r1 = chart1.Regularity(chart1.Project(p, Vec2::Zero()));
    found = std::min(r0, r1) > std::cos(40.0 * kPi / 180.0) && std::max(r0, r1) < std::cos(20.0 * kPi / 180.0);
  }
  ASSERT_TRUE(found);
  DataPtr other(mj_copyData(nullptr, m, d));
  mjtNum* s = other->plugin_state + m->plugin_stateadr[plant.contact_instance(0)];
  const ContactCoordinates eta = plant.contact(d, 0).coordinates();
  const Vec2 alpha1 = chart1.Project(chart0.Point(eta.alpha_f), Vec2::Zero());
  const double psi1 = PsiFromRotation(chart1.Geometry(alpha1).gauss_frame.transpose() *
                                      chart0.Geometry(eta.alpha_f).gauss_frame * PsiRotation(eta.psi));
  s[cs::kEta + 0] = alpha1.x();
  s[cs::kEta + 1] = alpha1.y();
  s[cs::kEta + 4] = psi1;
  s[cs::kChart + 0] = 1;
  mj_forward(m, d);
  mj_forward(m, other.get());
  const ContactView a = plant.contact(d, 0), b = plant.contact(other.get(), 0);
  ASSERT_EQ(a.chart(0), 0);
  ASSERT_EQ(b.chart(0), 1);
  ASSERT_EQ(a.status(), ContactStatus::kOk);
  ASSERT_EQ(b.status(), ContactStatus::kOk);
  const double force = a.force().head<3>().norm(), moment = a.force().tail<3>().norm();
  ASSERT_GT(force, min_force);  // a loaded spring
  std::printf("%s: force %.3e N, moment %.3e N m, C's axes turned by %.3f rad\n", f_kind.c_str(), force, moment,
              std::acos(std::clamp(a.rotation().col(0).dot(b.rotation().col(0)), -1.0, 1.0)));
  EXPECT_LT((a.rotation().col(2) - b.rotation().col(2)).norm(), 1e-14);  // the same normal
  EXPECT_GT((a.rotation().col(0) - b.rotation().col(0)).norm(), 0.1);   // other tangent axes
  EXPECT_LT((a.origin() - b.origin()).norm(), 1e-15);
  // Round-off: the anchors' points agree to ~1e-17 m (positions of 0.02 m), so the force to
  // mu_t times that (1e-13 N: bound 1e-11 N; the sphere's force is 2.6e-3 N).
  const double point_round_off = 1e-15, force_round_off = 1e4 * point_round_off;
  EXPECT_LT((a.rotation() * a.force().head<3>() - b.rotation() * b.force().head<3>()).norm(), force_round_off);
  EXPECT_LT((a.rotation() * a.force().tail<3>() - b.rotation() * b.force().tail<3>()).norm(), force_round_off * length);
  EXPECT_LT((a.rotation() * a.deflection().head<3>() - b.rotation() * b.deflection().head<3>()).norm(), point_round_off);
  EXPECT_LT((a.rotation() * a.deflection().tail<3>() - b.rotation() * b.deflection().tail<3>()).norm(), 1e-13);
  EXPECT_NEAR(a.energy(), b.energy(), force * point_round_off);
  for (int i = 0; i < m->nv; ++i) EXPECT_NEAR(d->qfrc_passive[i], other->qfrc_passive[i], force_round_off) << i;
}

TEST(Atlas, AContactStateInEitherChartGivesTheSameWrench) {
  const double R = 0.02, rho = 0.02, omega = 2.0 * kPi;
  Mat3 over_pole;
  over_pole << 0, 0, -1, 0, -1, 0, -1, 0, 0;
  const Mat3 R0 = over_pole.transpose();
  CheckAContactStateInEitherChartGivesTheSameWrench("sphere", {R}, R, 1e-3,
                                                    [&](double t) { return LoopPose(R, rho, omega, R0, t); });
}

// ---- The ellipsoid: a spheroid (a, a, c) whose atlas is the conformal chart of
// spheroid_conformal.h (poles at +-x_S, the spheroid's poles on its equator).

struct SpheroidShape {
  const char* name;
  double a, c;
  double max_drift, max_twist;  // the random rolls at 4 substeps: measured, 1.5x headroom
};

void PrintTo(const SpheroidShape& shape, std::ostream* os) { *os << shape.name; }

// Measured at 4 substeps: oblate 4.29e-4 m / 1.05e-3 rad (22 switches), prolate 1.05e-3 m / 4.03e-3 rad
// (32 switches); the round one, the floor's ball of LongRandomPathsSwitchChartsWithoutAClampedStep
// as a spheroid (its conformal chart the sphere's second chart), 1.39e-4 m / 3.36e-4 rad (35
// switches) against the ball's 1.07e-4 m / 4.7e-4 rad (another start, the same rolling velocities).
const SpheroidShape kShapes[] = {{"oblate", 0.05, 0.03, 6.5e-4, 1.6e-3}, {"prolate", 0.03, 0.05, 1.6e-3, 6.0e-3}};
// (a ball rolled along a meridian has no error to compare and no load on its spring: random rolls only)
const SpheroidShape kRound = {"round", 0.02, 0.02, 2.1e-4, 5.1e-4};

class EllipsoidAtlas : public ::testing::TestWithParam<SpheroidShape> {};
class EllipsoidRandomRolls : public ::testing::TestWithParam<SpheroidShape> {};

// The integral of f over [lo, hi]: 8-point Gauss-Legendre on `panels` equal panels (exact to
// round-off for the smooth integrands here).
template <class F>
auto GaussLegendre(const F& f, double lo, double hi, int panels) {
  static const double x[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267, 0.9602898564975363};
  static const double w[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
  const double h = (hi - lo) / panels;
  decltype(f(lo)) sum = 0.0 * f(lo);
  for (int p = 0; p < panels; ++p) {
    const double mid = lo + (p + 0.5) * h;
    for (int k = 0; k < 4; ++k) sum = sum + (0.5 * h * w[k]) * (f(mid - 0.5 * h * x[k]) + f(mid + 0.5 * h * x[k]));
  }
  return sum;
}

// The spheroid on body F (S_f = F) rolling without slip or spin on the floor along its meridian at
// longitude lambda0: its contact point at parametric latitude v(t) = v0 + (v1 - v0) t (past pi/2 the
// meridian continues over the pole as lambda0 + pi), moving along +x_W from the origin. With t, n
// the meridian's unit tangent (increasing v) and outward normal and e = t x n (the meridian plane's
// normal, constant), rolling maps [t, n, e] to [x_W, -z_W, y_W] and the contact point to the floor
// point (L(v), 0, 0), L the meridian's arc length from v0: R = [x_W, -z_W, y_W] [t, n, e]^T,
// translation (L, 0, 0) - R p(v). The rotation is about y_W only (no spin) and the contact point's
// material velocity is R' p + T' = (L', 0, 0) - R p' = 0 (no slip).
class MeridianRoll {
 public:
  MeridianRoll(double a, double c, double lambda0, double v0, double v1)
      : a_(a), c_(c), lambda0_(lambda0), v0_(v0), v1_(v1) {}
  double V(double t) const { return v0_ + (v1_ - v0_) * t; }
  Vec3 BodyPoint(double t) const {
    const double v = V(t);
    return Vec3(a_ * std::cos(v) * std::cos(lambda0_), a_ * std::cos(v) * std::sin(lambda0_), c_ * std::sin(v));
  }
  Vec3 FloorPoint(double t) const {
    const double v = V(t);
    auto speed = [this](double x) { return std::hypot(a_ * std::sin(x), c_ * std::cos(x)); };
    return Vec3(GaussLegendre(speed, v0_, v, 16), 0.0, 0.0);
  }
  RigidTransform Pose(double t) const {
    const double v = V(t);
    const double E = std::hypot(a_ * std::sin(v), c_ * std::cos(v));
    const Vec3 radial(std::cos(lambda0_), std::sin(lambda0_), 0.0), east(-std::sin(lambda0_), std::cos(lambda0_), 0.0);
    const Vec3 tangent = (-a_ * std::sin(v) * radial + c_ * std::cos(v) * Vec3::UnitZ()) / E;
    const Vec3 normal = (c_ * std::cos(v) * radial + a_ * std::sin(v) * Vec3::UnitZ()) / E;
    Mat3 body, world;
    body << tangent, normal, east;
    world << Vec3::UnitX(), -Vec3::UnitZ(), Vec3::UnitY();
    RigidTransform X = RigidTransform::Identity();
    X.linear() = world * body.transpose();
    X.translation() = FloorPoint(t) - X.linear() * BodyPoint(t);
    return X;
  }

 private:
  double a_, c_, lambda0_, v0_, v1_;
};

// Writes the contact's side-1 coordinates into its chart `to` (ChangeChart's conversion, as the
// plugin's own switch does) in d's plugin state.
void MoveSide1ToChart(const mjModel* m, mjData* d, const Plant& plant, int to) {
  const ContactView c = plant.contact(d, 0);
  const Surface& from = *c.constants->charts[0][c.chart(0)];
  const Surface& chart = *c.constants->charts[0][to];
  const ContactCoordinates eta = c.coordinates();
  const ChartChange change = ChangeChart(from, eta.alpha_f, chart);
  mjtNum* s = d->plugin_state + m->plugin_stateadr[plant.contact_instance(0)];
  s[cs::kEta + 0] = change.alpha.x();
  s[cs::kEta + 1] = change.alpha.y();
  s[cs::kEta + 4] = std::remainder(eta.psi + change.theta, 2.0 * kPi);
  s[cs::kChart + 0] = to;
}

// One meridian roll (1 s, from v = 0 over the pole to v = pi) at n steps; start_chart: the chart
// the contact is moved to after seating.
LoopRun RunMeridian(const SpheroidShape& shape, double lambda0, int n, int start_chart) {
  const MeridianRoll roll(shape.a, shape.c, lambda0, 0.0, kPi);
  const std::vector<double> inf = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  const std::string xml = test::DrivenContactXml("ellipsoid", {shape.a, shape.c}, "plane", inf,
                                                 RigidTransform::Identity(), roll.Pose(0.0), nullptr);
  const std::string path = test::WriteModel(std::string("atlas_meridian_") + shape.name + ".xml", xml);
  ModelPtr model = LoadModel(path);
  mjModel* m = model.get();
  m->opt.timestep = 1.0 / n;
  const Plant plant(m);
  DataPtr data = MakeData(m);
  mjData* d = data.get();
  mj_forward(m, d);
  if (start_chart != 0) MoveSide1ToChart(m, d, plant, start_chart);
  LoopRun run = DriveCountingSwitches(m, d, plant, n, start_chart, [&](double t) { return roll.Pose(t); });
  const ContactView c = plant.contact(d, 0);
  const RigidTransform X = roll.Pose(1.0);
  run.error = test::AnchorErrorOf(c, X.linear(), Mat3::Identity(), roll.BodyPoint(1.0), roll.FloorPoint(1.0));
  return run;
}

// The rolling reference itself: the meridian roll has the floor point where the body point is, the
// body's normal there is -z_W, and the arc length of a round spheroid's half meridian is pi a.
TEST(EllipsoidAtlasReference, AMeridianRollTouchesTheFloorWithoutSlip) {
  const MeridianRoll round(0.04, 0.04, 0.3, 0.0, kPi);
  EXPECT_NEAR(round.FloorPoint(1.0).x(), kPi * 0.04, 1e-16);
  const MeridianRoll roll(0.05, 0.03, 0.3, 0.0, kPi);
  const Ellipsoid ellipsoid(0.05, 0.03);
  for (double t : {0.0, 0.2, 0.5, 0.77, 1.0}) {
    const RigidTransform X = roll.Pose(t);
    const bool interior = t > 0.0 && t < 1.0;
    EXPECT_LT((X * roll.BodyPoint(t) - roll.FloorPoint(t)).norm(), 1e-17) << t;
    const Vec3 n = ellipsoid.Normal(ellipsoid.Project(roll.BodyPoint(t), Vec2::Zero()));
    EXPECT_LT((X.linear() * n + Vec3::UnitZ()).norm(), 1e-6) << t;  // the latitude chart clamps at the pole
    // No slip: the contact's material point does not move (central difference of its world position).
    if (!interior) continue;
    const double h = 1e-6;
    const Vec3 p = roll.BodyPoint(t);
    const Vec3 velocity = (roll.Pose(t + h) * p - roll.Pose(t - h) * p) / (2.0 * h);
    EXPECT_LT(velocity.norm(), 1e-8) << t;
    // While the contact point moves at |dp/dv| (v1 - v0) = pi E(v) over the body.
    EXPECT_GT((roll.BodyPoint(t + h) - roll.BodyPoint(t - h)).norm() / (2.0 * h), 0.03 * kPi) << t;
  }
}

// The spheroid rolled along a meridian over its pole (+z_S) in chart 0 switches into the conformal
// chart near the pole (regularity below cos 50 deg) and, on the meridian at longitude 0, back near
// the conformal chart's own pole -x_S: no clamped or singular step, and the accuracy of the same
// physical roll (on the meridian at longitude pi/2, the same motion by the spheroid's symmetry)
// started in the conformal chart, where its whole trace lies on that chart's equator (no switch),
// at second order in the step. By the meridian plane's symmetry psi stays exact (to round-off) in
// both runs: a chart switch turning psi by a wrong angle would show there (the random rolls below
// check psi's accuracy off that symmetry).
TEST_P(EllipsoidAtlas, ASpheroidRolledOverItsPoleIsAsAccurateAsOnItsOtherChartsEquator) {
  const SpheroidShape shape = GetParam();
  const std::vector<int> steps = {128, 256, 512};
  std::vector<LoopRun> pole, equator;
  for (int n : steps) {
    pole.push_back(RunMeridian(shape, 0.0, n, 0));
    equator.push_back(RunMeridian(shape, 0.5 * kPi, n, 1));
    std::printf("%s n=%d  over the pole: drift %.3e m twist %.3e rad (%d switches)  on chart 1's equator: drift "
                "%.3e m twist %.3e rad (%d switches)  ratio %.2f / %.2f\n",
                shape.name, n, pole.back().error.drift, pole.back().error.twist, pole.back().switches,
                equator.back().error.drift, equator.back().error.twist, equator.back().switches,
                pole.back().error.drift / equator.back().error.drift,
                pole.back().error.twist / equator.back().error.twist);
  }
  for (size_t i = 0; i < steps.size(); ++i) {
    EXPECT_TRUE(pole[i].clean) << "n=" << steps[i];
    EXPECT_TRUE(equator[i].clean) << "n=" << steps[i];
    EXPECT_EQ(pole[i].switches, 2) << "n=" << steps[i];  // into the conformal chart near the pole, and back
    EXPECT_EQ(equator[i].switches, 0) << "n=" << steps[i];
    // The sphere's bound (ABallRolledOverAPoleIsAsAccurateAsOnTheEquator): 2.5x. Measured: the roll
    // over the pole is the more accurate, 0.77x (oblate) and 0.90-0.92x (prolate) the other's drift.
    EXPECT_LT(pole[i].error.drift, 2.5 * equator[i].error.drift) << "n=" << steps[i];
    EXPECT_LT(pole[i].error.twist, 1e-12) << "n=" << steps[i];
    EXPECT_LT(equator[i].error.twist, 1e-12) << "n=" << steps[i];
  }
  for (size_t i = 0; i + 1 < steps.size(); ++i) {
    EXPECT_GT(std::log2(pole[i].error.drift / pole[i + 1].error.drift), 1.8) << "n=" << steps[i];
    EXPECT_GT(std::log2(equator[i].error.drift / equator[i + 1].error.drift), 1.8) << "n=" << steps[i];
  }
}

// A spheroid (body F, S_f = F) rolling without slip or spin on the floor with a horizontal angular
// velocity w, constant over each segment of 1/64 s (|w| uniform in [2, 12] rad/s, its direction
// kicked as in MakeRandomPath): within a segment R(t) = Exp(w t) R_0 exactly, the body's contact
// point is the support point p(n) = A n / sqrt(n^T A n) of its normal n = -R^T z_W (A = diag(a^2, a^2,
// c^2)), and the floor's contact point moves by x' = R Dp(n) R^T (w x z_W) (the body's contact point
// moving over the body, carried to the floor), integrated by Gauss-Legendre quadrature. Poses at
// `samples` points per segment.
struct SpheroidPath {
  std::vector<RigidTransform> X_W_F;  // segments * samples + 1
  std::vector<Vec3> contact_W;
  int samples = 4;
};

SpheroidPath MakeRandomSpheroidPath(double a, double c, int segments, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> speed(2.0, 12.0);
  std::normal_distribution<double> kick(0.0, 0.3);
  const Vec3 A(a * a, a * a, c * c);
  auto support = [&A](const Vec3& n) { return Vec3(A.cwiseProduct(n) / std::sqrt(n.dot(A.cwiseProduct(n)))); };
  auto support_derivative = [&A](const Vec3& n, const Vec3& dn) {
    const double nAn = n.dot(A.cwiseProduct(n));
    return Vec3((A.cwiseProduct(dn) - A.cwiseProduct(n) * (n.dot(A.cwiseProduct(dn)) / nAn)) / std::sqrt(nAn));
  };
  SpheroidPath path;
  const double h = 1.0 / 64.0;
  Mat3 R = ExpSO3(Vec3(0.3, 1.1, 0.0));  // the contact starts off the poles
  Vec3 x = Vec3::Zero();
  auto pose = [&](const Mat3& Rt, const Vec3& xt) {
    RigidTransform X = RigidTransform::Identity();
    X.linear() = Rt;
    X.translation() = xt - Rt * support(-Rt.transpose() * Vec3::UnitZ());
    return X;
  };
  path.X_W_F.push_back(pose(R, x));
  path.contact_W.push_back(x);
  Vec3 direction(1, 0, 0);
  for (int i = 0; i < segments; ++i) {
    direction += Vec3(kick(random), kick(random), kick(random));
    direction.z() = 0.0;
    direction.normalize();
    const Vec3 w = speed(random) * direction;
    const Mat3 R0 = R;
    auto rate = [&](double tau) {
      const Mat3 Rt = ExpSO3(tau * w) * R0;
      const Vec3 n = -Rt.transpose() * Vec3::UnitZ();
      return Vec3(Rt * support_derivative(n, Rt.transpose() * w.cross(Vec3::UnitZ())));
    };
    for (int k = 1; k <= path.samples; ++k) {
      const double t0 = h * (k - 1) / path.samples, t1 = h * k / path.samples;
      x += GaussLegendre(rate, t0, t1, 2);
      x.z() = 0.0;  // horizontal by construction; drop its round-off
      R = ExpSO3(t1 * w) * R0;
      path.X_W_F.push_back(pose(R, x));
      path.contact_W.push_back(x);
    }
  }
  return path;
}

struct SpheroidRun {
  test::AnchorError error;
  int switches = 0;
  bool clean = true;
};

SpheroidRun RunSpheroidPath(const SpheroidShape& shape, const SpheroidPath& path, int substeps) {
  const std::vector<double> inf = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  const std::string file =
      test::WriteModel(std::string("atlas_spheroid_random_") + shape.name + ".xml",
                       test::DrivenContactXml("ellipsoid", {shape.a, shape.c}, "plane", inf, RigidTransform::Identity(),
                                              path.X_W_F.front(), nullptr));
  ModelPtr model = LoadModel(file);
  mjModel* m = model.get();
  m->opt.timestep = 1.0 / (64.0 * substeps);
  const Plant plant(m);
  DataPtr data = MakeData(m);
  mjData* d = data.get();
  mj_forward(m, d);
  SpheroidRun run;
  int chart = plant.contact(d, 0).chart(0);
  const int stride = path.samples / substeps;
  for (size_t i = stride; i < path.X_W_F.size(); i += stride) {
    test::DriveTo(m, d, path.X_W_F[i]);
    mj_step(m, d);
    const ContactView c = plant.contact(d, 0);
    if (c.status() != ContactStatus::kOk) run.clean = false;
    run.switches += c.chart(0) != chart;
    chart = c.chart(0);
  }
  mj_forward(m, d);
  const ContactView c = plant.contact(d, 0);
  if (c.status() != ContactStatus::kOk) run.clean = false;
  const RigidTransform& X = path.X_W_F.back();
  run.error = test::AnchorErrorOf(c, X.linear(), Mat3::Identity(), X.inverse() * path.contact_W.back(),
                                  path.contact_W.back());
  return run;
}

TEST_P(EllipsoidRandomRolls, LongRandomRollsOfASpheroidSwitchChartsWithoutAClampedStep) {
  const SpheroidShape shape = GetParam();
  const SpheroidPath path = MakeRandomSpheroidPath(shape.a, shape.c, 20 * 64, 7);  // 20 s
  std::vector<SpheroidRun> runs;
  for (int substeps : {1, 2, 4}) {
    runs.push_back(RunSpheroidPath(shape, path, substeps));
    const SpheroidRun& r = runs.back();
    std::printf("%s, %d substeps: drift %.3e m twist %.3e rad, %d switches\n", shape.name, substeps, r.error.drift,
                r.error.twist, r.switches);
    EXPECT_TRUE(r.clean) << substeps;
    EXPECT_GT(r.switches, 20) << substeps;
  }
  EXPECT_LT(runs.back().error.drift, shape.max_drift);
  EXPECT_LT(runs.back().error.twist, shape.max_twist);
  EXPECT_GT(std::log2(runs[1].error.drift / runs[2].error.drift), 1.8);
  EXPECT_GT(std::log2(runs[1].error.twist / runs[2].error.twist), 1.8);
}

TEST_P(EllipsoidAtlas, AContactStateInEitherChartGivesTheSameWrench) {
  const SpheroidShape shape = GetParam();
  // Over the pole along the meridian at longitude 0.8: chart 0 and the conformal chart both between
  // 20 and 40 degrees of latitude on the way up.
  const MeridianRoll roll(shape.a, shape.c, 0.8, 0.0, kPi);
  // (a 3.7e-3 N force on the oblate spheroid, 4.1e-4 N on the prolate one)
  CheckAContactStateInEitherChartGivesTheSameWrench("ellipsoid", {shape.a, shape.c}, std::max(shape.a, shape.c), 2e-4,
                                                    [&roll](double t) { return roll.Pose(t); });
}

std::string ShapeName(const ::testing::TestParamInfo<SpheroidShape>& info) { return info.param.name; }

INSTANTIATE_TEST_SUITE_P(Spheroids, EllipsoidAtlas, ::testing::ValuesIn(kShapes), ShapeName);
INSTANTIATE_TEST_SUITE_P(Spheroids, EllipsoidRandomRolls, ::testing::Values(kShapes[0], kShapes[1], kRound), ShapeName);

}  // namespace
}  // namespace biomorph
