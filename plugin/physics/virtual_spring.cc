#include "plugin/physics/virtual_spring.h"

#include <algorithm>
#include <cmath>

#include "plugin/geometry/se3.h"
#include "plugin/kinematics/contact_kinematics.h"

namespace biomorph {

int ConstraintCount(ContactType type) {
  switch (type) {
    case ContactType::kPoint: return 3;
    case ContactType::kHinge: return 5;
    default: return 4;
  }
}

Vec6 ConstraintMask(const VirtualSpringParameters& parameters) {
  Vec6 mask;
  mask << 1.0, 1.0, 1.0, 0.0, 0.0, 1.0;  // soft finger: translations + spin (eq. 2.16, B)
  if (parameters.type == ContactType::kPoint) mask(5) = 0.0;  // hard finger: translations only
  if (parameters.type == ContactType::kHinge) {
    // 1-DoF contact: the tangent rotation that is not the rolling axis is blocked too.
    mask(3 + (parameters.hinge_axis == 0 ? 1 : 0)) = 1.0;
  }
  return mask;
}

Vec6 ContactDeflection(const RigidTransform& X_W_Cf, const RigidTransform& X_W_Co, double psi) {
  const Mat3 R_Cf = X_W_Cf.linear();
  const Mat3 R_ideal = R_Cf * PsiRotation(psi);  // ideal orientation of C_o (thesis 2.4)
  Vec6 dx;
  dx.head<3>() = R_Cf.transpose() * (X_W_Co.translation() - X_W_Cf.translation());
  // Log(R_Co R_ideal^T) is the world rotation vector taking the ideal pose onto C_o.
  dx.tail<3>() = R_Cf.transpose() * LogSO3(X_W_Co.linear() * R_ideal.transpose());
  return dx;
}

Vec6 ContactDeflectionRate(const RigidTransform& X_W_Cf, const RigidTransform& X_W_Co, double psi,
                           const Vec6& deflection, const Vec3& w_f, const Vec3& v_f, const Vec3& w_o,
                           const Vec3& v_o, double psi_dot) {
  const Mat3 R_Cf = X_W_Cf.linear();
  const Mat3 E = X_W_Co.linear() * (R_Cf * PsiRotation(psi)).transpose();
  const Vec3 W = R_Cf.transpose() * w_f;
  const Vec3 dx_p = deflection.head<3>(), dx_r = deflection.tail<3>();
  const Vec3 phi = R_Cf * dx_r;
  const Vec3 w_ideal = w_f - psi_dot * R_Cf.col(2);
  const Vec3 w = w_o - E * w_ideal;  // dE/dt E^T = [w]
  // J_l^-1(phi) w = w - phi x w / 2 + c phi x (phi x w), c = 1/theta^2 - (1 + cos theta) /
  // (2 theta sin theta) (-> 1/12 + theta^2 / 720 near 0).
  const double theta = phi.norm();
  const double c = theta < 1e-3 ? 1.0 / 12.0 + theta * theta / 720.0
                                : 1.0 / (theta * theta) - (1.0 + std::cos(theta)) / (2.0 * theta * std::sin(theta));
  const Vec3 phi_w = phi.cross(w);
  const Vec3 log_rate = w - 0.5 * phi_w + c * phi.cross(phi_w);
  Vec6 rate;
  rate.head<3>() = R_Cf.transpose() * (v_o - v_f) - W.cross(dx_p);
  rate.tail<3>() = R_Cf.transpose() * log_rate - W.cross(dx_r);
  return rate;
}

double VirtualSpringEnergy(const VirtualSpringParameters& p, const Vec6& deflection) {
  const Vec6 mask = ConstraintMask(p);
  Vec6 stiffness;
  stiffness << p.mu_t, p.mu_t, p.mu_t, p.mu_r, p.mu_r, p.mu_r;
  const Vec6 dx = mask.cwiseProduct(deflection);
  return 0.5 * dx.dot(stiffness.cwiseProduct(dx)) - mask.cwiseProduct(p.preload).dot(dx);
}

VirtualSpringResult EvaluateVirtualSpring(const VirtualSpringParameters& p,
                                          const RigidTransform& X_W_Cf,
                                          const RigidTransform& X_W_Co, double psi,
                                          const Vec6& relative_velocity_Cf) {
  VirtualSpringResult r;
  const Vec6 mask = ConstraintMask(p);
  Vec6 stiffness, damping;
  stiffness << p.mu_t, p.mu_t, p.mu_t, p.mu_r, p.mu_r, p.mu_r;
  damping << p.d_t, p.d_t, p.d_t, p.d_r, p.d_r, p.d_r;
  const Vec6 preload = mask.cwiseProduct(p.preload);

  r.deflection = ContactDeflection(X_W_Cf, X_W_Co, psi);
  r.point_W = 0.5 * (X_W_Cf.translation() + X_W_Co.translation());

  // Eq. 2.16 with damping, in the reported sign (wrench on O): f = S(-K dx - D dv) + f^.
  const Vec6 elastic = mask.cwiseProduct(-stiffness.cwiseProduct(r.deflection)) + preload;
  Vec6 force = elastic - mask.cwiseProduct(damping.cwiseProduct(relative_velocity_Cf));

  if (p.unilateral && force(2) < 0.0) {
    r.separated = true;
    return r;  // all forces zero, energy zero
  }

  if (p.slip) {
    const double bound = p.friction * std::max(force(2), 0.0);
    const Vec2 trial = force.head<2>();
    const double norm = trial.norm();
    if (norm > bound) {
      r.slipping = true;
      const Vec2 direction = norm > 0.0 ? Vec2(trial / norm) : Vec2::Zero();
      const Vec2 boundary = bound * direction;
      force.head<2>() = boundary;
      if (p.mu_t > 0.0) {
        // The o anchor slides so that -mu_t dx_t + f^_t equals the boundary force.
        const Vec2 dx_new = (preload.head<2>() - boundary) / p.mu_t;
        r.slip_displacement = dx_new - r.deflection.head<2>();
        r.deflection.head<2>() = dx_new;
      }
    }
  }

  r.force = force;
  const Mat3 R_Cf = X_W_Cf.linear();
  r.force_O_W = R_Cf * force.head<3>();
  r.moment_O_W = R_Cf * force.tail<3>();
  r.energy = VirtualSpringEnergy(p, r.deflection);
  return r;
}

}  // namespace biomorph
