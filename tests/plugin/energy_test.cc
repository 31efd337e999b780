// With damping on and the motors fixed, the total mechanical energy (kinetic, gravity, spring
// and tendon potential) never rises beyond round-off.
//
// The scenes run with the plugin's default integration=implicit (plugin/README.md, "Integration"):
// per mode semi-implicit Euler with omega'^2 = omega^2 / (1 + c h + (omega h)^2) and
// c' = c / (1 + c h + (omega h)^2), so the ratio of damping to stiffness, c' / omega'^2 = c / omega^2,
// is the explicit one; the scenes' damping satisfies d / k >= timestep for every spring, which keeps
// that step dissipative (a lightly damped stiff mode would show Euler's O(h) energy oscillation
// instead).
//
// With the contacts' passive_rolling option (plugin/README.md) round-off holds for every scene.
// Without it (the default, Montana's exact rolling) it holds for contacts on a plane (sphere,
// ellipsoid), while compressed contacts between two curved surfaces (the hinge and the saddle,
// pressed by their tendons' preloads by delta = 0.5-0.8 mm) meet only a looser, stated bound:
// Montana's equations assume touching surfaces, and with the contact pressed by h and sheared
// by t the rolling anchors change the spring's energy at fixed body poses by ~K h |w| |t| dt.
// That is a power, not an integration error: the one-step rise halves with the timestep
// (saddle: 1.8e-14, 9.4e-15, 4.8e-15 J at dt = 1e-4, 5e-5, 2.5e-5 s), and it shows when the
// bodies are nearly at rest, where it is linear in the speed and the damping quadratic.
//
// The bounds, as fractions of the energy scale (the largest total energy of the run), with what
// was measured:
//   round-off (planes; passive_rolling everywhere): 0 on the planes, 1.7e-14 (hinge) and 3.1e-14
//     (saddle) with passive_rolling, i.e. ~140 units in the last place of the energy; bound 1e-13,
//     3x the largest: round-off moves with the compiler's contraction of floating-point
//     expressions, so it gets twice the 1.5x headroom of the physical bounds;
//   the rolling power without passive_rolling: 5.3e-13 (hinge) and 2.5e-12 (saddle); bounds
//     8e-13 and 3.8e-12, 1.5x (a rise that grew by half fails).
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

double TotalEnergy(const mjModel* m, mjData* d, const Plant& p) {
  mj_forward(m, d);  // the plugin's potentials and MuJoCo's mass matrix at this state
  mj_energyPos(m, d);
  mj_energyVel(m, d);
  return d->energy[0] + d->energy[1] + p.PotentialEnergy(d);
}

// The scene `file` with passive_rolling=true on every contact; returns its path.
std::string WithPassiveRolling(const std::string& file) {
  int edited = 0;
  const std::string path = test::WithKeyOnEveryContact(file, "passive_rolling", "true", "passive_" + file, &edited);
  EXPECT_GT(edited, 0) << file;
  return path;
}

constexpr double kRoundOff = 1e-13;

// relative_bound: largest allowed one-step rise as a fraction of the energy scale.
void CheckEnergyNeverRises(const std::string& file, double motor, double seconds,
                           double relative_bound = kRoundOff, bool passive_rolling = false) {
  const std::string path = passive_rolling ? WithPassiveRolling(file) : test::ModelPath(file);
  ModelPtr model = LoadModel(path);
  mjModel* m = model.get();
  m->opt.enableflags |= mjENBL_ENERGY;  // mj_energyPos / mj_energyVel compute only when enabled
  const Plant p(m);
  DataPtr d = MakeData(m);
  for (int a = 0; a < m->nu; ++a) d->ctrl[a] = (a % 2 ? motor : -motor);  // fixed
  // Kick the free body: a roll, a push and a twist.
  const int dof = m->nv - 6;
  d->qvel[dof + 0] = 0.05;
  d->qvel[dof + 2] = -0.02;
  d->qvel[dof + 3] = 1.0;
  d->qvel[dof + 4] = 4.0;
  d->qvel[dof + 5] = -2.0;
  double E = TotalEnergy(m, d.get(), p);
  const double E0 = E;
  double max_rise = 0.0, scale = 0.0;
  const int n = static_cast<int>(seconds / m->opt.timestep);
  for (int i = 0; i < n; ++i) {
    mj_step(m, d.get());
    const double next = TotalEnergy(m, d.get(), p);
    max_rise = std::max(max_rise, next - E);
    scale = std::max(scale, std::abs(d->energy[0]) + std::abs(d->energy[1]) +
                                std::abs(p.PotentialEnergy(d.get())));
    E = next;
  }
  const double bound = relative_bound * scale;
  std::printf("%s%s: E0 = %.6e J, E_end = %.6e J, largest one-step rise %.3e J = %.2g of the scale (bound %.1e J)\n",
              file.c_str(), passive_rolling ? " (passive_rolling)" : "", E0, E, max_rise, max_rise / scale, bound);
  EXPECT_LT(E, E0 - 1e-3 * std::abs(E0));  // it did dissipate
  EXPECT_LE(max_rise, bound);
}

TEST(PluginEnergy, NeverRisesBeyondRoundOffOnAPlane) {
  CheckEnergyNeverRises("sphere_plane.xml", 0.0, 1.0);     // rolling about two axes + spin
  CheckEnergyNeverRises("ellipsoid_plane.xml", 0.0, 1.0);  // torsion, joint damping
}

TEST(PluginEnergy, WithPassiveRollingNeverRisesBeyondRoundOffAnywhere) {
  CheckEnergyNeverRises("rolling_hinge.xml", 0.001, 1.0, kRoundOff, true);
  CheckEnergyNeverRises("saddle_joint.xml", 0.0, 1.0, kRoundOff, true);
  CheckEnergyNeverRises("sphere_plane.xml", 0.0, 1.0, kRoundOff, true);
  CheckEnergyNeverRises("ellipsoid_plane.xml", 0.0, 1.0, kRoundOff, true);
}

TEST(PluginEnergy, CompressedCurvedContactsStayWithinTheStatedBound) {
  CheckEnergyNeverRises("rolling_hinge.xml", 0.001, 1.0, 8e-13);  // hinge, motors fixed (measured 5.3e-13)
  CheckEnergyNeverRises("saddle_joint.xml", 0.0, 1.0, 3.8e-12);   // saddle, four tendons (measured 2.5e-12)
}

}  // namespace
}  // namespace biomorph
