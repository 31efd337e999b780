// The command line against hostile and careless input: each case reproduces a way a run once hung,
// destroyed a file, ran a shell command, computed nothing with exit 0, or printed a useless
// message. The program is started with an argument vector (no shell here either), with a time
// limit, in a scratch folder of its own.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

extern char** environ;

namespace {
namespace fs = std::filesystem;

std::string Model(const std::string& name) { return std::string(BIOMORPH_MODEL_DIR) + "/" + name; }

fs::path ScratchFolder() {
  char pattern[] = "/tmp/biomorph_hostile_XXXXXX";
  return fs::path(mkdtemp(pattern));
}

// A started program: its output goes to a file in the scratch folder (stderr too, unless
// `stderr_file` is given).
struct Process {
  pid_t pid = -1;
  fs::path output;
};

Process Start(const std::vector<std::string>& args, const fs::path& cwd, const fs::path& stderr_file = "") {
  static int started = 0;
  Process p;
  p.output = cwd / (".output" + std::to_string(++started) + ".txt");
  std::vector<std::string> argv_strings = {BIOMORPH_CLI};
  argv_strings.insert(argv_strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_strings) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addchdir_np(&actions, cwd.c_str());
  posix_spawn_file_actions_addopen(&actions, 1, p.output.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (stderr_file.empty()) {
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
  } else {
    posix_spawn_file_actions_addopen(&actions, 2, stderr_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  }
  EXPECT_EQ(posix_spawn(&p.pid, argv[0], &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  return p;
}

struct Result {
  int code = -1;  // exit code; -1 if it had to be killed
  std::string out;
};

Result Finish(const Process& p, double limit_seconds = 120.0) {
  Result r;
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit_seconds);
  while (waitpid(p.pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(p.pid, SIGKILL);
      waitpid(p.pid, &status, 0);
      r.out = "(killed after " + std::to_string(limit_seconds) + " s) ";
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (WIFEXITED(status)) r.code = WEXITSTATUS(status);
  std::ifstream in(p.output);
  std::stringstream text;
  text << in.rdbuf();
  r.out += text.str();
  fs::remove(p.output);
  return r;
}

Result RunCli(const std::vector<std::string>& args, const fs::path& cwd, double limit_seconds = 120.0) {
  return Finish(Start(args, cwd), limit_seconds);
}

std::string Edited(const std::string& source, const std::string& from, const std::string& to, const fs::path& dir,
                   const std::string& name) {
  std::ifstream in(source);
  std::stringstream text;
  text << in.rdbuf();
  std::string xml = text.str();
  const size_t at = xml.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) xml.replace(at, from.size(), to);
  const fs::path path = dir / name;
  std::ofstream(path) << xml;
  return path.string();
}

std::vector<std::string> Entries(const fs::path& dir) {
  std::vector<std::string> names;
  if (!fs::exists(dir)) return names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  return names;
}

// ---- Bad arguments and models: one line, exit 2, nothing created ------------------------------

struct BadRun {
  const char* sentence;
  std::vector<std::string> args;  // after "simulate <model>"; {model} is replaced by the model
  const char* edit_from;          // an edit of models/hand3.xml, or nullptr
  const char* edit_to;
  const char* expected;           // part of the one-line message
};

const std::vector<BadRun>& BadRuns() {
  static const std::vector<BadRun> cases = {
      {"ADurationThatIsNotANumber", {"--duration", "nan"}, nullptr, nullptr, "--duration: must be a finite number > 0, not nan"},
      {"AnInfiniteDuration", {"--duration", "inf"}, nullptr, nullptr, "must be a finite number > 0, not inf"},
      {"ADurationBeyondTheCap", {"--duration", "1e20"}, nullptr, nullptr, "--duration 1e+20 s is beyond the cap of 1e6 s"},
      {"ADurationShorterThanATimestep", {"--duration", "1e-9"}, nullptr, nullptr,
       "--duration 1e-09 s is shorter than one timestep (0.002 s"},
      {"AFrameRateBeyondTheCap", {"--fps", "1e9"}, nullptr, nullptr, "--fps 1e+09 is beyond the cap of 1000"},
      {"AnImageBeyondTheCap", {"--width", "16384"}, nullptr, nullptr, "--width"},
      {"ALogEveryZeroSteps", {"--log-every", "0"}, nullptr, nullptr, "--log-every: must be an integer >= 1, not 0"},
      // (Linux limits one argument to 128 KiB.)
      {"AHundredKilobyteNumber", {"--duration", std::string(100000, '9')}, nullptr, nullptr, "characters)"},
      {"AMisspeltControllerElement", {}, "biomorph:controller", "biomorph:controler",
       "custom element \"biomorph:controler\" is not a biomorph element: did you mean \"biomorph:controller\"?"},
      {"AnOldStyleContactElement", {}, "<text name=\"biomorph:controller\"", "<text name=\"biomorph:Contact:x\" data=\"k=1\"/><text name=\"biomorph:controller\"",
       "custom element \"biomorph:Contact:x\" is not a biomorph element"},
      {"ARateThatWouldHangTheFirstStep", {}, "rate=500", "rate=1e308", "rate: \"1e308\" must be in [1, 500] Hz"},
      {"ARateThatNeverUpdates", {}, "rate=500", "rate=1e-300", "rate: \"1e-300\" must be in [1, 500] Hz"},
      {"AnAngleThatMakesEveryUpdateFail", {}, "angle_deg=10", "angle_deg=1e308", "angle_deg: \"1e308\" must be in [-360, 360] deg"},
      {"AnFmaxBeyondTheLargestDouble", {}, "<config key=\"fmax\" value=\"40\"/>", "<config key=\"fmax\" value=\"1e400\"/>",
       "fmax: \"1e400\" is out of range"},
  };
  return cases;
}

void PrintTo(const BadRun& c, std::ostream* os) { *os << c.sentence; }

class HostileArguments : public ::testing::TestWithParam<BadRun> {};

TEST_P(HostileArguments, GiveOneLineExitTwoAndCreateNothing) {
  const BadRun& c = GetParam();
  const fs::path dir = ScratchFolder();
  const std::string model =
      c.edit_from ? Edited(Model("hand3.xml"), c.edit_from, c.edit_to, dir, "edited.xml") : Model("hand3.xml");
  std::vector<std::string> args = {"simulate", model, "--out", (dir / "out").string(), "--no-plots", "--quiet"};
  args.insert(args.end(), c.args.begin(), c.args.end());
  const Result r = RunCli(args, dir, 60.0);
  EXPECT_EQ(r.code, 2) << r.out.substr(0, 500);
  EXPECT_NE(r.out.find(c.expected), std::string::npos) << r.out.substr(0, 500);
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out.substr(0, 500);
  EXPECT_LT(r.out.size(), 700u);
  EXPECT_FALSE(fs::exists(dir / "out")) << "the output folder was made for a run that could not start";
  EXPECT_FALSE(fs::exists(dir / "MUJOCO_LOG.TXT"));
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Reproducers, HostileArguments, ::testing::ValuesIn(BadRuns()),
                         [](const auto& info) { return std::string(info.param.sentence); });

TEST(HostileModel, ADirectoryIsNamedAsOne) {
  const fs::path dir = ScratchFolder();
  const Result r = RunCli({"simulate", dir.string(), "--no-plots"}, dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("cannot open model " + dir.string() + ": it is a directory"), std::string::npos) << r.out;
  fs::remove_all(dir);
}

TEST(HostileModel, AControllerThatNeverSucceedsFailsTheRunAsASingularHand) {
  // The "object" is a finger bone: the hand Jacobian is singular at every update.
  const fs::path dir = ScratchFolder();
  const std::string model = Edited(Model("hand3.xml"), "object=object", "object=f1_proximal", dir, "bone.xml");
  const Result r = RunCli({"simulate", model, "--duration", "0.02", "--video", "none", "--no-plots", "--quiet", "--out",
                        (dir / "out").string()},
                       dir);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("verdict: FAIL"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("singular_hand: 9 violation(s); first singular_hand: hand singular (A_h singular, or Gbar rank "
                       "deficient) at t = 0.0000 s"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("the hand Jacobian A_h is singular"), std::string::npos) << "the warning, whole: " << r.out;
  EXPECT_NE(r.out.find("control updates: 9 (0 successful)"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir / "out" / "log.csv"));  // kept: it shows what happened
  EXPECT_TRUE(fs::exists(dir / "out" / "summary.json"));
  fs::remove_all(dir);
}

// ---- Outputs: never an input, only regular files replaced, nothing left behind ----------------

TEST(HostileOutputs, TheModelIsNeverAnOutput) {
  const fs::path dir = ScratchFolder();
  const std::string model = (dir / "hand.xml").string();
  fs::copy_file(Model("hand3.xml"), model);
  const auto size = fs::file_size(model);
  struct Case {
    std::vector<std::string> outputs;
    int code;
  };
  const std::string csv = (dir / "hand.csv").string();
  for (const Case& c : {Case{{"--log", model}, 2}, Case{{"--log", csv, "--snapshot", model}, 2},
                        Case{{"--log", csv}, 0}}) {
    std::vector<std::string> args = {"simulate", model, "--duration", "0.002", "--video", "none", "--no-plots", "--quiet"};
    args.insert(args.end(), c.outputs.begin(), c.outputs.end());
    const Result r = RunCli(args, dir);
    EXPECT_EQ(r.code, c.code) << r.out;
    if (c.code == 2) {
      EXPECT_NE(r.out.find("is the model file"), std::string::npos) << r.out;
    }
    EXPECT_EQ(fs::file_size(model), size);
  }
  fs::remove_all(dir);
}

TEST(HostileOutputs, OnlyRegularFilesAreReplaced) {
  const fs::path dir = ScratchFolder();
  const fs::path fifo = dir / "fifo.csv", link = dir / "link.csv", target = dir / "target.csv";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0644), 0);
  std::ofstream(target) << "keep me\n";
  fs::create_symlink(target, link);
  for (const std::string& log : {fifo.string(), link.string(), std::string("/dev/null")}) {
    const Result r = RunCli({"simulate", Model("hand3.xml"), "--duration", "0.002", "--video", "none", "--no-plots",
                          "--quiet", "--log", log},
                         dir);
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("only regular files are replaced"), std::string::npos) << r.out;
  }
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(fifo)));
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link)));
  std::ifstream in(target);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "keep me");
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  fs::remove_all(dir);
}

TEST(HostileOutputs, NoPathReachesAShell) {
  // Quotes and command substitutions in the model's name and the output folder: the plots run
  // with an argument vector, so nothing is executed and the run succeeds.
  const fs::path dir = ScratchFolder();
  const std::string model = (dir / "m'$(touch PWNED)'.xml").string();
  fs::copy_file(Model("sphere_plane.xml"), model);
  const std::string out = (dir / "o'; touch PWNED2; '").string();
  const Result r = RunCli({"simulate", model, "--duration", "0.05", "--video", "none", "--quiet", "--out", out}, dir);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(fs::path(out) / "plots")) << r.out;
  for (const char* planted : {"PWNED", "PWNED2"}) {
    EXPECT_FALSE(fs::exists(dir / planted)) << planted;
    EXPECT_FALSE(fs::exists(fs::path(out) / planted)) << planted;
  }
  fs::remove_all(dir);
}

// Waits until `path` exists (a run has started writing), at most `seconds`.
bool AppearsWithin(const fs::path& path, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < deadline) {
    if (fs::exists(path)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

TEST(HostileOutputs, ABusyFolderIsRefusedAndAnInterruptedRunLeavesNothing) {
  const fs::path dir = ScratchFolder();
  const fs::path out = dir / "out";
  // A long run with a PNG sequence: its frames wait under temporary names.
  const Process first = Start({"simulate", Model("hand3.xml"), "--duration", "60", "--quiet", "--no-plots", "--width",
                               "64", "--height", "48", "--fps", "200", "--out", out.string(), "--video",
                               (out / "f_%05d.png").string()},
                              dir);
  ASSERT_TRUE(AppearsWithin(out, 60.0));
  bool pending_frame = false;
  for (int i = 0; i < 1000 && !pending_frame; ++i) {
    for (const auto& name : Entries(out)) pending_frame |= name.rfind(".f_", 0) == 0;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(pending_frame);
  const Result second = RunCli({"simulate", Model("hand3.xml"), "--duration", "0.002", "--video", "none", "--no-plots",
                             "--quiet", "--out", out.string()},
                            dir);
  EXPECT_EQ(second.code, 2) << second.out;
  EXPECT_NE(second.out.find("is in use by another biomorph run"), std::string::npos) << second.out;
  kill(first.pid, SIGINT);
  const Result interrupted = Finish(first);
  EXPECT_EQ(interrupted.code, 130) << interrupted.out;
  EXPECT_NE(interrupted.out.find("interrupted by signal 2"), std::string::npos) << interrupted.out;
  EXPECT_TRUE(Entries(out).empty()) << "left behind: " << (Entries(out).empty() ? "" : Entries(out)[0]);
  fs::remove_all(dir);
}

TEST(HostileOutputs, MujocoWarningsGoToStandardErrorAndNoLogFileIsWritten) {
  // A timestep of 0.05 s makes the sphere scene with explicit springs diverge (plugin/README.md,
  // "Integration": the implicit ones would hold it): MuJoCo warns of a bad acceleration.
  const fs::path dir = ScratchFolder();
  Edited(Edited(Model("sphere_plane.xml"), "timestep=\"1e-4\"", "timestep=\"0.05\"", dir, "fast0.xml"),
         "<config key=\"stiffness\" value=\"1e4,0.1\"/>",
         "<config key=\"stiffness\" value=\"1e4,0.1\"/><config key=\"integration\" value=\"explicit\"/>", dir,
         "fast.xml");
  const Result r = Finish(Start({"simulate", (dir / "fast.xml").string(), "--duration", "5", "--video", "none",
                                  "--no-plots", "--quiet", "--out", (dir / "o").string()},
                                 dir, dir / "stderr.txt"));
  EXPECT_EQ(r.code, 1) << r.out;  // the verdict: diverged
  std::ifstream err(dir / "stderr.txt");
  std::stringstream err_text;
  err_text << err.rdbuf();
  std::stringstream out_text(r.out);
  EXPECT_EQ(out_text.str().find("WARNING"), std::string::npos) << out_text.str();
  EXPECT_NE(err_text.str().find("biomorph: MuJoCo warning: "), std::string::npos) << err_text.str();
  EXPECT_FALSE(fs::exists(dir / "MUJOCO_LOG.TXT"));
  fs::remove_all(dir);
}

}  // namespace
