// The controller's cost on the default hand (models/hand3.xml): one whole control update (contact
// Jacobians, J_c' q', mass matrix, computed torque, force distribution, warm-started barrier
// solve, motor commands), one force distribution by either method, and the closed-loop real-time factor (simulated seconds per wall
// second) with physics (dt from the model) and control (rate from the model) together.
//   build/bench/controller/bench_controller --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <chrono>
#include <cstdio>
#include <string>

#include <benchmark/benchmark.h>

#include "controller/mujoco/controller_settings.h"
#include "controller/mujoco/hand_controller.h"
#include "plugin/mujoco/model_loader.h"

namespace {

const std::string kHand = std::string(BIOMORPH_MODEL_DIR) + "/hand3.xml";

struct Hand {
  biomorph::ModelPtr model = biomorph::LoadModel(kHand);
  biomorph::DataPtr data = biomorph::MakeData(model.get());
  mjData* d = data.get();
  biomorph::HandController controller{model.get(), biomorph::ReadControllerSettings(model.get(), kHand), kHand};
  Hand() {
    mj_forward(model.get(), d);
    controller.Reset(d);
  }
  void Step() { controller.Step(model.get(), d); }
};

void BM_ControlUpdate(benchmark::State& state) {
  Hand hand;
  const mjModel* m = hand.model.get();
  for (int i = 0; i < 200; ++i) mj_step(m, hand.d);  // a realistic, already-loaded grasp (plant alone)
  mj_forward(m, hand.d);
  hand.controller.UpdateNow(m, hand.d);              // warm start available
  for (auto _ : state) {
    hand.controller.UpdateNow(m, hand.d);
    benchmark::DoNotOptimize(hand.d->ctrl[0]);
  }
  state.counters["newton_iterations"] = hand.controller.report().iterations;
}
BENCHMARK(BM_ControlUpdate)->Unit(benchmark::kMicrosecond);

// One ForceDistribution::Update on the hand's matrices at a loaded grasp: arg 0 the default method
// (the normal equations there, the object's coordinates as the hub of the block-arrow Cholesky, as
// the controller sets it), arg 1 the column-pivoted QR path, arg 2 the normal equations without the
// hub (one dense block).
void BM_ForceDistribution(benchmark::State& state) {
  Hand hand;
  const mjModel* m = hand.model.get();
  for (int i = 0; i < 200; ++i) mj_step(m, hand.d);
  mj_forward(m, hand.d);
  hand.controller.UpdateNow(m, hand.d);
  const biomorph::ForceDistribution& source = hand.controller.update().distribution();
  const Eigen::Index nv = source.nv(), s = source.s(), r = source.r(), q = source.q();
  const Eigen::MatrixXd G = source.Gbar().leftCols(s), T = source.Gbar().rightCols(r);
  const Eigen::MatrixXd K = source.Kbar().topLeftCorner(s, s), Kt = source.Kbar().bottomRightCorner(r, r);
  Eigen::MatrixXd Gamma = Eigen::MatrixXd::Zero(q, r);
  for (Eigen::Index h = 0, row = 0; h < r; ++h) {
    if (hand.controller.update().motor_of(static_cast<int>(h)) >= 0) Gamma(row++, h) = 1.0;
  }
  biomorph::ForceDistributionOptions options = source.options();
  options.method = state.range(0) == 1 ? biomorph::ForceDistributionMethod::kQR : biomorph::ForceDistributionMethod::kAuto;
  if (state.range(0) == 2) options.hub_coordinates.clear();
  biomorph::ForceDistribution fd(nv, s, r, q, options);
  for (auto _ : state) {
    benchmark::DoNotOptimize(fd.Update(G, T, K, Kt, Gamma).ok());
  }
  state.counters["normal_equations"] = fd.used_normal_equations();
}
BENCHMARK(BM_ForceDistribution)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

void BM_ClosedLoop(benchmark::State& state) {
  Hand hand;
  const mjModel* m = hand.model.get();
  const int steps = static_cast<int>(0.1 / m->opt.timestep);  // 0.1 s of simulated time
  double simulated = 0.0, wall = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < steps; ++i) hand.Step();
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    simulated += steps * m->opt.timestep;
    state.PauseTiming();
    mj_resetData(m, hand.d);  // stay within the first 0.1 s of the manipulation
    mj_forward(m, hand.d);
    hand.controller.Reset(hand.d);
    state.ResumeTiming();
  }
  state.counters["real_time_factor"] = simulated / wall;
}
BENCHMARK(BM_ClosedLoop)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
