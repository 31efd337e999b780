#include "plugin/mujoco/contact_model.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "plugin/mujoco/initial_contact.h"
#include "plugin/mujoco/mujoco_eigen.h"
#include "plugin/mujoco/collision_check.h"
#include "plugin/surfaces/surfaces.h"

namespace biomorph {

RigidTransform SurfacePose(const mjData* d, const SurfaceConfig& side) {
  return GeomPose(d, side.geom) * side.X_G_S;
}

namespace {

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

}  // namespace

ContactModel BuildContactModel(const mjModel* m, const mjData* d, int instance) {
  ContactConfig c = ReadContactConfig(m, instance);
  ContactModel ci;
  const std::string element = c.element;
  for (int s = 0; s < 2; ++s) {
    ci.surface[s] = MakeSurface(c.side[s].kind, c.side[s].params);
    ci.domain[s] = ci.surface[s]->Domain();
    ci.charts[s].push_back(ci.surface[s]);
    for (std::shared_ptr<const Surface>& chart : ci.surface[s]->AlternativeCharts()) ci.charts[s].push_back(chart);
    for (const std::shared_ptr<const Surface>& chart : ci.charts[s]) ci.chart_domains[s].push_back(chart->Domain());
    ci.access[s] = MakeAccess(m, c.side[s].body);
  }
  if (!ci.access[0].has_dofs && !ci.access[1].has_dofs) {
    throw ConfigError(ConfigMessage("", element, "geom2", mj_id2name(m, mjOBJ_GEOM, c.side[1].geom),
                                    "and geom1 are both fixed to the world"));
  }
  // MuJoCo must not also collide the pair: its contact would fight the plugin's spring.
  const std::string collision = MujocoCollision(m, c.side[0].geom, c.side[1].geom);
  if (!collision.empty()) {
    throw ConfigError(ConfigMessage("", element, "geom2", mj_id2name(m, mjOBJ_GEOM, c.side[1].geom),
                                    "and geom1 are also collided by MuJoCo (" + collision +
                                        "): give both geoms contype=\"0\" conaffinity=\"0\", or "
                                        "exclude their bodies with <contact><exclude body1=... body2=.../>"));
  }
  ci.montana.motion = c.spring.type == ContactType::kHinge   ? ContactMotion::kRolling1Dof
                      : c.spring.type == ContactType::kPoint ? ContactMotion::kRollingSpin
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
  ci.config = std::move(c);
  const ContactConfig& cc = ci.config;

  ContactSearchResult found;
  try {
    found = SearchContact(ci, d);
  } catch (const SurfaceError& error) {
    throw ConfigError(ConfigMessage("", element, "geom1", mj_id2name(m, mjOBJ_GEOM, cc.side[0].geom),
                                    std::string("has no regular contact point with geom2 at "
                                                "the initial pose: ") + error.what()));
  }
  // Where, for the messages (formatted only when one is needed).
  auto where = [&found] {
    return " (alpha1=" + FormatAlpha(found.eta.alpha_f) + ", alpha2=" + FormatAlpha(found.eta.alpha_o) + ")";
  };
  if (!(found.gap <= cc.tolerance)) {
    throw ConfigError(ConfigMessage(
        "", element, "tolerance", FormatNumber(cc.tolerance),
        "is exceeded: the two contact points are " + FormatNumber(found.gap) +
            " m apart at the initial pose" + where() + "; move the bodies into contact or give alpha1/alpha2"));
  }
  if (!(found.normal_dot <= -std::cos(1e-2))) {
    throw ConfigError(ConfigMessage(
        "", element, "geom2", mj_id2name(m, mjOBJ_GEOM, cc.side[1].geom),
        "does not touch geom1 with opposite normals at the initial pose (n1 . n2 = " +
            FormatNumber(found.normal_dot) + ")" + where()));
  }
  // A given psi is the springs' rest angle: it must be the pose's own (a mismatch would start the
  // run with a twisted spring), within the same 0.01 rad as the normals.
  if (cc.has_psi && !(std::abs(found.psi_error) <= 1e-2)) {
    throw ConfigError(ConfigMessage("", element, "psi", FormatNumber(cc.psi),
                                    "does not match the initial pose: the contact frames' angle there is " +
                                        FormatNumber(cc.psi - found.psi_error) + " rad" + where() +
                                        "; leave psi out to take it from the pose"));
  }
  for (int s = 0; s < 2; ++s) {
    const Vec2& a = s == 0 ? found.eta.alpha_f : found.eta.alpha_o;
    if (!ci.domain[s].Contains(a)) {
      throw ConfigError(ConfigMessage("", element, "alpha" + std::to_string(s + 1), FormatAlpha(a),
                                      "is outside the chart domain of " + cc.side[s].kind));
    }
  }
  ci.eta0 = found.eta;
  ci.initial_gap = found.gap;

  // The relative curvature must be usable at the initial contact (Montana's equations).
  ContactCoordinateRates rates;
  const ContactKinematicsStatus status =
      MontanaRates(*ci.surface[0], *ci.surface[1], ci.eta0, Vec6::Zero(), ci.montana, &rates);
  if (status != ContactKinematicsStatus::kOk) {
    const bool rolling = cc.spring.type != ContactType::kHinge;  // rolling or point: 2-DoF rolling
    std::string problem =
        std::string(status == ContactKinematicsStatus::kSingularRelativeCurvature
                        ? "has a singular relative curvature K1 + K~2"
                        : std::string("has an unusable contact geometry (") + ToString(status) + ")") +
        " at the initial contact" + where();
    if (rolling && status == ContactKinematicsStatus::kSingularRelativeCurvature) {
      problem += "; a 1-DoF (hinge) contact needs type=hinge";
    }
    const char* type = cc.spring.type == ContactType::kHinge   ? "hinge"
                       : cc.spring.type == ContactType::kPoint ? "point"
                                                               : "rolling";
    throw ConfigError(ConfigMessage("", element, "type", type, problem));
  }
  return ci;
}

TendonModel BuildTendonModel(const mjModel* m, int instance) {
  TendonModel ti;
  ti.config = ReadTendonConfig(m, instance);
  const TendonConfig& t = ti.config;
  ti.law.stiffness = t.stiffness;
  ti.law.preload = t.preload;
  ti.law.damping = t.damping;
  ti.law.rest_length = t.rest_length_auto ? m->tendon_length0[t.tendon] : t.rest_length;
  return ti;
}

ContactSearchResult SearchContact(const ContactModel& model, const mjData* d, const ContactCoordinates* guess) {
  const ContactConfig& c = model.config;
  ContactSearchInput input;
  for (int s = 0; s < 2; ++s) {
    input.has_alpha[s] = c.has_alpha[s];
    input.alpha[s] = c.alpha[s];
  }
  input.has_psi = c.has_psi;
  input.psi = c.psi;
  if (guess) {
    input.use_guess = true;
    input.guess[0] = guess->alpha_f;
    input.guess[1] = guess->alpha_o;
  }
  return FindContactCoordinates(*model.surface[0], SurfacePose(d, c.side[0]), *model.surface[1],
                                SurfacePose(d, c.side[1]), input);
}

}  // namespace biomorph
