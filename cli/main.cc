// biomorph: simulate and analyse biomorphic hands on MuJoCo (see README.md, "Command line").
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>
#include <mujoco/mujoco.h>

#include "cli/analyze_command.h"
#include "cli/cli_error.h"
#include "cli/simulate_command.h"
#include "plugin/mujoco/register.h"

int main(int argc, char** argv) {
  CLI::App app{"biomorph: biomorphic hands on MuJoCo (rolling virtual-spring contacts, elastic tendons)"};
  // Which MuJoCo the program was built for, and which library it runs with.
  app.set_version_flag("--version", std::string("biomorph ") + BIOMORPH_VERSION + ", built for MuJoCo " +
                                        biomorph::BuiltMujocoVersionString() + " (running libmujoco " +
                                        mj_versionString() + ")");
  app.require_subcommand(1);
  biomorph::SimulateOptions simulate;
  biomorph::AnalyzeOptions analyze;
  biomorph::AddSimulateCommand(app, simulate);
  biomorph::AddAnalyzeCommand(app, analyze);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : biomorph::kExitUsage;
  }
  try {
    if (app.got_subcommand("simulate")) return biomorph::RunSimulate(simulate);
    if (app.got_subcommand("analyze")) return biomorph::RunAnalyze(analyze);
  } catch (const biomorph::CliError& e) {
    std::fprintf(stderr, "biomorph: %s\n", e.what());
    return e.code();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "biomorph: %s\n", e.what());
    return biomorph::kExitRuntime;
  }
  return biomorph::kExitUsage;
}
