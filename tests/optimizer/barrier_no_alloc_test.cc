// Solve and Evaluate allocate nothing once the optimizer is sized: Eigen's run-time heap check is
// armed (EIGEN_RUNTIME_NO_MALLOC, assertions on) and global operator new is counted.
#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "controller/optimizer/barrier_optimizer.h"
#include "tests/optimizer/optimizer_test_util.h"

namespace {
std::atomic<long> g_new_calls{0};
}  // namespace

// A counting replacement of the global allocation functions (malloc/free underneath).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
  ++g_new_calls;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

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

  const long before = g_new_calls.load();
  Eigen::internal::set_is_malloc_allowed(false);
  const bool cold_converged = optimizer.Solve(P, start).converged;
  P.SetContactForces(p0, P.Ep());  // the per-step refill
  const BarrierResult& warm = optimizer.Solve(P, optimizer.result().y);
  optimizer.Evaluate(P, warm.y, &cost, &grad, &hess);
  const BarrierMargin margin = optimizer.Margin(P, warm.y);
  Eigen::internal::set_is_malloc_allowed(true);
  const long after = g_new_calls.load();

  EXPECT_EQ(after, before);
  EXPECT_TRUE(cold_converged);
  EXPECT_TRUE(warm.converged);
  EXPECT_GT(margin.value, 0.0);
  EXPECT_GT(cost, 0.0);
}

}  // namespace
}  // namespace biomorph
