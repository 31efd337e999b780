// The options and outputs of `biomorph simulate` that tests/cli/cli_test.cc leaves out, each
// against something computed here:
//   the free camera (--lookat, --distance, --azimuth, --elevation): where coloured balls of a
//     small scene appear in the snapshot and how large, from the pinhole projection of MuJoCo's
//     free camera (fovy 45 deg);
//   --no-force-arrows, --no-tendon-colors, --no-text: the pixels each switches off, and only those;
//   --no-controller: the log, the summary and the plots of the plant alone;
//   a controlled run's summary lines and log columns: the smallest margins recomputed from the
//     logged forces and tensions with the sidecar's bounds, the tracking columns recomputed from
//     the logged object and reference poses, the row count;
//   the plots (scripts/plot_log.py, run by simulate) of a short log: every image there, not blank.
// Snapshots are decoded with ffmpeg (the program's own video dependency) into RGB bytes.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_test_util.h"

namespace biomorph::cli_options {
namespace {

using cli_test::CliRun;
using cli_test::Exists;
using cli_test::ReadFile;
using cli_test::Write;

CliRun Simulate(const std::string& args) { return cli_test::RunCli("simulate " + args); }
std::string TempDir() { return cli_test::MakeTempDir(); }

// ---------------------------------------------------------------------------------------------
// Images.

struct Image {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;  // row-major, top row first
  const unsigned char* At(int col, int row) const { return &rgb[3 * (static_cast<size_t>(row) * width + col)]; }
};

// A PNG decoded by ffmpeg; empty if it cannot be read.
Image ReadImage(const std::string& png) {
  Image image;
  const std::string size = cli_test::Capture("ffprobe -v error -select_streams v:0 -show_entries stream=width,height -of csv=p=0 '" + png + "'");
  if (std::sscanf(size.c_str(), "%d,%d", &image.width, &image.height) != 2) return Image{};
  const std::string bytes = cli_test::Capture("ffmpeg -v error -i '" + png + "' -f rawvideo -pix_fmt rgb24 -");
  if (bytes.size() != 3u * image.width * image.height) return Image{};
  image.rgb.assign(bytes.begin(), bytes.end());
  return image;
}

// A pixel of a saturated colour: its channel lit and more than twice each of the others.
bool Dominant(const unsigned char* p, int channel) {
  const int c = p[channel], a = p[(channel + 1) % 3], b = p[(channel + 2) % 3];
  return c > 50 && c > 2 * a && c > 2 * b;
}
constexpr int kRed = 0, kGreen = 1, kBlue = 2;

struct Blob {
  int pixels = 0;
  double col = 0.0, row = 0.0;  // centroid (pixels)
};

Blob Find(const Image& image, int channel) {
  Blob blob;
  for (int row = 0; row < image.height; ++row) {
    for (int col = 0; col < image.width; ++col) {
      if (!Dominant(image.At(col, row), channel)) continue;
      ++blob.pixels;
      blob.col += col;
      blob.row += row;
    }
  }
  if (blob.pixels > 0) {
    blob.col /= blob.pixels;
    blob.row /= blob.pixels;
  }
  return blob;
}

// The pixels where two images of one size differ.
std::vector<std::pair<int, int>> Differences(const Image& a, const Image& b) {
  std::vector<std::pair<int, int>> where;
  for (int row = 0; row < a.height; ++row) {
    for (int col = 0; col < a.width; ++col) {
      if (!std::equal(a.At(col, row), a.At(col, row) + 3, b.At(col, row))) where.push_back({col, row});
    }
  }
  return where;
}

// The snapshot (width x height) of `model` after `duration` s with `options`.
Image Snapshot(const std::string& model, const std::string& options, int width, int height, double duration = 0.002) {
  const std::string png = TempDir() + "/snapshot.png";
  const CliRun run = Simulate("'" + model + "' --duration " + std::to_string(duration) + " --width " +
                              std::to_string(width) + " --height " + std::to_string(height) +
                              " --video none --log none --summary none --quiet --snapshot '" + png + "' " + options);
  EXPECT_EQ(run.code, 0) << run.out;
  const Image image = ReadImage(png);
  EXPECT_EQ(image.width, width) << png;
  return image;
}

// ---------------------------------------------------------------------------------------------
// The free camera.

// Three balls of radius 5 cm, no dofs and no plugin: red at the origin, green 0.3 m along +x,
// blue 0.3 m above the red one; black background, MuJoCo's headlight.
std::string BallsScene(const std::string& dir) {
  return Write(dir + "/balls.xml", R"(<mujoco model="balls">
  <visual><global fovy="45"/><headlight ambient="0.5 0.5 0.5" diffuse="0.5 0.5 0.5"/></visual>
  <statistic center="0 0 0" extent="1"/>
  <worldbody>
    <geom name="red" type="sphere" size="0.05" pos="0 0 0" rgba="1 0 0 1"/>
    <geom name="green" type="sphere" size="0.05" pos="0.3 0 0" rgba="0 1 0 1"/>
    <geom name="blue" type="sphere" size="0.05" pos="0 0 0.3" rgba="0 0 1 1"/>
  </worldbody>
</mujoco>
)");
}

constexpr int kWidth = 320, kHeight = 240;
// The pinhole camera of a 45 deg vertical field of view: pixels per unit of tan(angle).
const double kFocalPixels = 0.5 * kHeight / std::tan(22.5 * M_PI / 180.0);

// The free camera's options; the point looked at is the model's <statistic center> unless
// --lookat is given.
std::string FreeCamera(double distance, double azimuth, double elevation) {
  std::ostringstream os;
  os << "--distance " << distance << " --azimuth " << azimuth << " --elevation " << elevation;
  return os.str();
}

std::string Lookat(double x, double y, double z) {
  std::ostringstream os;
  os << "--lookat " << x << " " << y << " " << z;
  return os.str();
}

class FreeCameraTest : public ::testing::Test {
 protected:
  void SetUp() override { scene_ = BallsScene(TempDir()); }
  Image Look(double distance, double azimuth, double elevation, const std::string& more = "") const {
    return Snapshot(scene_, FreeCamera(distance, azimuth, elevation) + " --no-text " + more, kWidth, kHeight);
  }
  std::string scene_;
};

// Azimuth 90, elevation 0 looks along +y with +x to the right and +z up: the point looked at (the
// scene's statistic centre, the red ball) is the image centre, and a ball at x appears x f /
// distance to the right of it.
TEST_F(FreeCameraTest, ThePointLookedAtIsTheImageCentre) {
  const Image image = Look(1.0, 90, 0);
  const Blob red = Find(image, kRed), green = Find(image, kGreen);
  ASSERT_GT(red.pixels, 100);
  ASSERT_GT(green.pixels, 100);
  EXPECT_NEAR(red.col, 0.5 * kWidth - 0.5, 1.0);
  EXPECT_NEAR(red.row, 0.5 * kHeight - 0.5, 1.0);
  EXPECT_NEAR(green.col - red.col, 0.3 * kFocalPixels, 0.05 * 0.3 * kFocalPixels);
}

// --lookat at the green ball centres it instead. Disabled: the program refuses `--lookat X Y Z`
// ("At least 9 required but received 3": CLI11 2.1 reads expected(3) on its std::array<double, 3>
// option as three arrays; without the expected(3) it takes three numbers). Enable it with that
// fix in cli/.
TEST_F(FreeCameraTest, LookatMovesThePointLookedAt) {
  const Image image = Look(1.0, 90, 0, Lookat(0.3, 0, 0));
  EXPECT_NEAR(Find(image, kGreen).col, 0.5 * kWidth - 0.5, 1.0);
  EXPECT_NEAR(Find(image, kGreen).row, 0.5 * kHeight - 0.5, 1.0);
  EXPECT_NEAR(Find(image, kRed).col, 0.5 * kWidth - 0.5 - 0.3 * kFocalPixels, 0.05 * 0.3 * kFocalPixels);
}

// A ball's apparent area scales like 1 / distance^2, and is pi (f R / distance)^2 pixels.
TEST_F(FreeCameraTest, TheDistanceScalesTheApparentSize) {
  const Blob near = Find(Look(0.5, 90, 0), kRed);
  const Blob far = Find(Look(1.0, 90, 0), kRed);
  const double expected_far = M_PI * std::pow(kFocalPixels * 0.05 / 1.0, 2);
  EXPECT_NEAR(far.pixels, expected_far, 0.1 * expected_far);
  EXPECT_NEAR(static_cast<double>(near.pixels) / far.pixels, 4.0, 0.4);
}

// Turning the camera half way round about z puts the green ball on the other side; a full turn
// gives the same picture.
TEST_F(FreeCameraTest, TheAzimuthTurnsTheCameraAboutTheVertical) {
  const Image from_front = Look(1.0, 90, 0);
  const Image from_back = Look(1.0, 270, 0);
  EXPECT_GT(Find(from_front, kGreen).col, Find(from_front, kRed).col + 50);
  EXPECT_LT(Find(from_back, kGreen).col, Find(from_back, kRed).col - 50);
  const Image full_turn = Look(1.0, 450, 0);
  EXPECT_EQ(Differences(from_front, full_turn).size(), 0u);
}

// At elevation 0 the blue ball shows above the red one; looking down from above (elevation
// -89 deg) it hides it.
TEST_F(FreeCameraTest, TheElevationTiltsTheCamera) {
  const Image level = Look(1.0, 90, 0);
  const Blob red = Find(level, kRed), blue = Find(level, kBlue);
  ASSERT_GT(blue.pixels, 100);
  EXPECT_NEAR(red.row - blue.row, 0.3 * kFocalPixels, 0.05 * 0.3 * kFocalPixels);
  const Image from_above = Look(1.0, 90, -89);
  EXPECT_GT(Find(from_above, kBlue).pixels, 100);
  EXPECT_LT(Find(from_above, kRed).pixels, 5);
}

TEST_F(FreeCameraTest, FreeCameraValuesWithANamedCameraAreAnError) {
  const std::string dir = TempDir();
  std::string xml = ReadFile(scene_);
  xml.replace(xml.find("<worldbody>"), 11, "<worldbody>\n    <camera name=\"fixed\" pos=\"0 -1 0\" xyaxes=\"1 0 0 0 0 1\"/>");
  const std::string model = Write(dir + "/with_camera.xml", xml);
  const CliRun run = Simulate("'" + model + "' --duration 0.002 --video none --log none --quiet --snapshot '" + dir +
                              "/x.png' --camera fixed --azimuth 30");
  EXPECT_EQ(run.code, 2) << run.out;
  EXPECT_NE(run.out.find("free camera"), std::string::npos) << run.out;
  EXPECT_FALSE(Exists(dir + "/x.png"));
}

// ---------------------------------------------------------------------------------------------
// What the video draws.

// models/sphere_plane.xml with a longer, wider force arrow (as tests/render's arrow test): a 30 g
// ball resting on one biomorph contact; its arrow runs straight up from the contact point.
std::string RestingBallScene(const std::string& dir) {
  std::string xml = ReadFile(std::string(BIOMORPH_MODEL_DIR) + "/sphere_plane.xml");
  const std::string open = "<mujoco model=\"sphere_plane\">";
  xml.replace(xml.find(open), open.size(),
              open + "<visual><map force=\"0.02\"/><scale forcewidth=\"0.2\"/></visual><statistic center=\"0 0 0\"/>");
  return Write(dir + "/resting_ball.xml", xml);
}

// The ball seen from the side (azimuth 90, elevation 0), the contact point (the statistic centre)
// at the image centre, after 0.3 s on the floor.
TEST(VideoSwitches, NoForceArrowsRemovesOnlyTheArrowAboveTheContact) {
  const std::string scene = RestingBallScene(TempDir());
  const std::string camera = FreeCamera(0.3, 90, 0) + " --no-text";
  const Image with = Snapshot(scene, camera, kWidth, kHeight, 0.3);
  const Image without = Snapshot(scene, camera + " --no-force-arrows", kWidth, kHeight, 0.3);
  const auto differ = Differences(with, without);
  EXPECT_GT(differ.size(), 200u);
  for (const auto& [col, row] : differ) {
    // The arrow: a vertical band through the centre column, from the contact up.
    ASSERT_LT(std::abs(col - 0.5 * kWidth), 0.1 * kWidth) << "pixel " << col << ", " << row;
    ASSERT_LT(row, 0.5 * kHeight + 0.05 * kHeight) << "pixel " << col << ", " << row;
  }
}

// A bead hanging from the world by a biomorph tendon whose MuJoCo colour is blue. At the start
// the tension is its 5 N preload, half way between t_min = 0 and t_max = 10: 5 N from either bound,
// the tension colour is green (bound_color.h: green from 2 N of margin).
std::string HangingBeadScene(const std::string& dir) {
  return Write(dir + "/bead.xml", R"(<mujoco model="bead">
  <option timestep="1e-4" integrator="Euler"/>
  <visual><headlight ambient="0.5 0.5 0.5" diffuse="0.5 0.5 0.5"/></visual>
  <statistic center="0 0 0.25" extent="0.2"/>
  <worldbody>
    <site name="hook" pos="0 0 0.3"/>
    <body name="bead" pos="0 0 0.2">
      <freejoint/>
      <geom type="sphere" size="0.01" mass="0.02" rgba="0.6 0.6 0.6 1" contype="0" conaffinity="0"/>
      <site name="eye" pos="0 0 0.01"/>
    </body>
  </worldbody>
  <tendon>
    <spatial name="string" width="0.004" rgba="0 0 1 1"><site site="hook"/><site site="eye"/></spatial>
  </tendon>
  <extension>
    <plugin plugin="biomorph.tendon">
      <instance name="string">
        <config key="stiffness" value="200"/>
        <config key="preload" value="5"/>
        <config key="tmax" value="10"/>
      </instance>
    </plugin>
  </extension>
</mujoco>
)");
}

TEST(VideoSwitches, NoTendonColorsLeavesTheTendonItsModelColour) {
  const std::string scene = HangingBeadScene(TempDir());
  const std::string camera = FreeCamera(0.3, 90, 0) + " --no-text";
  const Image colored = Snapshot(scene, camera, kWidth, kHeight);
  const Image plain = Snapshot(scene, camera + " --no-tendon-colors", kWidth, kHeight);
  EXPECT_GT(Find(colored, kGreen).pixels, 100);
  EXPECT_LT(Find(colored, kBlue).pixels, 5);
  EXPECT_GT(Find(plain, kBlue).pixels, 100);
  EXPECT_LT(Find(plain, kGreen).pixels, 5);
  // The same pixels: only the colour changed.
  EXPECT_NEAR(Find(colored, kGreen).pixels, Find(plain, kBlue).pixels, 0.05 * Find(plain, kBlue).pixels);
}

// The status line (t = ... s) sits in the top-left corner.
TEST(VideoSwitches, NoTextRemovesOnlyTheStatusLineInTheTopLeftCorner) {
  const std::string scene = BallsScene(TempDir());
  const std::string camera = FreeCamera(1.0, 90, 0);
  const Image with = Snapshot(scene, camera, kWidth, kHeight);
  const Image without = Snapshot(scene, camera + " --no-text", kWidth, kHeight);
  const auto differ = Differences(with, without);
  EXPECT_GT(differ.size(), 50u);
  for (const auto& [col, row] : differ) {
    ASSERT_LT(col, kWidth / 2) << "pixel " << col << ", " << row;
    ASSERT_LT(row, kHeight / 4) << "pixel " << col << ", " << row;
  }
}

// ---------------------------------------------------------------------------------------------
// Logs, summaries, plots.

using cli_test::InstanceNames;
using cli_test::Log;
using cli_test::ReadLog;

// The first number after `label` in the summary (NaN if absent).
double SummaryNumber(const std::string& out, const std::string& label) {
  const size_t at = out.find(label);
  if (at == std::string::npos) return std::numeric_limits<double>::quiet_NaN();
  return std::strtod(out.c_str() + at + label.size(), nullptr);
}

std::string SummaryLine(const std::string& out, const std::string& start) {
  const size_t at = out.find(start);
  if (at == std::string::npos) return "";
  return out.substr(at, out.find('\n', at) - at);
}

double Bound(const nlohmann::json& value, double absent) { return value.is_null() ? absent : value.get<double>(); }

// The default hand with its reference motion started at once (start=0, over 0.4 s instead of
// 2.5 s), so that 60 ms of it track a moving reference; written to `dir` (the model needs no
// other file).
std::string MovingHand(const std::string& dir) {
  std::string xml = ReadFile(std::string(BIOMORPH_MODEL_DIR) + "/hand3.xml");
  const std::string timing = "start=0.5 duration=2.5";
  EXPECT_NE(xml.find(timing), std::string::npos);
  xml.replace(xml.find(timing), timing.size(), "start=0 duration=0.4");
  return Write(dir + "/moving_hand.xml", xml);
}

TEST(ControlledRun, TheLogHasEveryColumnAndItsSummaryTheLogsSmallestMargins) {
  const std::string dir = TempDir();
  const std::string model = MovingHand(dir);
  const CliRun run = Simulate("'" + model + "' --duration 0.06 --video none --log-every 1 --no-plots --quiet --out '" +
                              dir + "/out'");
  ASSERT_EQ(run.code, 0) << run.out;
  const Log log = ReadLog(dir + "/out/log.csv");
  const nlohmann::json sidecar = nlohmann::json::parse(ReadFile(dir + "/out/log.json"));
  const std::string xml = ReadFile(model);
  const std::vector<std::string> tendons = InstanceNames(xml, "biomorph.tendon");
  const std::vector<std::string> contacts = InstanceNames(xml, "biomorph.contact");
  ASSERT_EQ(tendons.size(), 24u);
  ASSERT_EQ(contacts.size(), 12u);

  // The columns, in order.
  std::vector<std::string> expected = {"time", "px", "py", "pz", "qw", "qx", "qy", "qz", "ref_px", "ref_py", "ref_pz",
                                       "ref_qw", "ref_qx", "ref_qy", "ref_qz", "position_error_mm",
                                       "orientation_error_deg", "iterations", "commanded_margin"};
  for (const std::string& t : tendons) expected.push_back("tension:" + t);
  for (const std::string& c : contacts) {
    for (const char* column : {"pn:", "pt:", "spin:", "margin_normal:", "margin_friction:", "margin_module:"}) {
      expected.push_back(column + c);
    }
  }
  EXPECT_EQ(log.header, expected);

  // Rows: the initial state and one after every step (dt from the model).
  const double dt = sidecar["timestep"].get<double>();
  EXPECT_DOUBLE_EQ(dt, 2e-3);  // the default hand's (python/biomorph/hand_params.py)
  const long steps = std::lround(0.06 / dt);
  ASSERT_EQ(static_cast<long>(log.rows.size()), steps + 1);
  EXPECT_EQ(sidecar["rows"].get<long>(), steps + 1);
  EXPECT_EQ(sidecar["controller"].get<bool>(), true);
  for (size_t k = 0; k < log.rows.size(); ++k) EXPECT_NEAR(log.at(k, "time"), k * dt, 1e-9);

  // Every contact's margins from its logged forces and its bounds (sidecar): p_n - f_min,
  // mu p_n - |p_t|, f_max - |p| with |p| = hypot(p_n, |p_t|); the smallest over the run.
  const auto& bounds = sidecar["bounds"];
  double smallest_contact = std::numeric_limits<double>::infinity();
  std::map<std::string, double> smallest_contact_of;  // "name kind" -> smallest over the run
  for (size_t j = 0; j < contacts.size(); ++j) {
    const auto& b = bounds["contacts"][j];
    ASSERT_EQ(b["name"].get<std::string>(), contacts[j]);
    const double fmin = b["fmin"].get<double>(), mu = b["friction"].get<double>();
    const double fmax = Bound(b["fmax"], std::numeric_limits<double>::infinity());
    for (size_t k = 0; k < log.rows.size(); ++k) {
      const double pn = log.at(k, "pn:" + contacts[j]), pt = log.at(k, "pt:" + contacts[j]);
      const double margins[3] = {pn - fmin, mu * pn - pt, fmax - std::hypot(pn, pt)};
      const char* kinds[3] = {"normal", "friction", "module"};
      for (int i = 0; i < 3; ++i) {
        const double logged = log.at(k, std::string("margin_") + kinds[i] + ":" + contacts[j]);
        ASSERT_NEAR(logged, margins[i], 2e-5 * (1.0 + std::abs(pn))) << contacts[j] << " " << kinds[i] << " row " << k;
        smallest_contact = std::min(smallest_contact, margins[i]);
        const std::string key = contacts[j] + " " + kinds[i];
        smallest_contact_of[key] = std::min(smallest_contact_of.count(key) ? smallest_contact_of[key] : margins[i], margins[i]);
      }
    }
  }
  // The same for the tendons: t - t_min, t_max - t.
  double smallest_tendon = std::numeric_limits<double>::infinity();
  std::map<std::string, double> smallest_tendon_of;
  for (size_t h = 0; h < tendons.size(); ++h) {
    const auto& b = bounds["tendons"][h];
    ASSERT_EQ(b["name"].get<std::string>(), tendons[h]);
    const double tmin = b["tmin"].get<double>(), tmax = Bound(b["tmax"], std::numeric_limits<double>::infinity());
    for (size_t k = 0; k < log.rows.size(); ++k) {
      const double t = log.at(k, "tension:" + tendons[h]);
      for (const auto& [kind, margin] : {std::make_pair("lower", t - tmin), std::make_pair("upper", tmax - t)}) {
        smallest_tendon = std::min(smallest_tendon, margin);
        const std::string key = tendons[h] + " " + kind;
        smallest_tendon_of[key] = std::min(smallest_tendon_of.count(key) ? smallest_tendon_of[key] : margin, margin);
      }
    }
  }
  // The summary prints them with 4 significant digits, and names a bound whose margin (from the
  // log) is the smallest (the fingers are alike: several bounds may tie to the log's precision).
  const std::string contact_line = SummaryLine(run.out, "smallest contact margin:");
  EXPECT_NEAR(SummaryNumber(contact_line, "smallest contact margin: "), smallest_contact, 1e-3 * std::abs(smallest_contact))
      << run.out;
  std::smatch named;
  ASSERT_TRUE(std::regex_search(contact_line, named, std::regex(R"(at contact (\S+) (normal|friction|module) )")))
      << contact_line;
  EXPECT_NEAR(smallest_contact_of[named[1].str() + " " + named[2].str()], smallest_contact, 2e-5) << contact_line;
  const std::string tendon_line = SummaryLine(run.out, "smallest tendon margin:");
  EXPECT_NEAR(SummaryNumber(tendon_line, "smallest tendon margin: "), smallest_tendon, 1e-3 * std::abs(smallest_tendon))
      << run.out;
  ASSERT_TRUE(std::regex_search(tendon_line, named, std::regex(R"(at tendon (\S+) (lower|upper) )"))) << tendon_line;
  EXPECT_NEAR(smallest_tendon_of[named[1].str() + " " + named[2].str()], smallest_tendon, 2e-5) << tendon_line;
  EXPECT_NE(run.out.find("steps with a separated contact: 0\n"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("simulated 0.060 s in " + std::to_string(steps) + " steps (dt = 0.002 s)"), std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("log: " + dir + "/out/log.csv (" + std::to_string(steps + 1) + " rows, one every 1 steps)"),
            std::string::npos)
      << run.out;

  // The tracking columns: the error of a pose the object had at a logged instant at most three
  // control periods back (the update reads the state, and with delay=period its report is the
  // previous one's) against the logged reference: |p - p_r| in mm, the angle of q_r^-1 q in deg.
  // The reference moves from the first update on; the rows before the first report (2 ms) are
  // skipped.
  int checked = 0;
  double largest_error_mm = 0.0;
  for (size_t k = 0; k < log.rows.size(); ++k) {
    if (log.at(k, "time") < 2e-3 - 1e-9) continue;
    const double mm = log.at(k, "position_error_mm"), deg = log.at(k, "orientation_error_deg");
    largest_error_mm = std::max(largest_error_mm, mm);
    bool found = false;
    const size_t window = 3 * static_cast<size_t>(std::lround(1e-3 / dt)) + 1;  // three 1 ms periods of rows
    for (size_t j = k; j + window > k && !found; --j) {
      const double dx = log.at(j, "px") - log.at(k, "ref_px"), dy = log.at(j, "py") - log.at(k, "ref_py"),
                   dz = log.at(j, "pz") - log.at(k, "ref_pz");
      // q_r^-1 q: its vector part's length and its scalar part.
      const double w = log.at(j, "qw"), x = log.at(j, "qx"), y = log.at(j, "qy"), z = log.at(j, "qz");
      const double rw = log.at(k, "ref_qw"), rx = -log.at(k, "ref_qx"), ry = -log.at(k, "ref_qy"), rz = -log.at(k, "ref_qz");
      const double ew = rw * w - rx * x - ry * y - rz * z;
      const double ex = rw * x + rx * w + ry * z - rz * y;
      const double ey = rw * y - rx * z + ry * w + rz * x;
      const double ez = rw * z + rx * y - ry * x + rz * w;
      const double angle_deg = 2.0 * std::atan2(std::sqrt(ex * ex + ey * ey + ez * ez), std::abs(ew)) * 180.0 / M_PI;
      found = std::abs(1e3 * std::sqrt(dx * dx + dy * dy + dz * dz) - mm) < 1e-6 + 1e-5 * mm &&
              std::abs(angle_deg - deg) < 1e-6 + 1e-5 * deg;
      if (j == 0) break;
    }
    EXPECT_TRUE(found) << "row " << k << " (t = " << log.at(k, "time") << "): " << mm << " mm, " << deg << " deg";
    ++checked;
  }
  EXPECT_GE(checked, std::lround((0.06 - 2e-3) / dt));  // every row after the first report
  EXPECT_GT(largest_error_mm, 1e-3) << "the reference should be moving";
  // The final tracking error is the last row's, the peak the largest row's; the updates are one
  // per millisecond.
  const size_t last = log.rows.size() - 1;
  const std::string tracking_line = SummaryLine(run.out, "tracking error:");
  const std::string updates_line = SummaryLine(run.out, "control updates:");
  double peak_mm = 0.0, peak_deg = 0.0, final_mm = 0.0, final_deg = 0.0;
  int updates = 0, successful = 0, dim_E = 0;
  ASSERT_EQ(std::sscanf(tracking_line.c_str(), "tracking error: peak %lf mm (t = %*f s), %lf deg (t = %*f s); RMS %*f mm, "
                        "%*f deg; final %lf mm, %lf deg",
                        &peak_mm, &peak_deg, &final_mm, &final_deg),
            4)
      << run.out;
  ASSERT_EQ(std::sscanf(updates_line.c_str(), "control updates: %d (%d successful); dim E = %d", &updates, &successful,
                        &dim_E),
            3)
      << run.out;
  EXPECT_NEAR(peak_mm, largest_error_mm, 5e-4);
  EXPECT_EQ(successful, updates);
  EXPECT_NEAR(final_mm, log.at(last, "position_error_mm"), 5e-4);
  EXPECT_NEAR(final_deg, log.at(last, "orientation_error_deg"), 5e-4);
  EXPECT_GE(updates, steps - 1);  // one per step (rate = 1 / dt), the first command a period late
  EXPECT_LE(updates, steps);
  EXPECT_EQ(dim_E, 18);  // s + r - nv = 54 + 24 - 60
}

// The default log interval is one control period (2 ms = 1 step of the hand), and simulate runs
// scripts/plot_log.py on the log: four images, none blank (a blank one is one colour, a drawn one
// has its curves' colours over a white page).
TEST(ControlledRun, PlotsEveryFigureOfTheLog) {
  const std::string dir = TempDir();
  const CliRun run = Simulate("'" + MovingHand(dir) + "' --duration 0.1 --video none --quiet --out '" + dir + "/out'");
  ASSERT_EQ(run.code, 0) << run.out;
  EXPECT_NE(run.out.find("log: " + dir + "/out/log.csv (51 rows, one every 1 steps)"), std::string::npos) << run.out;
  EXPECT_EQ(ReadLog(dir + "/out/log.csv").rows.size(), 51u);
  EXPECT_NE(run.out.find("plots: " + dir + "/out/plots"), std::string::npos) << run.out;
  for (const char* figure : {"tracking_error.png", "object_trajectory.png", "tensions.png", "contact_forces.png"}) {
    SCOPED_TRACE(figure);
    const Image image = ReadImage(dir + "/out/plots/" + figure);
    ASSERT_GT(image.width, 300);
    ASSERT_GT(image.height, 200);
    long drawn = 0, coloured = 0;
    std::set<int> colours;
    for (int row = 0; row < image.height; ++row) {
      for (int col = 0; col < image.width; ++col) {
        const unsigned char* p = image.At(col, row);
        if (p[0] < 245 || p[1] < 245 || p[2] < 245) ++drawn;
        // Axes and text are black or grey; the curves are in colour.
        if (*std::max_element(p, p + 3) - *std::min_element(p, p + 3) > 60) {
          ++coloured;
          colours.insert((p[0] << 16) | (p[1] << 8) | p[2]);
        }
      }
    }
    const double pixels = static_cast<double>(image.width) * image.height;
    EXPECT_GT(drawn / pixels, 0.02) << "non-white share of the page";
    EXPECT_LT(drawn / pixels, 0.6);
    EXPECT_GT(coloured / pixels, 1e-3) << "the curves' share of the page";
    EXPECT_GT(colours.size(), 10u) << "the curves' colours";
  }
}

// --no-controller: the plant alone. No controller columns, the sidecar says so, no tracking line,
// and the plots are the plant's two (no tracking figures).
TEST(PlantOnlyRun, NoControllerLogsAndPlotsThePlantAlone) {
  const std::string dir = TempDir();
  const CliRun run = Simulate("'" + std::string(BIOMORPH_MODEL_DIR) + "/hand3.xml' --duration 0.02 --video none "
                              "--no-controller --quiet --out '" + dir + "/out'");
  ASSERT_EQ(run.code, 0) << run.out;
  const Log log = ReadLog(dir + "/out/log.csv");
  ASSERT_GT(log.header.size(), 1u);
  EXPECT_EQ(log.header[1].rfind("tension:", 0), 0u) << log.header[1];
  EXPECT_EQ(log.column.count("position_error_mm"), 0u);
  EXPECT_EQ(log.column.count("px"), 0u);
  EXPECT_EQ(log.header.size(), 1u + 24u + 12u * 6u);
  const nlohmann::json sidecar = nlohmann::json::parse(ReadFile(dir + "/out/log.json"));
  EXPECT_EQ(sidecar["controller"].get<bool>(), false);
  EXPECT_EQ(run.out.find("tracking error"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("smallest tendon margin:"), std::string::npos) << run.out;
  EXPECT_TRUE(Exists(dir + "/out/plots/tensions.png"));
  EXPECT_TRUE(Exists(dir + "/out/plots/contact_forces.png"));
  EXPECT_FALSE(Exists(dir + "/out/plots/tracking_error.png"));
  EXPECT_FALSE(Exists(dir + "/out/plots/object_trajectory.png"));
}

}  // namespace
}  // namespace biomorph::cli_options
