// The command line of `biomorph`: the options of each command, their CLI11 definitions, the checks
// that need no model, and the parse (shared by main and the argument fuzzer, tests/fuzz). Every
// bad argument is a one-line error with exit code 2 (kExitUsage).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace biomorph {

// Caps that keep a run bounded (README.md, "Command line").
inline constexpr double kMaxDuration = 1e6;  // s of simulated time
inline constexpr double kMaxFps = 1000.0;    // frames per simulated second
inline constexpr int kMaxImageSize = 8192;   // pixels, each of width and height

struct SimulateOptions {
  std::string model;
  double duration = 4.0;        // s of simulated time, in [timestep, kMaxDuration]
  std::string out;              // output folder; default out/<model stem>
  std::string video;            // default <out>/video.mp4; "none" disables; a %05d pattern writes PNGs
  std::string log;              // default <out>/log.csv; "none" disables
  std::string snapshot;         // a PNG of the last frame, optional
  std::string summary;          // default summary.json beside the log (or in <out>); "none" disables
  std::vector<std::string> set; // ELEMENT.KEY=VALUE overrides of plugin and controller keys
  double fps = 30.0;            // in (0, min(kMaxFps, 1 / timestep)]
  int width = 0, height = 0;    // 0: the model's offscreen size; at most kMaxImageSize
  std::string camera;           // a named camera of the model
  std::optional<std::array<double, 3>> lookat;
  std::optional<double> distance, azimuth, elevation;
  std::optional<int> log_every; // steps between log rows (>= 1); default: the steps of one control period (or 1 ms)
  bool no_controller = false;
  std::optional<double> force_scale;  // m/N of the force arrows (> 0); default: FittedForceArrowScale (visualize.h)
  bool no_forces = false, no_tendons = false, no_text = false;
  bool no_plots = false;
  bool quiet = false;
};

struct AnalyzeOptions {
  std::string model;
  std::vector<std::string> set; // ELEMENT.KEY=VALUE overrides
  bool json = false;
  bool preload = false;
};

// `biomorph sweep ...`: the arguments go on to python -m biomorph.sweep as they are (cli/sweep_command.h).
struct SweepArguments {
  std::vector<std::string> args;
};

enum class Command { kNone, kSimulate, kAnalyze, kSweep };

struct ParsedCommandLine {
  Command command = Command::kNone;
  SimulateOptions simulate;
  AnalyzeOptions analyze;
  SweepArguments sweep;
  // Set when the program must stop after the parse: 0 for --help / --version (their text in
  // `message`, for standard output), kExitUsage for a bad command line (`message` is the error).
  std::optional<int> exit_code;
  std::string message;
};

// Parses argv (argv[0] is the program) and checks what needs no model. Never throws.
ParsedCommandLine ParseCommandLine(int argc, const char* const* argv);

// The checks of SimulateOptions that need no model (finite numbers, caps, a camera given one way).
// Throws CliError(kExitUsage).
void CheckSimulateOptions(const SimulateOptions& options);

}  // namespace biomorph
