#include "render/video_writer.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "render/pending_file.h"

extern char** environ;

namespace biomorph {

namespace {

std::string LastLines(const std::string& text, int n) {
  size_t pos = text.size();
  while (pos > 0 && (text[pos - 1] == '\n' || text[pos - 1] == '\r')) --pos;
  const size_t end = pos;
  for (int i = 0; i < n && pos > 0; ++i) {
    const size_t nl = text.rfind('\n', pos - 1);
    pos = nl == std::string::npos ? 0 : nl;
    if (nl == std::string::npos) break;
  }
  std::string out = text.substr(pos, end - pos);
  while (!out.empty() && out.front() == '\n') out.erase(0, 1);
  return out;
}

std::string DescribeStatus(int status) {
  if (WIFEXITED(status)) return "exit status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return "killed by signal " + std::to_string(WTERMSIG(status));
  return "status " + std::to_string(status);
}

// A temporary, already unlinked file that receives ffmpeg's stderr.
int MakeLogFile() {
  const char* tmpdir = std::getenv("TMPDIR");
  std::string pattern = std::string(tmpdir != nullptr && tmpdir[0] != '\0' ? tmpdir : "/tmp") +
                        "/biomorph-ffmpeg-XXXXXX";
  std::vector<char> buf(pattern.begin(), pattern.end());
  buf.push_back('\0');
  const int fd = ::mkostemp(buf.data(), O_CLOEXEC);
  if (fd >= 0) ::unlink(buf.data());
  return fd;  // -1: ffmpeg's stderr goes to /dev/null instead
}

// write() all of buf to fd with SIGPIPE blocked for this thread, so a dead reader gives EPIPE
// instead of killing the process. Returns 0 or an errno value.
int WriteAll(int fd, const uint8_t* buf, size_t n) {
  sigset_t pipe_set, old_set, pending;
  sigemptyset(&pipe_set);
  sigaddset(&pipe_set, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_set, &old_set);
  sigpending(&pending);
  const bool was_pending = sigismember(&pending, SIGPIPE) == 1;
  int err = 0;
  while (n > 0) {
    const ssize_t w = ::write(fd, buf, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      err = errno;
      break;
    }
    buf += w;
    n -= static_cast<size_t>(w);
  }
  if (err == EPIPE && !was_pending) {
    const timespec zero = {0, 0};
    sigtimedwait(&pipe_set, nullptr, &zero);  // consume the SIGPIPE this write raised
  }
  pthread_sigmask(SIG_SETMASK, &old_set, nullptr);
  return err;
}

std::string FormatFps(double fps) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", fps);
  return buf;
}

}  // namespace

VideoWriter::VideoWriter(const std::string& path, int width, int height, double fps)
    : VideoWriter(path, width, height, fps, Options()) {}

VideoWriter::VideoWriter(const std::string& path, int width, int height, double fps, const Options& options)
    : path_(path), width_(width), height_(height) {
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384) {
    throw std::invalid_argument("VideoWriter('" + path + "'): invalid frame size " + std::to_string(width) + "x" +
                                std::to_string(height));
  }
  if (!std::isfinite(fps) || !(fps > 0)) {
    throw std::invalid_argument("VideoWriter('" + path + "'): fps = " + FormatFps(fps) + " must be finite and > 0");
  }
  if (options.crf < 0 || options.crf > 51) {
    throw std::invalid_argument("VideoWriter('" + path + "'): crf = " + std::to_string(options.crf) + " not in 0..51");
  }
  if (options.ffmpeg.empty()) throw std::invalid_argument("VideoWriter('" + path + "'): ffmpeg program name is empty");

  file_ = std::make_unique<PendingFile>(path);  // throws if the directory is not writable
  file_->CloseFd();                              // ffmpeg opens it by name (-y overwrites the empty file)

  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  std::vector<std::string> args = {options.ffmpeg, "-hide_banner", "-nostats", "-loglevel", "error", "-y",
                                   "-f", "rawvideo", "-pix_fmt", "rgb24", "-video_size", size,
                                   "-framerate", FormatFps(fps), "-i", "pipe:0", "-an"};
  if (width % 2 != 0 || height % 2 != 0) {
    args.insert(args.end(), {"-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"});
  }
  args.insert(args.end(), {"-c:v", options.codec, "-preset", options.preset, "-crf", std::to_string(options.crf),
                           "-pix_fmt", "yuv420p", "-movflags", "+faststart", "-f", "mp4", file_->temp_path()});
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    throw std::runtime_error("VideoWriter('" + path + "'): pipe failed: " + std::strerror(errno));
  }
  log_fd_ = MakeLogFile();
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[0], 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  if (log_fd_ >= 0) {
    posix_spawn_file_actions_adddup2(&actions, log_fd_, 2);
  } else {
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  }
  const int rc = ::posix_spawnp(&pid_, options.ffmpeg.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[0]);
  if (rc != 0) {
    ::close(fds[1]);
    pid_ = -1;
    if (log_fd_ >= 0) ::close(log_fd_);
    log_fd_ = -1;
    file_->Discard();
    closed_ = true;
    throw std::runtime_error("VideoWriter('" + path + "'): cannot run '" + options.ffmpeg + "': " +
                             std::strerror(rc) +
                             (rc == ENOENT ? " (ffmpeg is needed for MP4 output: apt-get install ffmpeg, or write a "
                                             "PNG sequence instead)"
                                           : ""));
  }
  pipe_fd_ = fds[1];
}

VideoWriter::~VideoWriter() {
  if (!closed_) Abort();
}

std::string VideoWriter::FinishProcess(int* status) {
  if (pipe_fd_ >= 0) {
    ::close(pipe_fd_);
    pipe_fd_ = -1;
  }
  *status = 0;
  if (pid_ > 0) {
    while (::waitpid(pid_, status, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
  }
  std::string log;
  if (log_fd_ >= 0) {
    char buf[4096];
    off_t off = 0;
    ssize_t n;
    while ((n = ::pread(log_fd_, buf, sizeof buf, off)) > 0 && log.size() < (1u << 20)) {
      log.append(buf, static_cast<size_t>(n));
      off += n;
    }
    ::close(log_fd_);
    log_fd_ = -1;
  }
  return log;
}

void VideoWriter::Abort() {
  closed_ = true;
  if (pid_ > 0) ::kill(pid_, SIGKILL);
  int status;
  FinishProcess(&status);
  if (file_) file_->Discard();
}

void VideoWriter::WriteFrame(const uint8_t* rgb) {
  if (closed_) throw std::logic_error("VideoWriter('" + path_ + "'): WriteFrame after Close");
  if (rgb == nullptr) throw std::invalid_argument("VideoWriter('" + path_ + "'): null frame");
  const size_t bytes = static_cast<size_t>(width_) * static_cast<size_t>(height_) * 3;
  const int err = WriteAll(pipe_fd_, rgb, bytes);
  if (err != 0) {
    int status;
    const std::string log = FinishProcess(&status);
    closed_ = true;
    file_->Discard();
    throw std::runtime_error("VideoWriter('" + path_ + "'): ffmpeg stopped accepting frames after " +
                             std::to_string(frames_) + " (" + std::strerror(err) + ", ffmpeg " +
                             DescribeStatus(status) + ")" + (log.empty() ? "" : ": " + LastLines(log, 5)));
  }
  ++frames_;
}

void VideoWriter::Close() {
  if (closed_) return;
  closed_ = true;
  int status;
  const std::string log = FinishProcess(&status);
  if (frames_ == 0) {
    file_->Discard();
    throw std::runtime_error("VideoWriter('" + path_ + "'): no frame was written; no video created");
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    file_->Discard();
    throw std::runtime_error("VideoWriter('" + path_ + "'): ffmpeg failed (" + DescribeStatus(status) + ")" +
                             (log.empty() ? "" : ": " + LastLines(log, 5)));
  }
  struct stat st;
  if (::stat(file_->temp_path().c_str(), &st) != 0 || st.st_size == 0) {
    file_->Discard();
    throw std::runtime_error("VideoWriter('" + path_ + "'): ffmpeg produced no output");
  }
  file_->Commit();
}

}  // namespace biomorph
