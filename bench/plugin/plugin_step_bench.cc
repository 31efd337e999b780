// mj_step time of MuJoCo alone and with the biomorph plugins, side by side in one run, for a
// model with the three-finger hand's counts (10 free bodies, 12 contacts, 24 tendons):
// models/hand3.xml, or a hand-like model generated here (BIOMORPH_BENCH_GENERATED=1).
//
// Both benchmarks step copies of the same recorded states (a trajectory of the model with its
// plugins, the motors moving; each state set with mj_setState before the timed mj_step):
//  - MuJoCoAlone: the same model without its <extension> (its owned geom pairs are excluded in
//    the model itself, so MuJoCo does the same collision and constraint work as with the plugins);
//  - WithPlugin: the model with its biomorph.contact and biomorph.tendon instances (their default
//    integration=implicit: the springs' implicit step, plugin/README.md "Integration");
//  - WithPluginExplicit: the same with integration=explicit (one instance's key governs the
//    model), the springs' evaluation without the implicit system (one step from each recorded
//    state: the hand at dt = 2 ms is not stable explicit, but one step times the same work).
// The summary prints the medians and the plugins' added time as a fraction of MuJoCo's step
// (the project's budget: at most 1.0), explicit and implicit.
//
//   build-plugin/bench/plugin/bench_plugin --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//   BIOMORPH_BENCH_GENERATED=1 build-plugin/bench/plugin/bench_plugin   # the generated model
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "plugin/mujoco/model_loader.h"
#include "plugin/mujoco/plant.h"

namespace biomorph {
namespace {

// ---- a generated hand-like model ---------------------------------------------------------

// A biomorph.contact instance between two geoms.
std::string Contact(const std::string& name, const std::string& geom1, const std::string& geom2) {
  return "<instance name=\"" + name + "\"><config key=\"geom1\" value=\"" + geom1 + "\"/><config key=\"geom2\" value=\"" +
         geom2 + "\"/><config key=\"stiffness\" value=\"5e3,0.05\"/><config key=\"damping\" value=\"2,1e-4\"/></instance>";
}

// Three fingers of three free phalanges stand around a free ball that touches the three
// fingertips; each finger: palm-p1, p1-p2, p2-p3 sphere-on-sphere rolling contacts and a tip
// contact with the ball (12 contacts); 8 tendons per finger (24).
std::string GeneratedHand() {
  std::ostringstream x;
  const double r = 0.008, L = 0.03, R_finger = 0.04;
  x << "<mujoco model=\"generated_hand\"><option timestep=\"1e-4\" gravity=\"0 0 0\"/><worldbody>";
  std::ostringstream tendons, contacts, tendon_instances, actuators;
  for (int f = 0; f < 3; ++f) {
    const double a = 2.0 * M_PI * f / 3.0, cx = R_finger * std::cos(a), cy = R_finger * std::sin(a);
    const std::string F = "f" + std::to_string(f);
    x << "<geom name=\"" << F << "_palm\" type=\"sphere\" size=\"" << r << "\" pos=\"" << cx << " "
      << cy << " 0\" contype=\"0\" conaffinity=\"0\"/>";
    for (int s = 0; s < 4; ++s) {
      const double sx = std::cos(a + s * M_PI / 2) * 0.6 * r, sy = std::sin(a + s * M_PI / 2) * 0.6 * r;
      x << "<site name=\"" << F << "_palm_s" << s << "\" pos=\"" << cx + sx << " " << cy + sy
        << " -0.02\"/>";
    }
    double z = 2 * r;  // base sphere centre of phalanx 1
    for (int b = 1; b <= 3; ++b) {
      const std::string B = F + "_p" + std::to_string(b);
      x << "<body name=\"" << B << "\" pos=\"" << cx << " " << cy << " " << z << "\"><freejoint/>"
        << "<geom name=\"" << B << "_base\" type=\"sphere\" size=\"" << r
        << "\" mass=\"0.005\" contype=\"0\" conaffinity=\"0\"/>"
        << "<geom name=\"" << B << "_shaft\" type=\"capsule\" fromto=\"0 0 0 0 0 " << L
        << "\" size=\"0.004\" mass=\"0.005\" contype=\"0\" conaffinity=\"0\"/>"
        << "<geom name=\"" << B << "_head\" type=\"sphere\" size=\"" << r << "\" pos=\"0 0 " << L
        << "\" mass=\"0.002\" contype=\"0\" conaffinity=\"0\"/>";
      for (int s = 0; s < 4; ++s) {
        const double sx = std::cos(a + s * M_PI / 2) * r, sy = std::sin(a + s * M_PI / 2) * r;
        x << "<site name=\"" << B << "_s" << s << "\" pos=\"" << sx << " " << sy << " "
          << 0.6 * L << "\"/>";
      }
      x << "</body>";
      const std::string g1 = b == 1 ? F + "_palm" : F + "_p" + std::to_string(b - 1) + "_head";
      contacts << Contact(B, g1, B + "_base");
      z += L + 2 * r;
    }
    // Tendons: from the palm's sites to phalanges 1..3 (flexor / extensor pairs) and an
    // abductor pair on phalanx 1: 8 per finger.
    int k = 0;
    auto tendon = [&](int palm_site, int bone, int site) {
      const std::string T = F + "_t" + std::to_string(k++);
      tendons << "<spatial name=\"" << T << "\"><site site=\"" << F << "_palm_s" << palm_site
              << "\"/><site site=\"" << F << "_p" << bone << "_s" << site << "\"/></spatial>";
      actuators << "<general name=\"" << T << "_motor\" tendon=\"" << T << "\" gainprm=\"0\"/>";
      tendon_instances << "<instance name=\"" << T << "\"><config key=\"stiffness\" value=\"500\"/>"
                       << "<config key=\"preload\" value=\"1\"/><config key=\"damping\" value=\"1\"/>"
                       << "<config key=\"motor\" value=\"" << T << "_motor\"/></instance>";
    };
    for (int bone = 1; bone <= 3; ++bone) {
      tendon(0, bone, 0);
      tendon(2, bone, 2);
    }
    tendon(1, 1, 1);
    tendon(3, 1, 3);
  }
  const double tip_z = 2 * r + 2 * (L + 2 * r) + L;  // head centre of phalanx 3
  const double ball_r = R_finger - r;
  x << "<body name=\"object\" pos=\"0 0 " << tip_z << "\"><freejoint/><geom name=\"object\" "
    << "type=\"sphere\" size=\"" << ball_r << "\" mass=\"0.05\" contype=\"0\" conaffinity=\"0\"/>"
    << "</body>";
  for (int f = 0; f < 3; ++f) {
    const std::string F = "f" + std::to_string(f);
    contacts << Contact(F + "_tip", F + "_p3_head", "object");
  }
  x << "</worldbody><tendon>" << tendons.str() << "</tendon><actuator>" << actuators.str()
    << "</actuator><extension><plugin plugin=\"biomorph.contact\">" << contacts.str()
    << "</plugin><plugin plugin=\"biomorph.tendon\">" << tendon_instances.str() << "</plugin></extension></mujoco>";
  return x.str();
}

// ---- shared setup ---------------------------------------------------------------------------

// The MJCF text without its comments and its <extension> element: the model for MuJoCo alone.
std::string WithoutExtension(std::string xml) {
  for (size_t at = xml.find("<!--"); at != std::string::npos; at = xml.find("<!--", at)) {
    xml.erase(at, xml.find("-->", at) + 3 - at);
  }
  const size_t begin = xml.find("<extension>"), end = xml.find("</extension>");
  if (begin != std::string::npos && end != std::string::npos) xml.erase(begin, end + 12 - begin);
  return xml;
}

struct Setup {
  ModelPtr model;  // with the plugins
  ModelPtr plain;  // the same without its <extension>
  ModelPtr explicit_model;  // the same with integration=explicit
  std::string name;
  // Recorded along a trajectory with the plugins: the full integration state, and the same
  // without the plugins' state (for the plain model).
  std::vector<std::vector<mjtNum>> states, plain_states;
  DataPtr work, plain_work, explicit_work;
  int free_bodies = 0, contacts = 0, tendons = 0;
};

constexpr int kWithPlugin = mjSTATE_INTEGRATION;
constexpr int kWithoutPlugin = mjSTATE_INTEGRATION & ~mjSTATE_PLUGIN;

Setup* g_setup = nullptr;

ModelPtr TryLoad(const std::string& path) {
  try {
    return LoadModel(path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_plugin: %s\n", e.what());
    return nullptr;
  }
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

Setup& GetSetup() {
  if (g_setup) return *g_setup;
  g_setup = new Setup;
  Setup& s = *g_setup;
  const std::string hand = std::string(BIOMORPH_MODEL_DIR) + "/hand3.xml";
  std::string xml;
  if (std::ifstream(hand).good() && !std::getenv("BIOMORPH_BENCH_GENERATED")) {
    s.model = TryLoad(hand);
    s.name = "models/hand3.xml";
    xml = ReadText(hand);
  }
  if (!s.model) {
    const std::string path = "/tmp/biomorph_bench_generated_hand.xml";
    xml = GeneratedHand();
    std::ofstream(path) << xml;
    s.model = TryLoad(path);
    s.name = "generated hand-like model";
  }
  if (!s.model) std::abort();
  {
    const std::string open = "<plugin plugin=\"biomorph.contact\">";
    std::string explicit_xml = xml;
    const size_t at = explicit_xml.find(">", explicit_xml.find("<instance", explicit_xml.find(open)));
    explicit_xml.insert(at + 1, "<config key=\"integration\" value=\"explicit\"/>");
    const std::string explicit_path = "/tmp/biomorph_bench_explicit.xml";
    std::ofstream(explicit_path) << explicit_xml;
    s.explicit_model = TryLoad(explicit_path);
    if (!s.explicit_model) std::abort();
  }
  const std::string plain_path = "/tmp/biomorph_bench_plain.xml";
  std::ofstream(plain_path) << WithoutExtension(xml);
  s.plain = TryLoad(plain_path);
  if (!s.plain) std::abort();
  const mjModel* m = s.model.get();
  const mjModel* p = s.plain.get();
  if (p->nq != m->nq || p->nv != m->nv || p->nu != m->nu || p->nplugin != 0 ||
      mj_stateSize(p, kWithoutPlugin) != mj_stateSize(m, kWithoutPlugin)) {
    std::fprintf(stderr, "bench_plugin: the model without <extension> does not match\n");
    std::abort();
  }
  const Plant plant(m);
  for (int j = 0; j < m->njnt; ++j) s.free_bodies += m->jnt_type[j] == mjJNT_FREE;
  s.contacts = plant.num_contacts();
  s.tendons = plant.num_tendons();
  // Record states along a trajectory with the motors moving. The recording steps through
  // mj_step1 and mj_step2 (the same step under Euler), so that only the timed steps are calls of
  // mj_step: `callgrind_per_call.py --toggle mj_step --function mj_step` then counts them alone.
  DataPtr d = MakeData(m);
  std::vector<mjtNum> state(mj_stateSize(m, kWithPlugin)), plain_state(mj_stateSize(m, kWithoutPlugin));
  for (int i = 0; i < 4000; ++i) {
    for (int a = 0; a < m->nu; ++a) d->ctrl[a] = 1e-3 * std::sin(3.0 * d->time + a);
    mj_step1(m, d.get());
    mj_step2(m, d.get());
    if (i % 20 == 19) {
      mj_getState(m, d.get(), state.data(), kWithPlugin);
      mj_getState(m, d.get(), plain_state.data(), kWithoutPlugin);
      s.states.push_back(state);
      s.plain_states.push_back(plain_state);
    }
  }
  s.work = MakeData(m);
  s.plain_work = MakeData(p);
  s.explicit_work = MakeData(s.explicit_model.get());
  return s;
}

// The time of one mj_step from recorded state `index`.
double StepTime(const mjModel* m, mjData* d, const std::vector<std::vector<mjtNum>>& states, int signature,
                size_t index) {
  mj_setState(m, d, states[index % states.size()].data(), signature);
  const auto t0 = std::chrono::steady_clock::now();
  mj_step(m, d);
  const auto t1 = std::chrono::steady_clock::now();
  return std::chrono::duration<double>(t1 - t0).count();
}

void BM_MuJoCoAlone(benchmark::State& state) {
  Setup& s = GetSetup();
  size_t i = 0;
  for (auto _ : state) {
    state.SetIterationTime(StepTime(s.plain.get(), s.plain_work.get(), s.plain_states, kWithoutPlugin, i++));
  }
  state.SetLabel(s.name + " without <extension>");
}

void BM_WithPlugin(benchmark::State& state) {
  Setup& s = GetSetup();
  size_t i = 0;
  for (auto _ : state) state.SetIterationTime(StepTime(s.model.get(), s.work.get(), s.states, kWithPlugin, i++));
  state.counters["contacts"] = s.contacts;
  state.counters["tendons"] = s.tendons;
  state.counters["free_bodies"] = s.free_bodies;
  state.SetLabel(s.name);
}

void BM_WithPluginExplicit(benchmark::State& state) {
  Setup& s = GetSetup();
  size_t i = 0;
  for (auto _ : state) {
    state.SetIterationTime(StepTime(s.explicit_model.get(), s.explicit_work.get(), s.states, kWithPlugin, i++));
  }
  state.SetLabel(s.name + " integration=explicit");
}

// The three in turn on the same recorded states: each iteration steps 20 states with MuJoCo
// alone, with the plugin and with it explicit, one state after another, so that the machine's
// drift (a shared host's speed changes from one second to the next) falls on all three alike. The
// counters are the medians over the iterations of each round's added cost, as a fraction of
// MuJoCo's step: the figures to quote when the separate medians above disagree.
double Median(std::vector<double> x) {
  if (x.empty()) return NAN;
  std::nth_element(x.begin(), x.begin() + x.size() / 2, x.end());
  return x[x.size() / 2];
}

void BM_Interleaved(benchmark::State& state) {
  Setup& s = GetSetup();
  std::vector<double> added, added_explicit;
  size_t i = 0;
  for (auto _ : state) {
    double alone = 0.0, with = 0.0, explicit_with = 0.0;
    for (int k = 0; k < 20; ++k, ++i) {
      alone += StepTime(s.plain.get(), s.plain_work.get(), s.plain_states, kWithoutPlugin, i);
      with += StepTime(s.model.get(), s.work.get(), s.states, kWithPlugin, i);
      explicit_with += StepTime(s.explicit_model.get(), s.explicit_work.get(), s.states, kWithPlugin, i);
    }
    state.SetIterationTime(alone + with + explicit_with);
    added.push_back((with - alone) / alone);
    added_explicit.push_back((explicit_with - alone) / alone);
  }
  state.counters["added_x"] = Median(added);
  state.counters["added_explicit_x"] = Median(added_explicit);
  state.SetLabel(s.name + ": 20 states x (alone, with, explicit) per iteration");
}

BENCHMARK(BM_MuJoCoAlone)->UseManualTime()->Unit(benchmark::kMicrosecond)->MinTime(0.5);
BENCHMARK(BM_WithPlugin)->UseManualTime()->Unit(benchmark::kMicrosecond)->MinTime(0.5);
BENCHMARK(BM_WithPluginExplicit)->UseManualTime()->Unit(benchmark::kMicrosecond)->MinTime(0.5);
BENCHMARK(BM_Interleaved)->UseManualTime()->Unit(benchmark::kMillisecond)->MinTime(1.0);

// Records the per-benchmark medians (or the single run) for the summary.
class SummaryReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      const std::string name = run.benchmark_name();
      const std::string base = name.substr(0, name.find('/'));
      const bool median = run.run_type == Run::RT_Aggregate && run.aggregate_name == "median";
      if (median || (run.run_type == Run::RT_Iteration && !medians_.count(base + "#median"))) {
        (median ? medians_[base + "#median"] : singles_[base]) = run.GetAdjustedRealTime();
        for (const auto& [key, counter] : run.counters) (median ? medians_ : singles_)[base + "." + key] = counter.value;
      }
    }
  }
  double Get(const std::string& base) const {
    auto it = medians_.find(base + "#median");
    if (it != medians_.end()) return it->second;
    auto single = singles_.find(base);
    return single != singles_.end() ? single->second : NAN;
  }
  // A counter of `base` (the median of the repetitions' values, or the single run's).
  double Counter(const std::string& base, const std::string& key) const {
    auto it = medians_.find(base + "." + key);
    if (it != medians_.end()) return it->second;
    auto single = singles_.find(base + "." + key);
    return single != singles_.end() ? single->second : NAN;
  }
  bool HasMedians() const { return !medians_.empty(); }

 private:
  std::map<std::string, double> medians_, singles_;
};

}  // namespace
}  // namespace biomorph

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  biomorph::SummaryReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const double alone = reporter.Get("BM_MuJoCoAlone"), with = reporter.Get("BM_WithPlugin");
  const double explicit_with = reporter.Get("BM_WithPluginExplicit");
  const biomorph::Setup& s = biomorph::GetSetup();
  std::printf("\nmodel: %s (%d free bodies, %d contacts, %d tendons, nv = %d, dt = %g s)\n", s.name.c_str(),
              s.free_bodies, s.contacts, s.tendons, static_cast<int>(s.model->nv), s.model->opt.timestep);
  // Only the figures whose benchmarks ran (a --benchmark_filter may leave some out).
  const bool have_alone = std::isfinite(alone), have_with = std::isfinite(with);
  const bool have_explicit = std::isfinite(explicit_with);
  const char* kind = reporter.HasMedians() ? "medians" : "(single run; use --benchmark_repetitions=5 for medians)";
  if (have_alone) std::printf("mj_step %s: MuJoCo alone %.2f us\n", kind, alone);
  if (have_alone && have_with) {
    std::printf("  with plugin, implicit (default): %.2f us | plugin adds %.2f us = %.2f x MuJoCo's step (budget 1.00)\n",
                with, with - alone, (with - alone) / alone);
  }
  if (have_alone && have_explicit) {
    std::printf("  with plugin, explicit:           %.2f us | plugin adds %.2f us = %.2f x MuJoCo's step\n",
                explicit_with, explicit_with - alone, (explicit_with - alone) / alone);
  }
  if (have_alone && have_with && have_explicit) {
    std::printf("  the implicit system alone: %.2f us = %.2f x MuJoCo's step\n", with - explicit_with,
                (with - explicit_with) / alone);
  }
  const double added = reporter.Counter("BM_Interleaved", "added_x");
  if (std::isfinite(added)) {
    std::printf("interleaved (the three in turn on each state, medians over rounds of 20 states): plugin adds %.2f x "
                "MuJoCo's step (budget 1.00), explicit %.2f x\n",
                added, reporter.Counter("BM_Interleaved", "added_explicit_x"));
  }
  benchmark::Shutdown();
  return 0;
}
