// Barrier optimizer at the three-finger hand's size: 12 contacts, 24 tendons, e = 18 internal-force
// coefficients, random feasible data (forces of a few newtons, kappa = 0.1 N).
//   BM_BarrierColdSolve: from y = 0 (an infeasible start for this data).
//   BM_BarrierWarmSolve: from the previous solution after a small change of p0 and t0 (a smooth
//     periodic drift of p0 and t0, at most `drift` per entry and step, one control step per
//     benchmark iteration).
//   BM_BarrierMarginPhase: the same data with kappa = 20 N, far above its margins: the barrier
//     minimiser crosses a bound and the max-min-margin phase finds forces within every bound
//     (the uncommon path; warm start from the previous solution, unchanged data).
// Run: bench_optimizer --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>

#include "controller/optimizer/barrier_optimizer.h"
#include "tests/optimizer/optimizer_test_util.h"

namespace biomorph {
namespace {

using testing::kPi;
constexpr int kContacts = 12;
constexpr int kTendons = 24;
constexpr int kInternal = 18;

void BM_BarrierColdSolve(benchmark::State& state) {
  testing::Instance inst = testing::MakeFeasibleInstance(kContacts, kTendons, kInternal, 2024);
  BarrierOptimizer optimizer(inst.problem);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(kInternal);
  int iterations = 0;
  bool ok = true;
  for (auto _ : state) {
    const BarrierResult& r = optimizer.Solve(inst.problem, zero);
    iterations = r.iterations;
    ok = ok && r.status == BarrierStatus::kConverged;
    benchmark::DoNotOptimize(r.y.data());
  }
  state.counters["newton_iterations"] = iterations;
  if (!ok) state.SkipWithError("cold solve did not converge to a feasible point");
}
BENCHMARK(BM_BarrierColdSolve)->Unit(benchmark::kMicrosecond);

void BM_BarrierWarmSolve(benchmark::State& state) {
  const double drift = state.range(0) / 1000.0;  // N
  testing::Instance inst = testing::MakeFeasibleInstance(kContacts, kTendons, kInternal, 2024);
  BarrierProblem& P = inst.problem;
  const Eigen::MatrixXd Ep = P.Ep();
  const Eigen::MatrixXd Et = P.Et();
  // A closed sequence of control steps: each entry of p0 and t0 follows a sine of amplitude
  // kAmplitude with its own phase, with kSteps = 2 pi kAmplitude / drift steps per period, so that
  // consecutive steps differ by up to `drift` per entry.
  constexpr double kAmplitude = 0.5;  // N
  const int kSteps = static_cast<int>(std::lround(2.0 * kPi * kAmplitude / drift));
  std::vector<Eigen::VectorXd> p0(kSteps), t0(kSteps);
  for (int k = 0; k < kSteps; ++k) {
    p0[k] = P.p0();
    t0[k] = P.t0();
    const double phase = 2.0 * kPi * k / kSteps;
    for (int i = 0; i < p0[k].size(); ++i) p0[k](i) += kAmplitude * std::sin(phase + 0.7 * i);
    for (int i = 0; i < t0[k].size(); ++i) t0[k](i) += kAmplitude * std::sin(phase + 1.3 * i);
  }
  BarrierOptimizer optimizer(P);
  optimizer.Solve(P, Eigen::VectorXd::Zero(kInternal));
  int k = 0;
  long total_iterations = 0;
  long solves = 0;
  bool ok = true;
  for (auto _ : state) {
    P.SetContactForces(p0[k], Ep);
    P.SetTendonTensions(t0[k], Et);
    const BarrierResult& r = optimizer.Solve(P, optimizer.result().y);
    total_iterations += r.iterations;
    ++solves;
    ok = ok && r.status == BarrierStatus::kConverged;
    benchmark::DoNotOptimize(r.y.data());
    k = (k + 1) % kSteps;
  }
  state.counters["newton_iterations"] = static_cast<double>(total_iterations) / static_cast<double>(solves);
  if (!ok) state.SkipWithError("warm solve did not converge to a feasible point");
}
// drift in mN per control step: 10 mN, 50 mN, 200 mN.
BENCHMARK(BM_BarrierWarmSolve)->Arg(10)->Arg(50)->Arg(200)->Unit(benchmark::kMicrosecond);

void BM_BarrierMarginPhase(benchmark::State& state) {
  testing::Instance inst = testing::MakeFeasibleInstance(kContacts, kTendons, kInternal, 2024, 20.0);
  BarrierOptimizer optimizer(inst.problem);
  optimizer.Solve(inst.problem, Eigen::VectorXd::Zero(kInternal));
  int iterations = 0, phase_iterations = 0;
  bool ok = true;
  for (auto _ : state) {
    const BarrierResult& r = optimizer.Solve(inst.problem, optimizer.result().y);
    iterations = r.iterations;
    phase_iterations = r.margin_phase_iterations;
    ok = ok && r.status == BarrierStatus::kConverged && r.margin_phase;
    benchmark::DoNotOptimize(r.y.data());
  }
  state.counters["newton_iterations"] = iterations;
  state.counters["phase_iterations"] = phase_iterations;
  if (!ok) state.SkipWithError("the phase did not run or did not find a feasible point");
}
BENCHMARK(BM_BarrierMarginPhase)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace biomorph

BENCHMARK_MAIN();
