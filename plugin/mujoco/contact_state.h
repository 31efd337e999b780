// What a biomorph.contact instance keeps per mjData, in two places:
//  - its state, in d->plugin_state at m->plugin_stateadr[instance] (kSize numbers): what the
//    next evaluation depends on besides MuJoCo's own state. Only the evaluation that commits (the
//    first after a completed step, or a seating one: contact_plugin.h) writes it. MuJoCo saves and restores it with
//    mjSTATE_PLUGIN (part of mjSTATE_FULLPHYSICS: mj_getState / mj_setState, rollouts, finite
//    differences), copies it in mj_copyData and resets it in mj_resetData (to the initial
//    coordinates, unseated);
//  - its outputs, in the instance's plugin data (ContactOutputs): functions of the state and of
//    MuJoCo's state, rewritten by every evaluation (like MuJoCo's own derived quantities, they
//    describe the state of the last mj_forward, or the start of the last mj_step).
//
//   state  [0..4]  eta = (alpha_f (u, v), alpha_o (u, v), psi)                       (eq. 1.42)
//          [5]     simulated time of the last committed evaluation (the pose of [11..17])
//          [6]     seated: 1 once the anchors sit at the contact point of a pose; 0 after a reset
//                  (the next evaluation seats them at its pose: contact_plugin.h)
//          [7]     separated: 1 while a unilateral contact is open (its anchors are re-seated
//                  every step instead of rolled)
//          [8..10] the misalignment of the unconstrained rotations (the deflection's rotation
//                  components x, y, z that no spring holds: x, y rolling, z the spin of a point
//                  contact; 0 where constrained) left by the last evaluation, which the next one
//                  rolls away
//          [11..17] the relative pose X_So_Sf (surface frame S_f in S_o) that eta belongs to:
//                  the position p_SoSf_So (m), then the unit quaternion (w, x, y, z) of R_So_Sf.
//                  The next committed evaluation advances eta along the displacement from this
//                  pose to its own (contact_plugin.h)
//          [18]    step completed: set by the plugin's advance callback (MuJoCo's mj_advance, the
//                  end of every integrator's step); the next evaluation commits its state and
//                  clears it
//          [19..20] the chart of the atlas (surfaces/surface.h; ContactModel::charts) that alpha_f
//                  and alpha_o are in: 0 (the surface's own chart, eta0's) or an alternative chart
//                  the point moved to near a singular point of its chart
#pragma once

#include "plugin/geometry/types.h"

namespace biomorph {
namespace contact_state {

inline constexpr int kEta = 0;
inline constexpr int kStamp = 5;
inline constexpr int kSeated = 6;
inline constexpr int kSeparated = 7;
inline constexpr int kMisalignment = 8;
inline constexpr int kPose = 11;
inline constexpr int kStepCompleted = 18;
inline constexpr int kChart = 19;
inline constexpr int kSize = 21;

}  // namespace contact_state

// Values of ContactOutputs::status.
enum class ContactStatus : int {
  kOk = 0,
  kSingular = 1,        // singular relative curvature (eta' set to zero)
  kIndefinite = 2,      // indefinite relative curvature: the surfaces interpenetrate (eta' zero)
  kOutOfDomain = 3,     // a contact point left its chart domain (clamped)
  kSingularChart = 4,   // a singular chart point or a non-finite state: no force applied
  kNotSeated = 5,       // the anchors could not be seated at the present pose (no closed contact
                        // within the tolerance): they stay at the initial coordinates
};
const char* ToString(ContactStatus status);

// The outputs of the last evaluation, in the contact frame C (origin: the midpoint of the two
// anchor points, the application point; axes: C_f, surface 1's Gauss frame, z its outward normal,
// pointing into O).
struct ContactOutputs {
  Vec5 eta_dot = Vec5::Zero();           // Montana's rates at the current state (eqs. 1.46 / 2.7)
  Vec3 p_WC = Vec3::Zero();              // origin of C, world (m)
  Mat3 R_WC = Mat3::Identity();          // axes of C in the world (columns)
  // C's motion at the state, along the bodies' motion and Montana's rates eta': the velocity of
  // its origin (the anchors' midpoint; m/s, world) and the angular velocity of its axes (C_f's, which
  // turn with F and along f's surface; rad/s, world).
  Vec3 v_WC = Vec3::Zero();
  Vec3 w_WC = Vec3::Zero();
  // Wrench on O (geom2's body) in C: f_tx, f_ty, p_n (normal, compression positive), m_x, m_y
  // (rolling), m_spin (N, N m); F gets the opposite.
  Vec6 force = Vec6::Zero();
  Vec6 deflection = Vec6::Zero();        // delta x in C (m, rad)
  bool slipping = false;                 // Coulomb slip this step
  ContactStatus status = ContactStatus::kOk;
  double energy = 0.0;                   // spring potential energy (J)
  // Under backward_euler only (deflection_rate_set): the deflection's rate at the state along the
  // bodies' motion and Montana's rates eta' (in C, m/s and rad/s), which the implicit step's
  // constant takes (implicit_integration.h).
  Vec6 deflection_rate = Vec6::Zero();
  bool deflection_rate_set = false;
};

struct TendonOutputs {
  double length = 0.0;   // L (m)
  double stretch = 0.0;  // L - L0 - q (m)
  double tension = 0.0;  // t (N)
  double energy = 0.0;   // V (J)
};

}  // namespace biomorph
