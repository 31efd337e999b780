// Computed-torque law (thesis 3.3.1, eq. 3.17):
//   FB = M(theta) (theta_r'' - Kv e' - Kp e) + C(theta, theta') theta' + N(theta)
// with bias = C theta' + N (MuJoCo: qfrc_bias), e = theta (-) theta_r the configuration error as a
// vector of nv components (the adapter forms it with mj_differentiatePos, so free joints' rotation
// errors live in the tangent space), e' = theta' - theta_r', and diagonal gains Kp, Kv (vectors).
// With the plant M theta'' + bias = FB exactly, the error obeys e'' + Kv e' + Kp e = 0 coordinate
// by coordinate (when theta_r'' is the reference's acceleration in the same coordinates).
//
// Plain function on Eigen types; no allocation (M is applied column by column). Throws
// std::invalid_argument on a size mismatch or a non-finite entry, naming the argument and index.
#pragma once

#include <Eigen/Core>

namespace biomorph {

void ComputedTorque(const Eigen::Ref<const Eigen::MatrixXd>& M,
                    const Eigen::Ref<const Eigen::VectorXd>& bias,
                    const Eigen::Ref<const Eigen::VectorXd>& reference_acceleration,
                    const Eigen::Ref<const Eigen::VectorXd>& e,
                    const Eigen::Ref<const Eigen::VectorXd>& e_dot,
                    const Eigen::Ref<const Eigen::VectorXd>& kp,
                    const Eigen::Ref<const Eigen::VectorXd>& kv, Eigen::Ref<Eigen::VectorXd> FB);

}  // namespace biomorph
