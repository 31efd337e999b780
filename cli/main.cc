// biomorph: simulate and analyse biomorphic hands on MuJoCo (see README.md, "Command line").
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include <mujoco/mujoco.h>

#include "cli/analyze_command.h"
#include "cli/cli_error.h"
#include "cli/command_line.h"
#include "cli/simulate_command.h"
#include "cli/sweep_command.h"
#include "plugin/mujoco/config.h"

namespace {

// MuJoCo's warnings and errors go to standard error, one line each, and no MUJOCO_LOG.TXT is
// written (MuJoCo's own handlers print to standard output and append to that file).
void Warning(const char* message) { std::fprintf(stderr, "biomorph: MuJoCo warning: %s\n", biomorph::OneLine(message ? message : "").c_str()); }
void Error(const char* message) {
  std::fprintf(stderr, "biomorph: MuJoCo error: %s\n", biomorph::OneLine(message ? message : "").c_str());
  std::exit(biomorph::kExitRuntime);  // MuJoCo's error handlers must not return
}

}  // namespace

int main(int argc, char** argv) {
  mju_user_warning = Warning;
  mju_user_error = Error;
  const biomorph::ParsedCommandLine parsed = biomorph::ParseCommandLine(argc, argv);
  if (parsed.exit_code) {
    if (*parsed.exit_code == 0) {
      std::fputs(parsed.message.c_str(), stdout);
    } else {
      std::fprintf(stderr, "biomorph: %s\n", parsed.message.c_str());
    }
    return *parsed.exit_code;
  }
  try {
    if (parsed.command == biomorph::Command::kSimulate) return biomorph::RunSimulate(parsed.simulate);
    if (parsed.command == biomorph::Command::kAnalyze) return biomorph::RunAnalyze(parsed.analyze);
    if (parsed.command == biomorph::Command::kSweep) return biomorph::RunSweep({parsed.sweep.args});
  } catch (const biomorph::CliError& e) {
    std::fprintf(stderr, "biomorph: %s\n", e.what());
    return e.code();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "biomorph: %s\n", e.what());
    return biomorph::kExitRuntime;
  }
  return biomorph::kExitUsage;
}
