// Generalized (spatial) inertia of a rigid body (thesis 2.8.1, eqs. 2.53-2.54), twist order (v, w).
#pragma once

#include "plugin/geometry/types.h"

namespace biomorph {

// A rigid body's mass properties in a body frame B. The principal frame I has its origin at the
// centre of mass com_B and axes R_BI (columns, in B); principal_moments are about those axes
// through the centre of mass (MuJoCo: body_mass, body_ipos, body_iquat, body_inertia).
struct RigidBodyInertia {
  double mass = 0.0;
  Vec3 com_B = Vec3::Zero();
  Mat3 R_BI = Mat3::Identity();
  Vec3 principal_moments = Vec3::Zero();
};

// Throws std::invalid_argument naming `name`, the field and the value: mass must be positive and
// finite, com_B finite, R_BI a rotation (orthonormal, det +1, to 1e-9), moments finite and >= 0.
void ValidateInertia(const RigidBodyInertia& inertia, const char* name = "body");

// Eq. 2.54: diag(m, m, m, Ixx, Iyy, Izz), the generalized inertia in the principal frame.
Mat6 PrincipalInertia(double mass, const Vec3& principal_moments);

// Eq. 2.53: the inertia of a body whose frame is B, expressed for twists of a frame A rigidly
// attached to it, X_AB the (constant) pose of B in A: M_A = Ad^-T_{X_AB} M_B Ad^-1_{X_AB}, so
// that 1/2 V_A^T M_A V_A = 1/2 V_B^T M_B V_B for body twists V_B = Ad^-1_{X_AB} V_A.
Mat6 TransformedInertia(const RigidTransform& X_AB, const Mat6& M_B);

// The generalized inertia in B: TransformedInertia(X_BI, PrincipalInertia(...)) with
// X_BI = (R_BI, com_B); equals [[m I, -m c^], [m c^, I_c - m c^ c^]] with I_c = R_BI diag R_BI^T.
Mat6 SpatialInertia(const RigidBodyInertia& inertia);

}  // namespace biomorph
