// Video and PNG output: MP4 files checked with ffprobe (frame count, codec, pixel format, size)
// and decoded back with ffmpeg; PNGs read back with libpng; error paths leave no file behind.
#include <gtest/gtest.h>
#include <png.h>
#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "render/frame_clock.h"
#include "render/frame_sink.h"
#include "render/offscreen_renderer.h"
#include "render/png_sequence_writer.h"
#include "render/png_writer.h"
#include "render/video_writer.h"
#include "tests/render/test_scene.h"

namespace biomorph {
namespace {

using test::TempDir;

std::string RunAndCapture(const std::string& command) {
  std::string out;
  if (FILE* p = ::popen(command.c_str(), "r")) {
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    ::pclose(p);
  }
  return out;
}

std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// key=value pairs ffprobe reports for the first video stream, frames counted by decoding.
std::map<std::string, std::string> Probe(const std::string& path) {
  const std::string out = RunAndCapture(
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=codec_name,pix_fmt,width,height,nb_read_frames -of default=noprint_wrappers=1 " +
      Quote(path) + " 2>&1");
  std::map<std::string, std::string> kv;
  std::istringstream is(out);
  std::string line;
  while (std::getline(is, line)) {
    const size_t eq = line.find('=');
    if (eq != std::string::npos) kv[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return kv;
}

bool Exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

std::string ReadAll(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// A synthetic frame: a gradient plus a bright square whose position depends on k.
std::vector<uint8_t> SyntheticFrame(int w, int h, int k) {
  std::vector<uint8_t> rgb(static_cast<size_t>(w) * h * 3);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      uint8_t* p = &rgb[(static_cast<size_t>(r) * w + c) * 3];
      const bool square = c >= 4 * k && c < 4 * k + 20 && r >= 10 && r < 30;
      p[0] = square ? 250 : static_cast<uint8_t>(255 * c / w);
      p[1] = square ? 250 : static_cast<uint8_t>(255 * r / h);
      p[2] = square ? 250 : 64;
    }
  }
  return rgb;
}

std::string ExceptionText(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

bool ReadPng(const std::string& path, std::vector<uint8_t>* rgb, int* w, int* h) {
  FILE* fp = std::fopen(path.c_str(), "rb");
  if (!fp) return false;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    std::fclose(fp);
    return false;
  }
  png_init_io(png, fp);
  png_read_info(png, info);
  *w = static_cast<int>(png_get_image_width(png, info));
  *h = static_cast<int>(png_get_image_height(png, info));
  const bool rgb8 = png_get_color_type(png, info) == PNG_COLOR_TYPE_RGB && png_get_bit_depth(png, info) == 8;
  rgb->assign(static_cast<size_t>(*w) * *h * 3, 0);
  for (int r = 0; r < *h && rgb8; ++r) png_read_row(png, rgb->data() + static_cast<size_t>(r) * *w * 3, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  std::fclose(fp);
  return rgb8;
}

TEST(VideoWriter, MP4HasTheFramesWrittenH264Yuv420pAndNoTemporaryFileRemains) {
  TempDir dir;
  const std::string path = dir.path + "/clip.mp4";
  const int W = 160, H = 120, N = 12;
  {
    VideoWriter video(path, W, H, 30);
    for (int k = 0; k < N; ++k) video.WriteFrame(SyntheticFrame(W, H, k));
    EXPECT_FALSE(Exists(path)) << "the target must not exist before Close()";
    EXPECT_EQ(dir.Files().size(), 1u);  // the hidden temporary file only
    video.Close();
    EXPECT_EQ(video.frames(), N);
  }
  EXPECT_EQ(dir.Files(), std::vector<std::string>{"clip.mp4"});
  auto kv = Probe(path);
  EXPECT_EQ(kv["codec_name"], "h264");
  EXPECT_EQ(kv["pix_fmt"], "yuv420p");
  EXPECT_EQ(kv["width"], std::to_string(W));
  EXPECT_EQ(kv["height"], std::to_string(H));
  EXPECT_EQ(kv["nb_read_frames"], std::to_string(N));
  // +faststart: the index (moov) precedes the media data (mdat).
  const std::string bytes = ReadAll(path);
  ASSERT_NE(bytes.find("moov"), std::string::npos);
  ASSERT_NE(bytes.find("mdat"), std::string::npos);
  EXPECT_LT(bytes.find("moov"), bytes.find("mdat"));
}

TEST(VideoWriter, OddSizesArePaddedToEven) {
  TempDir dir;
  const std::string path = dir.path + "/odd.mp4";
  VideoWriter video(path, 81, 61, 24);
  for (int k = 0; k < 5; ++k) video.WriteFrame(SyntheticFrame(81, 61, k));
  video.Close();
  auto kv = Probe(path);
  EXPECT_EQ(kv["width"], "82");
  EXPECT_EQ(kv["height"], "62");
  EXPECT_EQ(kv["nb_read_frames"], "5");
}

TEST(VideoWriter, UnwritablePathIsAnErrorAndLeavesNoFile) {
  const std::string missing_dir = "/nonexistent-biomorph-dir/out.mp4";
  const std::string text = ExceptionText([&] { VideoWriter v(missing_dir, 64, 48, 30); });
  EXPECT_NE(text.find(missing_dir), std::string::npos) << text;
  EXPECT_FALSE(Exists(missing_dir));

  TempDir dir;
  const std::string file = dir.path + "/plain";
  std::ofstream(file) << "x";
  const std::string under_file = file + "/out.mp4";  // parent is a regular file
  EXPECT_NE(ExceptionText([&] { VideoWriter v(under_file, 64, 48, 30); }).find(under_file), std::string::npos);
  EXPECT_NE(ExceptionText([&] { VideoWriter v(dir.path, 64, 48, 30); }).find("directory"), std::string::npos);
  EXPECT_EQ(dir.Files(), std::vector<std::string>{"plain"});
}

TEST(VideoWriter, MissingFfmpegIsAClearErrorAndLeavesNoFile) {
  TempDir dir;
  VideoWriter::Options o;
  o.ffmpeg = "biomorph-no-such-ffmpeg";
  const std::string text = ExceptionText([&] { VideoWriter v(dir.path + "/a.mp4", 64, 48, 30, o); });
  EXPECT_NE(text.find("biomorph-no-such-ffmpeg"), std::string::npos) << text;
  EXPECT_NE(text.find("ffmpeg"), std::string::npos) << text;
  EXPECT_TRUE(dir.Files().empty());
}

TEST(VideoWriter, EncoderFailureIsReportedAndLeavesNoFile) {
  TempDir dir;
  VideoWriter::Options o;
  o.codec = "biomorph_no_such_codec";
  const std::string text = ExceptionText([&] {
    VideoWriter v(dir.path + "/a.mp4", 64, 48, 30, o);
    for (int k = 0; k < 200; ++k) v.WriteFrame(SyntheticFrame(64, 48, k % 10));  // fails on write or close
    v.Close();
  });
  EXPECT_NE(text.find("ffmpeg"), std::string::npos) << text;
  EXPECT_TRUE(dir.Files().empty());
}

TEST(VideoWriter, UnclosedOrEmptyVideoLeavesNoFile) {
  TempDir dir;
  {
    VideoWriter v(dir.path + "/abandoned.mp4", 64, 48, 30);
    v.WriteFrame(SyntheticFrame(64, 48, 0));
  }  // destroyed without Close(), e.g. by an exception
  EXPECT_TRUE(dir.Files().empty());
  VideoWriter empty(dir.path + "/empty.mp4", 64, 48, 30);
  EXPECT_THROW(empty.Close(), std::runtime_error);
  EXPECT_TRUE(dir.Files().empty());
  VideoWriter v(dir.path + "/size.mp4", 64, 48, 30);
  EXPECT_THROW(v.WriteFrame(SyntheticFrame(32, 48, 0)), std::invalid_argument);
  EXPECT_THROW(VideoWriter(dir.path + "/x.mp4", 0, 48, 30), std::invalid_argument);
  EXPECT_THROW(VideoWriter(dir.path + "/x.mp4", 64, 48, 0), std::invalid_argument);
}

// Render a simulation at a fixed frame rate into an MP4; the decoded first frame matches the render.
TEST(VideoWriter, RenderedSimulationAtAFixedFrameRate) {
  test::Scene s;
  RenderOptions ro;
  ro.camera.name = "front";
  OffscreenRenderer renderer(s.m, ro);
  TempDir dir;
  const std::string path = dir.path + "/sim.mp4";
  const double fps = 25, duration = 0.4;
  VideoWriter video(path, renderer.width(), renderer.height(), fps);
  FrameClock clock(fps);
  std::vector<uint8_t> first;
  while (s.d->time <= duration + 1e-9) {
    for (int n = clock.Take(s.d->time); n > 0; --n) {
      const auto& rgb = renderer.Render(s.m, s.d);
      if (first.empty()) first = rgb;
      video.WriteFrame(rgb);
    }
    mj_step(s.m, s.d);
  }
  video.Close();
  const int expected = static_cast<int>(duration * fps) + 1;  // t = 0, 0.04, ..., 0.4
  EXPECT_EQ(video.frames(), expected);
  EXPECT_EQ(Probe(path)["nb_read_frames"], std::to_string(expected));

  const std::string decoded =
      RunAndCapture("ffmpeg -v error -i " + Quote(path) + " -frames:v 1 -f rawvideo -pix_fmt rgb24 - 2>/dev/null");
  ASSERT_EQ(decoded.size(), first.size());
  double abs_diff = 0, abs_diff_flipped = 0;
  const int W = renderer.width(), H = renderer.height();
  for (int r = 0; r < H; ++r) {
    for (int c = 0; c < W * 3; ++c) {
      const int v = first[static_cast<size_t>(r) * W * 3 + c];
      abs_diff += std::abs(static_cast<uint8_t>(decoded[static_cast<size_t>(r) * W * 3 + c]) - v);
      abs_diff_flipped += std::abs(static_cast<uint8_t>(decoded[static_cast<size_t>(H - 1 - r) * W * 3 + c]) - v);
    }
  }
  abs_diff /= static_cast<double>(first.size());
  abs_diff_flipped /= static_cast<double>(first.size());
  EXPECT_LT(abs_diff, 4.0) << "mean absolute difference per channel after H.264 round trip";
  EXPECT_GT(abs_diff_flipped, 4 * abs_diff) << "the video is not stored upside down";
}

TEST(Png, RoundTripIsExact) {
  TempDir dir;
  const std::string path = dir.path + "/snap.png";
  const auto frame = SyntheticFrame(37, 23, 2);
  WritePng(path, frame, 37, 23);
  std::vector<uint8_t> back;
  int w = 0, h = 0;
  ASSERT_TRUE(ReadPng(path, &back, &w, &h));
  EXPECT_EQ(w, 37);
  EXPECT_EQ(h, 23);
  EXPECT_TRUE(back == frame);
  EXPECT_EQ(dir.Files(), std::vector<std::string>{"snap.png"});
}

TEST(Png, ErrorsLeaveNoFile) {
  const std::string missing = "/nonexistent-biomorph-dir/snap.png";
  EXPECT_NE(ExceptionText([&] { WritePng(missing, SyntheticFrame(8, 8, 0), 8, 8); }).find(missing),
            std::string::npos);
  TempDir dir;
  EXPECT_THROW(WritePng(dir.path + "/a.png", SyntheticFrame(8, 8, 0), 9, 8), std::invalid_argument);
  EXPECT_TRUE(dir.Files().empty());
}

TEST(Png, SequenceNamesFramesByIndex) {
  TempDir dir;
  PngSequenceWriter seq(dir.path + "/f_%04d.png", 20, 10);
  for (int k = 0; k < 3; ++k) seq.WriteFrame(SyntheticFrame(20, 10, k));
  seq.Close();
  EXPECT_EQ(seq.frames(), 3);
  EXPECT_EQ(dir.Files(), (std::vector<std::string>{"f_0000.png", "f_0001.png", "f_0002.png"}));
  std::vector<uint8_t> back;
  int w, h;
  ASSERT_TRUE(ReadPng(dir.path + "/f_0002.png", &back, &w, &h));
  EXPECT_TRUE(back == SyntheticFrame(20, 10, 2));
  EXPECT_EQ(PngSequenceWriter("a%d.png", 1, 1).PathFor(12), "a12.png");
  EXPECT_EQ(PngSequenceWriter("100%%_%03d.png", 1, 1).PathFor(7), "100%_007.png");
  EXPECT_THROW(PngSequenceWriter("no_pattern.png", 1, 1), std::invalid_argument);
  EXPECT_THROW(PngSequenceWriter("%d_%d.png", 1, 1), std::invalid_argument);
  EXPECT_THROW(PngSequenceWriter("%s.png", 1, 1), std::invalid_argument);
}

TEST(FrameSink, OpenFrameSinkChoosesByTarget) {
  TempDir dir;
  auto png = OpenFrameSink(dir.path + "/p_%03d.png", 8, 8, 30);
  EXPECT_NE(dynamic_cast<PngSequenceWriter*>(png.get()), nullptr);
  auto mp4 = OpenFrameSink(dir.path + "/v.mp4", 8, 8, 30);
  EXPECT_NE(dynamic_cast<VideoWriter*>(mp4.get()), nullptr);
  mp4.reset();
  EXPECT_THROW(OpenFrameSink(dir.path + "/v.avi", 8, 8, 30), std::invalid_argument);
  EXPECT_TRUE(dir.Files().empty());
}

}  // namespace
}  // namespace biomorph
