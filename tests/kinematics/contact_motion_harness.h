// Test harness: drives two bodies through a prescribed relative motion at their contact and
// integrates the bodies' poses together with the contact coordinates (Montana's equations).
//
// Body O moves with a constant body twist V_O (in its surface frame S_o), so its pose is exact:
// X_W_So(t) = X_W_So(0) Exp(t V_O). Body F's body twist is chosen at every instant so that the
// twist of L_f relative to L_o (expressed in L_f, the header's convention) equals the
// prescribed relative twist V_rel(t):
//   V^b_F at L_f = Ad_{X_Lf_Lo} V^b_O at L_o + V_rel(t),
// with L_f, L_o the Gauss frames at the current coordinates, taken from the current (numerical)
// poses. The coupled state (X_W_Sf on SE(3), eta) is integrated by RK4 in exponential
// coordinates around the step's start (Runge-Kutta-Munthe-Kaas: X = X0 Exp(xi),
// xi' = dexp^-1_{-xi}(V^b)) or by Lie-Euler (X1 = X0 Exp(h V^b)).
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "plugin/geometry/se3.h"
#include "plugin/kinematics/contact_kinematics.h"
#include "plugin/surfaces/surface.h"

namespace biomorph::test {

enum class Integrator { kEuler, kRk4 };

struct ContactMotionCase {
  const Surface* surface_f = nullptr;
  const Surface* surface_o = nullptr;
  ContactCoordinates eta0;
  MontanaOptions options;
  RigidTransform X_W_So0 = RigidTransform::Identity();
  Vec6 twist_O = Vec6::Zero();                // constant body twist of O in S_o
  std::function<Vec6(double)> relative_twist;  // V_rel(t) = (v, w) of L_f rel. L_o, in L_f
  double duration = 1.0;
  double length_scale = 1.0;  // normalizes the gap between the contact points
};

struct ContactMotionState {
  RigidTransform X_W_Sf = RigidTransform::Identity();
  RigidTransform X_W_So = RigidTransform::Identity();
  ContactCoordinates eta;
};

// Violation of the ideal-contact conditions at one state.
struct ContactViolation {
  double gap = 0.0;         // |c_f - c_o| in world / length_scale
  double normal = 0.0;      // |n_f + n_o|
  double frame = 0.0;       // |R_Cf_Co - R_psi|_F (includes the normals)
  double Total() const { return gap + frame; }
};

struct ContactMotionResult {
  bool ok = false;                     // every rate evaluation returned kOk
  ContactKinematicsStatus first_failure = ContactKinematicsStatus::kOk;
  double max_violation = 0.0;          // max over the steps of ContactViolation::Total()
  ContactViolation max_parts;          // component-wise maxima
  ContactMotionState final_state;
  double contact_path_f = 0.0;         // integral of |M_f alpha_f'| dt (m)
  double contact_path_o = 0.0;         // integral of |M_o alpha_o'| dt (m)
};

// Contact coordinates eta = (alpha_f = (uf, vf), alpha_o = (uo, vo), psi), for the tests' tables.
inline ContactCoordinates Eta(double uf, double vf, double uo, double vo, double psi) {
  ContactCoordinates eta;
  eta.alpha_f = Vec2(uf, vf);
  eta.alpha_o = Vec2(uo, vo);
  eta.psi = psi;
  return eta;
}

// The state at t = 0 with F placed in ideal contact: X_W_Cf = X_W_Co (R_psi, 0).
ContactMotionState InitialState(const ContactMotionCase& motion_case);

ContactViolation Violation(const ContactMotionCase& motion_case, const ContactMotionState& state);

// F's body twist (in S_f) and eta' at (t, state). Returns the Montana status.
ContactKinematicsStatus Derivative(const ContactMotionCase& motion_case, double t,
                                   const ContactMotionState& state, Vec6* twist_F,
                                   ContactCoordinateRates* rates);

// states: when given, receives the state at t = 0 and after every step (steps + 1 entries).
ContactMotionResult Simulate(const ContactMotionCase& motion_case, Integrator integrator,
                             int steps, std::vector<ContactMotionState>* states = nullptr);

}  // namespace biomorph::test
