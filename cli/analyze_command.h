// `biomorph analyze MODEL`: the force distribution at the initial configuration (s, r, dim E, the
// optimizer's result and every margin) as a table, or JSON with --json.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

namespace biomorph {

struct AnalyzeOptions {
  std::string model;
  bool json = false;
};

void AddAnalyzeCommand(CLI::App& app, AnalyzeOptions& options);
int RunAnalyze(const AnalyzeOptions& options);  // throws CliError

}  // namespace biomorph
