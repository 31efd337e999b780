#include "cli/output_paths.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "cli/cli_error.h"
#include "render/pending_file.h"

namespace biomorph {
namespace fs = std::filesystem;

namespace {

std::string FolderOf(const std::string& file) {
  const fs::path folder = fs::path(file).parent_path();
  return folder.empty() ? std::string(".") : folder.string();
}

}  // namespace

void CheckOutput(const std::string& option, const std::string& output, const std::string& input) {
  std::error_code ec;
  if (fs::equivalent(output, input, ec)) {
    throw CliError(kExitUsage, option + " " + output + " is the model file " + input + "; an input is never an output");
  }
  struct stat st;
  if (::lstat(output.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    const char* what = S_ISDIR(st.st_mode) ? "a directory" : S_ISLNK(st.st_mode) ? "a symbolic link" : "a FIFO, socket or device";
    throw CliError(kExitUsage, option + " " + output + " exists and is " + what + "; only regular files are replaced");
  }
}

void EnsureFolder(const std::string& file) {
  const fs::path dir = fs::path(file).parent_path();
  if (dir.empty()) return;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw CliError(kExitUsage, "cannot create the output folder " + dir.string() + ": " + ec.message());
  }
  if (access(dir.c_str(), W_OK) != 0) throw CliError(kExitUsage, "the output folder " + dir.string() + " is not writable");
}

OutputFolders::~OutputFolders() {
  for (const Held& h : held_) ::close(h.fd);  // closing releases the lock
}

void OutputFolders::Claim(const std::string& file) {
  const std::string folder = FolderOf(file);
  std::error_code ec;
  for (const Held& h : held_) {
    if (h.folder == folder || fs::equivalent(h.folder, folder, ec)) return;
  }
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw CliError(kExitUsage, "cannot open the output folder " + folder + ": " + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd);
    if (err == EWOULDBLOCK) {
      throw CliError(kExitUsage, "the output folder " + folder +
                                     " is in use by another biomorph run; wait for it or choose another --out");
    }
    throw CliError(kExitUsage, "cannot lock the output folder " + folder + ": " + std::strerror(err));
  }
  held_.push_back({folder, fd});
}

void WriteTextFile(const std::string& file, const std::string& text) {
  try {
    PendingFile pending(file);
    const char* p = text.data();
    size_t left = text.size();
    while (left > 0) {
      const ssize_t n = write(pending.fd(), p, left);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) throw std::runtime_error("cannot write " + file + ": " + std::strerror(errno));
      p += n;
      left -= static_cast<size_t>(n);
    }
    pending.CloseFd();
    pending.Commit();
  } catch (const std::runtime_error& e) {
    throw CliError(kExitRuntime, e.what());
  }
}

}  // namespace biomorph
