// Computed-torque law, eq. 3.17. See computed_torque.h.
#include "controller/dynamics/computed_torque.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace biomorph {
namespace {

void CheckVector(const char* name, const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Index n) {
  if (v.size() != n) {
    std::ostringstream message;
    message << "computed torque: " << name << " has " << v.size() << " entries, expected " << n;
    throw std::invalid_argument(message.str());
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!std::isfinite(v(i))) {
      std::ostringstream message;
      message << "computed torque: " << name << "[" << i << "] is " << v(i);
      throw std::invalid_argument(message.str());
    }
  }
}

}  // namespace

void ComputedTorque(const Eigen::Ref<const Eigen::MatrixXd>& M,
                    const Eigen::Ref<const Eigen::VectorXd>& bias,
                    const Eigen::Ref<const Eigen::VectorXd>& reference_acceleration,
                    const Eigen::Ref<const Eigen::VectorXd>& e,
                    const Eigen::Ref<const Eigen::VectorXd>& e_dot,
                    const Eigen::Ref<const Eigen::VectorXd>& kp,
                    const Eigen::Ref<const Eigen::VectorXd>& kv, Eigen::Ref<Eigen::VectorXd> FB) {
  const Eigen::Index n = M.rows();
  if (M.cols() != n) {
    std::ostringstream message;
    message << "computed torque: M is " << M.rows() << " x " << M.cols() << ", expected square";
    throw std::invalid_argument(message.str());
  }
  if (!M.allFinite()) throw std::invalid_argument("computed torque: M has a non-finite entry");
  CheckVector("bias", bias, n);
  CheckVector("reference_acceleration", reference_acceleration, n);
  CheckVector("e", e, n);
  CheckVector("e_dot", e_dot, n);
  CheckVector("kp", kp, n);
  CheckVector("kv", kv, n);
  if (FB.size() != n) {
    std::ostringstream message;
    message << "computed torque: FB has " << FB.size() << " entries, expected " << n;
    throw std::invalid_argument(message.str());
  }
  // Eq. 3.17, FB = bias + sum_j M.col(j) a_j with a = theta_r'' - Kv e' - Kp e.
  FB = bias;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double a = reference_acceleration(j) - kv(j) * e_dot(j) - kp(j) * e(j);
    FB += M.col(j) * a;
  }
}

}  // namespace biomorph
