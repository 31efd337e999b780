#include "controller/mujoco/waypoint_settings.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>

#include <Eigen/Geometry>

#include "plugin/mujoco/config.h"

namespace biomorph {
namespace {

// The minimum-jerk move's keys, which the waypoints replace.
const char* const kMoveKeys[] = {"start", "duration", "translation", "axis", "angle_deg"};

std::string Trim(const std::string& s) {
  const size_t begin = s.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return "";
  return s.substr(begin, s.find_last_not_of(" \t\r") - begin + 1);
}

// The comma-separated numbers of text; false if a part is not a finite number.
bool ParseNumbers(const std::string& text, std::vector<double>* out) {
  out->clear();
  for (const std::string& raw : SplitList(text, ',')) {
    const std::string part = Trim(raw);
    char* end = nullptr;
    errno = 0;
    const double x = std::strtod(part.c_str(), &end);
    if (part.empty() || end != part.c_str() + part.size() || !std::isfinite(x) || errno == ERANGE) return false;
    out->push_back(x);
  }
  return true;
}

// Where one waypoint came from, for its messages: "waypoint k" of the key, or "file:line".
struct Source {
  std::string where;  // e.g. "waypoint 2" or "poses.csv:4"
  std::string text;   // the waypoint's text
};

std::string Folder(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? "" : path.substr(0, slash + 1);
}

std::vector<Waypoint> FromKey(const ConfigElement& e, std::vector<Source>* sources) {
  std::vector<std::string> parts = SplitList(e.Raw("waypoints"), ';');
  if (parts.size() > 1 && parts.back().empty()) parts.pop_back();  // a trailing ';'
  std::vector<Waypoint> out;
  std::vector<double> x;
  for (size_t k = 0; k < parts.size(); ++k) {
    const std::string where = "waypoint " + std::to_string(k + 1);
    if (!ParseNumbers(parts[k], &x) || x.size() != 7) {
      e.Fail("waypoints", parts[k],
             "(" + where + ") must be 7 comma-separated finite numbers t,x,y,z,rx,ry,rz (s, m, deg)");
    }
    Waypoint w;
    w.t = x[0];
    w.p_O0O_W = Vec3(x[1], x[2], x[3]);
    w.r_O0O = Vec3(x[4], x[5], x[6]) * (M_PI / 180.0);
    out.push_back(w);
    sources->push_back({where, parts[k]});
  }
  return out;
}

std::vector<Waypoint> FromFile(const ConfigElement& e, const std::string& model_path, std::vector<Source>* sources) {
  const std::string& value = e.Raw("pose_file");
  const std::string path = value.front() == '/' ? value : Folder(model_path) + value;
  std::ifstream in(path);
  if (!in) e.Fail("pose_file", value, "cannot be read (" + path + ")");
  const std::string location = ConfigLocation(model_path, e.element(), "pose_file");
  std::vector<Waypoint> out;
  std::vector<double> x;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::string row = Trim(line);
    if (row.empty() || row.front() == '#') continue;
    if (out.empty() && row == "t,x,y,z,qw,qx,qy,qz") continue;
    const std::string where = path + ":" + std::to_string(number);
    auto fail = [&](const std::string& problem) {
      throw ConfigError(location + ": " + where + ": \"" + Shortened(row) + "\" " + problem);
    };
    if (!ParseNumbers(row, &x) || x.size() != 8) {
      fail("must be 8 comma-separated finite numbers t,x,y,z,qw,qx,qy,qz (s, m, unit quaternion)");
    }
    Eigen::Quaterniond q(x[4], x[5], x[6], x[7]);
    if (!(std::abs(q.norm() - 1.0) <= 1e-3)) fail("has a quaternion of norm " + FormatNumber(q.norm()) + ", not 1");
    Waypoint w;
    w.t = x[0];
    w.p_O0O_W = Vec3(x[1], x[2], x[3]);
    w.r_O0O = RotationVectorNear(q.normalized().toRotationMatrix(), out.empty() ? Vec3::Zero() : out.back().r_O0O);
    out.push_back(w);
    sources->push_back({where, row});
  }
  if (in.bad()) e.Fail("pose_file", value, "cannot be read (" + path + ")");
  if (out.empty()) e.Fail("pose_file", value, "has no pose rows (" + path + ")");
  return out;
}

}  // namespace

std::vector<Waypoint> ReadWaypoints(const ConfigElement& e, const std::string& model_path) {
  const bool key = e.Has("waypoints"), file = e.Has("pose_file");
  if (!key && !file) return {};
  const char* given = key ? "waypoints" : "pose_file";
  if (key && file) e.Fail("pose_file", e.Raw("pose_file"), "cannot be given with waypoints (one of them, or neither)");
  for (const char* move : kMoveKeys) {
    if (e.Has(move)) {
      e.Fail(move, e.Raw(move), std::string("cannot be given with ") + given +
                                    " (the waypoints replace the minimum-jerk move's start, duration, translation, "
                                    "axis and angle_deg)");
    }
  }
  std::vector<Source> sources;
  const std::vector<Waypoint> waypoints = key ? FromKey(e, &sources) : FromFile(e, model_path, &sources);
  if (const auto problem = FindWaypointProblem(waypoints)) {
    if (problem->index < 0) e.Fail(given, e.Raw(given), problem->problem);
    const Source& s = sources[problem->index];
    if (key) e.Fail(given, s.text, "(" + s.where + ") " + problem->problem);
    throw ConfigError(ConfigLocation(model_path, e.element(), given) + ": " + s.where + ": \"" + Shortened(s.text) +
                      "\" " + problem->problem);
  }
  return waypoints;
}

}  // namespace biomorph
