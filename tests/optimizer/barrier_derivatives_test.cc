// Cost, gradient and Hessian of the total barrier cost (eqs. 3.30-3.34, corrected) against an
// independent implementation of the cost, finite differences and dual numbers, at points where
// the constraints sit on both branches of V (inside and beyond -kappa, including violated ones).
#include <cmath>
#include <random>
#include <string>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "controller/optimizer/barrier_optimizer.h"
#include "tests/optimizer/optimizer_test_util.h"

namespace biomorph {
namespace {

using testing::Instance;
using testing::MakeFeasibleInstance;
using testing::ReferenceConstraints;
using testing::ReferenceCost;
using testing::ReferenceGradient;

struct Check {
  double gradient_error = 0.0;  // max |g - g_fd| / max|g|
  double hessian_error = 0.0;   // max |H - H_fd| / max|H|
  double dual_error = 0.0;      // max |g - g_dual| / max|g|
  double cost_error = 0.0;      // |V - V_ref| / V_ref
  double min_eigen_ratio = 0.0; // lambda_min(H) / lambda_max(H)
};

Check CheckAt(BarrierOptimizer& optimizer, const BarrierProblem& problem, const Eigen::VectorXd& y) {
  const int e = problem.num_internal();
  double cost = 0.0;
  Eigen::VectorXd grad;
  Eigen::MatrixXd hess;
  optimizer.Evaluate(problem, y, &cost, &grad, &hess);
  Check c;
  const double reference = ReferenceCost(problem, y);
  c.cost_error = std::abs(cost - reference) / reference;
  Eigen::VectorXd grad_fd(e);
  Eigen::MatrixXd hess_fd(e, e);
  for (int i = 0; i < e; ++i) {
    const double h = 1e-6 * (1.0 + std::abs(y(i)));
    Eigen::VectorXd plus = y, minus = y;
    plus(i) += h;
    minus(i) -= h;
    double cost_plus, cost_minus;
    Eigen::VectorXd grad_plus, grad_minus;
    optimizer.Evaluate(problem, plus, &cost_plus, &grad_plus, nullptr);
    optimizer.Evaluate(problem, minus, &cost_minus, &grad_minus, nullptr);
    grad_fd(i) = (cost_plus - cost_minus) / (2.0 * h);
    hess_fd.col(i) = (grad_plus - grad_minus) / (2.0 * h);
  }
  const double g_scale = grad.cwiseAbs().maxCoeff();
  const double h_scale = hess.cwiseAbs().maxCoeff();
  c.gradient_error = (grad - grad_fd).cwiseAbs().maxCoeff() / g_scale;
  c.hessian_error = (hess - hess_fd).cwiseAbs().maxCoeff() / h_scale;
  c.dual_error = (grad - ReferenceGradient(problem, y)).cwiseAbs().maxCoeff() / g_scale;
  EXPECT_EQ((hess - hess.transpose()).cwiseAbs().maxCoeff(), 0.0);
  const Eigen::VectorXd eigen = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(hess).eigenvalues();
  c.min_eigen_ratio = eigen.minCoeff() / eigen.maxCoeff();
  return c;
}

TEST(BarrierDerivatives, MatchFiniteDifferencesOnBothBranches) {
  int inside = 0, beyond = 0, violated = 0, points = 0;
  for (unsigned seed = 1; seed <= 12; ++seed) {
    // kappa = 1 N against margins of a few newtons: near y_feasible the constraints fall on both
    // sides of -kappa; further out some are violated.
    Instance inst = MakeFeasibleInstance(3, 4, 5, seed, /*kappa=*/1.0);
    BarrierOptimizer optimizer(inst.problem);
    std::mt19937 rng(100 + seed);
    std::normal_distribution<double> normal(0.0, 1.0);
    for (double spread : {0.0, 0.3, 1.0, 3.0}) {
      Eigen::VectorXd y = inst.y_feasible;
      for (int i = 0; i < y.size(); ++i) y(i) += spread * normal(rng);
      bool near_switch = false;
      for (const auto& c : ReferenceConstraints(inst.problem, y)) {
        if (std::abs(c.s + 1.0) < 1e-2) near_switch = true;  // FD would straddle -kappa
      }
      if (near_switch) continue;
      for (const auto& c : ReferenceConstraints(inst.problem, y)) {
        if (c.s < -1.0) ++inside;
        if (c.s >= -1.0) ++beyond;
        if (c.s > 0.0) ++violated;
      }
      ++points;
      const Check c = CheckAt(optimizer, inst.problem, y);
      EXPECT_LT(c.cost_error, 1e-12) << "seed " << seed << " spread " << spread;
      EXPECT_LT(c.gradient_error, 1e-6) << "seed " << seed << " spread " << spread;
      EXPECT_LT(c.hessian_error, 1e-6) << "seed " << seed << " spread " << spread;
      EXPECT_LT(c.dual_error, 1e-11) << "seed " << seed << " spread " << spread;
      EXPECT_GT(c.min_eigen_ratio, -1e-12) << "Hessian not positive semidefinite";
    }
  }
  EXPECT_GT(points, 30);
  EXPECT_GT(inside, 50);
  EXPECT_GT(beyond, 50);
  EXPECT_GT(violated, 10);
}

// The Hessian's triangle update and the gradient run two rows and two columns at a time, with
// separate paths for an odd last row or column and for tendon counts that are not a multiple of
// four: even and odd e, the hand's size (12 contacts, 24 tendons, e = 18) and e = 1.
TEST(BarrierDerivatives, MatchFiniteDifferencesAcrossSizes) {
  struct Size {
    int nc, nr, e;
  };
  int points = 0;
  for (const Size& size : {Size{4, 7, 8}, Size{5, 9, 7}, Size{12, 24, 18}, Size{2, 3, 1}, Size{0, 6, 4}}) {
    for (unsigned seed = 1; seed <= 3; ++seed) {
      Instance inst = MakeFeasibleInstance(size.nc, size.nr, size.e, 50 * size.e + seed, /*kappa=*/1.0);
      BarrierOptimizer optimizer(inst.problem);
      std::mt19937 rng(200 + seed);
      std::normal_distribution<double> normal(0.0, 1.0);
      Eigen::VectorXd y = inst.y_feasible;
      for (int i = 0; i < y.size(); ++i) y(i) += 0.3 * normal(rng);
      bool near_switch = false;
      for (const auto& c : ReferenceConstraints(inst.problem, y)) {
        if (std::abs(c.s + 1.0) < 1e-2) near_switch = true;  // FD would straddle -kappa
      }
      if (near_switch) continue;
      ++points;
      const Check c = CheckAt(optimizer, inst.problem, y);
      SCOPED_TRACE("nc " + std::to_string(size.nc) + " nr " + std::to_string(size.nr) + " e " +
                   std::to_string(size.e) + " seed " + std::to_string(seed));
      EXPECT_LT(c.cost_error, 1e-12);
      EXPECT_LT(c.gradient_error, 1e-6);
      EXPECT_LT(c.hessian_error, 1e-6);
      EXPECT_LT(c.dual_error, 1e-11);
      EXPECT_GT(c.min_eigen_ratio, -1e-12);
    }
  }
  EXPECT_GE(points, 12);
}

// Where |p| = 0 and m = 0 the smoothed norms are still differentiable: derivatives stay finite
// and match finite differences (smoothing eps = 0.1 N here so that FD resolves it).
TEST(BarrierDerivatives, SmoothedNormsAtZero) {
  BarrierProblem problem(1, 0, 3);
  problem.set_kappa(1.0);
  problem.set_smoothing_ratio(0.1);
  ContactLimits limits;
  limits.f_min = -2.0;
  limits.f_max = 5.0;
  limits.beta = 3.0;
  limits.mu = 0.7;
  problem.SetContactLimits(0, limits);
  Eigen::Matrix3d Ep;
  Ep << 1.0, 0.2, -0.3, 0.1, 0.9, 0.4, -0.2, 0.3, 1.1;
  Eigen::RowVector3d Em(0.05, -0.02, 0.03);
  const Eigen::Vector3d y_zero(0.4, -0.7, 1.3);
  problem.SetContact(0, -Ep * y_zero, Ep, -Em.dot(y_zero), Em);
  BarrierOptimizer optimizer(problem);
  for (const Eigen::Vector3d& offset : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.01, -0.02, 0.005)}) {
    const Eigen::VectorXd y = y_zero + offset;
    const Check c = CheckAt(optimizer, problem, y);
    EXPECT_LT(c.cost_error, 1e-12);
    EXPECT_LT(c.gradient_error, 1e-6);
    EXPECT_LT(c.hessian_error, 1e-6);
    EXPECT_LT(c.dual_error, 1e-11);
    EXPECT_GT(c.min_eigen_ratio, -1e-12);
  }
}

}  // namespace
}  // namespace biomorph
