#include "render/png_writer.h"

#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <stdexcept>

#include "render/pending_file.h"

namespace biomorph {

namespace {

struct PngErrorState {
  char message[256] = {0};
};

void OnPngError(png_structp png, png_const_charp msg) {
  auto* state = static_cast<PngErrorState*>(png_get_error_ptr(png));
  std::snprintf(state->message, sizeof state->message, "%s", msg != nullptr ? msg : "unknown libpng error");
  png_longjmp(png, 1);
}

void OnPngWarning(png_structp, png_const_charp) {}

// Plain C-style writer: no object with a destructor lives across setjmp/longjmp here.
// Returns false with state->message filled on failure.
bool EncodePng(FILE* fp, const uint8_t* rgb, int width, int height, int level, PngErrorState* state) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, state, OnPngError, OnPngWarning);
  if (png == nullptr) {
    std::snprintf(state->message, sizeof state->message, "png_create_write_struct failed");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    std::snprintf(state->message, sizeof state->message, "png_create_info_struct failed");
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_init_io(png, fp);
  png_set_compression_level(png, level);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  const size_t stride = static_cast<size_t>(width) * 3;
  for (int r = 0; r < height; ++r) {
    png_write_row(png, const_cast<png_bytep>(rgb + static_cast<size_t>(r) * stride));
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

void WritePng(const std::string& path, const uint8_t* rgb, int width, int height, int compression_level) {
  PendingFile file(path);
  WritePng(&file, rgb, width, height, compression_level);
  file.Commit();
}

void WritePng(PendingFile* file, const uint8_t* rgb, int width, int height, int compression_level) {
  const std::string& path = file->target();
  if (rgb == nullptr || width <= 0 || height <= 0) {
    throw std::invalid_argument("WritePng('" + path + "'): invalid image " + std::to_string(width) + "x" +
                                std::to_string(height));
  }
  if (compression_level < 0 || compression_level > 9) {
    throw std::invalid_argument("WritePng('" + path + "'): compression_level " + std::to_string(compression_level) +
                                " not in 0..9");
  }
  FILE* fp = ::fdopen(file->fd(), "wb");
  if (fp == nullptr) throw std::runtime_error("WritePng('" + path + "'): fdopen failed");
  PngErrorState state;
  const bool ok = EncodePng(fp, rgb, width, height, compression_level, &state);
  const bool flushed = std::fflush(fp) == 0 && !std::ferror(fp);
  std::fclose(fp);  // closes file->fd()
  // The descriptor now belongs to nobody: tell PendingFile not to close it again.
  file->ReleaseFd();
  if (!ok || !flushed) {
    throw std::runtime_error("WritePng('" + path + "'): " + (ok ? std::string("write error") : state.message));
  }
}

void WritePng(const std::string& path, const std::vector<uint8_t>& rgb, int width, int height, int compression_level) {
  if (width <= 0 || height <= 0 || rgb.size() != static_cast<size_t>(width) * static_cast<size_t>(height) * 3) {
    throw std::invalid_argument("WritePng('" + path + "'): buffer of " + std::to_string(rgb.size()) +
                                " bytes does not hold a " + std::to_string(width) + "x" + std::to_string(height) +
                                " RGB image");
  }
  WritePng(path, rgb.data(), width, height, compression_level);
}

}  // namespace biomorph
