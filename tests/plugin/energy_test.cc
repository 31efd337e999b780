// With damping on and the motors fixed, the total mechanical energy (kinetic, gravity, spring
// and tendon potential) never rises beyond round-off.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

using test::DataPtr;
using test::MakeData;

double TotalEnergy(const mjModel* m, mjData* d, const PluginInstance& p) {
  mj_forward(m, d);  // the plugin's potentials and MuJoCo's mass matrix at this state
  mj_energyPos(m, d);
  mj_energyVel(m, d);
  return d->energy[0] + d->energy[1] + PotentialEnergy(p, d);
}

void CheckEnergyNeverRises(const std::string& file, double motor, double seconds) {
  ModelPtr model = LoadModel(test::ModelPath(file));
  const mjModel* m = model.get();
  const PluginInstance& p = *FindInstance(m);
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
                                std::abs(PotentialEnergy(p, d.get())));
    E = next;
  }
  // Round-off of a sum of terms of size `scale`, accumulated over one step's arithmetic.
  const double round_off = 1e-12 * scale;
  std::printf("%s: E0 = %.6e J, E_end = %.6e J, largest one-step rise %.3e J (round-off %.1e J)\n",
              file.c_str(), E0, E, max_rise, round_off);
  EXPECT_LT(E, E0 - 1e-3 * std::abs(E0 - E));  // it did dissipate
  EXPECT_LE(max_rise, round_off);
}

TEST(PluginEnergy, NeverRisesWithDampingAndFixedMotors) {
  CheckEnergyNeverRises("rolling_hinge.xml", 0.001, 0.5);
  CheckEnergyNeverRises("saddle_joint.xml", 0.0, 0.5);
}

}  // namespace
}  // namespace biomorph
