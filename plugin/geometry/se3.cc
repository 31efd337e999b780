// Rigid motions (thesis 1.2). See se3.h.
#include "plugin/geometry/se3.h"

#include <algorithm>
#include <cmath>

namespace biomorph {
namespace {

// sin(t)/t, (1 - cos t)/t^2 and (t - sin t)/t^3 with Taylor series near zero.
struct RodriguesCoefficients {
  double a, b, c;
};

RodriguesCoefficients Coefficients(double theta) {
  const double t2 = theta * theta;
  if (theta < 1e-4) {
    return {1.0 - t2 / 6.0, 0.5 - t2 / 24.0, 1.0 / 6.0 - t2 / 120.0};
  }
  const double s = std::sin(theta), co = std::cos(theta);
  return {s / theta, (1.0 - co) / t2, (theta - s) / (t2 * theta)};
}

}  // namespace

Mat3 Hat(const Vec3& w) {
  Mat3 w_hat;
  w_hat << 0.0, -w.z(), w.y(),  //
      w.z(), 0.0, -w.x(),       //
      -w.y(), w.x(), 0.0;
  return w_hat;
}

Vec3 Vee(const Mat3& w_hat) {
  return Vec3(w_hat(2, 1) - w_hat(1, 2), w_hat(0, 2) - w_hat(2, 0), w_hat(1, 0) - w_hat(0, 1)) *
         0.5;
}

Mat4 HatTwist(const Vec6& xi) {  // eq. 1.8, 1.10
  Mat4 xi_hat = Mat4::Zero();
  xi_hat.topLeftCorner<3, 3>() = Hat(xi.tail<3>());
  xi_hat.topRightCorner<3, 1>() = xi.head<3>();
  return xi_hat;
}

Vec6 VeeTwist(const Mat4& xi_hat) {  // eq. 1.9
  Vec6 xi;
  xi.head<3>() = xi_hat.topRightCorner<3, 1>();
  xi.tail<3>() = Vee(xi_hat.topLeftCorner<3, 3>());
  return xi;
}

Mat3 ExpSO3(const Vec3& w) {
  const RodriguesCoefficients k = Coefficients(w.norm());
  const Mat3 w_hat = Hat(w);
  return Mat3::Identity() + k.a * w_hat + k.b * w_hat * w_hat;
}

Vec3 LogSO3(const Mat3& R) {
  // sin(theta) n from the antisymmetric part, cos(theta) from the trace; atan2 keeps the angle
  // accurate everywhere (acos loses half the digits near 0 and pi).
  const Vec3 sin_axis = Vee(R - R.transpose()) * 0.5;
  const double sin_theta = sin_axis.norm();
  const double cos_theta = 0.5 * (R.trace() - 1.0);
  if (cos_theta > 0.0 && sin_theta < 1e-2 * cos_theta) {
    // Small angles (the per-step rotations and the springs' deflections): theta = atan(t),
    // t = sin / cos < 1e-2, so theta / sin(theta) = atan(t) / (t cos) by atan's series through
    // t^8 (the first term left out, t^10 / 11, is below 1e-21), without atan2.
    const double inverse_cos = 1.0 / cos_theta;
    const double t2 = sin_theta * sin_theta * inverse_cos * inverse_cos;
    const double atan_t_over_t = 1.0 + t2 * (-1.0 / 3.0 + t2 * (1.0 / 5.0 + t2 * (-1.0 / 7.0 + t2 / 9.0)));
    return sin_axis * (atan_t_over_t * inverse_cos);
  }
  const double theta = std::atan2(sin_theta, cos_theta);
  if (cos_theta > 0.0) return sin_axis * (theta / sin_theta);
  // theta >= pi/2: sym(R) - cos(theta) I = (1 - cos(theta)) n n^T exactly; its largest column
  // gives the axis, the antisymmetric part its sign.
  const Mat3 B = 0.5 * (R + R.transpose()) - cos_theta * Mat3::Identity();
  int k = 0;
  B.diagonal().maxCoeff(&k);
  Vec3 n = B.col(k).normalized();
  if (n.dot(sin_axis) < 0.0) n = -n;
  return n * theta;
}

RigidTransform ExpSE3(const Vec6& xi) {
  const Vec3 v = xi.head<3>(), w = xi.tail<3>();
  const RodriguesCoefficients k = Coefficients(w.norm());
  const Mat3 w_hat = Hat(w);
  const Mat3 w_hat2 = w_hat * w_hat;
  RigidTransform g = RigidTransform::Identity();
  g.linear() = Mat3::Identity() + k.a * w_hat + k.b * w_hat2;
  // Left Jacobian of SO(3): I + b w^ + c w^2 (the translation of eq. 1.16 for a general twist).
  g.translation() = (Mat3::Identity() + k.b * w_hat + k.c * w_hat2) * v;
  return g;
}

Vec6 LogSE3(const RigidTransform& g) {
  const Vec3 w = LogSO3(g.linear());
  const double theta = w.norm();
  const Mat3 w_hat = Hat(w);
  // Inverse left Jacobian: I - w^/2 + (1/theta^2)(1 - a/(2b)) w^2.
  double d;
  if (theta < 2e-2) {  // the closed form cancels badly for small angles
    const double t2 = theta * theta;
    d = 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0;
  } else {
    const RodriguesCoefficients k = Coefficients(theta);
    d = (1.0 - k.a / (2.0 * k.b)) / (theta * theta);
  }
  const Mat3 V_inv = Mat3::Identity() - 0.5 * w_hat + d * w_hat * w_hat;
  Vec6 xi;
  xi.head<3>() = V_inv * g.translation();
  xi.tail<3>() = w;
  return xi;
}

RigidTransform ExpTwist(const Vec6& xi, double theta) { return ExpSE3(xi * theta); }

Mat6 Adjoint(const RigidTransform& g) {
  const Mat3& R = g.linear();
  Mat6 ad = Mat6::Zero();
  ad.topLeftCorner<3, 3>() = R;
  ad.topRightCorner<3, 3>() = Hat(g.translation()) * R;
  ad.bottomRightCorner<3, 3>() = R;
  return ad;
}

Mat6 AdjointInverse(const RigidTransform& g) {
  const Mat3 Rt = g.linear().transpose();
  Mat6 ad = Mat6::Zero();
  ad.topLeftCorner<3, 3>() = Rt;
  ad.topRightCorner<3, 3>() = -Rt * Hat(g.translation());
  ad.bottomRightCorner<3, 3>() = Rt;
  return ad;
}

Mat6 LieBracketMatrix(const Vec6& xi) {
  Mat6 ad = Mat6::Zero();
  ad.topLeftCorner<3, 3>() = Hat(xi.tail<3>());
  ad.topRightCorner<3, 3>() = Hat(xi.head<3>());
  ad.bottomRightCorner<3, 3>() = Hat(xi.tail<3>());
  return ad;
}

Vec6 LieBracket(const Vec6& xi1, const Vec6& xi2) {  // eq. 2.57
  return LieBracketMatrix(xi1) * xi2;
}

}  // namespace biomorph
