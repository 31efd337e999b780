#include "cli/simulate_command.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>

#include <nlohmann/json.hpp>

#include "cli/cli_error.h"
#include "cli/interrupt.h"
#include "cli/model_session.h"
#include "cli/output_paths.h"
#include "cli/run_program.h"
#include "cli/run_summary.h"
#include "cli/simulation_log.h"
#include "controller/mujoco/plant_monitor.h"
#include "controller/mujoco/run_checks.h"
#include "plugin/mujoco/config.h"
#include "plugin/mujoco/plant.h"
#include "plugin/mujoco/visualize.h"
#include "render/force_legend_overlay.h"
#include "render/frame_clock.h"
#include "render/frame_sink.h"
#include "render/offscreen_renderer.h"
#include "render/png_sequence_writer.h"
#include "render/png_writer.h"
#include "render/status_text_overlay.h"
#include "render/tendon_tension_overlay.h"

namespace biomorph {
namespace fs = std::filesystem;

namespace {

std::string PlotScript() {
  for (const char* dir : {BIOMORPH_SOURCE_SCRIPTS_DIR, BIOMORPH_INSTALLED_SCRIPTS_DIR}) {
    const std::string path = std::string(dir) + "/plot_log.py";
    if (fs::exists(path)) return path;
  }
  return "";
}

class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled && isatty(fileno(stderr))) {}
  void Show(double fraction, double sim_time, double rtf) {
    if (!enabled_) return;
    const int percent = static_cast<int>(fraction * 100.0);
    if (percent == last_) return;
    last_ = percent;
    const int filled = percent * 30 / 100;
    std::fprintf(stderr, "\r[%.*s%*s] %3d%%  t = %.3f s  %.2fx real time", filled,
                 "##############################", 30 - filled, "", percent, sim_time, rtf);
    std::fflush(stderr);
  }
  void Done() {
    if (enabled_) std::fprintf(stderr, "\n");
  }

 private:
  bool enabled_;
  int last_ = -1;
};

}  // namespace

int RunSimulate(const SimulateOptions& o) {
  const fs::path model_path(o.model);
  const fs::path out = o.out.empty() ? fs::path("out") / model_path.stem() : fs::path(o.out);
  const std::string video = o.video.empty() ? (out / "video.mp4").string() : o.video;
  const std::string log_path = o.log.empty() ? (out / "log.csv").string() : o.log;
  const std::string summary_path =
      !o.summary.empty()     ? o.summary
      : log_path != "none" ? (fs::path(log_path).parent_path() / "summary.json").string()
                             : (out / "summary.json").string();

  // The model first: nothing is created for a run that cannot start.
  ModelSession session(o.model, !o.no_controller, o.set);
  const mjModel* m = session.model.get();
  mjData* d = session.data;
  const Plant& plant = *session.plant;
  HandController* controller = session.controller.get();
  const double dt = m->opt.timestep;
  if (o.duration < dt) {
    throw CliError(kExitUsage, "--duration " + FormatNumber(o.duration) + " s is shorter than one timestep (" +
                                   FormatNumber(dt) + " s of " + o.model + ")");
  }
  const std::string preload_warning = session.PreloadMismatch();
  if (!preload_warning.empty()) std::fprintf(stderr, "warning: %s: %s\n", o.model.c_str(), preload_warning.c_str());
  if (controller && !controller->update().bodies_left_out().empty()) {
    std::fprintf(stderr,
                 "warning: %s: %s not joined to the controller's object \"%s\" by any chain of biomorph contacts: "
                 "the controller leaves them alone\n",
                 o.model.c_str(), controller->update().bodies_left_out().c_str(), controller->settings().object.c_str());
  }

  // The outputs: never an input, only regular files replaced, their folders made and held.
  std::vector<std::pair<std::string, std::string>> outputs;  // option, path
  if (video != "none") outputs.push_back({"--video", video});
  if (log_path != "none") {
    outputs.push_back({"--log", log_path});
    outputs.push_back({"--log (its sidecar)", SimulationLog::SidecarPath(log_path)});
  }
  if (summary_path != "none") outputs.push_back({"--summary", summary_path});
  if (!o.snapshot.empty()) outputs.push_back({"--snapshot", o.snapshot});
  OutputFolders folders;
  for (const auto& [option, path] : outputs) {
    if (!IsSequencePattern(path)) CheckOutput(option, path, o.model);
    EnsureFolder(path);
    folders.Claim(path);
  }
  InterruptGuard interrupts;

  // Rendering.
  std::unique_ptr<OffscreenRenderer> renderer;
  std::unique_ptr<FrameSink> sink;
  std::shared_ptr<TendonTensionOverlay> tendon_colors;
  std::shared_ptr<StatusTextOverlay> status;
  const bool rendering = video != "none" || !o.snapshot.empty();
  if (rendering) {
    RenderOptions ro;
    ro.width = o.width;
    ro.height = o.height;
    ro.camera.name = o.camera;
    ro.camera.lookat = o.lookat;
    ro.camera.distance = o.distance;
    ro.camera.azimuth = o.azimuth;
    ro.camera.elevation = o.elevation;
    try {
      renderer = std::make_unique<OffscreenRenderer>(m, ro);
    } catch (const std::invalid_argument& e) {
      throw CliError(kExitUsage, e.what());
    }
    // The contact force arrows are the plugin's own (its visualize callback, in mjv_updateScene),
    // at --force-scale or the model's scale fitted to its largest finite fmax.
    renderer->vis_options().flags[mjVIS_CONTACTFORCE] = o.no_forces ? 0 : 1;
    double largest_fmax = 0;
    for (int j = 0; j < plant.num_contacts(); ++j) {
      const double fmax = plant.contact(d, j).constants->config.fmax;
      if (std::isfinite(fmax)) largest_fmax = std::max(largest_fmax, fmax);
    }
    const double force_scale = o.force_scale ? *o.force_scale : FittedForceArrowScale(m, largest_fmax);
    if (o.force_scale || force_scale > 0) {
      try {
        SetForceArrowScale(session.model.get(), force_scale);
      } catch (const std::invalid_argument& e) {
        throw CliError(kExitUsage, "--force-scale: " + std::string(e.what()) + " (" + o.model + ")");
      }
    }
    // Their legend and the margin colours' (with the status line: --no-text), for what is drawn.
    const bool arrows = !o.no_forces && plant.num_contacts() > 0;
    const bool colours = arrows || (!o.no_tendons && plant.num_tendons() > 0);
    if (!o.no_text && colours) renderer->AddOverlay(std::make_shared<ForceLegendOverlay>(arrows, colours));
    if (!o.no_tendons) {
      tendon_colors = std::make_shared<TendonTensionOverlay>();
      tendon_colors->tensions().resize(plant.num_tendons());
      renderer->AddOverlay(tendon_colors);
    }
    if (!o.no_text) {
      status = std::make_shared<StatusTextOverlay>();
      renderer->AddOverlay(status);
    }
    if (video != "none") {
      try {
        sink = OpenFrameSink(video, renderer->width(), renderer->height(), o.fps);
      } catch (const std::invalid_argument& e) {
        throw CliError(kExitUsage, e.what());
      }
    }
  }

  PlantMonitor monitor(m, d);
  std::unique_ptr<SimulationLog> log;
  if (log_path != "none") log = std::make_unique<SimulationLog>(log_path, m, d, plant, controller);
  int log_every = 0;
  if (o.log_every) {
    log_every = *o.log_every;
  } else {
    const double period = controller ? 1.0 / controller->settings().rate : 1e-3;
    log_every = std::max(1, static_cast<int>(std::lround(period / m->opt.timestep)));
  }

  auto draw = [&]() {
    if (tendon_colors) {
      for (int h = 0; h < plant.num_tendons(); ++h) {
        const TendonView t = plant.tendon(d, h);
        tendon_colors->tensions()[h] = {t.constants->config.tendon, t.tension(), t.constants->config.tmin,
                                        t.constants->config.tmax};
      }
    }
    if (status) {
      if (controller) {
        status->set_tracking_error(controller->report().position_error, controller->report().orientation_error);
      } else {
        status->set_tracking_error(NAN);
      }
    }
    return renderer->Render(m, d);
  };

  FrameClock clock(o.fps, d->time);
  const double start_time = d->time;
  const double end_time = d->time + o.duration;
  const long steps = std::lround(o.duration / m->opt.timestep);
  ProgressBar progress(!o.quiet);
  double render_seconds = 0.0;
  const auto wall_start = std::chrono::steady_clock::now();
  auto seconds_since = [](std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  auto take_frames = [&]() {
    if (!sink) return;
    // Frames cover [t_k, t_k + 1/fps): the instant at the end of the run starts no frame, so a
    // run of duration T writes T * fps frames (rounded), and at least the first one.
    const int due = clock.Take(std::max(start_time, std::min(d->time, end_time - 0.5 / o.fps)));
    if (due <= 0) return;
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<uint8_t>& rgb = draw();
    for (int k = 0; k < due; ++k) sink->WriteFrame(rgb);
    render_seconds += seconds_since(t0);
  };

  RunChecks checks(m, d, controller != nullptr, controller ? controller->settings().verdict : VerdictSettings{});
  WarningLog warnings;
  monitor.Observe(m, d);
  checks.ObserveStep(d, monitor);
  if (log) log->WriteRow(m, d, monitor);
  take_frames();
  long step = 0;
  double time_before_step = d->time;
  int seen_attempts = 0, successful_updates = 0;
  bool diverged = false;
  for (; step < steps; ++step) {
    if (const int signal = InterruptSignal()) {
      throw CliError(kExitInterrupted, "interrupted by signal " + std::to_string(signal) + " at t = " +
                                           std::to_string(d->time) + " s; no output was kept");
    }
    time_before_step = d->time;
    const bool stepped = session.Step();
    monitor.Observe(m, d);
    if (!stepped || monitor.non_finite()) {
      // MuJoCo resets the state after a non-finite one: the step that started at
      // time_before_step is where it diverged, and nothing after it is recorded.
      diverged = true;
      checks.ObserveDivergence(time_before_step);
      break;
    }
    checks.ObserveStep(d, monitor);
    if (controller && controller->report().attempts != seen_attempts) {
      const ControlReport& r = controller->report();
      seen_attempts = r.attempts;
      successful_updates += r.ok;
      checks.ObserveUpdate(r);
      warnings.Add(r);
    }
    if (log && (step + 1) % log_every == 0) log->WriteRow(m, d, monitor);
    take_frames();
    if ((step & 63) == 0) {
      const double wall = seconds_since(wall_start);
      progress.Show(static_cast<double>(step + 1) / steps, d->time, wall > 0 ? d->time / wall : 0.0);
    }
  }
  progress.Show(diverged ? static_cast<double>(step) / steps : 1.0, diverged ? time_before_step : d->time, 0.0);
  progress.Done();
  const double wall = seconds_since(wall_start);
  const double end = diverged ? time_before_step : d->time;  // the last state recorded

  // Every output is kept, for a failed or diverged run too: they show what went wrong, up to it.
  // (After a divergence d holds MuJoCo's reset state, so no snapshot is drawn from it.)
  if (!o.snapshot.empty() && !diverged) WritePng(o.snapshot, draw(), renderer->width(), renderer->height());
  if (sink) sink->Close();
  nlohmann::json log_info{{"model", o.model},     {"timestep", m->opt.timestep}, {"steps", step},
                          {"log_every", log_every}, {"duration", end},            {"controller", controller != nullptr}};
  if (diverged) log_info["diverged_at"] = time_before_step;
  if (log) log->Close(log_info);

  // The figures.
  std::printf("simulated %.3f s in %ld steps (dt = %g s), %.2fx real time (%.2fx without rendering)\n", end, step,
              m->opt.timestep, end / wall, end / std::max(wall - render_seconds, 1e-9));
  std::printf("smallest contact margin: %+.4g N at %s (t = %.3f s)\n", monitor.worst_contact().value,
              monitor.worst_contact().where.c_str(), monitor.worst_contact().time);
  std::printf("smallest tendon margin:  %+.4g N at %s (t = %.3f s)\n", monitor.worst_tendon().value,
              monitor.worst_tendon().where.c_str(), monitor.worst_tendon().time);
  std::printf("steps with a separated contact: %d\n", monitor.separations());
  if (controller) {
    const ControlReport& r = controller->report();
    const TrackingSummary& t = checks.tracking();
    std::printf("tracking error: peak %.3f mm (t = %.3f s), %.3f deg (t = %.3f s); RMS %.3f mm, %.3f deg; final %.3f mm, "
                "%.3f deg\n",
                t.peak_position * 1e3, t.peak_position_time, t.peak_orientation * 180.0 / M_PI, t.peak_orientation_time,
                t.rms_position * 1e3, t.rms_orientation * 180.0 / M_PI, t.final_position * 1e3,
                t.final_orientation * 180.0 / M_PI);
    std::printf("control updates: %d (%d successful); dim E = %d\n", r.attempts, successful_updates,
                r.internal_dimension);
  }
  for (const WarningLog::Entry* w : warnings.Entries()) {
    std::printf("warning (%d updates, first at t = %.4f s%s): %s\n", w->count, w->first_time,
                w->worst_amount > 0.0 ? (", worst by " + FormatNumber(w->worst_amount) + " N").c_str() : "",
                w->message.c_str());
  }
  if (!preload_warning.empty()) std::printf("warning (at the start): %s\n", preload_warning.c_str());
  if (sink) std::printf("video: %s (%lld frames at %g fps)\n", video.c_str(), static_cast<long long>(sink->frames()), o.fps);
  if (log) std::printf("log: %s (%ld rows, one every %d steps)\n", log_path.c_str(), log->rows(), log_every);

  std::string plots;
  if (log && !o.no_plots) {
    const std::string script = PlotScript();
    if (script.empty()) {
      std::printf("plots: skipped (scripts/plot_log.py not found)\n");
    } else {
      plots = (fs::path(log_path).parent_path() / "plots").string();
      std::string error;
      const int status = RunProgram({BIOMORPH_PYTHON_FOR_PLOTS, script, log_path, "--out", plots}, &error);
      if (status != 0) {
        throw CliError(kExitRuntime, "plotting failed: " + std::string(BIOMORPH_PYTHON_FOR_PLOTS) + " " + script + " " +
                                         log_path + " --out " + plots + ": " +
                                         (status < 0 ? error : "exit status " + std::to_string(status)));
      }
      std::printf("plots: %s\n", plots.c_str());
    }
  }

  // The verdict.
  nlohmann::json summary = VerdictJson(checks);
  summary["model"] = o.model;
  summary["overrides"] = o.set;
  summary["duration"] = end;
  summary["requested_duration"] = o.duration;
  summary["timestep"] = m->opt.timestep;
  summary["steps"] = step;
  summary["wall_seconds"] = wall;
  summary["real_time_factor"] = end / wall;
  summary["exit_code"] = checks.passed() ? static_cast<int>(kExitOk) : static_cast<int>(kExitFailedCheck);
  summary["margins"] = {{"contact", {{"value", monitor.worst_contact().value},
                                     {"where", monitor.worst_contact().where},
                                     {"time", monitor.worst_contact().time}}},
                        {"tendon", {{"value", monitor.worst_tendon().value},
                                    {"where", monitor.worst_tendon().where},
                                    {"time", monitor.worst_tendon().time}}},
                        {"separated_steps", monitor.separations()}};
  if (controller) {
    summary["control"] = {{"updates", controller->report().attempts}, {"successful", successful_updates},
                          {"dim_E", controller->report().internal_dimension}};
  }
  summary["warnings"] = WarningsJson(warnings);
  if (!preload_warning.empty()) summary["preload_warning"] = preload_warning;
  summary["outputs"] = {{"video", sink ? video : ""}, {"log", log ? log_path : ""}, {"plots", plots},
                        {"snapshot", o.snapshot.empty() || diverged ? "" : o.snapshot}};
  if (summary_path != "none") {
    WriteTextFile(summary_path, summary.dump(2) + "\n");
    std::printf("summary: %s\n", summary_path.c_str());
  }
  const std::vector<const CheckOutcome*> failures = checks.failures();
  if (failures.empty()) {
    std::printf("verdict: PASS (%s)\n", controller ? "every plant bound held, tracking within its tolerance"
                                                    : "no controller: the state stayed finite");
    return kExitOk;
  }
  std::printf("verdict: %s\n", diverged ? "DIVERGED" : "FAIL");
  for (const CheckOutcome* f : failures) {
    std::printf("  %s: %ld violation(s); first %s; worst %s\n", ToString(f->kind), f->count,
                Describe(f->kind, f->first).c_str(), Describe(f->kind, f->worst).c_str());
  }
  return kExitFailedCheck;
}

}  // namespace biomorph
