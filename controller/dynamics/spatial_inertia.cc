// See spatial_inertia.h.
#include "controller/dynamics/spatial_inertia.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "plugin/geometry/se3.h"

namespace biomorph {
namespace {

[[noreturn]] void Throw(const char* name, const std::string& field, const std::string& requirement,
                        double value) {
  std::ostringstream message;
  message.precision(17);
  message << "inertia of " << name << ": " << field << " " << requirement << ", got " << value;
  throw std::invalid_argument(message.str());
}

}  // namespace

void ValidateInertia(const RigidBodyInertia& inertia, const char* name) {
  if (!(inertia.mass > 0.0 && std::isfinite(inertia.mass))) {
    Throw(name, "mass", "must be positive and finite", inertia.mass);
  }
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(inertia.com_B(i))) {
      Throw(name, "com_B[" + std::to_string(i) + "]", "must be finite", inertia.com_B(i));
    }
    const double moment = inertia.principal_moments(i);
    if (!(moment >= 0.0 && std::isfinite(moment))) {
      Throw(name, "principal_moments[" + std::to_string(i) + "]", "must be finite and >= 0", moment);
    }
  }
  if (!inertia.R_BI.allFinite()) Throw(name, "R_BI", "must be finite", NAN);
  const double orthogonality = (inertia.R_BI.transpose() * inertia.R_BI - Mat3::Identity()).norm();
  if (orthogonality > 1e-9) Throw(name, "R_BI", "must be orthonormal (|R^T R - I|)", orthogonality);
  const double det = inertia.R_BI.determinant();
  if (det < 0.0) Throw(name, "R_BI", "must be a rotation (determinant)", det);
}

Mat6 PrincipalInertia(double mass, const Vec3& principal_moments) {  // eq. 2.54
  Mat6 M = Mat6::Zero();
  M.diagonal().head<3>().setConstant(mass);
  M.diagonal().tail<3>() = principal_moments;
  return M;
}

Mat6 TransformedInertia(const RigidTransform& X_AB, const Mat6& M_B) {  // eq. 2.53
  const Mat6 ad_inv = AdjointInverse(X_AB);
  return ad_inv.transpose() * M_B * ad_inv;
}

Mat6 SpatialInertia(const RigidBodyInertia& inertia) {
  RigidTransform X_BI = RigidTransform::Identity();
  X_BI.linear() = inertia.R_BI;
  X_BI.translation() = inertia.com_B;
  const Mat6 M = TransformedInertia(X_BI, PrincipalInertia(inertia.mass, inertia.principal_moments));
  return 0.5 * (M + M.transpose());  // exact symmetry
}

}  // namespace biomorph
