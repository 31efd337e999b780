// Computed-torque law (eq. 3.17): closed form, and the closed loop on the nonlinear virtual-chain
// plant follows the linear error dynamics e'' + Kv e' + Kp e = 0.
#include "controller/dynamics/computed_torque.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "controller/dynamics/chain_dynamics.h"
#include "tests/dynamics/dynamics_test_util.h"

namespace biomorph {
namespace {

TEST(ComputedTorqueTest, ClosedForm) {
  std::mt19937 rng(1);
  std::normal_distribution<double> normal;
  const int n = 12;
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < n * n; ++i) A.data()[i] = normal(rng);
  const Eigen::MatrixXd M = A * A.transpose() + Eigen::MatrixXd::Identity(n, n);
  auto random = [&]() {
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v[i] = normal(rng);
    return v;
  };
  const Eigen::VectorXd bias = random(), acc = random(), e = random(), ed = random();
  const Eigen::VectorXd kp = random().cwiseAbs() * 100, kv = random().cwiseAbs() * 20;
  Eigen::VectorXd FB(n);
  ComputedTorque(M, bias, acc, e, ed, kp, kv, FB);
  const Eigen::VectorXd a = acc - kv.cwiseProduct(ed) - kp.cwiseProduct(e);
  EXPECT_LT((FB - (M * a + bias)).norm(), 1e-12 * FB.norm());
  // Zero error: FB = M theta_r'' + bias (pure feed-forward).
  ComputedTorque(M, bias, acc, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n), kp, kv, FB);
  EXPECT_LT((FB - (M * acc + bias)).norm(), 1e-12 * FB.norm());
}

TEST(ComputedTorqueTest, BadInputsThrowNamingTheArgument) {
  const Eigen::MatrixXd M = Eigen::MatrixXd::Identity(3, 3);
  const Eigen::VectorXd v = Eigen::VectorXd::Ones(3);
  Eigen::VectorXd FB(3);
  EXPECT_THROW(ComputedTorque(M, Eigen::VectorXd::Ones(2), v, v, v, v, v, FB), std::invalid_argument);
  EXPECT_THROW(ComputedTorque(Eigen::MatrixXd::Ones(3, 2), v, v, v, v, v, v, FB), std::invalid_argument);
  Eigen::VectorXd bad = v;
  bad[1] = NAN;
  try {
    ComputedTorque(M, v, v, bad, v, v, v, FB);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("e[1]"), std::string::npos) << error.what();
  }
  Eigen::VectorXd small(2);
  EXPECT_THROW(ComputedTorque(M, v, v, v, v, v, v, small), std::invalid_argument);
}

// The plant: one free body as the virtual chain, M theta'' + C theta' + N = FB. The reference
// theta_r(t) = theta_0 + a sin(w t) (analytic derivatives). Critically damped gains per coordinate:
// e(t) = (e0 + (e0' + l e0) t) exp(-l t), l = sqrt(kp), kv = 2 l.
TEST(ComputedTorqueTest, ClosedLoopFollowsLinearErrorDynamics) {
  std::mt19937 rng(2);
  const VirtualChainDynamics plant(VirtualChain(testing::RandomPose(rng)), testing::RandomInertia(rng),
                                   Vec3(0, 0, -9.81));
  Vec6 theta0, amplitude;
  theta0 << 0.1, 0.2, -0.1, 0.3, -0.2, 0.5;
  amplitude << 0.05, -0.03, 0.04, 0.2, 0.1, -0.3;
  const double w = 2.0;
  auto reference = [&](double t, Vec6* r, Vec6* rd, Vec6* rdd) {
    *r = theta0 + amplitude * std::sin(w * t);
    *rd = amplitude * w * std::cos(w * t);
    *rdd = -amplitude * w * w * std::sin(w * t);
  };
  Vec6 lambda;
  lambda << 3.0, 4.0, 5.0, 6.0, 7.0, 8.0;
  const Eigen::VectorXd kp = lambda.cwiseProduct(lambda), kv = 2 * lambda;
  Vec6 e0, ed0;
  e0 << 0.02, -0.01, 0.03, 0.1, -0.05, 0.08;
  ed0 << 0.1, 0.0, -0.1, 0.2, 0.3, -0.2;
  auto rate = [&](double t, const Eigen::Matrix<double, 12, 1>& s) {
    const Vec6 q = s.head<6>(), qd = s.tail<6>();
    Vec6 r, rd, rdd;
    reference(t, &r, &rd, &rdd);
    VirtualChainDynamics::Terms terms;
    plant.Evaluate(q, qd, &terms);
    Eigen::VectorXd FB(6);
    ComputedTorque(terms.M, terms.C * qd + terms.N, rdd, q - r, qd - rd, kp, kv, FB);
    Eigen::Matrix<double, 12, 1> d;
    d << qd, terms.M.ldlt().solve(FB - terms.C * qd - terms.N);
    return d;
  };
  Vec6 r, rd, rdd;
  reference(0.0, &r, &rd, &rdd);
  Eigen::Matrix<double, 12, 1> x;
  x << r + e0, rd + ed0;
  const double dt = 1e-3;
  double t = 0.0;
  for (int step = 0; step < 1000; ++step) {
    const auto k1 = rate(t, x), k2 = rate(t + dt / 2, x + dt / 2 * k1),
               k3 = rate(t + dt / 2, x + dt / 2 * k2), k4 = rate(t + dt, x + dt * k3);
    x += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    t += dt;
  }
  reference(t, &r, &rd, &rdd);
  for (int i = 0; i < 6; ++i) {
    const double l = lambda[i];
    const double expected = (e0[i] + (ed0[i] + l * e0[i]) * t) * std::exp(-l * t);
    EXPECT_NEAR(x[i] - r[i], expected, 1e-9) << "coordinate " << i;
  }
}

}  // namespace
}  // namespace biomorph
