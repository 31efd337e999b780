#pragma once
// PNG output with libpng: a single snapshot.

#include <cstdint>
#include <string>
#include <vector>

namespace biomorph {

class PendingFile;

// Writes a width x height top-down RGB image (3 bytes per pixel) to path as an 8-bit RGB PNG.
// The file appears under its name only when complete. Throws std::runtime_error naming the path
// on failure (no file is left), std::invalid_argument on a bad size.
void WritePng(const std::string& path, const uint8_t* rgb, int width, int height, int compression_level = 3);
void WritePng(const std::string& path, const std::vector<uint8_t>& rgb, int width, int height,
              int compression_level = 3);
// The same into a pending file, left uncommitted (the caller commits it when its output is whole:
// PngSequenceWriter names its frames only when the sequence is complete).
void WritePng(PendingFile* file, const uint8_t* rgb, int width, int height, int compression_level = 3);

}  // namespace biomorph
