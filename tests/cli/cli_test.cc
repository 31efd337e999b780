// The command-line program end to end: a short simulate writes an MP4 of duration x fps frames
// (read back with ffprobe) and a log with one row per logged step; analyze prints the force
// distribution; every error case gives one line and a non-zero exit code, and leaves no file
// claiming to be complete.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

struct CliRun {
  int code;
  std::string out;  // stdout and stderr
};

CliRun Execute(const std::string& args, const std::string& env = "") {
  const std::string command = env + " '" + std::string(BIOMORPH_CLI) + "' " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  std::string out;
  char buffer[4096];
  while (size_t n = fread(buffer, 1, sizeof(buffer), pipe)) out.append(buffer, n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

std::string Model(const std::string& name) { return std::string(BIOMORPH_MODEL_DIR) + "/" + name; }

std::string TempDir(const std::string& tag) {
  char pattern[] = "/tmp/biomorph_cli_XXXXXX";
  const std::string dir = mkdtemp(pattern);
  return dir + "/" + tag;
}

bool Exists(const std::string& path) {
  struct stat s;
  return stat(path.c_str(), &s) == 0;
}

std::string Capture(const std::string& command) {
  FILE* pipe = popen(command.c_str(), "r");
  std::string out;
  char buffer[4096];
  while (size_t n = fread(buffer, 1, sizeof(buffer), pipe)) out.append(buffer, n);
  pclose(pipe);
  return out;
}

TEST(Simulate, WritesAVideoOfDurationTimesFpsFramesAndALogRowPerStep) {
  const std::string out = TempDir("sphere");
  const CliRun run = Execute("simulate '" + Model("sphere_plane.xml") + "' --duration 0.5 --fps 20 --width 160 --height 120 " +
                          "--log-every 1 --no-plots --quiet --out '" + out + "'");
  ASSERT_EQ(run.code, 0) << run.out;
  const std::string video = out + "/video.mp4";
  ASSERT_TRUE(Exists(video)) << run.out;
  const std::string frames =
      Capture("ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames,codec_name,pix_fmt "
              "-of default=noprint_wrappers=1 '" + video + "'");
  EXPECT_NE(frames.find("nb_read_frames=10"), std::string::npos) << frames;  // 0.5 s x 20 fps
  EXPECT_NE(frames.find("codec_name=h264"), std::string::npos) << frames;
  EXPECT_NE(frames.find("pix_fmt=yuv420p"), std::string::npos) << frames;

  std::ifstream log(out + "/log.csv");
  std::string line;
  std::getline(log, line);
  EXPECT_EQ(line.rfind("time,", 0), 0u) << line;
  long rows = 0;
  double last_time = -1.0;
  while (std::getline(log, line)) {
    const double t = std::stod(line.substr(0, line.find(',')));
    EXPECT_GT(t, last_time);
    last_time = t;
    ++rows;
  }
  std::ifstream sidecar_file(out + "/log.json");
  const nlohmann::json sidecar = nlohmann::json::parse(sidecar_file);
  const long steps = sidecar["steps"].get<long>();
  const double dt = sidecar["timestep"].get<double>();
  EXPECT_EQ(steps, std::lround(0.5 / dt));
  EXPECT_EQ(rows, steps + 1);  // the initial state and one row after every step
  EXPECT_NEAR(last_time, steps * dt, 1e-9);
  EXPECT_EQ(sidecar["rows"].get<long>(), rows);
}

TEST(Simulate, PngSequenceAndSnapshot) {
  const std::string out = TempDir("png");
  const CliRun run = Execute("simulate '" + Model("sphere_plane.xml") + "' --duration 0.2 --fps 10 --width 64 --height 48 " +
                          "--video '" + out + "/f_%03d.png' --snapshot '" + out + "/last.png' --log none --quiet");
  ASSERT_EQ(run.code, 0) << run.out;
  EXPECT_TRUE(Exists(out + "/f_000.png"));
  EXPECT_TRUE(Exists(out + "/f_001.png"));
  EXPECT_FALSE(Exists(out + "/f_002.png"));  // 0.2 s x 10 fps = 2 frames
  EXPECT_TRUE(Exists(out + "/last.png"));
}

TEST(Simulate, ErrorsGiveOneLineAndANonZeroExitCode) {
  const std::string out = TempDir("errors");
  CliRun run = Execute("simulate /no/such/model.xml --quiet --out '" + out + "'");
  EXPECT_EQ(run.code, 2);
  EXPECT_NE(run.out.find("cannot open model /no/such/model.xml"), std::string::npos) << run.out;

  const std::string bad = out + "_bad.xml";
  std::ofstream(bad) << "<mujoco><worldbody><body></mujoco>";
  run = Execute("simulate '" + bad + "' --quiet --out '" + out + "'");
  EXPECT_EQ(run.code, 2);
  EXPECT_NE(run.out.find("MuJoCo could not load the model"), std::string::npos) << run.out;
  EXPECT_EQ(std::count(run.out.begin(), run.out.end(), '\n'), 1) << run.out;  // MuJoCo's lines folded

  // A bad plugin configuration: MuJoCo's load error, on one line, naming the instance, key and value.
  std::ifstream scene(Model("sphere_plane.xml"));
  std::stringstream text;
  text << scene.rdbuf();
  std::string xml = text.str();
  const std::string stiffness = "<config key=\"stiffness\" value=\"1e4,0.1\"/>";
  ASSERT_NE(xml.find(stiffness), std::string::npos);
  xml.replace(xml.find(stiffness), stiffness.size(), "<config key=\"stiffness\" value=\"-3,0.1\"/>");
  const std::string negative = std::string(BIOMORPH_MODEL_DIR) + "/.cli_negative_stiffness_" + std::to_string(getpid()) + ".xml";
  std::ofstream(negative) << xml;
  run = Execute("simulate '" + negative + "' --quiet --out '" + out + "'");
  std::remove(negative.c_str());
  EXPECT_EQ(run.code, 2);
  EXPECT_NE(run.out.find("biomorph.contact \"ball_floor\": stiffness: \"-3,0.1\" must be non-negative"),
            std::string::npos) << run.out;
  EXPECT_EQ(std::count(run.out.begin(), run.out.end(), '\n'), 1) << run.out;

  run = Execute("simulate '" + Model("sphere_plane.xml") + "' --camera nosuchcam --quiet --out '" + out + "'");
  EXPECT_EQ(run.code, 2);
  EXPECT_NE(run.out.find("nosuchcam"), std::string::npos) << run.out;
  EXPECT_FALSE(Exists(out + "/video.mp4"));

  run = Execute("simulate '" + Model("sphere_plane.xml") + "' --quiet --out /proc/biomorph_cannot_write_here");
  EXPECT_EQ(run.code, 2);
  EXPECT_NE(run.out.find("/proc/biomorph_cannot_write_here"), std::string::npos) << run.out;

  // ffmpeg missing: no video is left under the target's name.
  run = Execute("simulate '" + Model("sphere_plane.xml") + "' --duration 0.1 --quiet --no-plots --out '" + out + "'",
                "PATH=/nonexistent");
  EXPECT_NE(run.code, 0);
  EXPECT_NE(run.out.find("ffmpeg"), std::string::npos) << run.out;
  EXPECT_FALSE(Exists(out + "/video.mp4"));
  EXPECT_EQ(std::count(run.out.begin(), run.out.end(), '\n'), 1) << run.out;
}

// --preload gives every contact's constrained components and every tendon's tension, the same
// numbers the full analysis prints.
TEST(Analyze, PreloadPrintsTheCommandedForcesAsPreloadKeys) {
  const CliRun run = Execute("analyze '" + Model("hand3.xml") + "' --preload");
  ASSERT_EQ(run.code, 0) << run.out;
  const nlohmann::json pre = nlohmann::json::parse(run.out);
  const nlohmann::json full = nlohmann::json::parse(Execute("analyze '" + Model("hand3.xml") + "' --json").out);
  ASSERT_EQ(pre["contacts"].size(), 12u);
  ASSERT_EQ(pre["tendons"].size(), 24u);
  for (const auto& c : full["contacts"]) {
    const auto& components = pre["contacts"].at(c["name"].get<std::string>());
    EXPECT_TRUE(components.size() == 4 || components.size() == 5) << c["name"];
    EXPECT_NEAR(components[2].get<double>(), c["p_n"].get<double>(), 1e-12) << c["name"];
  }
  for (const auto& t : full["tendons"]) {
    EXPECT_NEAR(pre["tendons"].at(t["name"].get<std::string>()).get<double>(), t["tension"].get<double>(), 1e-12);
  }
}

TEST(Analyze, PrintsTheForceDistributionOfTheHand) {
  const CliRun run = Execute("analyze '" + Model("hand3.xml") + "' --json");
  ASSERT_EQ(run.code, 0) << run.out;
  const nlohmann::json out = nlohmann::json::parse(run.out);
  EXPECT_EQ(out["s"].get<int>(), 54);
  EXPECT_EQ(out["r"].get<int>(), 24);
  EXPECT_EQ(out["dim_E"].get<int>(), 18);
  EXPECT_EQ(out["contacts"].size(), 12u);
  EXPECT_EQ(out["tendons"].size(), 24u);
  EXPECT_GT(out["optimizer"]["smallest_margin"].get<double>(), 0.0);
  for (const auto& c : out["contacts"]) EXPECT_GT(c["margin_normal"].get<double>(), 0.0) << c["name"];
  const CliRun table = Execute("analyze '" + Model("hand3.xml") + "'");
  EXPECT_EQ(table.code, 0);
  EXPECT_NE(table.out.find("dim E (active internal forces) = 18"), std::string::npos) << table.out;
  const CliRun no_controller = Execute("analyze '" + Model("sphere_plane.xml") + "'");
  EXPECT_EQ(no_controller.code, 2);
  EXPECT_NE(no_controller.out.find("biomorph:controller"), std::string::npos) << no_controller.out;
}

}  // namespace
