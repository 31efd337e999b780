// Finding the contact coordinates of two surfaces from their poses (no MuJoCo types): the two
// contact points are the fixed point of alternating Surface::Project between the surfaces,
// started from the coordinates given (if any) or from the nearest point of a coarse chart grid.
#pragma once

#include "plugin/geometry/types.h"
#include "plugin/kinematics/contact_kinematics.h"
#include "plugin/surfaces/surface.h"

namespace biomorph {

struct ContactSearchInput {
  bool has_alpha[2] = {false, false};  // a given coordinate is kept, not searched
  Vec2 alpha[2] = {Vec2::Zero(), Vec2::Zero()};
  bool has_psi = false;
  double psi = 0.0;
  // Starting guesses for searched coordinates (used when use_guess; else a grid search).
  bool use_guess = false;
  Vec2 guess[2] = {Vec2::Zero(), Vec2::Zero()};
};

struct ContactSearchResult {
  ContactCoordinates eta;
  double gap = 0.0;         // |p_f - p_o| at the result (m)
  double normal_dot = 0.0;  // n_f . n_o (-1 for opposite normals)
  double psi_error = 0.0;   // a given psi minus the frames' own angle at the result, wrapped to
                            // (-pi, pi] (rad); 0 when psi is found from the frames
};

// X_W_Sf, X_W_So: world poses of the two surface frames.
ContactSearchResult FindContactCoordinates(const Surface& surface_f, const RigidTransform& X_W_Sf,
                                           const Surface& surface_o, const RigidTransform& X_W_So,
                                           const ContactSearchInput& input);

// Chart coordinates of the point of `surface` nearest to p_S (coarse grid, then Project).
Vec2 NearestPoint(const Surface& surface, const Vec3& p_S);

// A rotation R_G_S for a sphere's surface frame that puts the point in direction n_G (geom
// frame) on the chart's equator at u = 0 (so the chart's poles are 90 degrees away), with the
// pole axis along the geom axis most orthogonal to n_G.
Mat3 SphereFrameFacing(const Vec3& n_G);

// psi of the relative orientation R_Cf^T R_Co ~ R_psi (least-squares over the 2x2 block).
double PsiFromFrames(const Mat3& R_W_Cf, const Mat3& R_W_Co);

}  // namespace biomorph
