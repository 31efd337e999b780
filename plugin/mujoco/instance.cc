#include "plugin/mujoco/instance.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "plugin/mujoco/initial_contact.h"
#include "plugin/mujoco/mujoco_eigen.h"
#include "plugin/mujoco/state_layout.h"
#include "plugin/surfaces/surfaces.h"

namespace biomorph {

int PluginInstance::ContactIndex(const std::string& name) const {
  for (size_t i = 0; i < contacts.size(); ++i) {
    if (contacts[i].config.name == name) return static_cast<int>(i);
  }
  return -1;
}

int PluginInstance::TendonIndex(const std::string& name) const {
  for (size_t i = 0; i < tendons.size(); ++i) {
    if (tendons[i].config.name == name) return static_cast<int>(i);
  }
  return -1;
}

bool PluginInstance::OwnsPair(int g1, int g2) const {
  const std::pair<int, int> key(std::min(g1, g2), std::max(g1, g2));
  for (const auto& pair : owned_pairs) {
    if (pair == key) return true;
  }
  return false;
}

int RequiredUserdata(const mjModel* m) {
  return layout::Required(CountContactElements(m), CountTendonElements(m));
}

RigidTransform SurfacePose(const mjData* d, const SurfaceConfig& side) {
  return GeomPose(d, side.geom) * side.X_G_S;
}

namespace {

struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

BodyAccess MakeAccess(const mjModel* m, int body) {
  BodyAccess a;
  a.body = body;
  a.has_dofs = m->body_weldid[body] != 0;
  if (a.has_dofs && m->body_parentid[body] == 0 && m->body_jntnum[body] == 1 &&
      m->jnt_type[m->body_jntadr[body]] == mjJNT_FREE) {
    a.free_root = true;
    a.free_joint = m->body_jntadr[body];
    a.free_dof = m->jnt_dofadr[a.free_joint];
  }
  return a;
}

std::string FormatAlpha(const Vec2& a) {
  std::ostringstream s;
  s.precision(6);
  s << "(" << a(0) << ", " << a(1) << ")";
  return s.str();
}

std::string FormatNumber(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

}  // namespace

std::unique_ptr<PluginInstance> BuildInstance(const mjModel* m, const std::string& model_path) {
  PluginConfig config = ReadConfig(m, model_path);
  auto instance = std::make_unique<PluginInstance>();
  instance->model = m;
  instance->model_path = model_path;
  const int nc = static_cast<int>(config.contacts.size());
  const int nt = static_cast<int>(config.tendons.size());
  instance->userdata_size = layout::Required(nc, nt);
  if (m->nuserdata < instance->userdata_size) {
    std::ostringstream problem;
    problem << "is too small: the plugin needs nuserdata >= " << instance->userdata_size << " ("
            << layout::kHeaderSize << " + " << layout::kContactSize << " per contact x " << nc
            << " + " << layout::kTendonSize << " per tendon x " << nt
            << "); declare <size nuserdata=\"" << instance->userdata_size << "\"/>";
    throw ConfigError(ConfigMessage(model_path, "size", "nuserdata",
                                    std::to_string(m->nuserdata), problem.str()));
  }

  // The model's initial pose qpos0.
  std::unique_ptr<mjData, DataDeleter> data(mj_makeData(m));
  if (!data) throw ConfigError(model_path + ": could not allocate mjData");
  mjData* d = data.get();
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_tendon(m, d);

  for (ContactConfig& c : config.contacts) {
    ContactInstance ci;
    const std::string& element = c.element;
    for (int s = 0; s < 2; ++s) {
      ci.surface[s] = MakeSurface(c.side[s].kind, c.side[s].params);
      ci.domain[s] = ci.surface[s]->Domain();
      ci.access[s] = MakeAccess(m, c.side[s].body);
    }
    if (!ci.access[0].has_dofs && !ci.access[1].has_dofs) {
      throw ConfigError(ConfigMessage(model_path, element, "geom2",
                                      mj_id2name(m, mjOBJ_GEOM, c.side[1].geom),
                                      "and geom1 are both fixed to the world"));
    }
    ci.montana.motion = c.spring.type == ContactType::kHinge ? ContactMotion::kRolling1Dof
                                                             : ContactMotion::kRolling;

    // A sphere whose frame was not given is turned so that its initial contact point lies on its
    // chart's equator (a sphere resting on a plane would otherwise touch at a chart pole).
    for (int s = 0; s < 2; ++s) {
      SurfaceConfig& side = c.side[s];
      if (side.kind != "sphere" || side.quat_given || c.has_alpha[s]) continue;
      const RigidTransform X_W_G = GeomPose(d, side.geom);
      const Vec3 center_W = X_W_G * side.X_G_S.translation();
      const SurfaceConfig& other = c.side[1 - s];
      const RigidTransform X_W_So = SurfacePose(d, other);
      const Vec2 alpha = NearestPoint(*ci.surface[1 - s], X_W_So.inverse() * center_W);
      const Vec3 toward_W = X_W_So * ci.surface[1 - s]->Point(alpha) - center_W;
      if (toward_W.norm() > 1e-12) {
        side.X_G_S.linear() = SphereFrameFacing(X_W_G.linear().transpose() * toward_W);
      }
    }

    ContactSearchInput input;
    for (int s = 0; s < 2; ++s) {
      input.has_alpha[s] = c.has_alpha[s];
      input.alpha[s] = c.alpha[s];
    }
    input.has_psi = c.has_psi;
    input.psi = c.psi;
    ContactSearchResult found;
    try {
      found = FindContactCoordinates(*ci.surface[0], SurfacePose(d, c.side[0]), *ci.surface[1],
                                     SurfacePose(d, c.side[1]), input);
    } catch (const SurfaceError& error) {
      throw ConfigError(ConfigMessage(model_path, element, "geom1",
                                      mj_id2name(m, mjOBJ_GEOM, c.side[0].geom),
                                      std::string("has no regular contact point with geom2 at "
                                                  "the initial pose: ") + error.what()));
    }
    const std::string where = " (alpha1=" + FormatAlpha(found.eta.alpha_f) +
                              ", alpha2=" + FormatAlpha(found.eta.alpha_o) + ")";
    if (!(found.gap <= c.tolerance)) {
      throw ConfigError(ConfigMessage(
          model_path, element, "tolerance", FormatNumber(c.tolerance),
          "is exceeded: the two contact points are " + FormatNumber(found.gap) +
              " m apart at the initial pose" + where + "; move the bodies into contact or give alpha1/alpha2"));
    }
    if (!(found.normal_dot <= -std::cos(1e-2))) {
      throw ConfigError(ConfigMessage(
          model_path, element, "geom2", mj_id2name(m, mjOBJ_GEOM, c.side[1].geom),
          "does not touch geom1 with opposite normals at the initial pose (n1 . n2 = " +
              FormatNumber(found.normal_dot) + ")" + where));
    }
    for (int s = 0; s < 2; ++s) {
      const Vec2& a = s == 0 ? found.eta.alpha_f : found.eta.alpha_o;
      if (!ci.domain[s].Contains(a)) {
        throw ConfigError(ConfigMessage(model_path, element, "alpha" + std::to_string(s + 1),
                                        FormatAlpha(a), "is outside the chart domain of " +
                                                            c.side[s].kind));
      }
    }
    ci.eta0 = found.eta;
    ci.initial_gap = found.gap;

    // The relative curvature must be usable at the initial contact (Montana's equations).
    ContactCoordinateRates rates;
    const ContactKinematicsStatus status =
        MontanaRates(*ci.surface[0], *ci.surface[1], ci.eta0, Vec6::Zero(), ci.montana, &rates);
    if (status != ContactKinematicsStatus::kOk) {
      const bool rolling = c.spring.type == ContactType::kRolling;
      std::string problem =
          std::string(status == ContactKinematicsStatus::kSingularRelativeCurvature
                          ? "has a singular relative curvature K1 + K~2"
                          : std::string("has an unusable contact geometry (") + ToString(status) +
                                ")") +
          " at the initial contact" + where;
      if (rolling && status == ContactKinematicsStatus::kSingularRelativeCurvature) {
        problem += "; a 1-DoF (hinge) contact needs type=hinge";
      }
      throw ConfigError(
          ConfigMessage(model_path, element, "type", rolling ? "rolling" : "hinge", problem));
    }
    instance->owned_pairs.emplace_back(std::min(c.side[0].geom, c.side[1].geom),
                                       std::max(c.side[0].geom, c.side[1].geom));
    ci.config = std::move(c);
    instance->contacts.push_back(std::move(ci));
  }
  std::sort(instance->owned_pairs.begin(), instance->owned_pairs.end());

  for (TendonConfig& t : config.tendons) {
    TendonInstance ti;
    ti.law.stiffness = t.stiffness;
    ti.law.preload = t.preload;
    ti.law.damping = t.damping;
    ti.law.rest_length = t.rest_length_auto ? d->ten_length[t.tendon] : t.rest_length;
    ti.config = std::move(t);
    instance->tendons.push_back(std::move(ti));
  }
  return instance;
}

}  // namespace biomorph
