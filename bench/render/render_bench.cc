// Render and render+encode throughput of biomorph::render, and a side-by-side run of Debian's
// mujoco-record on the same model at the same size.
//
//   render_bench [--model=PATH] [--width=640] [--height=480] [--fps=30] [--seconds=2]
//                [--samples=N] [--no_record] [Google Benchmark flags]
//
// Wall-clock time is what counts (OSMesa's llvmpipe renders in its own threads), so the
// benchmarks use real time; "fps" is frames per wall-clock second.
//
// Default model: the first models/*.xml with "hand" in its name, else the first models/*.xml,
// else tests/render/scene.xml. The model is simulated with plain MuJoCo (no plugin callbacks).
#include <benchmark/benchmark.h>
#include <dirent.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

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
  int samples = -1;  // multisamples; -1: the model's offsamples (mujoco-record always uses the model's)
  bool record = true;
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
      g_config.width = std::atoi(v);
    } else if (const char* v = value("--height=")) {
      g_config.height = std::atoi(v);
    } else if (const char* v = value("--fps=")) {
      g_config.fps = std::atof(v);
    } else if (const char* v = value("--seconds=")) {
      g_config.seconds = std::atof(v);
    } else if (const char* v = value("--samples=")) {
      g_config.samples = std::atoi(v);
    } else if (a == "--no_record") {
      g_config.record = false;
    } else {
      argv[out++] = argv[i];
    }
  }
  *argc = out;
  if (g_config.model.empty()) g_config.model = DefaultModel();
}

struct Data {
  mjData* d;
  explicit Data(const mjModel* m) : d(mj_makeData(m)) { mj_forward(m, d); }
  ~Data() { mj_deleteData(d); }
};

biomorph::RenderOptions Options() {
  biomorph::RenderOptions o;  // default free camera, as mujoco-record uses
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

// ---- side-by-side run against mujoco-record -------------------------------------------------

struct RunResult {
  bool ok = false;
  double wall = 0;
  std::string output;
};

// Runs argv with stdin from /dev/null, stdout+stderr to a file; extra_env is prepended to environ.
RunResult Run(const std::vector<std::string>& args, const std::vector<std::string>& extra_env = {}) {
  RunResult r;
  const std::string log = g_tmpdir + "/run.log";
  std::vector<std::string> a = args, env = extra_env;
  std::vector<char*> argv, envp;
  for (std::string& s : a) argv.push_back(s.data());
  argv.push_back(nullptr);
  for (std::string& s : env) envp.push_back(s.data());
  for (char** e = environ; *e != nullptr; ++e) envp.push_back(*e);
  envp.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  // Run in the scratch directory: mujoco-record's errors write MUJOCO_LOG.TXT into its cwd.
  posix_spawn_file_actions_addchdir_np(&fa, g_tmpdir.c_str());
  pid_t pid;
  const auto start = Clock::now();
  const int rc = posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    r.output = std::string("cannot run ") + args[0] + ": " + std::strerror(rc);
    return r;
  }
  int status = 0;
  waitpid(pid, &status, 0);
  r.wall = Seconds(start, Clock::now());
  if (FILE* f = std::fopen(log.c_str(), "r")) {
    char buf[512];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0 && r.output.size() < 4096) r.output.append(buf, n);
    std::fclose(f);
  }
  std::remove(log.c_str());
  // mujoco-record returns 1 on success (its main ends with "return 1").
  r.ok = WIFEXITED(status);
  return r;
}

long FileSize(const std::string& path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0 ? static_cast<long>(st.st_size) : -1;
}

void PrintRow(const char* what, long frames, double wall, const std::string& note) {
  if (frames > 0 && wall > 0) {
    std::printf("  %-40s %7ld %9.3f %8.1f  %s\n", what, frames, wall, frames / wall, note.c_str());
  } else {
    std::printf("  %-40s %7s %9s %8s  %s\n", what, "-", "-", "-", note.c_str());
  }
}

void CompareWithMujocoRecord() {
  const int W = g_config.width, H = g_config.height;
  std::printf("\nSide by side: %s, %dx%d, %.4g fps, %.4g s simulated (wall time includes set-up)\n",
              g_config.model.c_str(), W, H, g_config.fps, g_config.seconds);
  std::printf("  %-40s %7s %9s %8s\n", "", "frames", "wall [s]", "fps");

  // biomorph: simulate, render at the frame clock, encode H.264 MP4.
  {
    const auto start = Clock::now();
    Data data(g_model);
    biomorph::OffscreenRenderer renderer(g_model, Options());
    const std::string path = g_tmpdir + "/side_by_side.mp4";
    biomorph::VideoWriter video(path, W, H, g_config.fps);
    biomorph::FrameClock clock(g_config.fps);
    while (data.d->time < g_config.seconds) {
      for (int n = clock.Take(data.d->time); n > 0; --n) video.WriteFrame(renderer.Render(g_model, data.d));
      mj_step(g_model, data.d);
    }
    video.Close();
    PrintRow("biomorph: simulate+render+H.264 MP4", video.frames(), Seconds(start, Clock::now()), "");
    std::remove(path.c_str());
  }

  // mujoco-record sizes its offscreen buffer from the model: give it a binary copy of the model
  // (assets included) with offwidth x offheight set to the benchmark size.
  const std::string mjb = g_tmpdir + "/model.mjb", rgb = g_tmpdir + "/record.rgb";
  mjModel* sized = mj_copyModel(nullptr, g_model);
  sized->vis.global.offwidth = W;
  sized->vis.global.offheight = H;
  if (g_config.samples >= 0) sized->vis.quality.offsamples = g_config.samples;
  mj_saveModel(sized, mjb.c_str(), nullptr, 0);
  mj_deleteModel(sized);
  char seconds[32], fps[32];
  std::snprintf(seconds, sizeof seconds, "%.10g", g_config.seconds);
  std::snprintf(fps, sizeof fps, "%.10g", g_config.fps);
  const std::vector<std::string> cmd = {"mujoco-record", mjb, seconds, fps, rgb};
  RunResult rec = Run(cmd);
  std::string note = "renders to raw bottom-up RGB (and reads depth), no encoding";
  if (FileSize(rgb) <= 0 && rec.output.find("GLFW") != std::string::npos) {
    // No X display: rerun with the GLFW -> OSMesa shim.
    std::remove(rgb.c_str());
    rec = Run(cmd, {std::string("LD_PRELOAD=") + BIOMORPH_GLFW_SHIM});
    note += "; via GLFW->OSMesa LD_PRELOAD shim (no X display)";
  }
  const long bytes = FileSize(rgb);
  const long frames = bytes > 0 ? bytes / (3L * W * H) : 0;
  if (!rec.ok || frames <= 0) {
    std::string out = rec.output;
    std::replace(out.begin(), out.end(), '\n', ' ');
    PrintRow("mujoco-record", 0, 0, "failed: " + out.substr(0, 200));
  } else {
    PrintRow("mujoco-record: simulate+render+raw RGB", frames, rec.wall, note);
    // The same H.264 settings as VideoWriter on its raw output (rows bottom-up: vflip).
    const std::string mp4 = g_tmpdir + "/record.mp4";
    char size[32];
    std::snprintf(size, sizeof size, "%dx%d", W, H);
    const RunResult enc = Run({"ffmpeg", "-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt",
                               "rgb24", "-video_size", size, "-framerate", fps, "-i", rgb, "-vf", "vflip", "-c:v",
                               "libx264", "-preset", "medium", "-crf", "18", "-pix_fmt", "yuv420p", "-movflags",
                               "+faststart", mp4});
    if (enc.ok && FileSize(mp4) > 0) {
      PrintRow("mujoco-record + ffmpeg H.264 afterwards", frames, rec.wall + enc.wall, "sum of both wall times");
    }
    std::remove(mp4.c_str());
  }
  std::remove(rgb.c_str());
  std::remove(mjb.c_str());
  std::remove((g_tmpdir + "/MUJOCO_LOG.TXT").c_str());
}

}  // namespace

int main(int argc, char** argv) {
  ParseOwnFlags(&argc, argv);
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
  std::printf("model: %s  size %dx%d  fps %.4g\n", g_config.model.c_str(), g_config.width, g_config.height,
              g_config.fps);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  int rc = 0;
  try {
    benchmark::RunSpecifiedBenchmarks();
    if (g_config.record) CompareWithMujocoRecord();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "render_bench: %s\n", e.what());
    rc = 1;
  }
  benchmark::Shutdown();
  rmdir(g_tmpdir.c_str());
  mj_deleteModel(g_model);
  return rc;
}
