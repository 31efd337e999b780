#include "render/pending_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace biomorph {

namespace {

std::string SystemError(int err) { return std::strerror(err); }

// Only a regular file (or nothing) may stand where an output goes: a directory, a link, a FIFO
// or a device is never replaced.
void RequireReplaceable(const std::string& target) {
  struct stat st;
  if (::lstat(target.c_str(), &st) != 0) return;
  if (S_ISDIR(st.st_mode)) throw std::runtime_error("cannot write '" + target + "': it is a directory");
  if (!S_ISREG(st.st_mode)) {
    throw std::runtime_error("cannot write '" + target + "': it exists and is not a regular file (" +
                             (S_ISLNK(st.st_mode) ? "a symbolic link" : "a FIFO, socket or device") +
                             "); only regular files are replaced");
  }
}

}  // namespace

PendingFile::PendingFile(const std::string& target) : target_(target) {
  if (target.empty()) throw std::invalid_argument("output path is empty");
  if (target.back() == '/') throw std::invalid_argument("output path '" + target + "' names a directory");
  RequireReplaceable(target);
  const size_t slash = target.rfind('/');
  const std::string dir = slash == std::string::npos ? std::string() : target.substr(0, slash + 1);
  const std::string name = slash == std::string::npos ? target : target.substr(slash + 1);
  std::string pattern = dir + "." + name + ".XXXXXX";
  std::vector<char> buf(pattern.begin(), pattern.end());
  buf.push_back('\0');
  fd_ = ::mkostemp(buf.data(), O_CLOEXEC);
  if (fd_ < 0) {
    const int err = errno;
    throw std::runtime_error("cannot write '" + target + "': cannot create a file in '" +
                             (dir.empty() ? std::string(".") : dir) + "': " + SystemError(err));
  }
  ::fchmod(fd_, 0644 & ~[] {
    const mode_t mask = ::umask(0);
    ::umask(mask);
    return mask;
  }());
  temp_ = buf.data();
}

PendingFile::~PendingFile() {
  if (!committed_) Discard();
}

void PendingFile::CloseFd() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

void PendingFile::Discard() {
  CloseFd();
  if (!committed_ && !temp_.empty()) {
    ::unlink(temp_.c_str());
    temp_.clear();
  }
}

void PendingFile::Commit() {
  if (committed_) return;
  if (temp_.empty()) throw std::runtime_error("cannot write '" + target_ + "': the file was discarded");
  CloseFd();
  try {
    RequireReplaceable(target_);  // again: something may have appeared there since
  } catch (...) {
    Discard();
    throw;
  }
  if (::rename(temp_.c_str(), target_.c_str()) != 0) {
    const int err = errno;
    Discard();
    throw std::runtime_error("cannot rename the finished file onto '" + target_ + "': " + SystemError(err));
  }
  committed_ = true;
}

}  // namespace biomorph
