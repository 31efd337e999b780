// Contact coordinates and Montana's equations of contact (thesis 1.3.2, eqs. 1.42-1.46, 2.7).
//
// Conventions (every sign settled by tests/kinematics, which drive two bodies through pure
// rolling and general sliding motions and check that the contact points stay coincident, the
// normals opposite and the tangent frames related by R_psi, to integration accuracy):
//  - Two surfaces touch: f (on body F, surface frame S_f) and o (on body O, surface frame S_o).
//    The contact coordinates are eta = (alpha_f, alpha_o, psi)                      (eq. 1.42).
//  - The contact frame C_f is the Gauss frame of f at alpha_f: origin c_f(alpha_f), axes
//    [x_f y_f z_f] = [c_u/|c_u|, c_v/|c_v|, n_f] with n_f the OUTWARD normal of F; likewise C_o.
//  - Ideal contact: the origins coincide and the orientation of C_o relative to C_f is
//      R_Cf_Co = R_psi = [[cos, -sin, 0], [-sin, -cos, 0], [0, 0, -1]],
//    a symmetric involution, so also R_Co_Cf = R_psi, and z_o = -z_f (normals opposite).
//    Read as axes: x_o = cos(psi) x_f - sin(psi) y_f, y_o = -sin(psi) x_f - cos(psi) y_f, and
//    symmetrically x_f = cos(psi) x_o - sin(psi) y_o. So psi is the angle from x_f to x_o
//    measured positive about +z_o = -n_f (equivalently from x_o to x_f about +z_f = -n_o); i.e.
//    rotating x_o by -psi about o's outward normal gives x_f (Murray-Li-Sastry's sign).
//  - The local frames L_f, L_o are fixed to F and O and coincide with C_f, C_o at the current
//    instant. The relative motion (v, w) = (v_x, v_y, v_z, w_x, w_y, w_z) is the BODY twist of
//    L_f relative to L_o, expressed in L_f: (X_Lo_Lf)^-1 d/dt X_Lo_Lf. So v is the velocity of
//    F's material point at the contact minus that of O's, and w = w_F - w_O, both in C_f axes.
//  - Torsion T (surfaces/surface.cc) is such that T M alpha' = y . dx/dt, the rate at which the
//    Gauss frame's x axis turns toward y as the point moves on the surface.
// With these, eq. 1.45 holds exactly as follows (the extracted thesis text drops the inverse on
// K_f + K~_o and the R_psi in alpha_o'; the units show both belong there):
//   alpha_f' = M_f^-1 (K_f + K~_o)^-1 ([-w_y, w_x] - K~_o [v_x, v_y])
//   alpha_o' = M_o^-1 R_psi (K_f + K~_o)^-1 ([-w_y, w_x] + K_f [v_x, v_y])
//   psi'     = w_z + T_f M_f alpha_f' + T_o M_o alpha_o',     K~_o = R_psi K_o R_psi (2x2).
// Rolling (eq. 1.46 / 2.7) is the same with v = 0, w_z = 0; a point contact (free spin) keeps w_z.
#pragma once

#include "plugin/geometry/types.h"
#include "plugin/surfaces/surface.h"

namespace biomorph {

struct ContactCoordinates {  // eta, eq. 1.42
  Vec2 alpha_f = Vec2::Zero();
  Vec2 alpha_o = Vec2::Zero();
  double psi = 0.0;
};

struct ContactCoordinateRates {  // eta'
  Vec2 alpha_f_dot = Vec2::Zero();
  Vec2 alpha_o_dot = Vec2::Zero();
  double psi_dot = 0.0;
};

// Why a rate could not be computed.
enum class ContactKinematicsStatus {
  kOk,
  kSingularRelativeCurvature,    // K_f + K~_o (nearly) singular where the 2-DoF form inverts it
                                 // (or zero in every direction, for the 1-DoF form)
  kIndefiniteRelativeCurvature,  // K_f + K~_o not positive semidefinite: the surfaces
                                 // interpenetrate around the contact point
  kSingularChart,                // M_f or M_o not invertible (a chart pole) or the surface's
                                 // Geometry() threw there (the convenience overload only)
  kNonFiniteInput,               // NaN or infinity in the geometry, psi or the twist
};
const char* ToString(ContactKinematicsStatus status);

// The motion of a surface's Gauss frame (x, y, n at c(alpha); surfaces/surface.h) as its point
// moves at alpha_dot on the surface, in the frame's own axes: the point's velocity (M alpha_dot, 0)
// and the frame's angular velocity (-(K a)_y, (K a)_x, T a), a = M alpha_dot (n' = [x y] K a and
// x' . y = T a: eqs. 1.39-1.41).
void GaussFrameMotion(const SurfaceGeometry& g, const Vec2& alpha_dot, Vec3* velocity, Vec3* angular_velocity);

// Which contact the coordinates describe.
enum class ContactMotion {
  kSliding,   // general form, eq. 1.45: v_x, v_y, w_x, w_y, w_z enter (v_z = 0 is the contact
              // constraint and is ignored)
  kRolling,   // 2-DoF rolling, eq. 1.46 / 2.7: only w_x, w_y enter (v and w_z are ignored)
  kRollingSpin,  // point contact: 2-DoF rolling with free spin: w_x, w_y move the points as in
                 // kRolling and psi' also takes w_z (eq. 1.45 with v = 0); v is ignored
  kRolling1Dof,  // rolling hinge: K_f + K~_o singular along the hinge axis; only the curved
                 // direction evolves (pseudo-inverse with tolerance, see MontanaOptions), the
                 // other stays fixed. Only w_x, w_y enter.
};

// The 3x3 R_psi above (orientation of C_o in C_f, and of C_f in C_o: it is its own inverse).
Mat3 PsiRotation(double psi);
// The 2x2 R_psi of eq. 1.44 (the upper-left block).
Mat2 PsiRotation2(double psi);
// The psi of a relative orientation R_Cf_Co that is (close to) some R_psi: the least-squares
// angle, atan2(-(R01 + R10), R00 - R11). For finding psi from an initial pose.
double PsiFromRotation(const Mat3& R_Cf_Co);

// X_SC: the Gauss frame of the surface at alpha as a rigid transform in the surface frame.
// Throws SurfaceError where the chart is singular (Surface::Geometry does).
RigidTransform GaussFrame(const Surface& surface, const Vec2& alpha);
RigidTransform GaussFrame(const SurfaceGeometry& geometry);

// Body twist of frame L_f relative to frame L_o, expressed in L_f, given both frames' world poses and the world
// velocities of the bodies carrying them: w_*_W is the body's angular velocity and v_*_W the
// velocity of the body's material point at the frame origin, both in world coordinates.
// This is the (v, w) that MontanaRates takes:
//   v = R_W_Lf^T (v_F_W - v_O_W - w_O_W x (p_W_Lf - p_W_Lo)),  w = R_W_Lf^T (w_F_W - w_O_W).
Vec6 RelativeTwist(const RigidTransform& X_W_Lf, const Vec3& v_F_W, const Vec3& w_F_W,
                   const RigidTransform& X_W_Lo, const Vec3& v_O_W, const Vec3& w_O_W);

struct MontanaOptions {
  ContactMotion motion = ContactMotion::kRolling;
  // Eigenvalues of the symmetric K_f + K~_o with magnitude below
  //   max(curvature_tolerance, 1e-10 * largest |eigenvalue|)   (1/m)
  // count as zero: kRolling1Dof drops their directions (pseudo-inverse); kRolling, kRollingSpin and kSliding
  // report kSingularRelativeCurvature. Eigenvalues below minus that threshold are reported as
  // kIndefiniteRelativeCurvature in every mode.
  double curvature_tolerance = 1e-9;
  // For kRolling1Dof only: eigenvalues below hinge_relative_tolerance * largest eigenvalue are
  // dropped too. A hinge whose axes are misaligned by delta (psi off by delta) has a small
  // eigenvalue ~ delta^2 / R along the axis; keeping it would make the contact rush along the
  // axis (the crossed-cylinder solution) instead of staying fixed there.
  double hinge_relative_tolerance = 1e-2;
};

// Montana's equations: eta' from the geometry at the current coordinates and the relative
// twist (eq. 1.45, 1.46, 2.7). Returns kOk and fills *rates, or a status and leaves *rates zero.
// No allocation; safe to call every step.
ContactKinematicsStatus MontanaRates(const SurfaceGeometry& geometry_f,
                                     const SurfaceGeometry& geometry_o, double psi,
                                     const Vec6& relative_twist, const MontanaOptions& options,
                                     ContactCoordinateRates* rates);

// Montana's equations as a linear map of the twist at one state: what the rates take from the
// geometry, psi and the options (K_f + K~_o and its (pseudo-)inverse, K~_o, K_f, R_psi, the metrics'
// inverses, the torsions). The rates for a twist are then a few products:
//   MontanaRates(gf, go, psi, twist, options) = ApplyMontana(PrepareMontana(gf, go, psi, options), twist),
// bitwise (the same operations in the same order), statuses included.
struct MontanaMap {
  // kOk, or why no rate can be computed at this state (the twist's finiteness is ApplyMontana's);
  // the rest is set, and read, only with kOk.
  ContactKinematicsStatus status = ContactKinematicsStatus::kNonFiniteInput;
  ContactMotion motion = ContactMotion::kRolling;
  Mat2 K_rel_inv;   // (K_f + K~_o)^-1, or its pseudo-inverse (kRolling1Dof)
  Mat2 R_psi;       // eq. 1.44
  Mat2 K_f;         // symmetrized
  Mat2 K_o_tilde;   // R_psi K_o R_psi
  Vec2 M_f_inv;     // diagonal of M_f^-1
  Vec2 M_o_inv;
  RowVec2 torsion_f;
  RowVec2 torsion_o;
};
void PrepareMontana(const SurfaceGeometry& geometry_f, const SurfaceGeometry& geometry_o, double psi,
                    const MontanaOptions& options, MontanaMap* map);
// eta' for the relative twist at the map's state: kOk and *rates, or a status and *rates zero.
ContactKinematicsStatus ApplyMontana(const MontanaMap& map, const Vec6& relative_twist,
                                     ContactCoordinateRates* rates);

// Convenience: evaluates both surfaces' geometry at eta and calls MontanaRates. A chart
// singularity at eta (Surface::Geometry throws) is returned as kSingularChart.
ContactKinematicsStatus MontanaRates(const Surface& surface_f, const Surface& surface_o,
                                     const ContactCoordinates& eta, const Vec6& relative_twist,
                                     const MontanaOptions& options, ContactCoordinateRates* rates);

// eta carried over one step of relative motion given as a screw (the contact plugin's pose-driven
// integration, mujoco/contact_plugin.h). Over the step the pose of S_f relative to S_o moves as
//   X_So_Sf(s) = X_So_Sf(0) Exp(s xi_Sf),   s in [0, 1],
// xi_Sf = Log(X_So_Sf(0)^-1 X_So_Sf(1)): the constant body twist of S_f relative to S_o,
// expressed in S_f, per step (so the step's duration drops out: Montana's rates are linear in the
// twist). L_f and L_o are fixed to F and O, so the twist of L_f relative to L_o in L_f at
// coordinates eta is Ad(X_Sf_Lf)^-1 xi_Sf, X_Sf_Lf the Gauss frame of f at alpha_f:
//   w = R_Sf_Lf^T w_S,   v = R_Sf_Lf^T (v_S + w_S x p_Sf_Lf)                   (eq. 2.10),
// and eta' = F(eta, Ad(X_Sf_Lf(alpha_f))^-1 xi_Sf) (eqs. 1.45, 1.46, 2.7) is integrated over
// s in [0, 1] by the explicit midpoint rule:
//   k1 = F(eta),  k2 = F(eta + k1 / 2),  eta(1) = eta + k2,
// local error O(|xi|^3), so O(h^2) over a run of steps of length h. A rolling loop sampled at poses
// that lie exactly on it is then followed to second order in the step, whatever integrator made
// the poses. Returns kOk and fills *advanced (psi not wrapped, alpha not put in the chart's
// domain), or the status of the first failed rate and leaves *advanced = eta. No allocation.
ContactKinematicsStatus AdvanceAlongScrew(const Surface& surface_f, const Surface& surface_o,
                                          const ContactCoordinates& eta, const Vec6& xi_Sf,
                                          const MontanaOptions& options, ContactCoordinates* advanced);
// The same with the two surfaces' geometry at eta given (geometry_f = surface_f.Geometry(eta.alpha_f),
// geometry_o likewise), which the caller has already evaluated.
ContactKinematicsStatus AdvanceAlongScrew(const Surface& surface_f, const Surface& surface_o,
                                          const SurfaceGeometry& geometry_f, const SurfaceGeometry& geometry_o,
                                          const ContactCoordinates& eta, const Vec6& xi_Sf,
                                          const MontanaOptions& options, ContactCoordinates* advanced);

// The same with the map of Montana's equations at eta given (PrepareMontana(geometry_f,
// geometry_o, eta.psi, options)), for its first stage k1 = F(eta).
ContactKinematicsStatus AdvanceAlongScrew(const Surface& surface_f, const Surface& surface_o,
                                          const SurfaceGeometry& geometry_f, const MontanaMap& map_at_eta,
                                          const ContactCoordinates& eta, const Vec6& xi_Sf,
                                          const MontanaOptions& options, ContactCoordinates* advanced);

// A contact point moved from one chart of a surface's atlas to another (surfaces/surface.h: the
// same surface, frame and normal). alpha: the point's coordinates in `to` (Project of the point,
// wrapped into to's domain); theta: the angle by which the Gauss frame's x axis turns about the
// normal from `from`'s to `to`'s, x_to = cos(theta) x_from + sin(theta) y_from. With
// R_psi = Rz(-psi) diag(1, -1, -1) and R_C' = R_C Rz(theta) on either side,
//   R_Cf'^T R_Co' = Rz(-theta_f) R_psi Rz(theta_o) = R_psi',   psi' = psi + theta_f + theta_o,
// so the contact keeps its frames' relation, deflection and wrench (in the world) when psi is
// advanced by theta. regularity: to's Regularity there. Throws SurfaceError where a chart is
// singular at the point.
struct ChartChange {
  Vec2 alpha = Vec2::Zero();
  double theta = 0.0;
  double regularity = 0.0;
};
ChartChange ChangeChart(const Surface& from, const Vec2& alpha_from, const Surface& to);

// The relative twist that AdvanceAlongScrew feeds Montana's equations at coordinates alpha_f:
// xi_Sf carried to the Gauss frame of f there (Ad(X_Sf_Lf)^-1 xi_Sf).
Vec6 TwistAtContact(const SurfaceGeometry& geometry_f, const Vec6& xi_Sf);

}  // namespace biomorph
