// The rolling-valley scene of tests/plugin/rolling_valley_edge_test.cc and bench/plugin/
// rolling_valley_sweep.cc: a 30 g ball (radius r = 2 cm) on top of a spool (the saddle surface,
// r(v) = r_c + a v^2, along world x, its waist at x = 0) on slides x, z and a hinge about y, so it
// rolls along the spool's valley, whose profile has the radius of curvature rho = 1 / (2a) = r + 1 mm
// at the bottom. The contact carries the weight as its preload. Rolling in the valley is a pendulum of
// length rho - r with the rolling inertia 7/5 m: omega^2 = (5/7) g / (rho - r), explicit edge
// h* = 2 / omega = 23.9 ms. Its restoring force is the normal force turning with the contact normal,
// which the springs' linearization leaves explicit.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "plugin/mujoco/model_loader.h"
#include "tests/plugin/mjcf_number.h"

namespace biomorph::test::valley {

using test::Num;

constexpr double kBall = 0.02, kWaist = 0.03, kGap = 1e-3, kMass = 0.03, kGravity = 9.81;
constexpr double kSpeed = 1e-8;  // the start: rolling at the bottom (amplitude kSpeed / omega, linear)

inline double Omega() { return std::sqrt(5.0 / 7.0 * kGravity / kGap); }
inline double Edge() { return 2.0 / Omega(); }
// The explicit scheme from x = 0 at speed v0 stays within (v0 / omega) / sqrt(1 - (omega h)^2 / 4).
inline double ExplicitBound(double h) { return kSpeed / Omega() / std::sqrt(1.0 - std::pow(Omega() * h, 2) / 4.0); }
// The explicit scheme's rotation per step, arccos(1 - (omega h)^2 / 2) (radians).
inline double ExplicitAngle(double h) { return std::acos(1.0 - std::pow(Omega() * h, 2) / 2.0); }

struct Contact {
  std::string stiffness = "1e5,0.05";  // the contact's `stiffness` (translational, rotational)
  std::string damping = "5,1e-4";      // and `damping`
  std::string integration;             // the `integration` attribute ("": the default, implicit)
};

inline std::string SceneXml(double h, const Contact& contact = {}) {
  const double a = 1.0 / (2.0 * (kBall + kGap));  // rho = 1 / (2a) = r + gap
  const std::string integration =
      contact.integration.empty() ? "" : "<config key=\"integration\" value=\"" + contact.integration + "\"/>";
  return "<mujoco model=\"valley\"><option timestep=\"" + Num(h) + "\" integrator=\"Euler\" gravity=\"0 0 -" +
         Num(kGravity) + "\"/><worldbody>"
         "<geom name=\"spool\" type=\"cylinder\" size=\"" + Num(kWaist) + " 0.05\" quat=\"0.7071067811865476 0 "
         "0.7071067811865476 0\" contype=\"0\" conaffinity=\"0\"/>"
         "<body name=\"ball\" pos=\"0 0 " + Num(kWaist + kBall) + "\">"
         "<joint name=\"x\" type=\"slide\" axis=\"1 0 0\"/><joint name=\"z\" type=\"slide\" axis=\"0 0 1\"/>"
         "<joint name=\"ry\" type=\"hinge\" axis=\"0 1 0\"/>"
         "<geom name=\"ball\" type=\"sphere\" size=\"" + Num(kBall) + "\" mass=\"" + Num(kMass) +
         "\" contype=\"0\" conaffinity=\"0\"/></body></worldbody>"
         "<extension><plugin plugin=\"biomorph.contact\"><instance name=\"ball_spool\">"
         "<config key=\"geom1\" value=\"spool\"/><config key=\"geom2\" value=\"ball\"/>"
         "<config key=\"surface1\" value=\"saddle\"/><config key=\"params1\" value=\"" + Num(kWaist) + "," +
         Num(a) + ",0.1\"/>"
         "<config key=\"stiffness\" value=\"" + contact.stiffness + "\"/><config key=\"damping\" value=\"" +
         contact.damping + "\"/>"
         "<config key=\"preload\" value=\"0,0," + Num(kMass * kGravity) + ",0\"/>" + integration +
         "</instance></plugin></extension></mujoco>";
}

struct Run {
  std::vector<double> x;  // the ball's x after each step
  double peak = 0.0;
  bool finite = true;  // false: x left the valley's bottom (|x| >= the 1 mm gap) or was not finite
};

// Loads the scene file at `path`, sets the ball rolling at the bottom (the contact point at rest,
// v_x - w_y r = 0) and steps it.
inline Run Roll(const std::string& path, int steps) {
  ModelPtr model = LoadModel(path);
  DataPtr data = MakeData(model.get());
  mjModel* m = model.get();
  mjData* d = data.get();
  d->qvel[0] = kSpeed;
  d->qvel[2] = kSpeed / kBall;
  Run run;
  run.x.reserve(static_cast<size_t>(steps));
  for (int i = 0; i < steps && run.finite; ++i) {
    mj_step(m, d);
    run.finite = std::isfinite(d->qpos[0]) && std::abs(d->qpos[0]) < kGap;
    run.x.push_back(d->qpos[0]);
    run.peak = std::max(run.peak, std::abs(d->qpos[0]));
  }
  return run;
}

}  // namespace biomorph::test::valley
