#pragma once
// Where rendered frames go: an H.264 MP4 (VideoWriter) or a PNG sequence (PngSequenceWriter).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace biomorph {

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  // Appends one width() x height() top-down RGB frame (3 bytes per pixel).
  virtual void WriteFrame(const uint8_t* rgb) = 0;
  // Checks the size, then WriteFrame(rgb.data()).
  void WriteFrame(const std::vector<uint8_t>& rgb);
  // Finishes the output; afterwards the output is complete under its final name. Idempotent.
  virtual void Close() = 0;
  virtual int64_t frames() const = 0;
  virtual int width() const = 0;
  virtual int height() const = 0;
};

// Opens a sink for target:
//   "*.mp4"                         -> VideoWriter (H.264, yuv420p) at fps,
//   a name with one %d or %0Nd      -> PngSequenceWriter (e.g. "frames/f_%05d.png"),
// anything else -> std::invalid_argument naming the target.
std::unique_ptr<FrameSink> OpenFrameSink(const std::string& target, int width, int height, double fps);

}  // namespace biomorph
