// libFuzzer target: the program's argument handling (ParseCommandLine, cli/command_line.h). The
// input is the argument list, NUL- or newline-separated, after the program name. Whatever the
// input: no crash, no sanitizer report, no exception; a refused command line gets exit code 2
// and a message on one line of bounded length; an accepted simulate has finite, capped numbers.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "cli/cli_error.h"
#include "cli/command_line.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 4096) return -1;
  std::vector<std::string> args = {"biomorph"};
  std::string current;
  for (size_t i = 0; i < size && args.size() < 64; ++i) {
    const char c = static_cast<char>(data[i]);
    if (c == '\0' || c == '\n') {
      args.push_back(current);
      current.clear();
    } else {
      current += c;
    }
  }
  if (!current.empty()) args.push_back(current);
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  const biomorph::ParsedCommandLine parsed = biomorph::ParseCommandLine(static_cast<int>(argv.size()), argv.data());
  if (parsed.exit_code) {
    if (*parsed.exit_code != 0 && *parsed.exit_code != biomorph::kExitUsage) std::abort();
    if (*parsed.exit_code == biomorph::kExitUsage &&
        (parsed.message.empty() || parsed.message.find('\n') != std::string::npos || parsed.message.size() > 1000)) {
      std::abort();
    }
    return 0;
  }
  if (parsed.command == biomorph::Command::kSimulate) {
    const biomorph::SimulateOptions& o = parsed.simulate;
    if (!(o.duration > 0 && o.duration <= biomorph::kMaxDuration)) std::abort();
    if (!(o.fps > 0 && o.fps <= biomorph::kMaxFps)) std::abort();
    if (o.width < 0 || o.width > biomorph::kMaxImageSize || o.height < 0 || o.height > biomorph::kMaxImageSize) std::abort();
    if (o.log_every && *o.log_every < 1) std::abort();
  }
  return 0;
}
