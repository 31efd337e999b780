// The controller keys waypoints and pose_file (controller/mujoco/waypoint_settings.h): the key's
// units, the pose file and the key giving the same trajectory, the choice MakeObjectTrajectory
// makes, and every error naming the model file, the element, the key, the waypoint (file:line)
// and the value.
#include "controller/mujoco/waypoint_settings.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "controller/mujoco/controller_settings.h"
#include "controller/mujoco/hand_controller.h"
#include "plugin/geometry/se3.h"
#include "plugin/mujoco/config.h"
#include "plugin/mujoco/model_loader.h"

namespace biomorph {
namespace {

constexpr double kDeg = M_PI / 180.0;

// A folder of its own for the pose files, removed with them at the end.
struct Folder {
  std::string path = std::string(::testing::TempDir()) + "waypoint_settings_" + std::to_string(::getpid());
  Folder() { std::filesystem::create_directories(path); }
  ~Folder() { std::filesystem::remove_all(path); }
  std::string Write(const std::string& name, const std::string& text) const {
    std::ofstream(path + "/" + name) << text;
    return path + "/" + name;
  }
  std::string model() const { return path + "/model.xml"; }  // the model file messages name
};

// A free ball whose biomorph:controller element has `data`.
ModelPtr Ball(const std::string& data) {
  const std::string xml = "<mujoco><option timestep='0.0005'/><worldbody><body name='ball'><freejoint/>"
                          "<geom size='0.01'/></body></worldbody><custom><text name='biomorph:controller' data='" +
                          data + "'/></custom></mujoco>";
  mjSpec* spec = mj_parseXMLString(xml.c_str(), nullptr, nullptr, 0);
  EXPECT_NE(spec, nullptr);
  ModelPtr m(mj_compile(spec, nullptr));
  mj_deleteSpec(spec);
  EXPECT_NE(m, nullptr);
  return m;
}

// The ball's settings; the model is said to come from model_path (the folder a relative
// pose_file is read from).
ControllerSettings Read(const std::string& data, const std::string& model_path) {
  return ReadControllerSettings(Ball(data).get(), model_path);
}

std::string ErrorOf(const std::string& data, const std::string& model_path) {
  try {
    Read(data, model_path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

RigidTransform StartPose() {
  RigidTransform X = RigidTransform::Identity();
  X.linear() = ExpSO3(Vec3(0.3, -0.2, 0.9));
  X.translation() = Vec3(0.0, 0.01, 0.1);
  return X;
}

constexpr const char* kWaypoints =
    "waypoints=0.5,0,0,0,0,0,0;1.0,0,0,0.003,0,0,5;1.5,0.001,0,0.003,10,0,5;2.0,0,0,0.006,0,-30,170;2.4,0,0,0.006,0,0,"
    "200;";

TEST(WaypointSettings, TheKeyGivesSecondsMetresAndDegrees) {
  const ControllerSettings s = Read(std::string("object=ball ") + kWaypoints, "x.xml");
  ASSERT_EQ(s.waypoints.size(), 5u);  // the trailing ';' ends the list
  EXPECT_DOUBLE_EQ(s.waypoints[1].t, 1.0);
  EXPECT_DOUBLE_EQ(s.waypoints[1].p_O0O_W.z(), 0.003);
  EXPECT_NEAR(s.waypoints[1].r_O0O.z(), 5 * kDeg, 1e-15);
  EXPECT_NEAR(s.waypoints[4].r_O0O.z(), 200 * kDeg, 1e-15);
  // MakeObjectTrajectory takes them: the reference passes through the second waypoint.
  const std::unique_ptr<ObjectTrajectory> trajectory = MakeObjectTrajectory(s, StartPose());
  const ObjectReference r = trajectory->Evaluate(1.0);
  EXPECT_LT((r.X_WO.translation() - StartPose().translation() - Vec3(0, 0, 0.003)).norm(), 1e-15);
  EXPECT_LT((r.X_WO.linear() - StartPose().linear() * ExpSO3(Vec3(0, 0, 5 * kDeg))).norm(), 1e-14);
}

// The same waypoints as rows t,x,y,z,qw,qx,qy,qz (a header, a comment, blank lines; quaternions
// rounded to 9 digits, one of them given as -q, another past 180 deg) give the same reference.
TEST(WaypointSettings, ThePoseFileAndTheKeyGiveTheSameTrajectory) {
  const Folder folder;
  const ControllerSettings from_key = Read(std::string("object=ball ") + kWaypoints, folder.model());
  std::string csv = "t,x,y,z,qw,qx,qy,qz\n# the same poses as kWaypoints\n\n";
  int row = 0;
  for (const Waypoint& w : from_key.waypoints) {
    Eigen::Quaterniond q(ExpSO3(w.r_O0O));
    if (row++ == 2) q.coeffs() *= -1.0;
    char line[200];
    std::snprintf(line, sizeof(line), "%.17g,%.17g,%.17g,%.17g,%.9f,%.9f,%.9f,%.9f\n", w.t, w.p_O0O_W.x(),
                  w.p_O0O_W.y(), w.p_O0O_W.z(), q.w(), q.x(), q.y(), q.z());
    csv += line;
  }
  folder.Write("poses.csv", csv);
  const ControllerSettings from_file = Read("object=ball pose_file=poses.csv", folder.model());
  ASSERT_EQ(from_file.waypoints.size(), from_key.waypoints.size());
  const auto a = MakeObjectTrajectory(from_key, StartPose()), b = MakeObjectTrajectory(from_file, StartPose());
  for (double t = 0.0; t < 3.0; t += 0.01) {
    const ObjectReference ra = a->Evaluate(t), rb = b->Evaluate(t);
    EXPECT_LT((ra.X_WO.matrix() - rb.X_WO.matrix()).norm(), 1e-8) << "t = " << t;
    EXPECT_LT((ra.w_B - rb.w_B).norm() + (ra.v_W - rb.v_W).norm(), 1e-7) << "t = " << t;
    EXPECT_LT((ra.dw_B - rb.dw_B).norm() + (ra.a_W - rb.a_W).norm(), 1e-6) << "t = " << t;
  }
  // An absolute path reads the same file from anywhere.
  EXPECT_EQ(Read("object=ball pose_file=" + folder.path + "/poses.csv", "elsewhere/x.xml").waypoints.size(), 5u);
}

TEST(WaypointSettings, TheSettingsChooseTheReference) {
  ControllerSettings s = Read("object=ball start=0.1 duration=1 translation=0,0,0.01", "x.xml");
  EXPECT_TRUE(s.waypoints.empty());
  EXPECT_NE(dynamic_cast<MinimumJerkMove*>(MakeObjectTrajectory(s, StartPose()).get()), nullptr);
  s = Read(std::string("object=ball ") + kWaypoints, "x.xml");
  EXPECT_NE(dynamic_cast<WaypointTrajectory*>(MakeObjectTrajectory(s, StartPose()).get()), nullptr);
  // A caller's own trajectory replaces both, and gets the start pose.
  RigidTransform given = RigidTransform::Identity();
  s.custom_trajectory = [&given](const RigidTransform& X_WO0) {
    given = X_WO0;
    ObjectTrajectoryParameters hold;
    return std::make_unique<MinimumJerkMove>(X_WO0, hold);
  };
  EXPECT_NE(dynamic_cast<MinimumJerkMove*>(MakeObjectTrajectory(s, StartPose()).get()), nullptr);
  EXPECT_TRUE(given.isApprox(StartPose()));
  s.custom_trajectory = [](const RigidTransform&) { return std::unique_ptr<ObjectTrajectory>(); };
  EXPECT_THROW(MakeObjectTrajectory(s, StartPose()), std::invalid_argument);
}

// Waypoints or a trajectory a C++ caller sets that make no trajectory are refused when the
// controller is made (on the default hand), as a ConfigError naming the model file and the element.
TEST(WaypointSettings, TheControllerRefusesATrajectoryItCannotMake) {
  const std::string path = std::string(BIOMORPH_MODEL_DIR) + "/hand3.xml";
  const ModelPtr m = LoadModel(path);
  ControllerSettings s = ReadControllerSettings(m.get(), path);
  s.waypoints = {{0.0, Vec3::Zero(), Vec3::Zero()}, {0.0, Vec3::UnitZ() * 0.01, Vec3::Zero()}};
  try {
    HandController controller(m.get(), s, "x.xml");  // the path names the file in messages
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "x.xml: biomorph:controller: waypoint trajectory: waypoint 1 has time 0 s, not after the previous "
              "waypoint's 0 s (times must increase)");
  }
  s.waypoints.clear();
  s.custom_trajectory = [](const RigidTransform&) { return std::unique_ptr<ObjectTrajectory>(); };
  try {
    HandController controller(m.get(), s, "x.xml");
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "x.xml: biomorph:controller: the controller's custom_trajectory returned no trajectory");
  }
}

struct ErrorCase {
  const char* sentence;
  const char* data;              // the element's data after "object=ball "
  const char* file;              // poses.csv's text, or nullptr for none
  const char* expected;          // the message, with FOLDER for the test's folder
};

const ErrorCase kErrorCases[] = {
    {"OneWaypointIsTooFew", "waypoints=0,0,0,0,0,0,0", nullptr,
     "FOLDER/model.xml: biomorph:controller: waypoints: \"0,0,0,0,0,0,0\" needs at least two waypoints (the start "
     "pose and one more), got 1"},
    {"AWaypointWithTooFewNumbers", "waypoints=0,0,0,0,0,0,0;1,0,0", nullptr,
     "FOLDER/model.xml: biomorph:controller: waypoints: \"1,0,0\" (waypoint 2) must be 7 comma-separated finite "
     "numbers t,x,y,z,rx,ry,rz (s, m, deg)"},
    {"AWaypointThatIsNotANumber", "waypoints=0,0,0,0,0,0,0;1,0,0,up,0,0,0", nullptr,
     "FOLDER/model.xml: biomorph:controller: waypoints: \"1,0,0,up,0,0,0\" (waypoint 2) must be 7"},
    {"ANonFiniteWaypoint", "waypoints=0,0,0,0,0,0,0;1,0,0,nan,0,0,0", nullptr,
     "waypoints: \"1,0,0,nan,0,0,0\" (waypoint 2) must be 7 comma-separated finite"},
    {"AnEmptyWaypoint", "waypoints=0,0,0,0,0,0,0;;1,0,0,0,0,0,0", nullptr, "waypoints: \"\" (waypoint 2) must be 7"},
    {"TimesThatDoNotIncrease", "waypoints=0,0,0,0,0,0,0;1,0,0,0.001,0,0,0;1,0,0,0,0,0,0", nullptr,
     "FOLDER/model.xml: biomorph:controller: waypoints: \"1,0,0,0,0,0,0\" (waypoint 3) has time 1 s, not after the "
     "previous waypoint's 1 s (times must increase)"},
    {"AFirstWaypointOffTheStartPose", "waypoints=0.5,0,0,0.002,0,0,0;1,0,0,0,0,0,0", nullptr,
     "waypoints: \"0.5,0,0,0.002,0,0,0\" (waypoint 1) must be the start pose"},
    {"ATurnBeyondAFullTurn", "waypoints=0,0,0,0,0,0,0;1,0,0,0,0,0,361", nullptr,
     "waypoints: \"1,0,0,0,0,0,361\" (waypoint 2) turns 361 deg from the start pose (at most 360 deg)"},
    {"WaypointsWithAMoveKey", "duration=2 waypoints=0,0,0,0,0,0,0;1,0,0,0,0,0,0", nullptr,
     "FOLDER/model.xml: biomorph:controller: duration: \"2\" cannot be given with waypoints (the waypoints replace "
     "the minimum-jerk move's start, duration, translation, axis and angle_deg)"},
    {"APoseFileWithAMoveKey", "angle_deg=5 pose_file=poses.csv", "0,0,0,0,1,0,0,0\n1,0,0,0,1,0,0,0\n",
     "angle_deg: \"5\" cannot be given with pose_file"},
    {"BothWaypointsAndAPoseFile", "waypoints=0,0,0,0,0,0,0;1,0,0,0,0,0,0 pose_file=poses.csv", "",
     "FOLDER/model.xml: biomorph:controller: pose_file: \"poses.csv\" cannot be given with waypoints (one of them, or "
     "neither)"},
    {"AMissingPoseFile", "pose_file=missing.csv", nullptr,
     "FOLDER/model.xml: biomorph:controller: pose_file: \"missing.csv\" cannot be read (FOLDER/missing.csv)"},
    {"APoseFileThatIsAFolder", "pose_file=.", nullptr,
     "FOLDER/model.xml: biomorph:controller: pose_file: \".\" cannot be read (FOLDER/.)"},
    {"AnEmptyPoseFile", "pose_file=poses.csv", "# nothing\n",
     "FOLDER/model.xml: biomorph:controller: pose_file: \"poses.csv\" has no pose rows (FOLDER/poses.csv)"},
    {"ARowWithTooFewNumbers", "pose_file=poses.csv", "t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n1,0,0,0.01,1,0,0\n",
     "FOLDER/model.xml: biomorph:controller: pose_file: FOLDER/poses.csv:3: \"1,0,0,0.01,1,0,0\" must be 8 "
     "comma-separated finite numbers t,x,y,z,qw,qx,qy,qz (s, m, unit quaternion)"},
    {"ARowThatIsNotNumbers", "pose_file=poses.csv", "0,0,0,0,1,0,0,0\n1,0,0,0.01,one,0,0,0\n",
     "pose_file: FOLDER/poses.csv:2: \"1,0,0,0.01,one,0,0,0\" must be 8"},
    {"AQuaternionThatIsNotUnit", "pose_file=poses.csv", "0,0,0,0,1,0,0,0\n1,0,0,0.01,2,0,0,0\n",
     "pose_file: FOLDER/poses.csv:2: \"1,0,0,0.01,2,0,0,0\" has a quaternion of norm 2, not 1"},
    {"RowsWhoseTimesDoNotIncrease", "pose_file=poses.csv",
     "# poses\n0,0,0,0,1,0,0,0\n1,0,0,0,1,0,0,0\n0.5,0,0,0,1,0,0,0\n",
     "FOLDER/model.xml: biomorph:controller: pose_file: FOLDER/poses.csv:4: \"0.5,0,0,0,1,0,0,0\" has time 0.5 s, not "
     "after the previous waypoint's 1 s (times must increase)"},
    {"AFirstRowOffTheStartPose", "pose_file=poses.csv", "0,0,0,0,0,1,0,0\n1,0,0,0,1,0,0,0\n",
     "pose_file: FOLDER/poses.csv:1: \"0,0,0,0,0,1,0,0\" must be the start pose"},
    {"OneRowIsTooFew", "pose_file=poses.csv", "0,0,0,0,1,0,0,0\n",
     "pose_file: \"poses.csv\" needs at least two waypoints"},
};

void PrintTo(const ErrorCase& c, std::ostream* os) { *os << c.sentence; }

class WaypointSettingsError : public testing::TestWithParam<ErrorCase> {};

TEST_P(WaypointSettingsError, NamesFileElementKeyAndValue) {
  const ErrorCase& c = GetParam();
  const Folder folder;
  if (c.file) folder.Write("poses.csv", c.file);
  std::string expected = c.expected;
  for (size_t at = expected.find("FOLDER"); at != std::string::npos; at = expected.find("FOLDER")) {
    expected.replace(at, 6, folder.path);
  }
  const std::string message = ErrorOf(std::string("object=ball ") + c.data, folder.model());
  EXPECT_NE(message.find(expected), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

INSTANTIATE_TEST_SUITE_P(WaypointSettings, WaypointSettingsError, testing::ValuesIn(kErrorCases),
                         [](const auto& info) { return std::string(info.param.sentence); });

}  // namespace
}  // namespace biomorph
