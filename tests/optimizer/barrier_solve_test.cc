// Newton's method on the barrier cost: convergence from infeasible starts to strictly feasible
// points, agreement with an independent slow minimiser, warm starts, infeasible problems, bad input,
// the line search (sufficient decrease, its failure) and numerical failures.
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include "controller/optimizer/barrier_optimizer.h"
#include "tests/optimizer/optimizer_test_util.h"

namespace biomorph {
namespace {

using testing::Instance;
using testing::MakeFeasibleInstance;
using testing::ReferenceConstraints;
using testing::ReferenceGradient;
using testing::ReferenceMargin;
using testing::ReferenceMinimise;

struct Size {
  int nc, nr, e;
};
constexpr Size kSizes[] = {{3, 4, 5}, {2, 0, 4}, {0, 5, 3}, {4, 6, 8}, {1, 2, 2}};

Eigen::VectorXd FarStart(const Instance& inst, unsigned seed, double spread) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::VectorXd y = inst.y_feasible;
  for (int i = 0; i < y.size(); ++i) y(i) += spread * normal(rng);
  return y;
}

TEST(BarrierSolve, ConvergesFromInfeasibleStartToStrictlyFeasiblePoint) {
  int instances = 0;
  for (const Size& size : kSizes) {
    for (unsigned seed = 1; seed <= 10; ++seed) {
      Instance inst = MakeFeasibleInstance(size.nc, size.nr, size.e, 1000 * size.e + seed);
      const BarrierProblem& P = inst.problem;
      // Precondition: the construction point is feasible by more than the bound that guarantees
      // a strictly feasible minimiser.
      ASSERT_GT(ReferenceMargin(P, inst.y_feasible), testing::StrictFeasibilityBound(P));
      const Eigen::VectorXd start = FarStart(inst, seed, 10.0);
      if (!(ReferenceMargin(P, start) < 0.0)) continue;  // want an infeasible start
      ++instances;
      BarrierOptimizer optimizer(P);
      const BarrierResult& r = optimizer.Solve(P, start);
      SCOPED_TRACE("nc " + std::to_string(size.nc) + " nr " + std::to_string(size.nr) + " e " +
                   std::to_string(size.e) + " seed " + std::to_string(seed));
      EXPECT_EQ(r.status, BarrierStatus::kConverged) << ToString(r.status);
      EXPECT_TRUE(r.converged);
      EXPECT_TRUE(r.y.allFinite());
      EXPECT_GT(r.smallest_margin, 0.0);
      EXPECT_NEAR(r.smallest_margin, ReferenceMargin(P, r.y), 1e-12);
      // The named worst constraint attains the margin.
      bool found = false;
      for (const auto& c : ReferenceConstraints(P, r.y)) {
        if (c.kind == r.worst.kind && c.index == r.worst.index) {
          found = true;
          EXPECT_NEAR(-c.s, r.smallest_margin, 1e-12);
        }
      }
      EXPECT_TRUE(found);
      // First-order optimality of the independent reference cost at the result.
      const double g = ReferenceGradient(P, r.y).cwiseAbs().maxCoeff();
      const double g_start = ReferenceGradient(P, start).cwiseAbs().maxCoeff();
      EXPECT_LT(g, 1e-10 * g_start);
      EXPECT_LT(r.iterations, optimizer.options().max_iterations);
    }
  }
  EXPECT_GT(instances, 40);
}

TEST(BarrierSolve, AgreesWithIndependentSlowMinimiser) {
  for (const Size& size : {Size{3, 4, 5}, Size{2, 2, 4}, Size{0, 5, 3}, Size{4, 6, 8}}) {
    for (unsigned seed = 1; seed <= 4; ++seed) {
      Instance inst = MakeFeasibleInstance(size.nc, size.nr, size.e, 77 * size.e + seed);
      BarrierOptimizer optimizer(inst.problem);
      const BarrierResult& r = optimizer.Solve(inst.problem, FarStart(inst, seed, 10.0));
      ASSERT_TRUE(r.converged);
      // The reference starts from the construction point (feasible) and uses neither the
      // implementation's derivatives nor Newton steps.
      const Eigen::VectorXd y_ref = ReferenceMinimise(inst.problem, inst.y_feasible);
      EXPECT_LT((r.y - y_ref).cwiseAbs().maxCoeff(), 1e-6)
          << "e " << size.e << " seed " << seed << "\n newton " << r.y.transpose() << "\n reference "
          << y_ref.transpose();
    }
  }
}

TEST(BarrierSolve, WarmStartFromSolutionConvergesAtOnce) {
  for (const Size& size : kSizes) {
    for (unsigned seed = 1; seed <= 5; ++seed) {
      Instance inst = MakeFeasibleInstance(size.nc, size.nr, size.e, 31 * seed + size.e);
      BarrierOptimizer optimizer(inst.problem);
      optimizer.Solve(inst.problem, FarStart(inst, seed, 5.0));
      ASSERT_TRUE(optimizer.result().converged);
      const Eigen::VectorXd y_cold = optimizer.result().y;
      // Pass the optimizer's own result as the start: aliasing is allowed.
      const BarrierResult& warm = optimizer.Solve(inst.problem, optimizer.result().y);
      EXPECT_TRUE(warm.converged);
      EXPECT_LE(warm.iterations, 2);
      EXPECT_LT((warm.y - y_cold).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + y_cold.cwiseAbs().maxCoeff()));
    }
  }
}

TEST(BarrierSolve, WarmStartAfterPerturbationMatchesColdSolve) {
  Instance inst = MakeFeasibleInstance(4, 6, 8, 4242);
  BarrierProblem& P = inst.problem;
  BarrierOptimizer optimizer(P);
  BarrierOptimizer cold(P);
  optimizer.Solve(P, inst.y_feasible);
  std::mt19937 rng(5);
  std::normal_distribution<double> normal(0.0, 0.05);
  for (int step = 0; step < 20; ++step) {
    Eigen::VectorXd p0 = P.p0(), t0 = P.t0();
    for (int i = 0; i < p0.size(); ++i) p0(i) += normal(rng);
    for (int i = 0; i < t0.size(); ++i) t0(i) += normal(rng);
    P.SetContactForces(p0, Eigen::MatrixXd(P.Ep()));
    P.SetTendonTensions(t0, Eigen::MatrixXd(P.Et()));
    const BarrierResult& warm = optimizer.Solve(P, optimizer.result().y);
    const BarrierResult& reference = cold.Solve(P, Eigen::VectorXd::Zero(P.num_internal()));
    ASSERT_TRUE(warm.converged);
    ASSERT_TRUE(reference.converged);
    EXPECT_LT(warm.iterations, reference.iterations);
    EXPECT_LT((warm.y - reference.y).cwiseAbs().maxCoeff(), 1e-8);
  }
}

// Newton's method is affine invariant and the stopping test is relative: scaling every force,
// bound and kappa by L scales the minimiser by L.
TEST(BarrierSolve, ScalesWithTheForceUnit) {
  Instance inst = MakeFeasibleInstance(3, 4, 5, 99);
  const double L = 250.0;
  BarrierProblem scaled = inst.problem;
  scaled.set_kappa(L * inst.problem.kappa());
  scaled.SetContactForces(L * inst.problem.p0(), inst.problem.Ep());
  scaled.SetContactMoments(L * inst.problem.m0(), inst.problem.Em());
  scaled.SetTendonTensions(L * inst.problem.t0(), inst.problem.Et());
  for (int j = 0; j < 3; ++j) {
    ContactLimits limits = inst.problem.contact_limits(j);
    limits.f_min *= L;
    limits.f_max *= L;
    scaled.SetContactLimits(j, limits);
  }
  for (int h = 0; h < 4; ++h) {
    TendonLimits limits = inst.problem.tendon_limits(h);
    limits.t_min *= L;
    limits.t_max *= L;
    scaled.SetTendonLimits(h, limits);
  }
  BarrierOptimizer optimizer(inst.problem);
  const Eigen::VectorXd start = FarStart(inst, 3, 10.0);
  const BarrierResult base = optimizer.Solve(inst.problem, start);
  const BarrierResult& big = optimizer.Solve(scaled, L * start);
  ASSERT_TRUE(base.converged);
  ASSERT_TRUE(big.converged);
  EXPECT_LT((big.y / L - base.y).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(big.smallest_margin / L, base.smallest_margin, 1e-9);
  EXPECT_NEAR(big.cost * L * L, base.cost, 1e-9 * base.cost);
}

// A tendon whose tension no internal force can change, below its minimum: the best-effort
// minimiser is finite, every other constraint is satisfied, and the margin names that tendon with
// the closed-form value t0 - t_min.
TEST(BarrierSolve, InfeasibleTendonIsNamed) {
  Instance inst = MakeFeasibleInstance(3, 4, 5, 8);
  BarrierProblem& P = inst.problem;
  Eigen::VectorXd t0 = P.t0();
  Eigen::MatrixXd Et = P.Et();
  const int h = 2;
  Et.row(h).setZero();
  t0(h) = P.tendon_limits(h).t_min - 1.5;
  P.SetTendonTensions(t0, Et);
  BarrierOptimizer optimizer(P);
  const BarrierResult& r = optimizer.Solve(P, Eigen::VectorXd::Zero(5));
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.status, BarrierStatus::kConvergedInfeasible) << ToString(r.status);
  EXPECT_TRUE(r.y.allFinite());
  EXPECT_TRUE(std::isfinite(r.cost));
  EXPECT_EQ(r.worst.kind, BarrierConstraintKind::kTendonMin);
  EXPECT_EQ(r.worst.index, h);
  EXPECT_NEAR(r.smallest_margin, -1.5, 1e-12);
  for (const auto& c : ReferenceConstraints(P, r.y)) {
    if (!(c.kind == BarrierConstraintKind::kTendonMin && c.index == h)) {
      EXPECT_LT(c.s, 0.0);
    }
  }
}

// A contact whose normal force is fixed below f_min (tangential force free): the margin names its
// sigma_2 with the value p_n - f_min.
TEST(BarrierSolve, InfeasibleContactNormalIsNamed) {
  Instance inst = MakeFeasibleInstance(3, 4, 5, 9);
  BarrierProblem& P = inst.problem;
  const int j = 1;
  ContactLimits limits = P.contact_limits(j);
  limits.f_min = 4.0;
  limits.mu = 1.0;
  limits.beta = 0.0;
  limits.f_max = 20.0;
  P.SetContactLimits(j, limits);
  Eigen::VectorXd p0 = P.p0();
  Eigen::MatrixXd Ep = P.Ep();
  Ep.row(3 * j + 2).setZero();
  p0(3 * j + 2) = 3.0;  // p_n = 3 < f_min = 4 whatever y is
  // Zero tangential force at y_feasible, so that the rest stays feasible there.
  p0.segment<2>(3 * j) = -Ep.middleRows<2>(3 * j) * inst.y_feasible;
  P.SetContactForces(p0, Ep);
  BarrierOptimizer optimizer(P);
  const BarrierResult& r = optimizer.Solve(P, FarStart(inst, 4, 10.0));
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.status, BarrierStatus::kConvergedInfeasible) << ToString(r.status);
  EXPECT_TRUE(r.y.allFinite());
  EXPECT_EQ(r.worst.kind, BarrierConstraintKind::kContactMinNormal);
  EXPECT_EQ(r.worst.index, j);
  EXPECT_NEAR(r.smallest_margin, -1.0, 1e-12);
  for (const auto& c : ReferenceConstraints(P, r.y)) {
    if (!(c.kind == BarrierConstraintKind::kContactMinNormal && c.index == j)) {
      EXPECT_LT(c.s, 0.0);
    }
  }
}

TEST(BarrierSolve, NonFiniteInputIsReportedNotPropagated) {
  Instance inst = MakeFeasibleInstance(3, 4, 5, 10);
  BarrierOptimizer optimizer(inst.problem);
  const Eigen::VectorXd start = inst.y_feasible;
  {
    BarrierProblem P = inst.problem;
    Eigen::MatrixXd Ep = P.Ep();
    Ep(4, 2) = std::numeric_limits<double>::quiet_NaN();
    P.SetContactForces(Eigen::VectorXd(P.p0()), Ep);
    const BarrierResult& r = optimizer.Solve(P, start);
    EXPECT_EQ(r.status, BarrierStatus::kInvalidInput);
    EXPECT_FALSE(r.converged);
    EXPECT_STREQ(r.invalid_field, "contact force matrix Ep");
    EXPECT_EQ(r.invalid_index, 2 * 9 + 4);  // column-major flat index of (4, 2) in a 9-row matrix
    EXPECT_TRUE(r.y.allFinite());
    EXPECT_EQ(r.y, start);
    EXPECT_LT(r.smallest_margin, 0.0);
    EXPECT_FALSE(std::isnan(r.cost));
  }
  {
    BarrierProblem P = inst.problem;
    Eigen::VectorXd t0 = P.t0();
    t0(3) = std::numeric_limits<double>::infinity();
    P.SetTendonTensions(t0, Eigen::MatrixXd(P.Et()));
    const BarrierResult& r = optimizer.Solve(P, start);
    EXPECT_EQ(r.status, BarrierStatus::kInvalidInput);
    EXPECT_STREQ(r.invalid_field, "tendon tension offset t0");
    EXPECT_EQ(r.invalid_index, 3);
    EXPECT_TRUE(r.y.allFinite());
  }
  {
    Eigen::VectorXd bad = start;
    bad(1) = std::numeric_limits<double>::quiet_NaN();
    const BarrierResult& r = optimizer.Solve(inst.problem, bad);
    EXPECT_EQ(r.status, BarrierStatus::kInvalidInput);
    EXPECT_STREQ(r.invalid_field, "start y_start");
    EXPECT_EQ(r.invalid_index, 1);
    EXPECT_TRUE(r.y.allFinite());
  }
  // Still usable afterwards.
  EXPECT_EQ(optimizer.Solve(inst.problem, start).status, BarrierStatus::kConverged);
}

TEST(BarrierSolve, InvalidConfigurationThrowsWithMessage) {
  BarrierProblem P(2, 1, 3);
  auto message_of = [](auto&& action) {
    try {
      action();
    } catch (const std::invalid_argument& error) {
      return std::string(error.what());
    }
    return std::string();
  };
  ContactLimits bad_mu;
  bad_mu.mu = -0.5;
  EXPECT_NE(message_of([&] { P.SetContactLimits(1, bad_mu); }).find("contact 1: mu = -0.5"), std::string::npos);
  ContactLimits bad_beta;
  bad_beta.beta = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(message_of([&] { P.SetContactLimits(0, bad_beta); }).find("beta"), std::string::npos);
  TendonLimits bad_weight;
  bad_weight.weight_min = -1.0;
  EXPECT_NE(message_of([&] { P.SetTendonLimits(0, bad_weight); }).find("tendon 0: weight_min"), std::string::npos);
  EXPECT_NE(message_of([&] { P.set_kappa(0.0); }).find("kappa"), std::string::npos);
  EXPECT_NE(message_of([&] { P.SetContactForces(Eigen::VectorXd::Zero(5), Eigen::MatrixXd::Zero(6, 3)); })
                .find("p0 is 5 x 1, expected 6 x 1"),
            std::string::npos);
  EXPECT_THROW(P.SetTendon(1, 0.0, Eigen::RowVector3d::Zero()), std::invalid_argument);
  BarrierOptimizer optimizer(P);
  EXPECT_THROW(optimizer.Solve(P, Eigen::VectorXd::Zero(4)), std::invalid_argument);
  BarrierOptions options;
  options.armijo = 0.7;
  EXPECT_THROW(optimizer.set_options(options), std::invalid_argument);
}

TEST(BarrierSolve, DegenerateProblems) {
  // No internal forces: nothing to choose; the margin is that of the particular solution.
  BarrierProblem none(1, 1, 0);
  ContactLimits limits;
  limits.f_max = 10.0;
  none.SetContactLimits(0, limits);
  none.SetContactForces(Eigen::Vector3d(0.0, 0.0, 2.0), Eigen::MatrixXd::Zero(3, 0));
  none.SetTendonTensions(Eigen::VectorXd::Constant(1, 1.0), Eigen::MatrixXd::Zero(1, 0));
  BarrierOptimizer optimizer;
  const BarrierResult& r = optimizer.Solve(none, Eigen::VectorXd::Zero(0));
  EXPECT_EQ(r.status, BarrierStatus::kConverged);
  // Margins: contact 8 (f_max), 2 (f_min), 2 - 2 / sqrt(2) (friction, mu = 1); tendon 1.
  EXPECT_NEAR(r.smallest_margin, 2.0 - std::sqrt(2.0), 1e-15);
  EXPECT_EQ(r.worst.kind, BarrierConstraintKind::kContactFriction);
  EXPECT_EQ(r.worst.index, 0);

  // Every constraint switched off: zero cost, converged at the start, margin +inf.
  BarrierProblem off(1, 1, 2);
  ContactLimits zero_weights;
  zero_weights.weight_max = zero_weights.weight_min = zero_weights.weight_friction = 0.0;
  off.SetContactLimits(0, zero_weights);
  TendonLimits absent;
  absent.t_min = -std::numeric_limits<double>::infinity();
  off.SetTendonLimits(0, absent);
  const BarrierResult& r2 = optimizer.Solve(off, Eigen::Vector2d(1.0, 2.0));
  EXPECT_EQ(r2.status, BarrierStatus::kConverged);
  EXPECT_EQ(r2.cost, 0.0);
  EXPECT_EQ(r2.y, Eigen::Vector2d(1.0, 2.0));
  EXPECT_EQ(r2.smallest_margin, std::numeric_limits<double>::infinity());
  EXPECT_EQ(r2.worst.kind, BarrierConstraintKind::kNone);

  // Only lower bounds: no minimiser (the cost decreases forever); the iteration limit is reported.
  BarrierProblem unbounded(0, 1, 1);
  unbounded.SetTendon(0, 0.0, Eigen::RowVectorXd::Constant(1, 1.0));
  const BarrierResult& r3 = optimizer.Solve(unbounded, Eigen::VectorXd::Zero(1));
  EXPECT_EQ(r3.status, BarrierStatus::kMaxIterations);
  EXPECT_TRUE(r3.y.allFinite());
  EXPECT_GT(r3.smallest_margin, 0.0);
}

// The iterates y_k of a solve (k = 0 the start, then one per Newton step), by stopping the same
// solve after k steps (max_iterations = k; the solve is deterministic; without the max-min margin
// phase, which would replace an infeasible iterate).
std::vector<Eigen::VectorXd> Iterates(const BarrierProblem& P, const Eigen::VectorXd& start, BarrierOptions options) {
  options.margin_phase = false;
  std::vector<Eigen::VectorXd> iterates = {start};
  BarrierOptimizer full(P, options);
  const int steps = full.Solve(P, start).iterations;
  for (int k = 1; k <= steps; ++k) {
    options.max_iterations = k;
    BarrierOptimizer stopped(P, options);
    iterates.push_back(stopped.Solve(P, start).y);
  }
  return iterates;
}

// Armijo's condition (eq. 3.36 with a step length): every accepted step lowers the cost (the
// independent reference cost), from far infeasible starts, with a demanding constant.
TEST(BarrierLineSearch, EveryStepLowersTheCost) {
  BarrierOptions options;
  options.armijo = 0.4;
  int steps = 0;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    Instance inst = MakeFeasibleInstance(3, 4, 5, 7000 + seed);
    const std::vector<Eigen::VectorXd> y = Iterates(inst.problem, FarStart(inst, seed, 10.0), options);
    for (size_t k = 1; k + 1 < y.size(); ++k) {  // the last step is the closing full Newton step
      ++steps;
      EXPECT_LT(testing::ReferenceCost(inst.problem, y[k]), testing::ReferenceCost(inst.problem, y[k - 1]))
          << "seed " << seed << " step " << k;
    }
  }
  // Measured: 201 steps.
  EXPECT_GT(steps, 100);
}

// With no backtracking allowed the full Newton step must already decrease the cost sufficiently;
// from far starts it often does not, and the solve stops there with kLineSearchFailed: at a
// finite y that the accepted steps lowered, from which the full Newton step (computed here from the
// optimizer's Hessian) indeed fails Armijo's condition by the reference cost. The same start
// converges with backtracking. (The barrier's own line search: without the max-min margin phase.)
TEST(BarrierLineSearch, AFullNewtonStepWithoutSufficientDecreaseIsALineSearchFailure) {
  BarrierOptions no_backtracking;
  no_backtracking.max_backtracks = 0;
  no_backtracking.margin_phase = false;
  int failures = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    Instance inst = MakeFeasibleInstance(3, 4, 8, 8000 + seed);
    const BarrierProblem& P = inst.problem;
    const Eigen::VectorXd start = FarStart(inst, seed, 10.0);
    BarrierOptimizer optimizer(P, no_backtracking);
    const BarrierResult& r = optimizer.Solve(P, start);
    if (r.status != BarrierStatus::kLineSearchFailed) {
      EXPECT_TRUE(r.status == BarrierStatus::kConverged || r.status == BarrierStatus::kConvergedInfeasible)
          << "seed " << seed << ": " << ToString(r.status);
      continue;
    }
    ++failures;
    SCOPED_TRACE("seed " + std::to_string(seed));
    EXPECT_FALSE(r.converged);
    ASSERT_TRUE(r.y.allFinite());
    EXPECT_LE(testing::ReferenceCost(P, r.y), testing::ReferenceCost(P, start));
    EXPECT_NEAR(r.cost, testing::ReferenceCost(P, r.y), 1e-12 * r.cost);
    double cost = 0.0;
    Eigen::VectorXd grad;
    Eigen::MatrixXd hess;
    optimizer.Evaluate(P, r.y, &cost, &grad, &hess);
    const Eigen::VectorXd step = -hess.ldlt().solve(grad);
    const double lambda2 = -grad.dot(step);
    ASSERT_GT(lambda2, 0.0);
    EXPECT_GT(testing::ReferenceCost(P, r.y + step), cost - no_backtracking.armijo * lambda2);
    BarrierOptimizer backtracking(P);
    EXPECT_EQ(backtracking.Solve(P, start).status, BarrierStatus::kConverged);
  }
  // Measured: 13 of the 20 starts.
  std::printf("line-search failures: %d of 20 starts\n", failures);
  EXPECT_GE(failures, 7);
}

// A cost or gradient that overflows (finite data and start) is a numerical failure: reported, the
// start kept, never a non-finite y.
TEST(BarrierSolve, OverflowIsANumericalFailure) {
  // The cost overflows at the start: y = 1e200 puts the tension at 1e200 N, V ~ a s^2 = inf.
  BarrierProblem huge_start(0, 1, 1);
  TendonLimits limits;
  limits.t_min = 1.0;
  limits.t_max = 2.0;
  huge_start.SetTendonLimits(0, limits);
  huge_start.SetTendon(0, 1.5, Eigen::RowVectorXd::Constant(1, 1.0));
  // The cost is finite (t = 5 N: V(3) = 28.5 with kappa = 1) but its gradient V'(3) Et = 13e308
  // overflows.
  BarrierProblem huge_gradient(0, 1, 1);
  huge_gradient.set_kappa(1.0);
  huge_gradient.SetTendonLimits(0, limits);
  huge_gradient.SetTendon(0, 5.0, Eigen::RowVectorXd::Constant(1, 1e308));
  struct Case {
    const char* sentence;
    const BarrierProblem* problem;
    Eigen::VectorXd start;
    bool finite_cost;
  };
  const Case cases[] = {{"TheCostOverflowsAtTheStart", &huge_start, Eigen::VectorXd::Constant(1, 1e200), false},
                        {"TheGradientOverflowsWhereTheCostIsFinite", &huge_gradient, Eigen::VectorXd::Zero(1), true}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.sentence);
    BarrierOptimizer optimizer(*c.problem);
    const BarrierResult& r = optimizer.Solve(*c.problem, c.start);
    EXPECT_EQ(r.status, BarrierStatus::kNumericalFailure) << ToString(r.status);
    EXPECT_FALSE(r.converged);
    EXPECT_EQ(r.iterations, 0);
    EXPECT_EQ(r.y, c.start);
    EXPECT_EQ(std::isfinite(r.cost), c.finite_cost) << r.cost;
    EXPECT_STREQ(ToString(r.status), "numerical failure");
  }
}

}  // namespace
}  // namespace biomorph
