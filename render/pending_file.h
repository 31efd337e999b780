#pragma once
// A file written under a temporary name next to its target and renamed onto the target only when
// complete, so that a partial file never carries the final name. Removed if not committed.

#include <string>

namespace biomorph {

class PendingFile {
 public:
  // Creates (O_EXCL) a hidden temporary file ".<name>.XXXXXX" in the target's directory.
  // Throws std::runtime_error naming the target and the system error when that is impossible
  // (missing directory, no permission), and when the target exists but is not a regular file (a
  // directory, a symbolic link, a FIFO, a device: only regular files are ever replaced).
  explicit PendingFile(const std::string& target);
  ~PendingFile();  // removes the temporary file unless committed
  PendingFile(const PendingFile&) = delete;
  PendingFile& operator=(const PendingFile&) = delete;

  const std::string& target() const { return target_; }
  const std::string& temp_path() const { return temp_; }
  // Descriptor of the temporary file, open for writing (owned; closed by Commit/Discard/destructor).
  int fd() const { return fd_; }
  // Closes the descriptor (if open) without committing.
  void CloseFd();
  // Forgets the descriptor after the caller closed it (e.g. through fclose of an fdopen stream).
  void ReleaseFd() { fd_ = -1; }

  // Renames the temporary file onto the target (checked again to be absent or a regular file).
  // Throws std::runtime_error on failure (and removes the temporary file).
  void Commit();
  // Removes the temporary file now.
  void Discard();
  bool committed() const { return committed_; }

 private:
  std::string target_;
  std::string temp_;
  int fd_ = -1;
  bool committed_ = false;
};

}  // namespace biomorph
