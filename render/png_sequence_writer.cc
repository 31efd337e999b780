#include "render/png_sequence_writer.h"

#include <cctype>
#include <stdexcept>

#include "render/png_writer.h"

namespace biomorph {

namespace {

// Parses pattern into prefix, digit count and suffix; returns false if it is not one %d / %0Nd.
bool ParsePattern(const std::string& p, std::string* prefix, int* digits, std::string* suffix) {
  std::string before, after;
  int found = 0, width = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    if (p[i] != '%') {
      (found ? after : before) += p[i];
      continue;
    }
    if (i + 1 < p.size() && p[i + 1] == '%') {
      (found ? after : before) += '%';
      ++i;
      continue;
    }
    size_t j = i + 1;
    int w = 0;
    if (j < p.size() && p[j] == '0') {
      ++j;
      while (j < p.size() && std::isdigit(static_cast<unsigned char>(p[j]))) w = w * 10 + (p[j++] - '0');
      if (w == 0 || w > 12) return false;
    }
    if (j >= p.size() || p[j] != 'd' || found) return false;
    found = 1;
    width = w;
    i = j;
  }
  if (!found) return false;
  if (prefix) *prefix = before;
  if (suffix) *suffix = after;
  if (digits) *digits = width;
  return true;
}

}  // namespace

bool IsSequencePattern(const std::string& s) { return ParsePattern(s, nullptr, nullptr, nullptr); }

PngSequenceWriter::PngSequenceWriter(const std::string& pattern, int width, int height, int first_index)
    : width_(width), height_(height), first_(first_index) {
  if (!ParsePattern(pattern, &prefix_, &digits_, &suffix_)) {
    throw std::invalid_argument("PNG sequence pattern '" + pattern +
                                "' must contain exactly one %d or %0Nd (N <= 12) and no other % (use %%)");
  }
  if (width <= 0 || height <= 0 || first_index < 0) {
    throw std::invalid_argument("PNG sequence '" + pattern + "': invalid size " + std::to_string(width) + "x" +
                                std::to_string(height) + " or first index " + std::to_string(first_index));
  }
}

std::string PngSequenceWriter::PathFor(int64_t k) const {
  std::string n = std::to_string(k);
  if (static_cast<int>(n.size()) < digits_) n.insert(0, static_cast<size_t>(digits_) - n.size(), '0');
  return prefix_ + n + suffix_;
}

void PngSequenceWriter::WriteFrame(const uint8_t* rgb) {
  auto file = std::make_unique<PendingFile>(PathFor(first_ + frames_));
  WritePng(file.get(), rgb, width_, height_);
  pending_.push_back(std::move(file));
  ++frames_;
}

void PngSequenceWriter::Close() {
  for (auto& file : pending_) file->Commit();
  pending_.clear();
}

}  // namespace biomorph
