// Test helper: a linear network of virtual-spring contacts and elastic tendons between free
// bodies, written from the physics and independent of controller/distribution.
//
// Generalized coordinates: per body, dtheta_i = (dp_i, dphi_i), the small translation of the
// body's reference point c_i and its small rotation vector, both in world axes. A point x fixed to
// body i moves by dx = dp_i + dphi_i x (x - c_i). Body -1 is the ground (fixed).
//
// Springs and their energies (f = -dU/dd for contacts, t = dU/ds for tendons):
//  - contact between bodies a and b at x with frame R = [t1 t2 n]: the deflection
//      d = [R^T (dx_b(x) - dx_a(x)); n . (dphi_b - dphi_a); (t2 . (dphi_b - dphi_a)) if hinge],
//    U = 1/2 d^T K d - fhat^T d, force f = fhat - K d: the wrench components on body b in the
//    contact frame (rolling: c = 4; hinge about t1: c = 5);
//  - tendon through points p_1..p_L (each fixed to a body or the ground): stretch
//      s = dL - (Gamma^T dq)_j,  dL = sum_l u_l . (dx_{l+1} - dx_l),  u_l the unit segment
//    directions, U = 1/2 kt s^2 + that s, tension t = that + kt s (q > 0 pays the tendon out).
// Matrices for the library: J_c and ten_J assembled column-block by column-block from the point
// Jacobians, G = J_c^T, T = -ten_J^T. The equilibrium under a required generalized force FB
// (equivalently an external load -FB) minimises U + FB^T dtheta: found here by Newton's method
// on finite-difference derivatives of the energy (exact for a quadratic up to round-off).
#pragma once

#include <algorithm>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "plugin/geometry/types.h"

namespace biomorph::testing {

struct NetworkPoint {
  int body;  // -1: ground
  Vec3 x;
};

struct ContactSpring {
  int body_a, body_b;  // either may be -1 (ground), not both
  Vec3 x;
  Mat3 R;              // columns t1, t2, n
  bool hinge = false;  // c = 5: also blocks rotation about t2 (t1 is the hinge axis)
  Eigen::MatrixXd K;   // c x c, symmetric positive definite
  Eigen::VectorXd fhat;  // c
  int size() const { return hinge ? 5 : 4; }
};

struct TendonSpring {
  std::vector<NetworkPoint> path;
  double kt = 1.0;
  double that = 0.0;
};

class SpringNetwork {
 public:
  std::vector<Vec3> centers;
  std::vector<ContactSpring> contacts;
  std::vector<TendonSpring> tendons;
  Eigen::MatrixXd Gamma;  // q x r

  int n() const { return static_cast<int>(centers.size()); }
  int nv() const { return 6 * n(); }
  int s() const {
    int total = 0;
    for (const auto& c : contacts) total += c.size();
    return total;
  }
  int r() const { return static_cast<int>(tendons.size()); }
  int q() const { return static_cast<int>(Gamma.rows()); }

  Vec3 PointDisplacement(const NetworkPoint& p, const Eigen::VectorXd& dtheta) const {
    if (p.body < 0) return Vec3::Zero();
    const Vec3 dp = dtheta.segment<3>(6 * p.body);
    const Vec3 dphi = dtheta.segment<3>(6 * p.body + 3);
    return dp + dphi.cross(p.x - centers[p.body]);
  }
  Vec3 Rotation(int body, const Eigen::VectorXd& dtheta) const {
    if (body < 0) return Vec3::Zero();
    return dtheta.segment<3>(6 * body + 3);
  }

  Eigen::VectorXd ContactDeflection(const ContactSpring& c, const Eigen::VectorXd& dtheta) const {
    Eigen::VectorXd d(c.size());
    const Vec3 dx = PointDisplacement({c.body_b, c.x}, dtheta) - PointDisplacement({c.body_a, c.x}, dtheta);
    const Vec3 dphi = Rotation(c.body_b, dtheta) - Rotation(c.body_a, dtheta);
    d.head<3>() = c.R.transpose() * dx;
    d(3) = c.R.col(2).dot(dphi);
    if (c.hinge) d(4) = c.R.col(1).dot(dphi);
    return d;
  }

  double TendonStretch(int j, const Eigen::VectorXd& dtheta, const Eigen::VectorXd& dq) const {
    const auto& path = tendons[j].path;
    double dL = 0.0;
    for (size_t l = 0; l + 1 < path.size(); ++l) {
      const Vec3 u = (path[l + 1].x - path[l].x).normalized();
      dL += u.dot(PointDisplacement(path[l + 1], dtheta) - PointDisplacement(path[l], dtheta));
    }
    double motor = 0.0;
    for (int i = 0; i < q(); ++i) motor += Gamma(i, j) * dq(i);
    return dL - motor;
  }

  double Energy(const Eigen::VectorXd& dtheta, const Eigen::VectorXd& dq) const {
    double U = 0.0;
    for (const auto& c : contacts) {
      const Eigen::VectorXd d = ContactDeflection(c, dtheta);
      U += 0.5 * d.dot(c.K * d) - c.fhat.dot(d);
    }
    for (int j = 0; j < r(); ++j) {
      const double s = TendonStretch(j, dtheta, dq);
      U += 0.5 * tendons[j].kt * s * s + tendons[j].that * s;
    }
    return U;
  }

  // fbar = [f; t] at the displacement (dtheta, dq).
  Eigen::VectorXd Forces(const Eigen::VectorXd& dtheta, const Eigen::VectorXd& dq) const {
    Eigen::VectorXd fbar(s() + r());
    int row = 0;
    for (const auto& c : contacts) {
      fbar.segment(row, c.size()) = c.fhat - c.K * ContactDeflection(c, dtheta);
      row += c.size();
    }
    for (int j = 0; j < r(); ++j) {
      fbar(row + j) = tendons[j].that + tendons[j].kt * TendonStretch(j, dtheta, dq);
    }
    return fbar;
  }

  Eigen::VectorXd Preload() const { return Forces(Eigen::VectorXd::Zero(nv()), Eigen::VectorXd::Zero(q())); }

  // The equilibrium displacement: argmin over dtheta of U(dtheta, dq) + FB^T dtheta, by one
  // Newton step from 0 with central-difference gradient and Hessian (step h = 1: no truncation
  // error for a quadratic).
  Eigen::VectorXd Equilibrium(const Eigen::VectorXd& FB, const Eigen::VectorXd& dq) const {
    const int N = nv();
    auto Pi = [&](const Eigen::VectorXd& x) { return Energy(x, dq) + FB.dot(x); };
    Eigen::VectorXd g(N);
    Eigen::MatrixXd H(N, N);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(N);
    for (int i = 0; i < N; ++i) {
      Eigen::VectorXd xp = x, xm = x;
      xp(i) += 1.0;
      xm(i) -= 1.0;
      g(i) = 0.5 * (Pi(xp) - Pi(xm));
      for (int k = 0; k <= i; ++k) {
        Eigen::VectorXd a = x, b = x, c = x, d = x;
        a(i) += 1.0; a(k) += 1.0;
        b(i) += 1.0; b(k) -= 1.0;
        c(i) -= 1.0; c(k) += 1.0;
        d(i) -= 1.0; d(k) -= 1.0;
        H(i, k) = H(k, i) = 0.25 * (Pi(a) - Pi(b) - Pi(c) + Pi(d));
      }
    }
    return H.fullPivLu().solve(-g);
  }

  // Point Jacobian (3 x nv) of a point fixed to body b: dx = [I, -(x - c)^] dtheta_b.
  Eigen::MatrixXd PointJacobian(const NetworkPoint& p) const {
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(3, nv());
    if (p.body < 0) return J;
    const Vec3 r = p.x - centers[p.body];
    Mat3 r_hat;
    r_hat << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
    J.block<3, 3>(0, 6 * p.body).setIdentity();
    J.block<3, 3>(0, 6 * p.body + 3) = -r_hat;
    return J;
  }
  Eigen::MatrixXd RotationJacobian(int body) const {
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(3, nv());
    if (body >= 0) J.block<3, 3>(0, 6 * body + 3).setIdentity();
    return J;
  }

  Eigen::MatrixXd Jc() const {
    Eigen::MatrixXd J(s(), nv());
    int row = 0;
    for (const auto& c : contacts) {
      const Eigen::MatrixXd Jt = PointJacobian({c.body_b, c.x}) - PointJacobian({c.body_a, c.x});
      const Eigen::MatrixXd Jr = RotationJacobian(c.body_b) - RotationJacobian(c.body_a);
      J.middleRows(row, 3) = c.R.transpose() * Jt;
      J.row(row + 3) = c.R.col(2).transpose() * Jr;
      if (c.hinge) J.row(row + 4) = c.R.col(1).transpose() * Jr;
      row += c.size();
    }
    return J;
  }
  Eigen::MatrixXd TenJ() const {
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(r(), nv());
    for (int j = 0; j < r(); ++j) {
      const auto& path = tendons[j].path;
      for (size_t l = 0; l + 1 < path.size(); ++l) {
        const Vec3 u = (path[l + 1].x - path[l].x).normalized();
        J.row(j) += u.transpose() * (PointJacobian(path[l + 1]) - PointJacobian(path[l]));
      }
    }
    return J;
  }
  Eigen::MatrixXd G() const { return Jc().transpose(); }
  Eigen::MatrixXd T() const { return -TenJ().transpose(); }
  Eigen::MatrixXd K() const {
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(s(), s());
    int row = 0;
    for (const auto& c : contacts) {
      K.block(row, row, c.size(), c.size()) = c.K;
      row += c.size();
    }
    return K;
  }
  Eigen::MatrixXd Kt() const {
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(r(), r());
    for (int j = 0; j < r(); ++j) K(j, j) = tendons[j].kt;
    return K;
  }
};

inline Mat3 RandomRotation(std::mt19937& rng) {
  std::normal_distribution<double> normal;
  Eigen::Quaterniond quat(normal(rng), normal(rng), normal(rng), normal(rng));
  return quat.normalized().toRotationMatrix();
}

inline Eigen::MatrixXd RandomMatrix(std::mt19937& rng, int rows, int cols) {
  std::normal_distribution<double> normal;
  Eigen::MatrixXd A(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) A(i, j) = normal(rng);
  return A;
}

inline Eigen::MatrixXd ContactStiffness(bool hinge, double mu_t, double mu_r) {
  const int c = hinge ? 5 : 4;
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(c, c);
  K.diagonal().head<3>().setConstant(mu_t);
  K.diagonal().tail(c - 3).setConstant(mu_r);
  return K;
}

// A finger of two phalanges on a fixed palm: palm-P1 and P1-P2 rolling hinges (c = 5, flexion
// axis ~y), four tendons in two agonist-antagonist pairs: two end on P1, two pass a sheath on P1
// and end on P2. nv = 12, s = 10, r = 4, s + r - nv = 2. Gamma = I_4 when motors = 4; with
// motors = 1 only the first tendon is motorised (the others are ligaments).
inline SpringNetwork HandLikeNetwork(int motors = 4, bool with_preload = false) {
  SpringNetwork net;
  net.centers = {Vec3(0.02, 0.001, 0.0005), Vec3(0.055, -0.001, 0.0)};
  const Mat3 R = Eigen::AngleAxisd(0.05, Vec3(0.3, 0.2, 1.0).normalized()).toRotationMatrix();
  Mat3 frame;  // t1 = hinge axis (y), t2 = z, n = x (along the bone)
  frame.col(0) = R * Vec3::UnitY();
  frame.col(1) = R * Vec3::UnitZ();
  frame.col(2) = R * Vec3::UnitX();
  ContactSpring c0{-1, 0, Vec3(0.0, 0.0, 0.0), frame, true, ContactStiffness(true, 2e4, 5.0),
                   Eigen::VectorXd::Zero(5)};
  ContactSpring c1{0, 1, Vec3(0.04, 0.0005, 0.0), frame, true, ContactStiffness(true, 1e4, 3.0),
                   Eigen::VectorXd::Zero(5)};
  if (with_preload) {
    c0.fhat << 0.1, -0.2, 1.5, 0.001, -0.002;
    c1.fhat << -0.05, 0.1, 0.8, 0.0005, 0.001;
  }
  net.contacts = {c0, c1};
  auto tendon = [](std::vector<NetworkPoint> path, double kt, double that) {
    TendonSpring t;
    t.path = std::move(path);
    t.kt = kt;
    t.that = that;
    return t;
  };
  const double pre = with_preload ? 1.0 : 0.0;
  net.tendons = {
      tendon({{-1, Vec3(-0.03, 0.002, -0.010)}, {0, Vec3(0.015, 0.001, -0.007)}}, 800.0, 2.0 * pre),
      tendon({{-1, Vec3(-0.03, -0.002, 0.010)}, {0, Vec3(0.015, 0.0, 0.007)}}, 900.0, 1.5 * pre),
      tendon({{-1, Vec3(-0.03, 0.001, -0.012)}, {0, Vec3(0.03, 0.0, -0.008)}, {1, Vec3(0.055, 0.0, -0.006)}},
             600.0, 1.0 * pre),
      tendon({{-1, Vec3(-0.03, 0.0, 0.012)}, {0, Vec3(0.03, 0.001, 0.008)}, {1, Vec3(0.056, 0.0, 0.006)}},
             700.0, 1.2 * pre),
  };
  net.Gamma = Eigen::MatrixXd::Zero(motors, 4);
  for (int i = 0; i < motors; ++i) net.Gamma(i, i) = 1.0;
  return net;
}

// A random network of n free bodies: every body touches the ground or an earlier body (rolling
// or hinge contacts at random points and frames, random SPD contact stiffness), plus extra
// contacts and random tendons, motors on a random subset of tendons (one motor may drive two).
inline SpringNetwork RandomNetwork(std::mt19937& rng, int n, int extra_contacts, int num_tendons,
                                   int motors) {
  std::uniform_real_distribution<double> u(-0.05, 0.05), stiff(0.5, 2.0);
  std::bernoulli_distribution coin(0.5);
  SpringNetwork net;
  for (int i = 0; i < n; ++i) net.centers.push_back(Vec3(u(rng), u(rng), u(rng)));
  auto random_contact = [&](int a, int b) {
    ContactSpring c;
    c.body_a = a;
    c.body_b = b;
    c.x = Vec3(u(rng), u(rng), u(rng));
    c.R = RandomRotation(rng);
    c.hinge = coin(rng);
    const int size = c.size();
    const Eigen::MatrixXd A = RandomMatrix(rng, size, size);
    Eigen::MatrixXd D = Eigen::MatrixXd::Zero(size, size);
    D.diagonal().head<3>().setConstant(1e4 * stiff(rng));
    D.diagonal().tail(size - 3).setConstant(2.0 * stiff(rng));
    // A coupled SPD block with the translational/rotational scales of D.
    c.K = D.cwiseSqrt() * (Eigen::MatrixXd::Identity(size, size) + 0.3 * A * A.transpose()) *
          D.cwiseSqrt();
    c.fhat = RandomMatrix(rng, size, 1);
    return c;
  };
  std::uniform_int_distribution<int> body(-1, n - 1);
  for (int i = 0; i < n; ++i) {
    std::uniform_int_distribution<int> earlier(-1, i - 1);
    net.contacts.push_back(random_contact(earlier(rng), i));
  }
  for (int k = 0; k < extra_contacts; ++k) {
    int a = body(rng), b = body(rng);
    while (a == b) b = body(rng);
    net.contacts.push_back(random_contact(a, b));
  }
  for (int j = 0; j < num_tendons; ++j) {
    TendonSpring t;
    std::uniform_int_distribution<int> length(2, 4);
    const int L = length(rng);
    int previous = -2;
    for (int l = 0; l < L; ++l) {
      int b = body(rng);
      while (b == previous) b = body(rng);
      previous = b;
      t.path.push_back({b, Vec3(u(rng), u(rng), u(rng))});
    }
    t.kt = 1e3 * stiff(rng);
    t.that = stiff(rng);
    net.tendons.push_back(t);
  }
  // Motors: motor i drives tendon perm[i]; the last motor also drives one more tendon if any left.
  std::vector<int> perm(num_tendons);
  for (int j = 0; j < num_tendons; ++j) perm[j] = j;
  std::shuffle(perm.begin(), perm.end(), rng);
  net.Gamma = Eigen::MatrixXd::Zero(motors, num_tendons);
  for (int i = 0; i < motors; ++i) net.Gamma(i, perm[i]) = 1.0;
  if (motors > 0 && motors < num_tendons && coin(rng)) net.Gamma(motors - 1, perm[motors]) = 1.0;
  return net;
}

}  // namespace biomorph::testing
