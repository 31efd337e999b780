// The point contact (type=point, hard finger, c = 3) in simulation, on models/sphere_plane.xml
// with the contact's type overridden:
//  - a ball spinning about the contact normal: psi follows the relative spin in closed form,
//    psi(t) = psi0 + w_n t with w_n = (w_F - w_O) . n_f (F the floor, O the ball), over several
//    turns (a rolling contact without spin stiffness, whose psi stays put, wanders off after 1-2 rad), while
//    the anchors stay put, the spring applies no moment and the spin rate stays constant;
//  - a ball rolled by a torque (no spin): the same path as with the rolling contact (to round-off
//    along a geodesic of the chart; elsewhere to 1e-5 of the distance, and without the small spin
//    that the rolling contact's spin spring gives the ball from its integration error of psi).
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>
#include <ostream>

#include <gtest/gtest.h>

#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

// The scene with its contact a point contact (no rotational stiffness or damping).
ModelPtr PointScene() {
  return LoadModel(test::ModelPath("sphere_plane.xml"), {{"ball_floor", "type", "point"},
                                                         {"ball_floor", "stiffness", "1e4,0"},
                                                         {"ball_floor", "damping", "2,0"}});
}

// Distance of two chart points, each coordinate taken modulo 2 pi (the sphere's longitude is
// periodic; the other coordinates stay far below pi here).
double ChartDistance(const Vec2& a, const Vec2& b) {
  return std::hypot(std::remainder(a(0) - b(0), 2.0 * M_PI), std::remainder(a(1) - b(1), 2.0 * M_PI));
}

struct SpinCase {
  const char* sentence;
  double w;  // the ball's spin about the world z axis, the floor's normal (rad/s)
};

// gtest prints a parameter in test listings (and so in ctest's names): the case's name, not bytes.
void PrintTo(const SpinCase& c, std::ostream* os) { *os << c.sentence; }

class PointContactSpin : public ::testing::TestWithParam<SpinCase> {};

TEST_P(PointContactSpin, PsiFollowsTheRelativeSpinInClosedForm) {
  const double w = GetParam().w;
  ModelPtr model = PointScene();
  const mjModel* m = model.get();
  DataPtr d = MakeData(m);
  const Plant plant(m);
  d->qvel[5] = w;  // free joint: angular velocity in the ball's frame, whose z is the world's here
  mj_step(m, d.get());  // seats the anchors
  const ContactView c0 = plant.contact(d.get(), 0);
  const ContactCoordinates eta0 = c0.coordinates();
  const double t0 = d->time;
  const double w_n = -w;  // (w_F - w_O) . n_f, n_f = +z: the floor relative to the ball
  const double turns = 3.0;  // relative spin to cover: more than 2 pi
  const int steps = static_cast<int>(std::ceil(turns * 2.0 * M_PI / std::abs(w) / m->opt.timestep));
  double psi_error = 0.0, frame_error = 0.0, anchor_move = 0.0, centre_move = 0.0, spin_change = 0.0;
  for (int i = 0; i < steps; ++i) {
    mj_step(m, d.get());
    const ContactView c = plant.contact(d.get(), 0);
    ASSERT_EQ(c.status(), ContactStatus::kOk) << "step " << i;
    // No moment in any component; the translational force carries the ball's weight only.
    ASSERT_EQ(c.force().tail<3>(), Vec3::Zero()) << "step " << i;
    const ContactCoordinates eta = c.coordinates();
    const double t = d->time - t0;
    psi_error = std::max(psi_error, std::abs(std::remainder(eta.psi - (eta0.psi + w_n * t), 2.0 * M_PI)));
    // Independently: psi against the contact frames' own angle (the deflection's spin component).
    frame_error = std::max(frame_error, std::abs(c.deflection()(5)));
    anchor_move = std::max(anchor_move, std::max(ChartDistance(eta.alpha_f, eta0.alpha_f),
                                                 ChartDistance(eta.alpha_o, eta0.alpha_o)));
    centre_move = std::max(centre_move, std::hypot(d->qpos[0], d->qpos[1]));
    spin_change = std::max(spin_change, std::abs(d->qvel[5] - w));
  }
  const double covered = std::abs(w_n) * (d->time - t0);
  std::printf("w = %g rad/s: %.2f rad of relative spin, |psi - closed form| <= %.2e, |frame spin| <= %.2e, "
              "anchors moved <= %.2e, centre moved <= %.2e m, spin changed <= %.2e rad/s\n",
              w, covered, psi_error, frame_error, anchor_move, centre_move, spin_change);
  EXPECT_GT(covered, 2.0 * M_PI);
  EXPECT_LT(psi_error, 1e-9);
  EXPECT_LT(frame_error, 1e-9);
  EXPECT_LT(anchor_move, 1e-9);
  EXPECT_LT(centre_move, 1e-9);
  EXPECT_LT(spin_change, 1e-9 * std::abs(w)) << "a spin moment acted";
}

const SpinCase kSpinCases[] = {
    {"SlowSpinAboutPlusZ", 4.0},
    {"SpinAboutMinusZ", -12.0},
    {"FastSpin", 40.0},
    {"VeryFastSpinAboutMinusZ", -150.0},
};

INSTANTIATE_TEST_SUITE_P(Rates, PointContactSpin, ::testing::ValuesIn(kSpinCases),
                         [](const auto& info) { return std::string(info.param.sentence); });

struct Sample {
  std::vector<double> qpos;
  ContactCoordinates eta;
  double spin_deflection = 0.0;  // the deflection's spin component: psi against the frames' angle
  double w_z = 0.0;              // the ball's angular velocity about the world z (rad/s)
  double shear = 0.0;            // |tangential deflection| (m)
};

// The ball pushed by a horizontal torque (tau_x, tau_y) for 0.05 s and then coasting, to 0.4 s.
// tau_x = 0 rolls it along the sphere chart's equator (a geodesic along which psi stays put);
// otherwise along a great circle crossing the equator at an angle, so that the rolling also turns
// psi through the chart's torsion. Nothing spins the ball about the normal.
std::vector<Sample> RollWithoutSpin(const mjModel* m, double tau_x, double tau_y) {
  DataPtr d = MakeData(m);
  const Plant plant(m);
  const int ball = mj_name2id(m, mjOBJ_BODY, "ball");
  std::vector<Sample> samples;
  while (d->time < 0.4) {
    d->xfrc_applied[6 * ball + 3] = d->time < 0.05 ? tau_x : 0.0;
    d->xfrc_applied[6 * ball + 4] = d->time < 0.05 ? tau_y : 0.0;
    mj_step(m, d.get());
    const ContactView c = plant.contact(d.get(), 0);
    const Vec3 w_W = ToMat3(d->xmat + 9 * ball) * Vec3(d->qvel[3], d->qvel[4], d->qvel[5]);
    samples.push_back({std::vector<double>(d->qpos, d->qpos + m->nq), c.coordinates(), c.deflection()(5), w_W.z(),
                       c.deflection().head<2>().norm()});
  }
  return samples;
}

struct Comparison {
  double position = 0.0, coordinates = 0.0, psi = 0.0;  // point against rolling, largest over the run
  double travelled = 0.0, psi_turn = 0.0;               // the point contact's run
  double point_spin_deflection = 0.0, rolling_spin_deflection = 0.0, point_w_z = 0.0, rolling_w_z = 0.0;
  double rolling_spin = 0.0;    // largest |turn of the rolling contact's ball about the normal|
  double psi_minus_spin = 0.0;  // largest |psi_rolling - psi_point + that turn|
  double point_shear = 0.0, rolling_shear = 0.0;  // largest tangential deflection while coasting (m)
};

Comparison ComparePointWithRolling(double tau_x, double tau_y) {
  ModelPtr rolling = LoadModel(test::ModelPath("sphere_plane.xml"));
  ModelPtr point = PointScene();
  const std::vector<Sample> a = RollWithoutSpin(rolling.get(), tau_x, tau_y);
  const std::vector<Sample> b = RollWithoutSpin(point.get(), tau_x, tau_y);
  EXPECT_EQ(a.size(), b.size());
  Comparison r;
  const double m_timestep = point->opt.timestep;
  double rolling_spin = 0.0;  // the rolling contact's ball's turn about the normal (rad)
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    for (int k = 0; k < 3; ++k) r.position = std::max(r.position, std::abs(a[i].qpos[k] - b[i].qpos[k]));
    r.coordinates = std::max(r.coordinates, ChartDistance(a[i].eta.alpha_f, b[i].eta.alpha_f));
    r.coordinates = std::max(r.coordinates, ChartDistance(a[i].eta.alpha_o, b[i].eta.alpha_o));
    rolling_spin += a[i].w_z * m_timestep;
    r.psi_minus_spin = std::max(r.psi_minus_spin,
                                std::abs(std::remainder(a[i].eta.psi - b[i].eta.psi + rolling_spin, 2.0 * M_PI)));
    r.rolling_spin = std::max(r.rolling_spin, std::abs(rolling_spin));
    if (i > a.size() / 2) {  // coasting: no torque shears the contact
      r.point_shear = std::max(r.point_shear, b[i].shear);
      r.rolling_shear = std::max(r.rolling_shear, a[i].shear);
    }
    r.psi = std::max(r.psi, std::abs(std::remainder(a[i].eta.psi - b[i].eta.psi, 2.0 * M_PI)));
    r.psi_turn = std::max(r.psi_turn, std::abs(std::remainder(b[i].eta.psi - b.front().eta.psi, 2.0 * M_PI)));
    r.point_spin_deflection = std::max(r.point_spin_deflection, std::abs(b[i].spin_deflection));
    r.rolling_spin_deflection = std::max(r.rolling_spin_deflection, std::abs(a[i].spin_deflection));
    r.point_w_z = std::max(r.point_w_z, std::abs(b[i].w_z));
    r.rolling_w_z = std::max(r.rolling_w_z, std::abs(a[i].w_z));
  }
  r.travelled = std::hypot(b.back().qpos[0] - b.front().qpos[0], b.back().qpos[1] - b.front().qpos[1]);
  std::printf("torque (%g, %g): rolled %.4f m, psi turned up to %.3f rad; point vs rolling: centre <= %.2e m, "
              "alpha <= %.2e, psi <= %.2e; spin deflection point %.2e, rolling %.2e; |w_z| point %.2e, "
              "rolling %.2e rad/s; rolling ball spun <= %.2e rad, psi difference less that spin <= %.2e; "
              "shear while coasting: point %.2e m, rolling %.2e m\n",
              tau_x, tau_y, r.travelled, r.psi_turn, r.position, r.coordinates, r.psi, r.point_spin_deflection,
              r.rolling_spin_deflection, r.point_w_z, r.rolling_w_z, r.rolling_spin, r.psi_minus_spin,
              r.point_shear, r.rolling_shear);
  return r;
}

// Along the equator psi has no reason to move: the two contact types are the same computation
// but for the spin, which neither sees, so they agree to round-off.
TEST(PointContactRolling, RollingAlongAGeodesicFollowsTheRollingContactsPath) {
  const Comparison r = ComparePointWithRolling(0.0, 6e-3);
  EXPECT_GT(r.travelled, 0.05) << "the ball rolled";
  EXPECT_LT(r.position, 1e-12);
  EXPECT_LT(r.coordinates, 1e-10);
  EXPECT_LT(r.psi, 1e-10);
}

// Off the equator the rolling turns psi (torsion). Nothing spins the ball about the normal, so
// its spin rate should stay 0: the point contact keeps it there (psi follows the frames' own angle
// to within one step's lag) while the rolling contact holds psi with its spin spring, which turns
// the first-order integration error of psi into a small spin of the ball (printed: ~8e-3 rad/s,
// 5e-4 rad). The centres' paths and the shear while coasting (the anchors' placement at the
// contact point) agree with the rolling contact's.
TEST(PointContactRolling, RollingOffAGeodesicKeepsTheRollingContactsPathWithoutSpinningTheBall) {
  const Comparison r = ComparePointWithRolling(3e-3, 6e-3);
  EXPECT_GT(r.travelled, 0.05) << "the ball rolled";
  EXPECT_GT(r.psi_turn, 0.05) << "the rolling path turned psi (torsion exercised)";
  EXPECT_LT(r.point_spin_deflection, 1e-5);
  EXPECT_LT(r.point_w_z, 1e-5) << "the point contact spun the ball";
  EXPECT_LT(r.position, 1e-5 * r.travelled);
  EXPECT_GT(r.rolling_shear, 0.0);
  EXPECT_LT(std::abs(r.point_shear - r.rolling_shear), 0.01 * r.rolling_shear);
}

}  // namespace
}  // namespace biomorph
