#include "render/frame_sink.h"

#include <stdexcept>

#include "render/png_sequence_writer.h"
#include "render/video_writer.h"

namespace biomorph {

void FrameSink::WriteFrame(const std::vector<uint8_t>& rgb) {
  const size_t expected = static_cast<size_t>(width()) * static_cast<size_t>(height()) * 3;
  if (rgb.size() != expected) {
    throw std::invalid_argument("FrameSink::WriteFrame: frame of " + std::to_string(rgb.size()) +
                                " bytes, expected " + std::to_string(expected) + " (" + std::to_string(width()) +
                                "x" + std::to_string(height()) + " RGB)");
  }
  WriteFrame(rgb.data());
}

namespace {
bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}
}  // namespace

std::unique_ptr<FrameSink> OpenFrameSink(const std::string& target, int width, int height, double fps) {
  if (IsSequencePattern(target)) return std::make_unique<PngSequenceWriter>(target, width, height);
  if (EndsWith(target, ".mp4") || EndsWith(target, ".MP4")) {
    return std::make_unique<VideoWriter>(target, width, height, fps);
  }
  throw std::invalid_argument("output '" + target +
                              "': expected a .mp4 file or a PNG sequence pattern with %d / %0Nd "
                              "(e.g. frames/frame_%05d.png)");
}

}  // namespace biomorph
