// Errors the command-line program reports as one line and an exit code.
#pragma once

#include <stdexcept>
#include <string>

namespace biomorph {

enum ExitCode : int {
  kExitOk = 0,
  kExitFailedCheck = 1,  // simulate: the run finished (or diverged) and failed a check (summary.json
                         // says which); analyze: the request is infeasible or the hand singular
  kExitUsage = 2,    // bad input: options, model file, configuration, camera, output path
  kExitRuntime = 3,  // the program failed: an output that cannot be written, ffmpeg or the plots
                     // failing
  kExitInterrupted = 130,  // stopped by SIGINT, SIGTERM or SIGHUP (no output kept)
};

class CliError : public std::runtime_error {
 public:
  CliError(ExitCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  ExitCode code() const { return code_; }

 private:
  ExitCode code_;
};

}  // namespace biomorph
