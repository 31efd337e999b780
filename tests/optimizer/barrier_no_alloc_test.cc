// Solve and Evaluate allocate nothing once the optimizer is sized: Eigen's run-time heap check is
// armed (EIGEN_RUNTIME_NO_MALLOC, assertions on), and every malloc / calloc / realloc of the
// process is counted (tests/malloc_counter.h; operator new allocates through malloc). The count is
// skipped under AddressSanitizer, which owns malloc.
#include <cmath>
#include <cstdlib>

#include <gtest/gtest.h>

#include "controller/optimizer/barrier_optimizer.h"
#include "tests/malloc_counter.h"
#include "tests/optimizer/optimizer_test_util.h"

namespace biomorph {
namespace {

TEST(BarrierNoAlloc, SolveAndEvaluateDoNotAllocate) {
  testing::Instance inst = testing::MakeFeasibleInstance(12, 24, 18, 3);
  BarrierProblem& P = inst.problem;
  BarrierOptimizer optimizer(P);
  const Eigen::VectorXd start = Eigen::VectorXd::Zero(18);
  Eigen::VectorXd grad(18);
  Eigen::MatrixXd hess(18, 18);
  Eigen::VectorXd p0 = P.p0();
  p0.array() += 0.01;
  double cost = 0.0;

#ifndef BIOMORPH_NO_MALLOC_HOOK
  g_allocations = 0;
  g_counting = true;
#endif
  Eigen::internal::set_is_malloc_allowed(false);
  const bool cold_converged = optimizer.Solve(P, start).converged;
  P.SetContactForces(p0, P.Ep());  // the per-step refill
  const BarrierResult& warm = optimizer.Solve(P, optimizer.result().y);
  optimizer.Evaluate(P, warm.y, &cost, &grad, &hess);
  const BarrierMargin margin = optimizer.Margin(P, warm.y);
  Eigen::internal::set_is_malloc_allowed(true);
#ifndef BIOMORPH_NO_MALLOC_HOOK
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
#endif

  EXPECT_TRUE(cold_converged);
  EXPECT_TRUE(warm.converged);
  EXPECT_GT(margin.value, 0.0);
  EXPECT_GT(cost, 0.0);
}

// Solves P from zero, runs `between` (more per-step calls and the refill), then solves P again with
// tendon 0 fixed below its bound (infeasible), all inside one allocation count, and checks that
// the count is zero, that the first solve needed the max-min margin phase and held every bound,
// and that the second one proved infeasibility by the fixed tendon's 1 N.
template <class Between>
void ExpectFeasibleThenInfeasibleWithoutAllocation(BarrierProblem& P, BarrierOptimizer& optimizer,
                                                    Between between) {
  const Eigen::VectorXd start = Eigen::VectorXd::Zero(P.num_internal());
  Eigen::VectorXd t0 = P.t0();
  Eigen::MatrixXd Et = P.Et();
  Et.row(0).setZero();
  t0(0) = P.tendon_limits(0).t_min - 1.0;  // tendon 0 fixed below its bound: infeasible
#ifndef BIOMORPH_NO_MALLOC_HOOK
  g_allocations = 0;
  g_counting = true;
#endif
  Eigen::internal::set_is_malloc_allowed(false);
  const BarrierResult& feasible = optimizer.Solve(P, start);
  const bool feasible_phase = feasible.margin_phase;
  const BarrierStatus feasible_status = feasible.status;
  between(feasible.y);
  P.SetTendonTensions(t0, Et);  // the per-step refill
  const BarrierResult& infeasible = optimizer.Solve(P, optimizer.result().y);
  Eigen::internal::set_is_malloc_allowed(true);
#ifndef BIOMORPH_NO_MALLOC_HOOK
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
#endif
  EXPECT_TRUE(feasible_phase);
  EXPECT_EQ(feasible_status, BarrierStatus::kConverged);
  EXPECT_TRUE(infeasible.margin_phase);
  EXPECT_EQ(infeasible.status, BarrierStatus::kConvergedInfeasible);
  EXPECT_NEAR(infeasible.max_min_margin, -1.0, 1e-4);
}

// The max-min margin phase (the barrier minimiser infeasible at a kappa far above the problem's
// margins) allocates nothing either, on a feasible problem and on an infeasible one.
TEST(BarrierNoAlloc, TheMaxMarginPhaseDoesNotAllocate) {
  testing::Instance inst = testing::MakeFeasibleInstance(12, 24, 18, 3, 20.0);
  BarrierOptimizer optimizer(inst.problem);
  ExpectFeasibleThenInfeasibleWithoutAllocation(inst.problem, optimizer, [](const Eigen::VectorXd&) {});
}

// A banded problem (every contact's and tendon's column range narrower than e): Solve, Evaluate,
// Margin and the max-min margin phase (feasible and infeasible) allocate nothing either.
TEST(BarrierNoAlloc, BandedProblemsDoNotAllocate) {
  testing::Instance inst = testing::MakeBandedInstance(20, 40, 34, 12, 3, 20.0);
  BarrierProblem& P = inst.problem;
  BarrierOptimizer optimizer(P);
  Eigen::VectorXd grad(34);
  Eigen::MatrixXd hess(34, 34);
  double cost = 0.0;
  BarrierMargin margin;
  ExpectFeasibleThenInfeasibleWithoutAllocation(P, optimizer, [&](const Eigen::VectorXd& y) {
    optimizer.Evaluate(P, y, &cost, &grad, &hess);
    margin = optimizer.Margin(P, y);
    P.SetTendonColumns(0, 0, 0);
  });
  EXPECT_FALSE(P.all_columns_full());
  EXPECT_GE(margin.value, 0.0);
  EXPECT_GT(cost, 0.0);
}

// A problem with a metric (BarrierProblem::SetInternalMetric, a non-orthonormal basis): its
// per-step refill, Solve with the whitened Newton systems and the max-min margin phase (feasible
// and infeasible) allocate nothing either.
TEST(BarrierNoAlloc, AProblemWithAMetricDoesNotAllocate) {
  testing::Instance inst = testing::MakeFeasibleInstance(12, 24, 18, 3, 20.0);
  BarrierProblem& P = inst.problem;
  Eigen::MatrixXd T = Eigen::MatrixXd::Identity(18, 18);
  for (int i = 0; i < 18; ++i) {
    T(i, i) = std::pow(10.0, 3.0 * i / 17.0);  // columns scaled 1 .. 1e3, mixed by a band
    if (i > 0) T(i - 1, i) = 0.5 * T(i, i);
  }
  P.SetContactForces(P.p0(), P.Ep() * T);
  P.SetContactMoments(P.m0(), P.Em() * T);
  P.SetTendonTensions(P.t0(), P.Et() * T);
  const Eigen::MatrixXd gram = T.transpose() * T;
  P.SetInternalMetric(gram);
  BarrierOptimizer optimizer(P);
  ExpectFeasibleThenInfeasibleWithoutAllocation(P, optimizer,
                                                [&](const Eigen::VectorXd&) { P.SetInternalMetric(gram); });
  EXPECT_TRUE(P.has_internal_metric());
}

// The counter sees an allocation, also one made through operator new (so a zero above means
// something).
TEST(BarrierNoAlloc, TheCounterSeesAllocations) {
#ifdef BIOMORPH_NO_MALLOC_HOOK
  GTEST_SKIP() << "malloc is owned by the sanitizer";
#else
  g_allocations = 0;
  g_counting = true;
  double* volatile through_new = new double[64];
  void* volatile through_malloc = std::malloc(64);
  g_counting = false;
  delete[] through_new;
  std::free(through_malloc);
  EXPECT_EQ(g_allocations.load(), 2);
#endif
}

}  // namespace
}  // namespace biomorph
