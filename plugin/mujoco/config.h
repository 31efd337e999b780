// The configuration of biomorph's plugin instances (schema: plugin/README.md):
//   <extension>
//     <plugin plugin="biomorph.contact"><instance name="tip"><config key="geom1" value="pad"/>...
//     <plugin plugin="biomorph.tendon"><instance name="flexor"><config key="stiffness" value="1000"/>...
// Every key is validated; a bad value throws ConfigError whose message names the instance, the key
// and the value, e.g.
//   biomorph.contact "tip1": stiffness: "-3,0.1" must be non-negative
// (the plugin turns it into a load error: plugin/mujoco/register.cc).
#pragma once

#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "plugin/geometry/types.h"
#include "plugin/physics/virtual_spring.h"

namespace biomorph {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A text of several lines (MuJoCo's, CLI11's) on one line: its lines joined by "; ", a line
// repeating the one before dropped (the compiler appends a plugin's warning twice), surrounding
// blanks trimmed.
std::string OneLine(const std::string& text);
// A number as messages show it: six significant digits ("1e+06", "0.0002", "inf").
std::string FormatNumber(double x);
// A text longer than `shown` characters (a line) as its start and its length: how messages show
// values and fields.
std::string Shortened(const std::string& text, size_t shown = 60);
// "<model>: <element>: <field>", leaving out the empty parts.
std::string ConfigLocation(const std::string& model_path, const std::string& element, const std::string& field);
// ConfigLocation + ": \"<value>\" <problem>".
std::string ConfigMessage(const std::string& model_path, const std::string& element,
                          const std::string& field, const std::string& value,
                          const std::string& problem);

inline constexpr const char* kContactPluginName = "biomorph.contact";
inline constexpr const char* kTendonPluginName = "biomorph.tendon";

// The configuration keys of the two plugins (their mjpPlugin attributes: MuJoCo's compiler rejects
// any other key).
inline constexpr const char* kContactKeys[] = {
    "geom1",     "geom2",   "surface1", "surface2", "params1", "params2",   "pos1",
    "quat1",     "pos2",    "quat2",    "type",     "hinge_axis", "stiffness", "damping",
    "preload",   "friction", "fmin",    "fmax",     "alpha1",  "alpha2",    "psi",
    "unilateral", "slip",   "passive_rolling", "tolerance", "integration"};
inline constexpr const char* kTendonKeys[] = {"stiffness", "rest_length", "preload", "damping",
                                              "motor",     "tmin",        "tmax",    "integration"};

// One side of a contact: the geom, its surface and the surface frame S in the geom frame G.
struct SurfaceConfig {
  int geom = -1;
  int body = -1;
  std::string kind;             // plane, sphere, cylinder, ellipsoid, saddle
  std::vector<double> params;   // MakeSurface parameters
  RigidTransform X_G_S = RigidTransform::Identity();
  bool quat_given = false;  // quat1/quat2 given (else a default sphere frame may be turned)
};

struct ContactConfig {
  std::string name;       // the instance name
  std::string element;    // how messages name it: biomorph.contact "NAME"
  SurfaceConfig side[2];  // [0]: f (geom1), [1]: o (geom2)
  VirtualSpringParameters spring;
  double fmin = 0.0;
  double fmax = std::numeric_limits<double>::infinity();
  // Initial contact coordinates, each either given or found from the initial pose.
  bool has_alpha[2] = {false, false};
  Vec2 alpha[2] = {Vec2::Zero(), Vec2::Zero()};
  bool has_psi = false;
  double psi = 0.0;
  // The anchors' rolling advance does no work on the spring (contact_plugin.cc, RemoveRollingWork):
  // the energy never rises, and a pressed, sheared contact creeps. Off: Montana's exact rolling.
  bool passive_rolling = false;
  double tolerance = 1e-4;  // max distance between the two initial contact points (m)
};

struct TendonConfig {
  std::string name;     // the instance name, which names the MuJoCo spatial tendon
  std::string element;  // biomorph.tendon "NAME"
  int tendon = -1;
  double stiffness = 0.0;
  bool rest_length_auto = true;
  double rest_length = 0.0;
  double preload = 0.0;
  double damping = 0.0;
  int motor = -1;  // actuator id, -1 for a ligament
  int motor_ctrl = -1;  // the motor's entry of d->ctrl (actuator_ctrladr)
  double tmin = 0.0;
  double tmax = std::numeric_limits<double>::infinity();
};

// Reads and validates the configuration of plugin instance `instance` of m (a biomorph.contact /
// biomorph.tendon instance). Throws ConfigError.
ContactConfig ReadContactConfig(const mjModel* m, int instance);
TendonConfig ReadTendonConfig(const mjModel* m, int instance);

}  // namespace biomorph
