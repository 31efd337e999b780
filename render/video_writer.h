#pragma once
// Frames to an H.264 MP4 (yuv420p, -movflags +faststart: plays in browsers and common players)
// through Debian's ffmpeg, fed raw rgb24 frames through a pipe.
//
// The video is written to a hidden temporary file next to the target and renamed onto the target
// only by a successful Close(): a file under the target's name is always complete. Destroying an
// unclosed writer (e.g. after an exception) stops ffmpeg and removes the temporary file.

#include <sys/types.h>

#include <memory>
#include <string>

#include "render/frame_sink.h"

namespace biomorph {

class PendingFile;

class VideoWriter : public FrameSink {
 public:
  struct Options {
    std::string ffmpeg = "ffmpeg";   // program name (searched in PATH) or path
    std::string codec = "libx264";
    std::string preset = "medium";   // x264 preset
    int crf = 18;                    // x264 constant rate factor (0..51, lower is better)
  };

  // Starts ffmpeg. Throws std::invalid_argument on a bad size / fps / option, std::runtime_error
  // when the output cannot be created (naming the path and the system error) or ffmpeg cannot be
  // started (naming the program). Odd sizes are padded by one black row/column (yuv420p needs even).
  VideoWriter(const std::string& path, int width, int height, double fps, const Options& options);
  VideoWriter(const std::string& path, int width, int height, double fps);
  ~VideoWriter() override;

  void WriteFrame(const uint8_t* rgb) override;
  using FrameSink::WriteFrame;
  // Waits for ffmpeg, checks its exit status and renames the file onto the target. Throws
  // std::runtime_error with ffmpeg's error output if encoding failed or no frame was written.
  void Close() override;

  int64_t frames() const override { return frames_; }
  int width() const override { return width_; }
  int height() const override { return height_; }
  const std::string& path() const { return path_; }

 private:
  void Abort();                           // stop ffmpeg, drop the temporary file
  std::string FinishProcess(int* status);  // close the pipe, wait; returns ffmpeg's stderr text

  std::string path_;
  int width_, height_;
  std::unique_ptr<PendingFile> file_;
  pid_t pid_ = -1;
  int pipe_fd_ = -1;
  int log_fd_ = -1;
  int64_t frames_ = 0;
  bool closed_ = false;
};

}  // namespace biomorph
