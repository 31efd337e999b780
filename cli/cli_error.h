// Errors the command-line program reports as one line and an exit code.
#pragma once

#include <stdexcept>
#include <string>

namespace biomorph {

enum ExitCode : int {
  kExitOk = 0,
  kExitUsage = 2,    // bad input: options, model file, configuration, camera, output path
  kExitRuntime = 3,  // the run failed: divergence, a controller that never succeeded, ffmpeg
                     // failure, plotting failure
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
