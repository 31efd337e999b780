// The max-min margin phase on random problems: when the barrier minimiser violates a bound but a
// strictly feasible y exists, Solve returns a y satisfying every bound; when none exists it says
// so, with the max-min margin (checked against an independent log-sum-exp computation and, for a
// tendon fixed outside its bounds, against the closed form).
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "controller/optimizer/barrier_optimizer.h"
#include "tests/optimizer/max_min_reference.h"
#include "tests/optimizer/optimizer_test_util.h"

namespace biomorph {
namespace {

using testing::Instance;
using testing::MakeFeasibleInstance;
using testing::ReferenceMargin;
using testing::ReferenceMaxMin;

BarrierOptions WithoutPhase() {
  BarrierOptions options;
  options.margin_phase = false;
  return options;
}


// kappa a few times the max-min margin M (the barrier minimiser is only guaranteed feasible for
// kappa below about M sqrt(6 w_min / W)). Precondition (the phase is needed): without it the
// barrier minimiser violates a bound, although the construction point satisfies every bound. With
// it every bound holds, and the margin is the independent max-min margin.
TEST(MaxMarginPhase, ReturnsForcesWithinEveryBoundWhenTheBarrierMinimiserViolatesOne) {
  int exercised = 0;
  int problems = 0;
  for (const testing::ProblemShape& c : testing::kPhaseShapes) {
    for (unsigned seed = 1; seed <= 3; ++seed) {
      for (double factor : {2.0, 5.0, 20.0}) {
        SCOPED_TRACE(std::string(c.name) + ", seed " + std::to_string(seed) + ", kappa / M = " +
                     std::to_string(factor));
        ++problems;
        Instance inst = MakeFeasibleInstance(c.nc, c.nr, c.e, seed);
        BarrierProblem& P = inst.problem;
        ASSERT_GT(ReferenceMargin(P, inst.y_feasible), 0.0);
        const testing::MaxMin reference = ReferenceMaxMin(P, inst.y_feasible);
        P.set_kappa(factor * reference.margin);
        const Eigen::VectorXd zero = Eigen::VectorXd::Zero(c.e);
        BarrierOptimizer barrier_only(P, WithoutPhase());
        const BarrierResult& plain = barrier_only.Solve(P, zero);
        if (!(plain.smallest_margin < 0.0)) continue;  // the barrier alone succeeds: nothing to test
        EXPECT_EQ(plain.status, BarrierStatus::kConvergedInfeasible);
        EXPECT_FALSE(plain.margin_phase);
        ++exercised;
        BarrierOptimizer optimizer(P);
        const BarrierResult& r = optimizer.Solve(P, zero);
        EXPECT_EQ(r.status, BarrierStatus::kConverged) << ToString(r.status);
        EXPECT_TRUE(r.margin_phase);
        EXPECT_GE(r.smallest_margin, 0.0);
        EXPECT_GE(ReferenceMargin(P, r.y), 0.0);
        const double tolerance = 1e-5 * P.kappa() + reference.tolerance;
        EXPECT_NEAR(r.max_min_margin, reference.margin, tolerance);
        EXPECT_NEAR(r.smallest_margin, reference.margin, tolerance);
      }
    }
  }
  std::printf("barrier minimiser infeasible (phase exercised) in %d of %d problems\n", exercised, problems);
  EXPECT_GE(exercised, 10);  // the cases do exercise the phase
}

// A tendon fixed below its lower bound (its row of Et zero): no y is feasible, and the largest
// smallest margin is the tendon's t0 - t_min (the rest keeps a larger margin at the construction
// point). y stays the barrier minimiser, which violates only that tendon.
TEST(MaxMarginPhase, ATendonFixedOutsideItsBoundsIsInfeasibleByTheClosedFormAmount) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    Instance inst = MakeFeasibleInstance(3, 4, 5, seed);
    BarrierProblem& P = inst.problem;
    Eigen::VectorXd t0 = P.t0();
    Eigen::MatrixXd Et = P.Et();
    const int h = 1;
    Et.row(h).setZero();
    t0(h) = P.tendon_limits(h).t_min - 0.05;  // a small violation: the others keep more margin
    P.SetTendonTensions(t0, Et);
    BarrierOptimizer optimizer(P);
    const BarrierResult& r = optimizer.Solve(P, Eigen::VectorXd::Zero(5));
    EXPECT_EQ(r.status, BarrierStatus::kConvergedInfeasible) << ToString(r.status);
    EXPECT_TRUE(r.margin_phase);
    EXPECT_NEAR(r.max_min_margin, -0.05, 1e-6 * P.kappa());
    EXPECT_EQ(r.worst.kind, BarrierConstraintKind::kTendonMin);
    EXPECT_EQ(r.worst.index, h);
    EXPECT_NEAR(r.smallest_margin, -0.05, 1e-12);
  }
}

// Every force pushed by a common load beyond what the bounds allow: no y is feasible, and the
// max-min margin agrees with the independent computation (which never exceeds it).
TEST(MaxMarginPhase, AnOverloadedProblemReportsTheIndependentMaxMinMargin) {
  for (unsigned seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    Instance inst = MakeFeasibleInstance(4, 6, 6, seed, 0.5);
    BarrierProblem& P = inst.problem;
    // The load: the first tangential component of every contact grows by 40 N (beyond f_max).
    Eigen::VectorXd p0 = P.p0();
    for (int j = 0; j < P.num_contacts(); ++j) p0(3 * j) += 40.0;
    P.SetContactForces(p0, P.Ep());
    const testing::MaxMin reference = ReferenceMaxMin(P, inst.y_feasible);
    ASSERT_LT(reference.margin, -0.01);
    BarrierOptimizer optimizer(P);
    const BarrierResult& r = optimizer.Solve(P, Eigen::VectorXd::Zero(6));
    EXPECT_EQ(r.status, BarrierStatus::kConvergedInfeasible) << ToString(r.status);
    EXPECT_LT(r.smallest_margin, 0.0);
    EXPECT_LE(r.smallest_margin, r.max_min_margin + 1e-12);  // no y beats the max-min margin
    EXPECT_NEAR(r.max_min_margin, reference.margin, 1e-5 * P.kappa() + reference.tolerance);
  }
}

// A phase stopped by its iteration limit on an infeasible problem gives no verdict: the status says
// why it stopped (not "infeasible"), no max-min margin, and y is the barrier minimiser.
TEST(MaxMarginPhase, APhaseStoppedByItsIterationLimitClaimsNoInfeasibility) {
  Instance inst = MakeFeasibleInstance(3, 4, 5, 3);
  BarrierProblem& P = inst.problem;
  Eigen::VectorXd t0 = P.t0();
  Eigen::MatrixXd Et = P.Et();
  Et.row(0).setZero();
  t0(0) = P.tendon_limits(0).t_max + 0.5;  // tendon 0 fixed above its bound
  P.SetTendonTensions(t0, Et);
  BarrierOptions limited;
  limited.max_margin_iterations = 2;
  BarrierOptimizer barrier_only(P, WithoutPhase());
  const Eigen::VectorXd y_barrier = barrier_only.Solve(P, Eigen::VectorXd::Zero(5)).y;
  BarrierOptimizer optimizer(P, limited);
  const BarrierResult& r = optimizer.Solve(P, Eigen::VectorXd::Zero(5));
  EXPECT_TRUE(r.margin_phase);
  EXPECT_EQ(r.margin_phase_iterations, 2);
  EXPECT_EQ(r.status, BarrierStatus::kMaxIterations) << ToString(r.status);
  EXPECT_FALSE(r.converged);
  EXPECT_TRUE(std::isnan(r.max_min_margin));
  EXPECT_EQ((r.y - y_barrier).norm(), 0.0);
  EXPECT_NEAR(r.smallest_margin, -0.5, 1e-12);
}

// The phase is off when asked, and never runs when the barrier minimiser is feasible.
TEST(MaxMarginPhase, RunsOnlyWhenTheBarrierMinimiserViolatesABound) {
  Instance inst = MakeFeasibleInstance(12, 24, 18, 2024);  // the benchmark's problem
  BarrierOptimizer optimizer(inst.problem);
  const BarrierResult& r = optimizer.Solve(inst.problem, Eigen::VectorXd::Zero(18));
  EXPECT_EQ(r.status, BarrierStatus::kConverged);
  EXPECT_FALSE(r.margin_phase);
  EXPECT_EQ(r.margin_phase_iterations, 0);
  EXPECT_TRUE(std::isnan(r.max_min_margin));
}

TEST(MaxMarginPhase, InvalidOptionsAreRejectedWithTheirName) {
  const struct {
    const char* name;
    BarrierOptions options;
    const char* field;
  } cases[] = {
      {"a zero tolerance", [] { BarrierOptions o; o.margin_tolerance = 0.0; return o; }(), "margin_tolerance"},
      {"a NaN tolerance", [] { BarrierOptions o; o.margin_tolerance = NAN; return o; }(), "margin_tolerance"},
      {"negative iterations", [] { BarrierOptions o; o.max_margin_iterations = -1; return o; }(), "max_margin_iterations"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    BarrierOptimizer optimizer;
    try {
      optimizer.set_options(c.options);
      ADD_FAILURE() << "accepted";
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find(c.field), std::string::npos) << error.what();
    }
  }
}

}  // namespace
}  // namespace biomorph
