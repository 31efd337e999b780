#pragma once
// A PNG frame sequence: frame k (k = 0, 1, ...) goes to the pattern with its one %d / %0Nd
// replaced by k, e.g. "out/frame_%05d.png" -> out/frame_00000.png, out/frame_00001.png, ...
// Frames are written under hidden temporary names and take their names together in Close(), so a
// sequence under its final names is complete; one never closed (an error, an interrupt) leaves
// nothing behind.

#include <memory>
#include <string>
#include <vector>

#include "render/pending_file.h"

#include "render/frame_sink.h"

namespace biomorph {

class PngSequenceWriter : public FrameSink {
 public:
  // Throws std::invalid_argument if pattern lacks exactly one %d / %0Nd (N <= 12), or other %
  // characters are present (write %% for a literal %), or the size is invalid.
  PngSequenceWriter(const std::string& pattern, int width, int height, int first_index = 0);

  void WriteFrame(const uint8_t* rgb) override;
  using FrameSink::WriteFrame;
  // Renames every frame onto its name. Throws std::runtime_error naming the frame that failed.
  void Close() override;
  int64_t frames() const override { return frames_; }
  int width() const override { return width_; }
  int height() const override { return height_; }

  // The file name of frame index k.
  std::string PathFor(int64_t k) const;

 private:
  std::string prefix_, suffix_;
  int digits_ = 0;
  int width_, height_;
  int64_t first_;
  int64_t frames_ = 0;
  std::vector<std::unique_ptr<PendingFile>> pending_;  // the frames written, until Close
};

// True if s contains a %d or %0Nd conversion (the form PngSequenceWriter expects).
bool IsSequencePattern(const std::string& s);

}  // namespace biomorph
