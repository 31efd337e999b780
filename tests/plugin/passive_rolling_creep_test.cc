// passive_rolling's creep: the shortfall of the distance a ball rolls against R times its rolling
// angle, as a fraction of the distance. Measured for a ball rolling from rest down an incline
// (tests/plugin/models/sphere_incline.xml, gravity tilted) and for a ball driven by a torque on a
// level plane and then coasting, over stiffnesses, angles, radii, timesteps and speeds; asserted
// against the bound of plugin/README.md (passive_rolling): |creep| < h / R, h the normal
// deflection (contact_plugin.cc, RemoveRollingWork, derives it). Each case must meet it with 1.5x
// headroom, and the largest case must come within 3x of it (a bound that says something).
//
// Measured (creep; h / R; their ratio), dt = 1e-4 s unless named:
//   incline 10 deg, mu_t = 1e3 / 1e4 / 1e5:  -4.7e-7 / -3.5e-6 / -3.9e-5;  1.4e-2 / 1.4e-3 / 1.4e-4;
//                                             3e-5 / 2.4e-3 / 0.27
//   incline 2 / 20 deg (1e4):                 -1.6e-7 / -1.3e-5
//   incline R = 0.01 / 0.04 m:                -1.4e-5 / -8.6e-7
//   incline dt = 5e-5 / 2.5e-5:               -4.5e-7 / -6.1e-8
//   torque, coasting at 50 rad/s, 1e3/1e4/1e5: -1.3e-6 / 5.5e-4 / 3.3e-5 (ratio 0.37 at 1e4)
//   torque, dt = 5e-5:                         1.6e-4
//   torque, coasting at 100 / 200 rad/s:       2.9e-4 / 4.7e-4
//   torque, 200 rad/s, 1e3 / 1e5:              4.7e-4 / 9.0e-5 (ratio 0.60, the largest)
// (Before the fix of RemoveRollingWork the 10 deg incline at 1e4 crept by -1.4e-2, 10 h / R.)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

constexpr double kMass = 0.03;  // kg, the scene's ball

struct Case {
  const char* name;
  double stiffness;  // mu_t (N/m); damping d_t = 2e-4 s * mu_t
  double angle_deg;  // incline; 0: level plane, driven by a torque
  double radius;     // m
  double timestep;   // s
  double push = 0.1;  // s of torque on the level plane (0.1 s: 50 rad/s)
  bool passive = true;
};

struct RollResult {
  double creep = 0.0;            // (R theta - rolled) / rolled
  double h = 0.0;                // largest normal deflection (m)
  double t = 0.0;                // largest tangential deflection (m)
  double max_energy_rise = 0.0;  // largest one-step rise of the total energy (J)
  double energy_scale = 0.0;     // largest |total energy| (J)
};

// The scene text with the case's stiffness, damping and radius, the ball placed pressed by its
// static deflection h = m g cos(angle) / mu_t (no drop onto the plane).
std::string SceneFor(const Case& c) {
  std::string xml = test::ReadFile(test::TestModelPath("sphere_incline.xml"));
  char text[64];
  std::snprintf(text, sizeof text, "value=\"%.6g,0.1\"", c.stiffness);
  xml = test::Substitute(xml, "value=\"1e4,0.1\"", text);
  std::snprintf(text, sizeof text, "value=\"%.6g,2e-4\"", 2e-4 * c.stiffness);
  xml = test::Substitute(xml, "value=\"2,2e-4\"", text);
  std::snprintf(text, sizeof text, "size=\"%.6g\"", c.radius);
  xml = test::Substitute(xml, "size=\"0.02\"", text);
  const double h = kMass * 9.81 * std::cos(c.angle_deg * M_PI / 180.0) / c.stiffness;
  std::snprintf(text, sizeof text, "pos=\"0 0 %.9g\"", c.radius - h);
  xml = test::Substitute(xml, "pos=\"0 0 0.02\"", text);
  if (!c.passive) xml = test::Substitute(xml, "value=\"true\"", "value=\"false\"");
  return test::WriteModel(std::string("creep_") + c.name + ".xml", xml);
}

double TotalEnergy(const mjModel* m, mjData* d, const Plant& p) {
  mj_energyPos(m, d);
  mj_energyVel(m, d);
  return d->energy[0] + d->energy[1] + p.PotentialEnergy(d);
}

RollResult Measure(const Case& c) {
  ModelPtr model = LoadModel(SceneFor(c));
  mjModel* m = model.get();
  m->opt.timestep = c.timestep;
  m->opt.enableflags |= mjENBL_ENERGY;
  const double a = c.angle_deg * M_PI / 180.0;
  m->opt.gravity[0] = 9.81 * std::sin(a);
  m->opt.gravity[2] = -9.81 * std::cos(a);
  DataPtr data = MakeData(m);
  mjData* d = data.get();
  const Plant p(m);
  const int ball = mj_name2id(m, mjOBJ_BODY, "ball");
  // ~500 rad/s^2 while pushed (the friction force 0.3 N, near the normal force, scaled with R).
  const double torque = 0.42 * c.radius * c.radius / 0.02;
  const double push = c.angle_deg > 0.0 ? 0.0 : c.push;
  const int steps = static_cast<int>(std::lround(std::max(0.3, 1.5 * push) / c.timestep));
  mj_forward(m, d);
  RollResult r;
  double E = TotalEnergy(m, d, p), angle = 0.0, previous = 0.0;
  r.energy_scale = std::abs(E);
  const double x0 = d->qpos[0];
  for (int i = 0; i < steps; ++i) {
    d->xfrc_applied[6 * ball + 4] = d->time < push ? torque : 0.0;
    mj_step(m, d);
    mj_forward(m, d);  // outputs and energy at the new state
    const double current = 2.0 * std::atan2(d->qpos[5], d->qpos[3]);  // rotation about world y
    angle += std::remainder(current - previous, 2.0 * M_PI);
    previous = current;
    const Vec6 dx = p.contact(d, 0).deflection();
    r.h = std::max(r.h, -dx(2));
    r.t = std::max(r.t, dx.head<2>().norm());
    const double next = TotalEnergy(m, d, p);
    r.max_energy_rise = std::max(r.max_energy_rise, next - E);
    r.energy_scale = std::max(r.energy_scale, std::abs(next));
    E = next;
  }
  // The anchor on the plane is where the ball has rolled to; the centre sits the present
  // tangential deflection beside it (a steady offset, not creep).
  const double rolled = d->qpos[0] - x0 - p.contact(d, 0).deflection()(0);
  r.creep = (c.radius * angle - rolled) / rolled;
  return r;
}

const Case kCases[] = {
    {"incline_10deg_K1e4", 1e4, 10, 0.02, 1e-4},
    {"incline_10deg_K1e3", 1e3, 10, 0.02, 1e-4},
    {"incline_10deg_K1e5", 1e5, 10, 0.02, 1e-4},
    {"incline_2deg_K1e4", 1e4, 2, 0.02, 1e-4},
    {"incline_20deg_K1e4", 1e4, 20, 0.02, 1e-4},
    {"incline_10deg_R0.01", 1e4, 10, 0.01, 1e-4},
    {"incline_10deg_R0.04", 1e4, 10, 0.04, 1e-4},
    {"incline_10deg_dt5e-5", 1e4, 10, 0.02, 5e-5},
    {"incline_10deg_dt2.5e-5", 1e4, 10, 0.02, 2.5e-5},
    {"torque_50rad/s_K1e4", 1e4, 0, 0.02, 1e-4},
    {"torque_50rad/s_K1e3", 1e3, 0, 0.02, 1e-4},
    {"torque_50rad/s_K1e5", 1e5, 0, 0.02, 1e-4},
    {"torque_50rad/s_dt5e-5", 1e4, 0, 0.02, 5e-5},
    {"torque_100rad/s_K1e4", 1e4, 0, 0.02, 1e-4, 0.2},
    {"torque_200rad/s_K1e4", 1e4, 0, 0.02, 1e-4, 0.4},
    {"torque_200rad/s_K1e3", 1e3, 0, 0.02, 1e-4, 0.4},
    {"torque_200rad/s_K1e5", 1e5, 0, 0.02, 1e-4, 0.4},
};

std::string FileName(std::string name) {
  std::replace(name.begin(), name.end(), '/', '_');
  return name;
}

TEST(PassiveRollingCreep, StaysUnderTheNormalDeflectionOverTheRadiusWithHeadroomAndWithinThreeTimesOfIt) {
  double largest_ratio = 0.0;
  std::printf("%-24s %11s %10s %11s %10s\n", "case", "creep", "h/R", "creep/(h/R)", "t/R");
  for (Case c : kCases) {
    const std::string name = FileName(c.name);
    c.name = name.c_str();
    const RollResult r = Measure(c);
    const double bound = r.h / c.radius;
    const double ratio = std::abs(r.creep) / bound;
    largest_ratio = std::max(largest_ratio, ratio);
    std::printf("%-24s %11.3e %10.3e %11.3e %10.3e\n", c.name, r.creep, bound, ratio, r.t / c.radius);
    EXPECT_LT(1.5 * std::abs(r.creep), bound) << c.name;
  }
  EXPECT_GT(3.0 * largest_ratio, 1.0) << "the bound is more than 3x loose over the whole table";
}

// The measurement itself: with Montana's exact rolling (passive_rolling=false) the same runs
// roll R theta to round-off, so what the table shows is passive_rolling's.
TEST(PassiveRollingCreep, ExactRollingShowsNoCreepInTheSameMeasurement) {
  for (const Case& c : {Case{"exact_incline", 1e4, 10, 0.02, 1e-4, 0.1, false},
                        Case{"exact_torque", 1e4, 0, 0.02, 1e-4, 0.1, false}}) {
    EXPECT_LT(std::abs(Measure(c).creep), 1e-12) << c.name;
  }
}

// Damping on, no torque: the total energy (kinetic, gravity, spring) never rises beyond
// round-off (5e-14 of its scale, as tests/plugin/energy_test.cc) while the balls roll down.
TEST(PassiveRollingCreep, EnergyNeverRisesOnTheInclines) {
  for (Case c : kCases) {
    if (c.angle_deg == 0.0) continue;
    const std::string name = FileName(c.name);
    c.name = name.c_str();
    const RollResult r = Measure(c);
    EXPECT_LE(r.max_energy_rise, 5e-14 * r.energy_scale) << c.name;
  }
}

}  // namespace
}  // namespace biomorph
