// `biomorph simulate MODEL`: load the model with the plugin (and its controller, if the model
// configures one), simulate, render a video with overlays, log, plot, and print a summary.
#pragma once

#include <array>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

namespace biomorph {

struct SimulateOptions {
  std::string model;
  double duration = 4.0;        // s of simulated time
  std::string out;              // output folder; default out/<model stem>
  std::string video;            // default <out>/video.mp4; "none" disables; a %05d pattern writes PNGs
  std::string log;              // default <out>/log.csv; "none" disables
  std::string snapshot;         // a PNG of the last frame, optional
  double fps = 30.0;
  int width = 0, height = 0;    // 0: the model's offscreen size
  std::string camera;           // a named camera of the model
  std::optional<std::array<double, 3>> lookat;
  std::optional<double> distance, azimuth, elevation;
  int log_every = 0;            // steps between log rows; 0: the steps in one control period (or 1 ms)
  bool no_controller = false;
  bool no_forces = false, no_tendons = false, no_text = false;
  bool no_plots = false;
  bool quiet = false;
};

void AddSimulateCommand(CLI::App& app, SimulateOptions& options);
int RunSimulate(const SimulateOptions& options);  // throws CliError

}  // namespace biomorph
