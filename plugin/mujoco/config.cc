#include "plugin/mujoco/config.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include "plugin/mujoco/config_element.h"
#include "plugin/surfaces/surfaces.h"

namespace biomorph {

std::string OneLine(const std::string& text) {
  std::string out, previous, line;
  for (size_t start = 0; start <= text.size();) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    line = text.substr(start, end - start);
    const size_t first = line.find_first_not_of(" \t\r"), last = line.find_last_not_of(" \t\r");
    line = first == std::string::npos ? "" : line.substr(first, last - first + 1);
    if (!line.empty() && line != previous) {
      if (!out.empty()) out += "; ";
      out += line;
      previous = line;
    }
    start = end + 1;
  }
  return out;
}

std::string FormatNumber(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

std::string Shortened(const std::string& text, size_t shown) {
  if (text.size() <= shown) return text;
  return text.substr(0, shown) + "... (" + std::to_string(text.size()) + " characters)";
}

std::string ConfigLocation(const std::string& model_path, const std::string& element, const std::string& field_text) {
  const std::string field = Shortened(field_text);
  std::string location;
  for (const std::string* part : {&model_path, &element, &field}) {
    if (part->empty()) continue;
    if (!location.empty()) location += ": ";
    location += *part;
  }
  return location;
}

std::string ConfigMessage(const std::string& model_path, const std::string& element,
                          const std::string& field, const std::string& value,
                          const std::string& problem) {
  return ConfigLocation(model_path, element, field) + ": \"" + Shortened(value) + "\" " + problem;
}

namespace {

// The instance's <config> pairs (those of the plugin's declared keys that are given).
template <size_t N>
ConfigElement InstanceElement(const mjModel* m, int instance, const char* plugin, const char* const (&keys)[N]) {
  std::vector<std::pair<std::string, std::string>> pairs;
  for (const char* key : keys) {
    const char* value = mj_getPluginConfig(m, instance, key);
    pairs.emplace_back(key, value ? value : "");
  }
  const char* name = mj_id2name(m, mjOBJ_PLUGIN, instance);
  return ConfigElement("", std::string(plugin) + " \"" + (name ? name : "") + "\"", pairs);
}

// The plugin instances of m that run `plugin`, before `instance`.
std::vector<int> EarlierInstances(const mjModel* m, int instance, const char* plugin) {
  int slot = -1;
  std::vector<int> earlier;
  if (!mjp_getPlugin(plugin, &slot)) return earlier;
  for (int j = 0; j < instance; ++j) {
    if (m->plugin[j] == slot) earlier.push_back(j);
  }
  return earlier;
}

const char* GeomTypeName(int type) {
  switch (type) {
    case mjGEOM_PLANE: return "plane";
    case mjGEOM_HFIELD: return "hfield";
    case mjGEOM_SPHERE: return "sphere";
    case mjGEOM_CAPSULE: return "capsule";
    case mjGEOM_ELLIPSOID: return "ellipsoid";
    case mjGEOM_CYLINDER: return "cylinder";
    case mjGEOM_BOX: return "box";
    case mjGEOM_MESH: return "mesh";
    default: return "unknown";
  }
}

RigidTransform PoseFromKeys(const ConfigElement& e, const std::string& pos_key,
                            const std::string& quat_key, const RigidTransform& fallback) {
  RigidTransform X = fallback;
  if (e.Has(quat_key)) {
    const std::vector<double> q = e.Vector(quat_key, 4, "four numbers w,x,y,z");
    Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
    const double norm = quat.norm();
    if (!(norm > 1e-12)) e.Fail(quat_key, e.Raw(quat_key), "must be a non-zero quaternion");
    quat.coeffs() /= norm;
    X.linear() = quat.toRotationMatrix();
  }
  if (e.Has(pos_key)) {
    const std::vector<double> p = e.Vector(pos_key, 3, "three numbers x,y,z");
    X.translation() = Vec3(p[0], p[1], p[2]);
  }
  return X;
}

// The default surface of a geom from its type and size; returns false when there is none.
// A spheroid's surface frame is rotated so that its axis of revolution is z.
bool DefaultSurface(const mjModel* m, int geom, std::string* kind, std::vector<double>* params,
                    RigidTransform* X_G_S) {
  const mjtNum* size = m->geom_size + 3 * geom;
  *X_G_S = RigidTransform::Identity();
  const double inf = std::numeric_limits<double>::infinity();
  switch (m->geom_type[geom]) {
    case mjGEOM_PLANE:
      *kind = "plane";
      *params = {size[0] > 0 ? size[0] : inf, size[1] > 0 ? size[1] : inf};
      return true;
    case mjGEOM_SPHERE:
      *kind = "sphere";
      *params = {size[0]};
      return true;
    case mjGEOM_CYLINDER:
      *kind = "cylinder";
      *params = {size[0], size[1]};
      return true;
    case mjGEOM_ELLIPSOID: {
      const double a = size[0], b = size[1], c = size[2];
      *kind = "ellipsoid";
      Mat3 R = Mat3::Identity();  // columns: the surface frame axes in the geom frame
      if (a == b) {
        *params = {a, c};
      } else if (b == c) {  // revolution axis x: S = (y_G, z_G, x_G)
        *params = {b, a};
        R << 0, 0, 1, 1, 0, 0, 0, 1, 0;
      } else if (a == c) {  // revolution axis y: S = (z_G, x_G, y_G)
        *params = {a, b};
        R << 0, 1, 0, 0, 0, 1, 1, 0, 0;
      } else {
        return false;
      }
      X_G_S->linear() = R;
      return true;
    }
    default:
      return false;
  }
}

const std::set<std::string>& SurfaceKinds() {
  static const std::set<std::string> kinds = {"plane", "sphere", "cylinder", "ellipsoid",
                                              "saddle"};
  return kinds;
}

SurfaceConfig ReadSide(const mjModel* m, const ConfigElement& e, int index) {
  const std::string n = std::to_string(index + 1);
  const std::string geom_key = "geom" + n, surface_key = "surface" + n,
                    params_key = "params" + n;
  SurfaceConfig side;
  if (!e.Has(geom_key)) e.Missing(geom_key, "the name of a geom");
  const std::string& geom_name = e.Raw(geom_key);
  side.geom = mj_name2id(m, mjOBJ_GEOM, geom_name.c_str());
  if (side.geom < 0) e.Fail(geom_key, geom_name, "is not a geom of the model");
  side.body = m->geom_bodyid[side.geom];

  std::string default_kind;
  std::vector<double> default_params;
  RigidTransform default_frame;
  const bool has_default =
      DefaultSurface(m, side.geom, &default_kind, &default_params, &default_frame);

  if (e.Has(surface_key)) {
    side.kind = e.Raw(surface_key);
    if (!SurfaceKinds().count(side.kind)) {
      e.Fail(surface_key, side.kind,
             "is not a surface kind (plane, sphere, cylinder, ellipsoid, saddle)");
    }
  } else if (has_default) {
    side.kind = default_kind;
  } else {
    e.Fail(geom_key, geom_name,
           std::string("has no default surface (geom type ") +
               GeomTypeName(m->geom_type[side.geom]) + "): give " + surface_key + " and " +
               params_key);
  }

  bool frame_defaulted = false;
  if (e.Has(params_key)) {
    side.params = e.Numbers(params_key, /*allow_infinite=*/true);
  } else if (has_default && side.kind == default_kind) {
    side.params = default_params;
    frame_defaulted = true;
  } else {
    e.Missing(params_key, "the " + side.kind + " parameters (see plugin/README.md)");
  }

  // Validate the parameters by building the surface once.
  try {
    MakeSurface(side.kind, side.params);
  } catch (const SurfaceError& error) {
    const std::string value = e.Has(params_key) ? e.Raw(params_key) : [&] {
      std::ostringstream s;
      s.precision(17);
      for (size_t i = 0; i < side.params.size(); ++i) s << (i ? "," : "") << side.params[i];
      return s.str();
    }();
    e.Fail(params_key, value, std::string("is invalid: ") + error.what());
  }

  side.X_G_S = PoseFromKeys(e, "pos" + n, "quat" + n,
                            frame_defaulted ? default_frame : RigidTransform::Identity());
  side.quat_given = e.Has("quat" + n);
  return side;
}

ContactConfig ReadContact(const mjModel* m, const ConfigElement& e, const std::string& name) {
  ContactConfig c;
  c.name = name;
  c.element = e.element();
  c.side[0] = ReadSide(m, e, 0);
  c.side[1] = ReadSide(m, e, 1);
  if (c.side[0].geom == c.side[1].geom) e.Fail("geom2", e.Raw("geom2"), "is the same as geom1");
  if (c.side[0].body == c.side[1].body) {
    e.Fail("geom2", e.Raw("geom2"), "is on the same body as geom1");
  }

  VirtualSpringParameters& s = c.spring;
  s.type = e.Choice("type", s.type,
                    {{"rolling", ContactType::kRolling}, {"hinge", ContactType::kHinge}, {"point", ContactType::kPoint}});
  if (e.Has("hinge_axis") && s.type != ContactType::kHinge) {
    e.Fail("hinge_axis", e.Raw("hinge_axis"), "is only for type=hinge");
  }
  s.hinge_axis = e.Choice("hinge_axis", s.hinge_axis, {{"x", 0}, {"y", 1}});

  if (!e.Has("stiffness")) e.Missing("stiffness", "mu_t,mu_r");
  {
    const std::vector<double> k = e.Vector("stiffness", 2, "two numbers mu_t,mu_r");
    if (k[0] < 0.0 || k[1] < 0.0) e.Fail("stiffness", e.Raw("stiffness"), "must be non-negative");
    s.mu_t = k[0];
    s.mu_r = k[1];
  }
  // A point contact has no rotational spring: a rotational stiffness would be silently unused.
  if (s.type == ContactType::kPoint && s.mu_r != 0.0) {
    e.Fail("stiffness", e.Raw("stiffness"), "must have mu_r = 0 for type=point (its rotations are free)");
  }
  if (e.Has("damping")) {
    const std::vector<double> d = e.Vector("damping", 2, "two numbers d_t,d_r");
    if (d[0] < 0.0 || d[1] < 0.0) e.Fail("damping", e.Raw("damping"), "must be non-negative");
    s.d_t = d[0];
    s.d_r = d[1];
    if (s.type == ContactType::kPoint && s.d_r != 0.0) {
      e.Fail("damping", e.Raw("damping"), "must have d_r = 0 for type=point (its rotations are free)");
    }
  }
  if (e.Has("preload")) {
    const int count = ConstraintCount(s.type);
    const char* components = s.type == ContactType::kHinge   ? "f_x,f_y,f_z,m_blocked,m_z"
                             : s.type == ContactType::kPoint ? "f_x,f_y,f_z"
                                                             : "f_x,f_y,f_z,m_z";
    const std::vector<double> f =
        e.Vector("preload", count, std::to_string(count) + " numbers (" + components + ")");
    s.preload.setZero();
    s.preload.head<3>() = Vec3(f[0], f[1], f[2]);
    if (s.type == ContactType::kHinge) s.preload(3 + (s.hinge_axis == 0 ? 1 : 0)) = f[3];
    if (s.type != ContactType::kPoint) s.preload(5) = f[count - 1];
  }
  s.friction = e.NonNegative("friction", 1.0);
  c.fmin = e.NonNegative("fmin", 0.0);
  c.fmax = e.NonNegative("fmax", std::numeric_limits<double>::infinity(), true);
  if (c.fmax <= 0.0) e.Fail("fmax", e.Raw("fmax"), "must be positive");
  if (c.fmax < c.fmin) e.Fail("fmax", e.Raw("fmax"), "must not be below fmin");
  for (int i = 0; i < 2; ++i) {
    const std::string key = "alpha" + std::to_string(i + 1);
    if (e.Has(key)) {
      const std::vector<double> a = e.Vector(key, 2, "two numbers u,v");
      c.has_alpha[i] = true;
      c.alpha[i] = Vec2(a[0], a[1]);
    }
  }
  if (e.Has("psi")) {
    c.has_psi = true;
    c.psi = e.Scalar("psi");
  }
  s.unilateral = e.Bool("unilateral", false);
  s.slip = e.Bool("slip", false);
  c.passive_rolling = e.Bool("passive_rolling", false);
  if (e.Has("tolerance")) {
    c.tolerance = e.Scalar("tolerance");
    if (!(c.tolerance > 0.0)) e.Fail("tolerance", e.Raw("tolerance"), "must be positive");
  }
  return c;
}

TendonConfig ReadTendon(const mjModel* m, const ConfigElement& e, const std::string& name) {
  TendonConfig t;
  t.name = name;
  t.element = e.element();
  t.tendon = mj_name2id(m, mjOBJ_TENDON, name.c_str());
  if (t.tendon < 0) e.Fail("name", name, "is not a tendon of the model (the instance name names the spatial tendon)");
  // A spatial tendon through sites (the thesis's tendon): no joint wraps, at least two sites.
  int sites = 0;
  for (int w = m->tendon_adr[t.tendon]; w < m->tendon_adr[t.tendon] + m->tendon_num[t.tendon];
       ++w) {
    if (m->wrap_type[w] == mjWRAP_JOINT) {
      e.Fail("name", name, "is a fixed tendon (joint coefficients), not a spatial tendon through sites");
    }
    if (m->wrap_type[w] == mjWRAP_SITE) ++sites;
  }
  if (sites < 2) e.Fail("name", name, "has no sites (a spatial tendon through sites is required)");

  if (!e.Has("stiffness")) e.Missing("stiffness", "k_t");
  t.stiffness = e.NonNegative("stiffness", 0.0);
  if (e.Has("rest_length") && e.Raw("rest_length") != "auto") {
    t.rest_length_auto = false;
    t.rest_length = e.Scalar("rest_length");
    if (!(t.rest_length > 0.0)) e.Fail("rest_length", e.Raw("rest_length"), "must be positive or auto");
  }
  if (e.Has("preload")) t.preload = e.Scalar("preload");
  t.damping = e.NonNegative("damping", 0.0);
  t.tmin = e.NonNegative("tmin", 0.0);
  t.tmax = e.NonNegative("tmax", std::numeric_limits<double>::infinity(), true);
  if (t.tmax < t.tmin) e.Fail("tmax", e.Raw("tmax"), "must not be below tmin");
  if (e.Has("motor")) {
    const std::string& motor = e.Raw("motor");
    t.motor = mj_name2id(m, mjOBJ_ACTUATOR, motor.c_str());
    if (t.motor < 0) e.Fail("motor", motor, "is not an actuator of the model");
    if (m->actuator_ctrlnum[t.motor] != 1) e.Fail("motor", motor, "must have exactly one control");
    t.motor_ctrl = m->actuator_ctrladr[t.motor];
    const mjtNum* gain = m->actuator_gainprm + mjNGAIN * t.motor;
    const mjtNum* bias = m->actuator_biasprm + mjNBIAS * t.motor;
    const bool no_gain = m->actuator_gaintype[t.motor] == mjGAIN_FIXED && gain[0] == 0.0;
    const bool no_bias = m->actuator_biastype[t.motor] == mjBIAS_NONE ||
                         (m->actuator_biastype[t.motor] == mjBIAS_AFFINE && bias[0] == 0.0 &&
                          bias[1] == 0.0 && bias[2] == 0.0);
    if (!no_gain || !no_bias) {
      e.Fail("motor", motor,
             "would produce MuJoCo force itself: a motor must have gainprm=\"0\" and no bias "
             "(it only sets the tendon-end displacement through ctrl)");
    }
  }
  return t;
}

}  // namespace

ContactConfig ReadContactConfig(const mjModel* m, int instance) {
  const ConfigElement e = InstanceElement(m, instance, kContactPluginName, kContactKeys);
  const char* name = mj_id2name(m, mjOBJ_PLUGIN, instance);
  ContactConfig c = ReadContact(m, e, name ? name : "");
  // One contact per geom pair. (Pairs of values, not std::minmax's pair of references, which
  // would refer to the temporaries of mj_name2id.)
  auto unordered = [](int a, int b) { return std::pair<int, int>(std::min(a, b), std::max(a, b)); };
  const std::pair<int, int> pair = unordered(c.side[0].geom, c.side[1].geom);
  for (int j : EarlierInstances(m, instance, kContactPluginName)) {
    const char* g1 = mj_getPluginConfig(m, j, "geom1");
    const char* g2 = mj_getPluginConfig(m, j, "geom2");
    if (!g1 || !g2) continue;
    const std::pair<int, int> other = unordered(mj_name2id(m, mjOBJ_GEOM, g1), mj_name2id(m, mjOBJ_GEOM, g2));
    if (other == pair) {
      const char* other_name = mj_id2name(m, mjOBJ_PLUGIN, j);
      e.Fail("geom2", e.Raw("geom2"), std::string("pairs the same geoms as ") + kContactPluginName + " \"" +
                                          (other_name ? other_name : "") + "\"");
    }
  }
  return c;
}

TendonConfig ReadTendonConfig(const mjModel* m, int instance) {
  const ConfigElement e = InstanceElement(m, instance, kTendonPluginName, kTendonKeys);
  const char* name = mj_id2name(m, mjOBJ_PLUGIN, instance);
  if (!name || !*name) {
    e.Fail("name", "", "is missing: a biomorph.tendon instance is named after its MuJoCo spatial tendon");
  }
  TendonConfig t = ReadTendon(m, e, name);
  // MuJoCo's names are unique per type, so two instances cannot name the same tendon; an instance
  // name is checked against the tendons above.
  return t;
}

}  // namespace biomorph
