// Render and render+encode throughput of biomorph::render, and a side-by-side run of MuJoCo's own
// Python renderer (mujoco.Renderer on OSMesa, from the same wheel) on the same model, image size
// and frame schedule.
//
//   render_bench [--model=PATH] [--width=640] [--height=480] [--fps=30] [--seconds=2]
//                [--samples=N] [--python=PATH] [--no_python] [--no_side_by_side]
//                [Google Benchmark flags]
//
// Wall-clock time is what counts (OSMesa's llvmpipe renders in its own threads), so the
// benchmarks use real time; "fps" is frames per wall-clock second.
//
// Default model: the first models/*.xml with "hand" in its name, else the first models/*.xml,
// else tests/render/scene.xml. The model is simulated with mj_step; the biomorph plugins are
// registered (this program links them; the Python side loads the same library with
// mj_loadPluginLibrary), so the hand's contacts and tendons work on both sides.
#include <benchmark/benchmark.h>
#include <dirent.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/flag_number.h"
#include "render/frame_clock.h"
#include "render/offscreen_renderer.h"
#include "render/video_writer.h"

extern char** environ;

namespace {

struct Config {
  std::string model;
  int width = 640;
  int height = 480;
  double fps = 30;
  double seconds = 2;
  int samples = -1;  // multisamples; -1: the model's offsamples (what mujoco.Renderer uses)
  std::string python = BIOMORPH_PYTHON_EXE;
  bool run_python = true;
  bool side_by_side = true;
} g_config;

mjModel* g_model = nullptr;
std::string g_tmpdir;

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

std::string DefaultModel() {
  std::vector<std::string> xml;
  if (DIR* dir = opendir(BIOMORPH_MODEL_DIR)) {
    while (dirent* e = readdir(dir)) {
      const std::string n = e->d_name;
      if (n.size() > 4 && n.compare(n.size() - 4, 4, ".xml") == 0) xml.push_back(n);
    }
    closedir(dir);
  }
  std::sort(xml.begin(), xml.end());
  for (const std::string& n : xml) {
    if (n.find("hand") != std::string::npos) return std::string(BIOMORPH_MODEL_DIR) + "/" + n;
  }
  if (!xml.empty()) return std::string(BIOMORPH_MODEL_DIR) + "/" + xml.front();
  return BIOMORPH_RENDER_TEST_SCENE;
}

double ParseNumber(const std::string& flag, const char* text) {
  return biomorph::bench::FlagNumber(flag, text, "a number", [](double) { return true; });
}

int ParseInt(const std::string& flag, const char* text) {
  return static_cast<int>(biomorph::bench::FlagNumber(flag, text, "an integer (at most 1e6 in size)", [](double v) {
    return v == std::floor(v) && std::abs(v) <= 1e6;
  }));
}

// Removes --model= etc. from argv (before Google Benchmark sees it).
void ParseOwnFlags(int* argc, char** argv) {
  int out = 1;
  for (int i = 1; i < *argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* key) -> const char* {
      const size_t n = std::strlen(key);
      return a.compare(0, n, key) == 0 ? argv[i] + n : nullptr;
    };
    if (const char* v = value("--model=")) {
      g_config.model = v;
    } else if (const char* v = value("--width=")) {
      g_config.width = ParseInt("--width", v);
    } else if (const char* v = value("--height=")) {
      g_config.height = ParseInt("--height", v);
    } else if (const char* v = value("--fps=")) {
      g_config.fps = ParseNumber("--fps", v);
    } else if (const char* v = value("--seconds=")) {
      g_config.seconds = ParseNumber("--seconds", v);
    } else if (const char* v = value("--samples=")) {
      g_config.samples = ParseInt("--samples", v);
    } else if (const char* v = value("--python=")) {
      g_config.python = v;
    } else if (a == "--no_python") {
      g_config.run_python = false;
    } else if (a == "--no_side_by_side") {
      g_config.side_by_side = false;
    } else {
      argv[out++] = argv[i];
    }
  }
  *argc = out;
  if (g_config.model.empty()) g_config.model = DefaultModel();
  // Absolute, because the Python side runs in a scratch directory.
  if (char* absolute = ::realpath(g_config.model.c_str(), nullptr)) {
    g_config.model = absolute;
    std::free(absolute);
  }
  if (g_config.width <= 0 || g_config.height <= 0 || !(g_config.fps > 0) || !(g_config.seconds > 0)) {
    throw std::invalid_argument("--width, --height, --fps and --seconds must be positive");
  }
}

struct Data {
  mjData* d;
  explicit Data(const mjModel* m) : d(mj_makeData(m)) { mj_forward(m, d); }
  ~Data() { mj_deleteData(d); }
};

biomorph::RenderOptions Options() {
  biomorph::RenderOptions o;  // the default free camera, as mujoco.Renderer.update_scene(data) uses
  o.width = g_config.width;
  o.height = g_config.height;
  o.samples = g_config.samples;
  return o;
}

// Simulation steps per video frame at the configured fps.
int StepsPerFrame() {
  return std::max(1, static_cast<int>(std::lround(1.0 / (g_config.fps * g_model->opt.timestep))));
}

void BM_Render(benchmark::State& state) {
  Data data(g_model);
  biomorph::OffscreenRenderer renderer(g_model, Options());
  const int steps = StepsPerFrame();
  for (auto _ : state) {
    state.PauseTiming();
    for (int i = 0; i < steps; ++i) mj_step(g_model, data.d);
    state.ResumeTiming();
    benchmark::DoNotOptimize(renderer.Render(g_model, data.d).data());
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Render)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();

void BM_RenderEncode(benchmark::State& state) {
  Data data(g_model);
  biomorph::OffscreenRenderer renderer(g_model, Options());
  const std::string path = g_tmpdir + "/bench.mp4";
  biomorph::VideoWriter video(path, renderer.width(), renderer.height(), g_config.fps);
  const int steps = StepsPerFrame();
  const auto start = Clock::now();
  for (auto _ : state) {
    state.PauseTiming();
    for (int i = 0; i < steps; ++i) mj_step(g_model, data.d);
    state.ResumeTiming();
    video.WriteFrame(renderer.Render(g_model, data.d));
  }
  video.Close();  // flushes the encoder's lookahead
  const double wall = Seconds(start, Clock::now());
  std::remove(path.c_str());
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["fps_incl_close"] = static_cast<double>(state.iterations()) / wall;
}
BENCHMARK(BM_RenderEncode)->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();

// ---- side by side with MuJoCo's Python renderer ----------------------------------------------

// The figures of one simulate+render run (the key=value line mujoco_renderer_fps.py prints).
struct RunFigures {
  long frames = 0;
  double setup = 0;          // s, model load to ready renderer
  double render = 0;         // s, sum over frames of scene update + render + read-back
  double render_median = 0;  // s per frame
  double loop = 0;           // s, the whole simulate+render (+encode) loop
  std::string note;
};

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// biomorph: simulate `seconds`, render at the frame clock (the instants mujoco_renderer_fps.py uses
// too), optionally encode to H.264.
RunFigures RunBiomorph(bool encode) {
  RunFigures f;
  const auto start = Clock::now();
  char err[1000] = "";
  mjModel* m = mj_loadXML(g_config.model.c_str(), nullptr, err, sizeof err);
  if (m == nullptr) throw std::runtime_error(std::string("cannot load the model: ") + err);
  Data data(m);
  std::unique_ptr<biomorph::VideoWriter> video;
  {
    biomorph::OffscreenRenderer renderer(m, Options());
    const std::string path = g_tmpdir + "/side_by_side.mp4";
    if (encode) video = std::make_unique<biomorph::VideoWriter>(path, renderer.width(), renderer.height(), g_config.fps);
    f.setup = Seconds(start, Clock::now());
    biomorph::FrameClock clock(g_config.fps);
    std::vector<double> per_frame;
    const auto loop_start = Clock::now();
    while (data.d->time < g_config.seconds) {
      for (int n = clock.Take(data.d->time); n > 0; --n) {
        const auto t0 = Clock::now();
        const std::vector<uint8_t>& rgb = renderer.Render(m, data.d);
        per_frame.push_back(Seconds(t0, Clock::now()));
        if (video) video->WriteFrame(rgb);
      }
      mj_step(m, data.d);
    }
    if (video) video->Close();
    f.loop = Seconds(loop_start, Clock::now());
    f.frames = static_cast<long>(per_frame.size());
    for (double t : per_frame) f.render += t;
    f.render_median = Median(per_frame);
    std::remove(path.c_str());
  }
  mj_deleteModel(m);
  return f;
}

// Runs argv (no shell) with stdin from /dev/null and stdout+stderr into a file; returns the output.
std::string Run(const std::vector<std::string>& args, int* status) {
  const std::string log = g_tmpdir + "/run.log";
  std::vector<std::string> a = args;
  std::vector<char*> argv;
  for (std::string& s : a) argv.push_back(s.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  // In the scratch directory: a MuJoCo error writes MUJOCO_LOG.TXT into the working directory.
  posix_spawn_file_actions_addchdir_np(&fa, g_tmpdir.c_str());
  pid_t pid;
  const int rc = posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    *status = -1;
    return std::string("cannot run ") + args[0] + ": " + std::strerror(rc);
  }
  while (waitpid(pid, status, 0) < 0 && errno == EINTR) {
  }
  std::string out;
  if (FILE* f = std::fopen(log.c_str(), "r")) {
    char buf[512];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0 && out.size() < 16384) out.append(buf, n);
    std::fclose(f);
  }
  std::remove(log.c_str());
  std::remove((g_tmpdir + "/MUJOCO_LOG.TXT").c_str());
  return out;
}

RunFigures RunMujocoPython() {
  char number[64];
  auto text = [&](double v) {
    std::snprintf(number, sizeof number, "%.10g", v);
    return std::string(number);
  };
  const std::vector<std::string> cmd = {g_config.python,
                                        BIOMORPH_RENDER_BENCH_SCRIPT,
                                        "--model=" + g_config.model,
                                        std::string("--plugin=") + BIOMORPH_PLUGIN_LIBRARY,
                                        "--width=" + std::to_string(g_config.width),
                                        "--height=" + std::to_string(g_config.height),
                                        "--fps=" + text(g_config.fps),
                                        "--seconds=" + text(g_config.seconds)};
  int status = 0;
  const std::string out = Run(cmd, &status);
  RunFigures f;
  std::map<std::string, std::string> kv;
  std::istringstream words(out);
  for (std::string w; words >> w;) {
    const size_t eq = w.find('=');
    if (eq != std::string::npos) kv[w.substr(0, eq)] = w.substr(eq + 1);
  }
  if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0) || kv.count("frames") == 0) {
    std::string one_line = out;
    std::replace(one_line.begin(), one_line.end(), '\n', ' ');
    f.note = "failed: " + one_line.substr(0, 300);
    return f;
  }
  f.frames = std::atol(kv["frames"].c_str());
  f.setup = std::atof(kv["setup_s"].c_str());
  f.render = std::atof(kv["render_s"].c_str());
  f.render_median = 1e-3 * std::atof(kv["render_median_ms"].c_str());
  f.loop = std::atof(kv["loop_s"].c_str());
  f.note = "mujoco " + kv["mujoco"] + ", " + kv["renderer"] + " renderer";
  return f;
}

void PrintRow(const char* what, const RunFigures& f) {
  if (f.frames > 0) {
    std::printf("  %-38s %6ld %8.2f %9.1f %7.2f %9.2f %7.2f  %s\n", what, f.frames, f.setup, 1e3 * f.render_median,
                f.frames / f.render, f.loop, f.frames / f.loop, f.note.c_str());
  } else {
    std::printf("  %-38s %6s %8s %9s %7s %9s %7s  %s\n", what, "-", "-", "-", "-", "-", "-", f.note.c_str());
  }
  std::fflush(stdout);
}

void SideBySide() {
  std::printf("\nSide by side: %s, %dx%d, frames at %.4g fps over %.4g s simulated\n", g_config.model.c_str(),
              g_config.width, g_config.height, g_config.fps, g_config.seconds);
  std::printf("  %-38s %6s %8s %9s %7s %9s %7s\n", "", "frames", "setup s", "median ms", "fps", "loop s", "loop fps");
  std::printf("  (median ms and fps: scene update + render + read-back per frame; loop: simulate + render [+ encode])\n");
  PrintRow("biomorph OffscreenRenderer", RunBiomorph(false));
  PrintRow("biomorph OffscreenRenderer + H.264 MP4", RunBiomorph(true));
  if (g_config.run_python) {
    PrintRow("MuJoCo Python mujoco.Renderer (OSMesa)", RunMujocoPython());
  }
}

}  // namespace

int main(int argc, char** argv) {
  try {
    ParseOwnFlags(&argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "render_bench: %s\n", e.what());
    return 2;
  }
  char err[1000] = "";
  g_model = mj_loadXML(g_config.model.c_str(), nullptr, err, sizeof err);
  if (g_model == nullptr) {
    std::fprintf(stderr, "render_bench: cannot load model '%s': %s\n", g_config.model.c_str(), err);
    return 2;
  }
  char tmpl[] = "/tmp/biomorph-render-bench-XXXXXX";
  if (mkdtemp(tmpl) == nullptr) {
    std::fprintf(stderr, "render_bench: mkdtemp failed\n");
    return 2;
  }
  g_tmpdir = tmpl;
  std::printf("model: %s  size %dx%d  fps %.4g  MuJoCo %s\n", g_config.model.c_str(), g_config.width,
              g_config.height, g_config.fps, mj_versionString());
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  int rc = 0;
  try {
    benchmark::RunSpecifiedBenchmarks();
    if (g_config.side_by_side) SideBySide();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "render_bench: %s\n", e.what());
    rc = 1;
  }
  benchmark::Shutdown();
  rmdir(g_tmpdir.c_str());
  mj_deleteModel(g_model);
  return rc;
}
