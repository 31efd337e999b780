// What the program may write: outputs are checked before anything is written, and a run holds its
// output folders for itself.
//   - an output is never one of the run's inputs (the model file), and only a regular file (or
//     nothing) is ever replaced (PendingFile checks the second again when it writes);
//   - folders are made only once the model has loaded (EnsureFolder);
//   - OutputFolders::Claim locks each folder (flock on the folder itself, released when the run
//     ends, leaving no file behind): a second run into a folder in use is refused.
#pragma once

#include <string>
#include <vector>

namespace biomorph {

// Throws CliError(kExitUsage) when `output` (given as option `option`) names the same file as
// `input`, or exists and is not a regular file.
void CheckOutput(const std::string& option, const std::string& output, const std::string& input);

// Creates the folder that will hold `file` (and its parents). Throws CliError when impossible.
void EnsureFolder(const std::string& file);

// Writes `text` to `file` whole (a PendingFile renamed onto it). Throws CliError(kExitRuntime)
// naming the file when it cannot.
void WriteTextFile(const std::string& file, const std::string& text);

class OutputFolders {
 public:
  OutputFolders() = default;
  ~OutputFolders();
  OutputFolders(const OutputFolders&) = delete;
  OutputFolders& operator=(const OutputFolders&) = delete;
  // Locks the folder that holds `file` (once per folder). Throws CliError(kExitUsage) naming the
  // folder when another run holds it.
  void Claim(const std::string& file);

 private:
  struct Held {
    std::string folder;
    int fd;
  };
  std::vector<Held> held_;
};

}  // namespace biomorph
