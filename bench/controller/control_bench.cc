// The controller's cost on a hand (default models/hand3.xml): one whole control update (contact
// Jacobians, J_c' q', mass matrix, computed torque, force distribution, warm-started barrier
// solve, motor commands) at one repeated state and along the manipulation, one force distribution
// by each method, one physics step of the plant alone, and the closed-loop real-time factor
// (simulated seconds per wall second) with physics and control (rate from the model) together,
// over its first 0.1 s and over the whole manipulation: arg 0 the model's own loop (pipelined when its delay is
// a period), arg 1 the instantaneous loop (delay = none: update and physics add up, the rest of
// the update's reference on the worker beside its factorisation), arg 2 the same on the calling
// thread alone (worker = false).
//   build/bench/controller/bench_controller --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//       [--model=PATH] [--timestep=DT]     (DT overrides the model's option timestep, seconds)
//       [--set=ELEMENT.KEY=VALUE ...]      (as biomorph simulate's --set, before the model compiles;
//                                           e.g. --timestep=0.002 --set=controller.rate=500)
//       [--native=NATIVE.xml] [--native-timestep=DT]   (BM_NativeVsBiomorph: the jointed analog by
//                                           bench/native/make_native_hand.py, side by side)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/flag_number.h"
#include "controller/mujoco/controller_settings.h"
#include "controller/mujoco/hand_controller.h"
#include "plugin/mujoco/model_loader.h"

namespace {

std::string g_model = std::string(BIOMORPH_MODEL_DIR) + "/hand3.xml";
std::vector<biomorph::ConfigOverride> g_overrides;  // --set, applied to the model's text in order
double g_timestep = 0.0;  // 0: the model's
std::string g_native;     // the jointed MuJoCo-native analog (bench/native/make_native_hand.py), or none
double g_native_timestep = 0.0;
// The main job's manipulation (s of simulated time): on the default hand its hold, its move from
// 0.5 s to 3.0 s and the hold after.
constexpr double kManipulation = 3.5;

// A flag's value in seconds: a finite number above 0.
double PositiveSeconds(const char* flag, const char* text) {
  return biomorph::bench::FlagNumber(flag, text, "a positive number of seconds", [](double x) { return x > 0.0; });
}

biomorph::ModelPtr LoadBenchModel() {
  biomorph::ModelPtr model = biomorph::LoadModel(g_model, g_overrides);
  if (g_timestep > 0.0) model->opt.timestep = g_timestep;
  return model;
}

biomorph::ControllerSettings Settings(const mjModel* m, bool instantaneous, bool worker) {
  biomorph::ControllerSettings settings = biomorph::ReadControllerSettings(m, g_model);
  if (instantaneous) settings.delay = biomorph::CommandDelay::kNone;
  if (!worker) settings.worker = false;
  return settings;
}

struct Hand {
  explicit Hand(bool instantaneous = false, bool worker = true)
      : model(LoadBenchModel()),
        data(biomorph::MakeData(model.get())),
        d(data.get()),
        controller(model.get(), Settings(model.get(), instantaneous, worker), g_model) {
    mj_forward(model.get(), d);
    controller.Reset(d);
  }
  biomorph::ModelPtr model;
  biomorph::DataPtr data;
  mjData* d;
  biomorph::HandController controller;
  void Step() { controller.Step(model.get(), d); }
};

// One whole update (UpdateNow): arg 0 on the calling thread alone (worker = false), arg 1 the
// instantaneous loop's (delay = none), the rest of its reference on the worker beside the force
// distribution's factorisation (OverlappedUpdate).
void BM_ControlUpdate(benchmark::State& state) {
  const bool overlapped = state.range(0) == 1;
  Hand hand(/*instantaneous=*/overlapped, /*worker=*/overlapped);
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
BENCHMARK(BM_ControlUpdate)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// One update on the calling thread, as BM_ControlUpdate/0, but along the main job's manipulation
// (kManipulation) instead of at one repeated state, whose warm start is exact: the state before each
// control step of a recorded closed-loop run (mj_getState, mjSTATE_INTEGRATION), restored and
// taken through mj_step1 untimed, then the update timed, in the run's order (the controller reset
// where the recording starts over). Counters: the recorded updates and the optimizer's Newton steps
// per update.
void BM_ControlUpdateInUse(benchmark::State& state) {
  Hand hand(/*instantaneous=*/false, /*worker=*/false);
  const mjModel* m = hand.model.get();
  mjData* d = hand.d;
  const int size = mj_stateSize(m, mjSTATE_INTEGRATION);
  std::vector<std::vector<mjtNum>> states;
  std::vector<mjtNum> before(size);
  const long steps = std::lround(kManipulation / m->opt.timestep);
  for (long i = 0; i < steps; ++i) {
    mj_getState(m, d, before.data(), mjSTATE_INTEGRATION);
    const int updates = hand.controller.report().updates;
    hand.Step();
    if (hand.controller.report().updates != updates) states.push_back(before);
  }
  size_t next = 0;
  long newton_steps = 0, updates = 0;
  for (auto _ : state) {
    state.PauseTiming();
    if (next == 0) {
      mj_setState(m, d, states[0].data(), mjSTATE_INTEGRATION);
      mj_forward(m, d);
      hand.controller.Reset(d);
    }
    mj_setState(m, d, states[next].data(), mjSTATE_INTEGRATION);
    mj_step1(m, d);
    next = (next + 1) % states.size();
    state.ResumeTiming();
    hand.controller.UpdateNow(m, d);
    benchmark::DoNotOptimize(d->ctrl[0]);
    newton_steps += hand.controller.report().iterations;
    ++updates;
  }
  state.counters["recorded_updates"] = static_cast<double>(states.size());
  state.counters["newton_steps_per_update"] = updates > 0 ? static_cast<double>(newton_steps) / updates : 0.0;
}
BENCHMARK(BM_ControlUpdateInUse)->Unit(benchmark::kMicrosecond);

// One controller per hand of the model (bench/compose_hands.py: the objects h0_object, h1_object,
// ...; a model without them is one hand, its element's object), each on its own object.
std::vector<std::unique_ptr<biomorph::HandController>> ControllerPerHand(const mjModel* m, bool worker) {
  std::vector<std::unique_ptr<biomorph::HandController>> hands;
  for (int k = 0;; ++k) {
    const std::string object = "h" + std::to_string(k) + "_object";
    const bool composed = mj_name2id(m, mjOBJ_BODY, object.c_str()) >= 0;
    if (!composed && k > 0) break;
    biomorph::ControllerSettings settings = Settings(m, /*instantaneous=*/false, worker);
    if (composed) settings.object = object;
    hands.push_back(std::make_unique<biomorph::HandController>(m, settings, g_model));
    if (!composed) break;
  }
  return hands;
}

std::vector<biomorph::HandController*> Pointers(const std::vector<std::unique_ptr<biomorph::HandController>>& hands) {
  std::vector<biomorph::HandController*> out;
  for (const auto& hand : hands) out.push_back(hand.get());
  return out;
}

// One control period of every hand in the model: one UpdateNow of each controller, all on the
// calling thread (worker = false), at a loaded grasp. Counter: the hands.
void BM_EveryHand(benchmark::State& state) {
  biomorph::ModelPtr model = LoadBenchModel();
  const mjModel* m = model.get();
  biomorph::DataPtr data = biomorph::MakeData(m);
  mjData* d = data.get();
  const auto hands = ControllerPerHand(m, /*worker=*/false);
  for (int i = 0; i < 200; ++i) mj_step(m, d);  // a realistic, already-loaded grasp (plant alone)
  mj_forward(m, d);
  for (const auto& hand : hands) hand->UpdateNow(m, d);  // warm starts available
  for (auto _ : state) {
    for (const auto& hand : hands) hand->UpdateNow(m, d);
    benchmark::DoNotOptimize(d->ctrl[0]);
  }
  state.counters["hands"] = static_cast<double>(hands.size());
}
BENCHMARK(BM_EveryHand)->Unit(benchmark::kMicrosecond);

// The closed loop of every hand in the model (StepHands: mj_step1, each controller's Update,
// mj_step2), as BM_ClosedLoop: arg 0 the model's own loop (each controller's worker, pipelined
// when the delay is a period), arg 1 the same on the calling thread alone (worker = false).
void BM_EveryHandClosedLoop(benchmark::State& state) {
  biomorph::ModelPtr model = LoadBenchModel();
  const mjModel* m = model.get();
  biomorph::DataPtr data = biomorph::MakeData(m);
  mjData* d = data.get();
  const auto hands = ControllerPerHand(m, /*worker=*/state.range(0) == 0);
  const std::vector<biomorph::HandController*> controllers = Pointers(hands);
  mj_forward(m, d);
  const int steps = static_cast<int>(0.1 / m->opt.timestep);  // 0.1 s of simulated time
  double simulated = 0.0, wall = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < steps; ++i) biomorph::StepHands(m, d, controllers);
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    simulated += steps * m->opt.timestep;
    state.PauseTiming();
    mj_resetData(m, d);  // stay within the first 0.1 s of the manipulation
    mj_forward(m, d);
    for (biomorph::HandController* hand : controllers) hand->Reset(d);
    state.ResumeTiming();
  }
  state.counters["hands"] = static_cast<double>(hands.size());
  state.counters["real_time_factor"] = simulated / wall;
}
BENCHMARK(BM_EveryHandClosedLoop)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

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

// One mj_step of the plant alone (the plugin's springs and tendons, no controller), at a loaded
// grasp: the physics' per-step cost.
void BM_PhysicsStep(benchmark::State& state) {
  biomorph::ModelPtr model = LoadBenchModel();
  biomorph::DataPtr data = biomorph::MakeData(model.get());
  const mjModel* m = model.get();
  mjData* d = data.get();
  for (int i = 0; i < 200; ++i) mj_step(m, d);
  for (auto _ : state) {
    mj_step(m, d);
    benchmark::DoNotOptimize(d->qacc[0]);
  }
  state.counters["timestep_us"] = 1e6 * m->opt.timestep;
}
BENCHMARK(BM_PhysicsStep)->Unit(benchmark::kMicrosecond);

void BM_ClosedLoop(benchmark::State& state) {
  Hand hand(/*instantaneous=*/state.range(0) >= 1, /*worker=*/state.range(0) != 2);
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
  state.counters["timestep_us"] = 1e6 * m->opt.timestep;
}
BENCHMARK(BM_ClosedLoop)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// The main job's whole manipulation (kManipulation) from the initial state, once per iteration; arg as
// BM_ClosedLoop's, whose 0.1 s is the first hold alone, where the forces barely change. Counters:
// the real-time factor and the optimizer's Newton steps per control update (the warm start's
// work: controller setting warm_start_order).
void BM_Manipulation(benchmark::State& state) {
  Hand hand(/*instantaneous=*/state.range(0) >= 1, /*worker=*/state.range(0) != 2);
  const mjModel* m = hand.model.get();
  const long steps = std::lround(kManipulation / m->opt.timestep);
  double simulated = 0.0, wall = 0.0;
  long newton_steps = 0, updates = 0;
  for (auto _ : state) {
    state.PauseTiming();
    mj_resetData(m, hand.d);
    mj_forward(m, hand.d);
    hand.controller.Reset(hand.d);
    int last = hand.controller.report().updates;
    state.ResumeTiming();
    const auto t0 = std::chrono::steady_clock::now();
    for (long i = 0; i < steps; ++i) {
      hand.Step();
      const biomorph::ControlReport& report = hand.controller.report();
      if (report.updates != last) {
        last = report.updates;
        newton_steps += report.iterations;
        ++updates;
      }
    }
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    simulated += steps * m->opt.timestep;
  }
  state.counters["real_time_factor"] = simulated / wall;
  state.counters["newton_steps_per_update"] = updates > 0 ? static_cast<double>(newton_steps) / updates : 0.0;
}
BENCHMARK(BM_Manipulation)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// The closed loop with its background worker and the same loop on the calling thread alone
// (worker = false: the same numbers), side by side over the same simulated span (0.1 s,
// alternating, repeated by the benchmark), so that a machine whose speed drifts sees both alike:
// each real-time factor and their ratio. Arg 0: the model's own loop (pipelined when its delay is
// a period); arg 1: instantaneous (delay = none, OverlappedUpdate).
void BM_WorkerVsCallingThread(benchmark::State& state) {
  const bool instantaneous = state.range(0) == 1;
  Hand threaded(instantaneous, /*worker=*/true), alone(instantaneous, /*worker=*/false);
  const mjModel* m = threaded.model.get();
  const int steps = static_cast<int>(0.1 / m->opt.timestep + 0.5);
  double wall_threaded = 0.0, wall_alone = 0.0, simulated = 0.0;
  auto run = [steps](Hand& hand) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < steps; ++i) hand.Step();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  for (auto _ : state) {
    wall_threaded += run(threaded);
    wall_alone += run(alone);
    simulated += steps * m->opt.timestep;
    state.PauseTiming();
    for (Hand* hand : {&threaded, &alone}) {
      mj_resetData(hand->model.get(), hand->d);
      mj_forward(hand->model.get(), hand->d);
      hand->controller.Reset(hand->d);
    }
    state.ResumeTiming();
  }
  state.counters["worker_real_time_factor"] = simulated / wall_threaded;
  state.counters["alone_real_time_factor"] = simulated / wall_alone;
  state.counters["worker_speedup"] = wall_alone / wall_threaded;
}
BENCHMARK(BM_WorkerVsCallingThread)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The biomorph closed loop and the jointed MuJoCo-native analog of the same hand, side by side over
// the same simulated span (0.1 s, alternating, repeated by the benchmark), each real-time factor and
// their ratio. The native loop: hinge joints for the bone contacts, MuJoCo contacts at the
// fingertips, the same spatial tendons each driven by a MuJoCo position actuator (kp = the tendon
// stiffness, pull only); its control update, at the biomorph controller's rate, commands every
// tendon to the length at which it pulls with the biomorph model's preload (a position-controlled
// grasp holding the object). Arg 0: the biomorph model's own loop; arg 1: instantaneous.
void BM_NativeVsBiomorph(benchmark::State& state) {
  if (g_native.empty()) {
    state.SkipWithError("no --native=PATH (write one with bench/native/make_native_hand.py)");
    return;
  }
  Hand hand(/*instantaneous=*/state.range(0) == 1);
  const mjModel* m = hand.model.get();
  biomorph::ModelPtr native = biomorph::LoadModel(g_native);
  if (g_native_timestep > 0.0) native->opt.timestep = g_native_timestep;
  biomorph::DataPtr native_data = biomorph::MakeData(native.get());
  mjData* nd = native_data.get();
  const int preload_id = mj_name2id(native.get(), mjOBJ_NUMERIC, "native:preload");
  if (preload_id < 0 || native->nu != native->ntendon) {
    state.SkipWithError("the native model lacks its native:preload numeric or a motor per tendon");
    return;
  }
  const double* preload = native->numeric_data + native->numeric_adr[preload_id];
  mj_forward(native.get(), nd);
  std::vector<double> hold(native->nu);
  for (int a = 0; a < native->nu; ++a) {
    hold[a] = nd->ten_length[native->actuator_trnid[2 * a]] - preload[a] / native->actuator_gainprm[mjNGAIN * a];
  }
  const double span = 0.1, period = 1.0 / hand.controller.update().settings().rate;
  const int steps = static_cast<int>(span / m->opt.timestep + 0.5);
  const int native_steps = static_cast<int>(span / native->opt.timestep + 0.5);
  double wall_biomorph = 0.0, wall_native = 0.0, simulated = 0.0;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < steps; ++i) hand.Step();
    wall_biomorph += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    t0 = std::chrono::steady_clock::now();
    double next_update = nd->time;
    for (int i = 0; i < native_steps; ++i) {
      if (nd->time + 1e-9 >= next_update) {  // the native loop's control update
        for (int a = 0; a < native->nu; ++a) nd->ctrl[a] = hold[a];
        next_update += period;
      }
      mj_step(native.get(), nd);
    }
    wall_native += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    simulated += span;
    state.PauseTiming();
    mj_resetData(m, hand.d);
    mj_forward(m, hand.d);
    hand.controller.Reset(hand.d);
    mj_resetData(native.get(), nd);
    state.ResumeTiming();
  }
  state.counters["biomorph_real_time_factor"] = simulated / wall_biomorph;
  state.counters["native_real_time_factor"] = simulated / wall_native;
  state.counters["native_over_biomorph"] = wall_biomorph / wall_native;
  state.counters["native_timestep_us"] = 1e6 * native->opt.timestep;
}
BENCHMARK(BM_NativeVsBiomorph)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  // This program's own flags first (Google Benchmark refuses the ones it does not know).
  // A bad flag, model or setting is one line on stderr and exit code 2, before any benchmark runs.
  int kept = 1;
  try {
    for (int i = 1; i < argc; ++i) {
      if (std::strncmp(argv[i], "--model=", 8) == 0) {
        g_model = argv[i] + 8;
      } else if (std::strncmp(argv[i], "--timestep=", 11) == 0) {
        g_timestep = PositiveSeconds("--timestep", argv[i] + 11);
      } else if (std::strncmp(argv[i], "--set=", 6) == 0) {
        g_overrides.push_back(biomorph::ParseSettingOverride(argv[i] + 6));
      } else if (std::strncmp(argv[i], "--native=", 9) == 0) {
        g_native = argv[i] + 9;
      } else if (std::strncmp(argv[i], "--native-timestep=", 18) == 0) {
        g_native_timestep = PositiveSeconds("--native-timestep", argv[i] + 18);
      } else {
        argv[kept++] = argv[i];
      }
    }
    // The model and its controller's settings, as the benchmarks will read them.
    const biomorph::ModelPtr model = LoadBenchModel();
    biomorph::ReadControllerSettings(model.get(), g_model);
    if (!g_native.empty()) biomorph::LoadModel(g_native);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_controller: %s\n", e.what());
    return 2;
  }
  argc = kept;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::AddCustomContext("model", g_model);
  benchmark::AddCustomContext("timestep", g_timestep > 0.0 ? std::to_string(g_timestep) : "the model's");
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
