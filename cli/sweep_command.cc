#include "cli/sweep_command.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "cli/cli_error.h"
#include "cli/run_program.h"

namespace biomorph {
namespace fs = std::filesystem;

int RunSweep(const SweepOptions& options) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) ::setenv("BIOMORPH_CLI", self.c_str(), 1);
  // The build's package (build/python) first, when this program runs from its build tree.
  const std::string package = BIOMORPH_BUILD_PYTHON_DIR;
  if (fs::exists(fs::path(package) / "biomorph" / "sweep.py", ec)) {
    const char* old = std::getenv("PYTHONPATH");
    ::setenv("PYTHONPATH", (old && *old ? package + ":" + old : package).c_str(), 1);
  }
  // The sweep stops when this process dies (prctl PR_SET_PDEATHSIG in biomorph.sweep).
  ::setenv("BIOMORPH_SWEEP_PARENT", std::to_string(::getpid()).c_str(), 1);
  std::vector<std::string> argv = {BIOMORPH_PYTHON_FOR_PLOTS, "-m", "biomorph.sweep"};
  argv.insert(argv.end(), options.args.begin(), options.args.end());
  std::string error;
  const int status = RunProgram(argv, &error);
  if (status < 0) throw CliError(kExitRuntime, "sweep: " + error);
  return status;
}

}  // namespace biomorph
