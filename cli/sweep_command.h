// `biomorph sweep STUDY --out DIR [...]`: a design study over many simulate runs. The work is done by
// the Python package's biomorph.sweep (python/biomorph/sweep.py; README.md, "Design studies"), run
// with the project environment's Python; this program passes its arguments on as they are.
#pragma once

#include <string>
#include <vector>

namespace biomorph {

struct SweepOptions {
  std::vector<std::string> args;  // everything after `sweep`, for python -m biomorph.sweep
};

// Runs `BIOMORPH_PYTHON_FOR_PLOTS -m biomorph.sweep ARGS` with this program as the cases' biomorph
// (BIOMORPH_CLI) and the build's Python package first on PYTHONPATH; returns its exit code (0 every
// case passed, 1 some did not, 2 a bad study, 130 interrupted). Throws CliError(kExitRuntime) when
// Python cannot be started.
int RunSweep(const SweepOptions& options);

}  // namespace biomorph
