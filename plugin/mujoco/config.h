// The MJCF configuration reader: the `biomorph:contact:NAME` and `biomorph:tendon:NAME` custom
// text elements of a compiled mjModel (schema: plugin/README.md). Every key is validated; a bad
// value throws ConfigError whose message names the model file, the element, the field and the
// value, e.g.
//   models/x.xml: biomorph:contact:tip1: stiffness: "-3" must be non-negative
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

// Formats "<model>: <element>: <field>: \"<value>\" <problem>" (element/field may be empty).
std::string ConfigMessage(const std::string& model_path, const std::string& element,
                          const std::string& field, const std::string& value,
                          const std::string& problem);

inline constexpr const char* kConfigPrefix = "biomorph:";
inline constexpr const char* kContactPrefix = "biomorph:contact:";
inline constexpr const char* kTendonPrefix = "biomorph:tendon:";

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
  std::string name;     // NAME of biomorph:contact:NAME
  std::string element;  // the full text element name
  SurfaceConfig side[2];  // [0]: f (geom1), [1]: o (geom2)
  VirtualSpringParameters spring;
  double fmin = 0.0;
  double fmax = std::numeric_limits<double>::infinity();
  // Initial contact coordinates, each either given or found from the initial pose.
  bool has_alpha[2] = {false, false};
  Vec2 alpha[2] = {Vec2::Zero(), Vec2::Zero()};
  bool has_psi = false;
  // The anchors' rolling advance does no work on the spring (passive.cc, RemoveRollingWork): the
  // energy never rises, and a pressed, sheared contact creeps. Off: Montana's exact rolling.
  bool passive_rolling = false;
  double psi = 0.0;
  double tolerance = 1e-4;  // max distance between the two initial contact points (m)
};

struct TendonConfig {
  std::string name;
  std::string element;
  int tendon = -1;
  double stiffness = 0.0;
  bool rest_length_auto = true;
  double rest_length = 0.0;
  double preload = 0.0;
  double damping = 0.0;
  int motor = -1;  // actuator id, -1 for a ligament
  double tmin = 0.0;
  double tmax = std::numeric_limits<double>::infinity();
};

struct PluginConfig {
  std::string model_path;
  std::vector<ContactConfig> contacts;
  std::vector<TendonConfig> tendons;
};

// Reads and validates the biomorph:contact:NAME and biomorph:tendon:NAME elements of m (other
// biomorph: elements, such as biomorph:controller, belong to other parts and are ignored; a
// name starting with biomorph:contact or biomorph:tendon without ":NAME" is an error).
// Throws ConfigError.
PluginConfig ReadConfig(const mjModel* m, const std::string& model_path);

// Numbers of biomorph:contact: and biomorph:tendon: elements of m (no validation).
int CountContactElements(const mjModel* m);
int CountTendonElements(const mjModel* m);

}  // namespace biomorph
