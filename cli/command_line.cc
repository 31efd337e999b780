#include "cli/command_line.h"

#include <cmath>
#include <sstream>

#include <CLI/CLI.hpp>
#include <mujoco/mujoco.h>

#include "cli/cli_error.h"
#include "plugin/mujoco/config.h"
#include "plugin/mujoco/register.h"

namespace biomorph {
namespace {

// A finite number, above zero if `positive` ("nan", "inf" and overflowing numbers are refused).
CLI::Validator FiniteNumber(bool positive) {
  return CLI::Validator(
      [positive](std::string& text) -> std::string {
        std::istringstream in(text);
        double x = 0.0;
        if (!(in >> x) || !in.eof() || !std::isfinite(x) || (positive && !(x > 0.0))) {
          return std::string("must be a finite number") + (positive ? " > 0" : "") + ", not " + text;
        }
        return "";
      },
      positive ? "FINITE > 0" : "FINITE");
}
const CLI::Validator kFinitePositive = FiniteNumber(true);
const CLI::Validator kFinite = FiniteNumber(false);

const CLI::Validator kPositiveInteger(
    [](std::string& text) -> std::string {
      std::istringstream in(text);
      long x = 0;
      if (!(in >> x) || !in.eof() || x < 1 || x > 1000000000) return "must be an integer >= 1, not " + text;
      return "";
    },
    "INTEGER >= 1");

void AddSet(CLI::App* cmd, std::vector<std::string>& set) {
  cmd->add_option("--set", set,
                  "override a key before the model compiles: ELEMENT.KEY=VALUE, ELEMENT a plugin instance or "
                  "`controller` (repeatable; e.g. --set f1_tip.friction=0.8 --set controller.kp=400)")
      ->allow_extra_args(false)
      ->take_all();
}

void AddSimulate(CLI::App& app, SimulateOptions& o) {
  CLI::App* cmd = app.add_subcommand("simulate", "simulate a model, write its video, log and plots");
  cmd->add_option("model", o.model, "MJCF model with biomorph plugins")->required();
  cmd->add_option("--duration", o.duration, "simulated seconds (at least one timestep, at most 1e6)")
      ->capture_default_str()->check(kFinitePositive);
  cmd->add_option("--out", o.out, "output folder (default out/<model name>)");
  cmd->add_option("--video", o.video, "video path (.mp4), a PNG pattern such as frames/f_%05d.png, or none");
  cmd->add_option("--log", o.log, "CSV log path, or none (default <out>/log.csv)");
  cmd->add_option("--snapshot", o.snapshot, "also write the last frame as a PNG");
  cmd->add_option("--summary", o.summary, "the run's verdict and figures as JSON, or none (default summary.json beside the log)");
  AddSet(cmd, o.set);
  cmd->add_option("--fps", o.fps, "video frames per simulated second (at most 1000 and one per timestep)")
      ->capture_default_str()->check(kFinitePositive);
  cmd->add_option("--width", o.width, "image width (default: the model's offwidth; at most 8192)")
      ->check(CLI::Range(0, kMaxImageSize));
  cmd->add_option("--height", o.height, "image height (default: the model's offheight; at most 8192)")
      ->check(CLI::Range(0, kMaxImageSize));
  cmd->add_option("--camera", o.camera, "a named camera of the model");
  // A std::array<double, 3> takes its three numbers by itself (expected(3) would ask for three arrays).
  cmd->add_option("--lookat", o.lookat, "free camera: point looked at (x y z, m)")->check(kFinite);
  cmd->add_option("--distance", o.distance, "free camera: distance (m)")->check(kFinitePositive);
  cmd->add_option("--azimuth", o.azimuth, "free camera: azimuth (deg)")->check(kFinite);
  cmd->add_option("--elevation", o.elevation, "free camera: elevation (deg)")->check(kFinite);
  cmd->add_option("--log-every", o.log_every, "physics steps between log rows, >= 1 (default: one control period)")
      ->check(kPositiveInteger);
  cmd->add_flag("--no-controller", o.no_controller, "run the plant alone (motors held at their initial commands)");
  cmd->add_option("--force-scale", o.force_scale,
                  "force arrow length per newton, m/N (default: the model's, shortened so that an arrow at the "
                  "largest contact fmax spans at most 0.3 <statistic extent>)")
      ->check(kFinitePositive);
  cmd->add_flag("--no-force-arrows", o.no_forces, "no contact force arrows in the video");
  cmd->add_flag("--no-tendon-colors", o.no_tendons, "no tension colours in the video");
  cmd->add_flag("--no-text", o.no_text, "no status line and no legend in the video");
  cmd->add_flag("--no-plots", o.no_plots, "do not run scripts/plot_log.py on the log");
  cmd->add_flag("--quiet", o.quiet, "no progress bar");
}

void AddAnalyze(CLI::App& app, AnalyzeOptions& o) {
  CLI::App* cmd = app.add_subcommand("analyze", "force distribution at the initial configuration");
  cmd->add_option("model", o.model, "MJCF model with biomorph plugins and a biomorph:controller element")->required();
  cmd->add_flag("--json", o.json, "machine-readable output");
  AddSet(cmd, o.set);
  cmd->add_flag("--preload", o.preload,
                "print only the commanded forces and tensions as the plugin's preload keys (JSON)");
}

// Every argument after `sweep` (its --help too) is passed on to python -m biomorph.sweep.
CLI::App* AddSweep(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("sweep", "run a design study: STUDY.toml --out DIR [--workers N] [--ray ADDRESS]");
  cmd->prefix_command();
  cmd->set_help_flag();
  return cmd;
}

}  // namespace

void CheckSimulateOptions(const SimulateOptions& o) {
  if (!(o.duration <= kMaxDuration)) {
    throw CliError(kExitUsage, "--duration " + FormatNumber(o.duration) + " s is beyond the cap of 1e6 s");
  }
  if (!(o.fps <= kMaxFps)) throw CliError(kExitUsage, "--fps " + FormatNumber(o.fps) + " is beyond the cap of 1000");
  if (!o.camera.empty() && (o.lookat || o.distance || o.azimuth || o.elevation)) {
    throw CliError(kExitUsage, "--camera " + o.camera +
                                   " is a model camera; --lookat, --distance, --azimuth and --elevation apply only "
                                   "to the free camera");
  }
}

ParsedCommandLine ParseCommandLine(int argc, const char* const* argv) {
  ParsedCommandLine parsed;
  CLI::App app{"biomorph: biomorphic hands on MuJoCo (rolling virtual-spring contacts, elastic tendons)"};
  app.set_version_flag("--version", std::string("biomorph ") + BIOMORPH_VERSION + ", built for MuJoCo " +
                                        BuiltMujocoVersionString() + " (running libmujoco " + mj_versionString() + ")");
  app.require_subcommand(1);
  AddSimulate(app, parsed.simulate);
  AddAnalyze(app, parsed.analyze);
  CLI::App* sweep = AddSweep(app);
  try {
    app.parse(argc, argv);
    if (app.got_subcommand("simulate")) {
      parsed.command = Command::kSimulate;
      CheckSimulateOptions(parsed.simulate);
    } else if (app.got_subcommand("analyze")) {
      parsed.command = Command::kAnalyze;
    } else if (app.got_subcommand("sweep")) {
      parsed.command = Command::kSweep;
      parsed.sweep.args = sweep->remaining();
    }
  } catch (const CLI::ParseError& e) {
    // --help and --version end the parse too (CLI11's exit code 0, their text on `out`).
    std::ostringstream out, err;
    const bool ok = app.exit(e, out, err) == 0;
    parsed.exit_code = ok ? 0 : static_cast<int>(kExitUsage);
    parsed.message = ok ? out.str() : Shortened(OneLine(err.str()), 300);
  } catch (const CliError& e) {
    parsed.exit_code = e.code();
    parsed.message = e.what();
  }
  return parsed;
}

}  // namespace biomorph
