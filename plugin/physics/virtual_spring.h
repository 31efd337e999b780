// The virtual-spring contact law (thesis 2.5.1, eqs. 2.13-2.22), in its finite form.
//
// Two bodies touch: F carries surface f (contact frame C_f = Gauss frame of f at alpha_f), O
// carries surface o (C_o at alpha_o). Ideally the origins coincide and C_o = C_f rotated by
// R_psi (contact_kinematics.h). The deflection delta x is the finite SE(3) error of C_o from that
// ideal pose X_W_Cf * R_psi, with every component expressed in C_f:
//   translation  dx_p = R_Cf^T (p_o - p_f)
//   rotation     dx_r = R_Cf^T Log(R_Co (R_Cf R_psi)^T)          (world rotation vector -> C_f)
// (the finite version of eq. 2.15). B^T selects the constrained components (eq. 2.16):
//   rolling (2-DoF rolling / soft finger, c = 4): the three translations and the spin (z);
//   hinge   (1-DoF rolling, c = 5): also the tangent rotation about the axis that is not the
//           rolling axis (hinge_axis y -> rotation about x is blocked, and vice versa);
//   point   (hard finger, c = 3): the three translations only; every relative rotation is free,
//           so the moment is zero and psi follows the relative spin (contact_kinematics.h,
//           ContactMotion::kRollingSpin) instead of being held by a spin spring.
//
// Sign convention (settled by tests/plugin/virtual_spring_test.cc): the reported wrench is the
// wrench applied TO O BY F, components in C_f, at the application point (the midpoint of the two
// anchor points p_f, p_o). F receives the equal and opposite wrench at the same point.
//   force = S (-K dx - D dv) + f^,   K = diag(mu_t I3, mu_r I3), D = diag(d_t I3, d_r I3)
// with S the 0/1 selection of the constrained components and dv the velocity of O relative to F
// (linear at the application point, angular) in C_f. The spring restores: the force on O opposes
// O's displacement. Since z of C_f is f's outward normal (it points from F into O), the normal
// component force(2) = p_n is positive in compression. The preload f^ is given in the same
// components (a positive normal preload compresses the contact at zero deflection).
// The elastic part derives from the potential V = sum_i (1/2 K_i dx_i^2 - f^_i dx_i) over the
// constrained components: exactly for the translations (isotropic stiffness, midpoint application),
// to first order in the rotation error for the moments (the moment uses Log directly, not its
// Jacobian, so that the two wrenches stay equal and opposite).
//
// Options (both off = the thesis's bilateral elastic model):
//  - unilateral: when p_n < 0 (the spring would pull), every component is zero and `separated`
//    is set; the energy is then zero.
//  - slip (Coulomb): when |f_t| > mu max(p_n, 0), the tangential force is put on the cone
//    boundary (direction of the trial force, no tangential damping) and `slip_displacement`
//    gives the tangential move of the anchor on o (in C_f x, y) that makes the elastic tangential
//    force equal that boundary force; `deflection` and `energy` already include the move.
#pragma once

#include "plugin/geometry/types.h"

namespace biomorph {

enum class ContactType {
  kRolling,  // c = 4: translations + spin
  kHinge,    // c = 5: translations + spin + the blocked tangent rotation
  kPoint,    // c = 3: translations only (hard finger, free spin)
};

struct VirtualSpringParameters {
  ContactType type = ContactType::kRolling;
  int hinge_axis = 1;  // kHinge: the free rolling axis in C_f, 0 = x, 1 = y
  double mu_t = 0.0;   // translational stiffness (N/m)
  double mu_r = 0.0;   // rotational stiffness (N m/rad)
  double d_t = 0.0;    // translational damping (N s/m)
  double d_r = 0.0;    // rotational damping (N m s/rad)
  Vec6 preload = Vec6::Zero();  // f^ in the six reported components (unconstrained ones ignored)
  bool unilateral = false;
  bool slip = false;
  double friction = 1.0;  // mu, for the slip option
};

// The spring's elastic energy V = sum over the constrained components of 1/2 K dx^2 - f^ dx at
// deflection dx (so that -dV/ddx is the elastic force), as VirtualSpringResult::energy reports it.
double VirtualSpringEnergy(const VirtualSpringParameters& parameters, const Vec6& deflection);

// Number of constrained components c (3, 4 or 5).
int ConstraintCount(ContactType type);
// 1 for the constrained components of (f_x, f_y, f_z, m_x, m_y, m_z), 0 otherwise (B^T).
Vec6 ConstraintMask(const VirtualSpringParameters& parameters);

// The finite SE(3) deflection of C_o from its ideal pose X_W_Cf * R_psi, in C_f (see above).
Vec6 ContactDeflection(const RigidTransform& X_W_Cf, const RigidTransform& X_W_Co, double psi);

// The rate of the deflection ContactDeflection(X_W_Cf, X_W_Co, psi) = `deflection` when the frame
// C_f turns at the world angular velocity w_f with its origin moving at v_f, C_o likewise (w_o,
// v_o), and psi changes at psi_dot (the frames' motions: the bodies' and the anchors' along their
// surfaces, contact_kinematics.h GaussFrameMotion). Components in C_f, like the deflection:
//   translation  R_Cf^T (v_o - v_f) - W x dx_p,                          W = R_Cf^T w_f
//   rotation     R_Cf^T J_l^-1(phi) (w_o - E w_ideal) - W x dx_r,        phi = R_Cf dx_r = Log E,
// with E = R_Co R_ideal^T, w_ideal = w_f - psi_dot R_Cf z (R_ideal = R_Cf R_psi, R_psi = R_x(pi)
// R_z(psi)) and J_l^-1 the inverse of SO(3)'s left Jacobian (d Log E / dt for dE/dt E^T = [w]).
Vec6 ContactDeflectionRate(const RigidTransform& X_W_Cf, const RigidTransform& X_W_Co, double psi,
                           const Vec6& deflection, const Vec3& w_f, const Vec3& v_f, const Vec3& w_o,
                           const Vec3& v_o, double psi_dot);

struct VirtualSpringResult {
  Vec6 deflection = Vec6::Zero();  // dx in C_f (after a slip move)
  Vec6 force = Vec6::Zero();       // wrench on O in C_f: (f_tx, f_ty, p_n, m_x, m_y, m_spin)
  Vec3 point_W = Vec3::Zero();     // application point (midpoint of the anchors), world
  Vec3 force_O_W = Vec3::Zero();   // world force on O at point_W (F gets the opposite)
  Vec3 moment_O_W = Vec3::Zero();  // world moment on O (F gets the opposite)
  double energy = 0.0;             // spring potential V
  bool separated = false;
  bool slipping = false;
  Vec2 slip_displacement = Vec2::Zero();  // move of the o anchor in C_f (x, y), slip option
};

// Evaluates the spring. relative_velocity_Cf = (v_O - v_F at point_W, w_O - w_F), in C_f.
VirtualSpringResult EvaluateVirtualSpring(const VirtualSpringParameters& parameters,
                                          const RigidTransform& X_W_Cf,
                                          const RigidTransform& X_W_Co, double psi,
                                          const Vec6& relative_velocity_Cf);

}  // namespace biomorph
