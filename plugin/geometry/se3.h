// Rigid motions: twists, exponential and logarithm, adjoint, Lie bracket (thesis 1.2, eqs. 1.2-1.20).
#pragma once

#include "plugin/geometry/types.h"

namespace biomorph {

// so(3): w^ (skew matrix) and its inverse.
Mat3 Hat(const Vec3& w);
Vec3 Vee(const Mat3& w_hat);

// se(3): xi = (v, w) -> [[w^, v], [0, 0]] (eq. 1.8, 1.10) and its inverse (eq. 1.9).
Mat4 HatTwist(const Vec6& xi);
Vec6 VeeTwist(const Mat4& xi_hat);

// SO(3) exponential (Rodrigues) of the rotation vector w (angle |w|) and its logarithm
// (rotation vector with angle in [0, pi]); both exact near zero and near pi.
Mat3 ExpSO3(const Vec3& w);
Vec3 LogSO3(const Mat3& R);

// SE(3) exponential of the twist xi (eq. 1.16/1.17 with theta folded into xi), and the logarithm:
// ExpSE3(LogSE3(g)) == g for every g whose rotation angle is below pi.
RigidTransform ExpSE3(const Vec6& xi);
Vec6 LogSE3(const RigidTransform& g);

// exp(xi^ theta) for a joint twist: revolute (|w| = 1) or prismatic (w = 0, |v| = 1).
RigidTransform ExpTwist(const Vec6& xi, double theta);

// Adjoint Ad_g = [[R, p^ R], [0, R]] maps twists in B-coordinates to A-coordinates for g = X_AB.
Mat6 Adjoint(const RigidTransform& g);
// Ad_g^{-1} = Ad_{g^{-1}}, computed without inverting a 6x6 matrix.
Mat6 AdjointInverse(const RigidTransform& g);

// Lie bracket [xi1, xi2] = (xi1^ xi2^ - xi2^ xi1^)^v (eq. 2.57), and its matrix ad_xi1.
Vec6 LieBracket(const Vec6& xi1, const Vec6& xi2);
Mat6 LieBracketMatrix(const Vec6& xi);

}  // namespace biomorph
