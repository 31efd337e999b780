// `biomorph simulate MODEL`: load the model with the plugin (and its controller, if the model
// configures one), simulate, render a video with overlays, log, plot, and print a summary.
#pragma once

#include "cli/command_line.h"

namespace biomorph {

int RunSimulate(const SimulateOptions& options);  // throws CliError

}  // namespace biomorph
