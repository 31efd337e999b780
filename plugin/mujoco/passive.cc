#include "plugin/mujoco/passive.h"

#include <algorithm>
#include <cmath>

#include "plugin/mujoco/initial_contact.h"
#include "plugin/mujoco/mujoco_eigen.h"
#include "plugin/mujoco/state_layout.h"
#include "plugin/physics/elastic_tendon.h"
#include "plugin/physics/virtual_spring.h"

namespace biomorph {
namespace {

using namespace layout;

RigidTransform FrameOf(const RigidTransform& X_W_S, const SurfaceGeometry& g) {
  RigidTransform X = RigidTransform::Identity();
  X.linear() = X_W_S.linear() * g.gauss_frame;
  X.translation() = X_W_S * g.point;
  return X;
}

// Wraps periodic coordinates; clamps the others just inside the domain (chart singularities such
// as a sphere's poles sit on the boundary). Returns false when it had to clamp.
bool KeepInDomain(const ChartDomain& domain, Vec2* alpha) {
  *alpha = domain.Wrap(*alpha);
  bool inside = true;
  for (int i = 0; i < 2; ++i) {
    if (i == 0 && domain.u_periodic) continue;
    const double span = domain.upper(i) - domain.lower(i);
    const double margin = std::isfinite(span) ? 1e-9 * span : 0.0;
    const double lo = domain.lower(i) + margin, hi = domain.upper(i) - margin;
    if ((*alpha)(i) < lo) {
      (*alpha)(i) = lo;
      inside = false;
    } else if ((*alpha)(i) > hi) {
      (*alpha)(i) = hi;
      inside = false;
    }
  }
  return inside;
}

double WrapAngle(double a) {
  if (a > M_PI || a <= -M_PI) a = std::remainder(a, 2.0 * M_PI);
  return a;
}

int StatusCode(ContactKinematicsStatus status) {
  switch (status) {
    case ContactKinematicsStatus::kOk: return kStatusOk;
    case ContactKinematicsStatus::kSingularRelativeCurvature: return kStatusSingular;
    case ContactKinematicsStatus::kIndefiniteRelativeCurvature: return kStatusIndefinite;
    default: return kStatusSingularChart;
  }
}

// Adds the wrench (F, M) applied at world point p to the body's generalized forces.
void ApplyWrench(const mjModel* m, mjData* d, const BodyAccess& a, const Vec3& F, const Vec3& M,
                 const Vec3& p) {
  if (!a.has_dofs) return;
  if (a.free_root) {
    // Free joint: translational dofs along the world axes; rotational dofs about the body's own
    // axes (columns of xmat) through the joint anchor.
    mjtNum* q = d->qfrc_passive + a.free_dof;
    const Vec3 torque = M + (p - ToVec3(d->xanchor + 3 * a.free_joint)).cross(F);
    const Vec3 local = ToMat3(d->xmat + 9 * a.body).transpose() * torque;
    for (int i = 0; i < 3; ++i) {
      q[i] += F(i);
      q[3 + i] += local(i);
    }
  } else {
    mjtNum force[3] = {F(0), F(1), F(2)}, moment[3] = {M(0), M(1), M(2)},
           point[3] = {p(0), p(1), p(2)};
    mj_applyFT(m, d, force, moment, point, a.body, d->qfrc_passive);
  }
}

// qfrc_passive += scale * ten_J(row tendon), dense or sparse Jacobian.
void AddTendonForce(const mjModel* m, mjData* d, int tendon, double scale) {
  if (mj_isSparse(m)) {
    const int adr = d->ten_J_rowadr[tendon];
    for (int k = 0; k < d->ten_J_rownnz[tendon]; ++k) {
      d->qfrc_passive[d->ten_J_colind[adr + k]] += scale * d->ten_J[adr + k];
    }
  } else {
    const mjtNum* row = d->ten_J + static_cast<long>(tendon) * m->nv;
    for (int j = 0; j < m->nv; ++j) d->qfrc_passive[j] += scale * row[j];
  }
}

void StoreRates(mjtNum* s, const ContactCoordinateRates& rates) {
  s[kEtaDot + 0] = rates.alpha_f_dot(0);
  s[kEtaDot + 1] = rates.alpha_f_dot(1);
  s[kEtaDot + 2] = rates.alpha_o_dot(0);
  s[kEtaDot + 3] = rates.alpha_o_dot(1);
  s[kEtaDot + 4] = rates.psi_dot;
}

// The spring's energy with the anchors at eta and the bodies where they are.
double EnergyAt(const ContactInstance& ci, const RigidTransform& X_W_Sf, const RigidTransform& X_W_So,
                const ContactCoordinates& eta) {
  const RigidTransform X_W_Cf = FrameOf(X_W_Sf, ci.surface[0]->Geometry(eta.alpha_f));
  const RigidTransform X_W_Co = FrameOf(X_W_So, ci.surface[1]->Geometry(eta.alpha_o));
  return VirtualSpringEnergy(ci.config.spring, ContactDeflection(X_W_Cf, X_W_Co, eta.psi));
}

// passive_rolling (plugin/README.md). Montana's equations assume touching surfaces: with the
// contact pressed by h and sheared, advancing the anchors by their rates changes the spring's
// energy at fixed body poses (by ~K h |w| |t| dt), energy that no force paid for. A rise is
// removed by moving the coordinates eta = (alpha_f, alpha_o, psi) back along the gradient of that
// energy (forward differences, at most two first-order steps, each no longer than the rolling
// step itself): the advance then does no work, to second order. Nothing changes when the
// surfaces touch or the spring is relaxed; a pressed, sheared contact creeps instead (~h / R per
// unit rolled for a ball on a plane).
void RemoveRollingWork(const ContactInstance& ci, const RigidTransform& X_W_Sf, const RigidTransform& X_W_So,
                       double energy_before, const ContactCoordinates& before, ContactCoordinates* eta) {
  auto pack = [](const ContactCoordinates& e) {
    Vec5 x;
    x << e.alpha_f, e.alpha_o, e.psi;
    return x;
  };
  auto unpack = [](const Vec5& x) {
    ContactCoordinates e;
    e.alpha_f = x.head<2>();
    e.alpha_o = x.segment<2>(2);
    e.psi = x(4);
    return e;
  };
  const Vec5 x0 = pack(before);
  Vec5 x = pack(*eta);
  const double rolling_step = (x - x0).norm();
  if (!(rolling_step > 0.0)) return;
  double energy = EnergyAt(ci, X_W_Sf, X_W_So, unpack(x));
  for (int iteration = 0; iteration < 2; ++iteration) {
    const double rise = energy - energy_before;
    if (!(rise > 0.0)) break;
    const double h = 1e-7;
    Vec5 gradient;
    for (int k = 0; k < 5; ++k) {
      Vec5 xk = x;
      xk(k) += h;
      gradient(k) = (EnergyAt(ci, X_W_Sf, X_W_So, unpack(xk)) - energy) / h;
    }
    const double g2 = gradient.squaredNorm();
    if (!(g2 > 0.0) || !std::isfinite(g2)) break;
    Vec5 step = (rise / g2) * gradient;
    const double length = step.norm();
    if (length > rolling_step) step *= rolling_step / length;
    // Kept only if it lowers the energy (a rise of the normal spring, which sliding the anchors
    // cannot undo to first order, is left alone rather than traded for a shear).
    const double lowered = EnergyAt(ci, X_W_Sf, X_W_So, unpack(x - step));
    if (!(lowered < energy)) break;
    x -= step;
    energy = lowered;
  }
  *eta = unpack(x);
}

void EvaluateContact(const ContactInstance& ci, const mjModel* m, mjData* d, mjtNum* s,
                     double dt) {
  const ContactConfig& c = ci.config;
  ContactCoordinates eta;
  eta.alpha_f = Vec2(s[kEta + 0], s[kEta + 1]);
  eta.alpha_o = Vec2(s[kEta + 2], s[kEta + 3]);
  eta.psi = s[kEta + 4];
  const RigidTransform X_W_Sf = SurfacePose(d, c.side[0]);
  const RigidTransform X_W_So = SurfacePose(d, c.side[1]);
  const BodyMotion motion_f = MotionOf(m, d, c.side[0].body);
  const BodyMotion motion_o = MotionOf(m, d, c.side[1].body);
  int status = kStatusOk;

  if (dt > 0.0 && s[kSeparated] != 0.0) {
    // An open unilateral contact has no anchors to roll: they are re-seated at the surfaces'
    // nearest points each step (and psi at the present relative orientation), so that the
    // contact closes again without a tangential or spin jump.
    ContactSearchInput input;
    input.use_guess = true;
    input.guess[0] = eta.alpha_f;
    input.guess[1] = eta.alpha_o;
    eta = FindContactCoordinates(*ci.surface[0], X_W_Sf, *ci.surface[1], X_W_So, input).eta;
    const bool inside_f = KeepInDomain(ci.domain[0], &eta.alpha_f);
    const bool inside_o = KeepInDomain(ci.domain[1], &eta.alpha_o);
    if (!inside_f || !inside_o) status = kStatusOutOfDomain;
  } else if (dt > 0.0) {
    // Semi-implicit advance (passive.h): rate at the previous coordinates, current velocities.
    const SurfaceGeometry gf = ci.surface[0]->Geometry(eta.alpha_f);
    const SurfaceGeometry go = ci.surface[1]->Geometry(eta.alpha_o);
    const RigidTransform X_W_Lf = FrameOf(X_W_Sf, gf), X_W_Lo = FrameOf(X_W_So, go);
    Vec6 twist = RelativeTwist(X_W_Lf, motion_f.VelocityAt(X_W_Lf.translation()), motion_f.w,
                               X_W_Lo, motion_o.VelocityAt(X_W_Lo.translation()), motion_o.w);
    // Drift correction: the unconstrained rolling rotations of the deflection (the misalignment
    // of the two normals) have no spring to hold them, so the integration error of eta would
    // accumulate there and move the anchors off the true contact point. The misalignment left
    // by the previous call is rolled away within this step: O rolling by phi relative to F is
    // the twist -phi / dt of L_f relative to L_o (first order; exact rolling leaves phi = 0).
    const Vec6 free = Vec6::Ones() - ConstraintMask(c.spring);
    twist(3) -= free(3) * s[kDeflection + 3] / dt;
    twist(4) -= free(4) * s[kDeflection + 4] / dt;
    ContactCoordinateRates rates;
    if (MontanaRates(gf, go, eta.psi, twist, ci.montana, &rates) == ContactKinematicsStatus::kOk) {
      const ContactCoordinates before = eta;
      eta.alpha_f += dt * rates.alpha_f_dot;
      eta.alpha_o += dt * rates.alpha_o_dot;
      eta.psi += dt * rates.psi_dot;
      if (c.passive_rolling) {
        const double energy_before =
            VirtualSpringEnergy(c.spring, ContactDeflection(X_W_Lf, X_W_Lo, before.psi));
        RemoveRollingWork(ci, X_W_Sf, X_W_So, energy_before, before, &eta);
      }
    }
    const bool inside_f = KeepInDomain(ci.domain[0], &eta.alpha_f);
    const bool inside_o = KeepInDomain(ci.domain[1], &eta.alpha_o);
    if (!inside_f || !inside_o) status = kStatusOutOfDomain;
    eta.psi = WrapAngle(eta.psi);
  }

  // The springs at the current coordinates (eqs. 2.13-2.22).
  const SurfaceGeometry gf = ci.surface[0]->Geometry(eta.alpha_f);
  const SurfaceGeometry go = ci.surface[1]->Geometry(eta.alpha_o);
  const RigidTransform X_W_Cf = FrameOf(X_W_Sf, gf), X_W_Co = FrameOf(X_W_So, go);
  const Mat3 R_Cf = X_W_Cf.linear();
  const Vec3 point = 0.5 * (X_W_Cf.translation() + X_W_Co.translation());
  Vec6 relative_velocity;
  relative_velocity.head<3>() =
      R_Cf.transpose() * (motion_o.VelocityAt(point) - motion_f.VelocityAt(point));
  relative_velocity.tail<3>() = R_Cf.transpose() * (motion_o.w - motion_f.w);
  VirtualSpringResult r = EvaluateVirtualSpring(c.spring, X_W_Cf, X_W_Co, eta.psi,
                                                relative_velocity);

  // eta' at the current state (reported).
  const Vec6 twist =
      RelativeTwist(X_W_Cf, motion_f.VelocityAt(X_W_Cf.translation()), motion_f.w, X_W_Co,
                    motion_o.VelocityAt(X_W_Co.translation()), motion_o.w);
  ContactCoordinateRates rates;
  const ContactKinematicsStatus kinematics =
      MontanaRates(gf, go, eta.psi, twist, ci.montana, &rates);
  if (kinematics != ContactKinematicsStatus::kOk) {
    rates = ContactCoordinateRates();
    if (status == kStatusOk) status = StatusCode(kinematics);
  }

  // Coulomb slip: the anchor on o slides (first order in the tangent plane of o).
  if (r.slipping && r.slip_displacement.squaredNorm() > 0.0) {
    const Vec3 delta_So =
        X_W_So.linear().transpose() *
        (R_Cf * Vec3(r.slip_displacement(0), r.slip_displacement(1), 0.0));
    const Vec2 dalpha(go.gauss_frame.col(0).dot(delta_So) / go.metric(0, 0),
                      go.gauss_frame.col(1).dot(delta_So) / go.metric(1, 1));
    if (dalpha.allFinite()) {
      eta.alpha_o += dalpha;
      if (!KeepInDomain(ci.domain[1], &eta.alpha_o)) status = kStatusOutOfDomain;
    }
  }

  // Never hand MuJoCo a NaN: a degenerate evaluation applies nothing and says so.
  const bool finite = r.force.allFinite() && point.allFinite() && r.deflection.allFinite();
  if (!finite) {
    r = VirtualSpringResult();
    status = kStatusSingularChart;
  }

  s[kEta + 0] = eta.alpha_f(0);
  s[kEta + 1] = eta.alpha_f(1);
  s[kEta + 2] = eta.alpha_o(0);
  s[kEta + 3] = eta.alpha_o(1);
  s[kEta + 4] = eta.psi;
  StoreRates(s, rates);
  for (int i = 0; i < 3; ++i) s[kFrameOrigin + i] = finite ? point(i) : 0.0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) s[kFrameRotation + 3 * i + j] = R_Cf(i, j);
  }
  for (int i = 0; i < 6; ++i) {
    s[kForce + i] = r.force(i);
    s[kDeflection + i] = r.deflection(i);
  }
  s[kSeparated] = r.separated ? 1.0 : 0.0;
  s[kSlipping] = r.slipping ? 1.0 : 0.0;
  s[kStatus] = status;
  s[kEnergy] = r.energy;

  if (finite && !r.separated) {
    ApplyWrench(m, d, ci.access[1], r.force_O_W, r.moment_O_W, point);
    ApplyWrench(m, d, ci.access[0], -r.force_O_W, -r.moment_O_W, point);
  }
}

void StepContact(const ContactInstance& ci, const mjModel* m, mjData* d, mjtNum* s, double dt) {
  try {
    EvaluateContact(ci, m, d, s, dt);
  } catch (const SurfaceError&) {
    // A chart singularity (Surface::Geometry throws there): keep eta, apply nothing, say so.
    for (int i = kEtaDot; i < kContactSize; ++i) s[i] = 0.0;
    s[kStatus] = kStatusSingularChart;
  }
}

void StepTendon(const TendonInstance& ti, const mjModel* m, mjData* d, mjtNum* s) {
  const int id = ti.config.tendon;
  double q = 0.0;
  const int motor = ti.config.motor;
  if (motor >= 0) {
    q = d->ctrl[motor];
    if (!(m->opt.disableflags & mjDSBL_CLAMPCTRL) && m->actuator_ctrllimited[motor]) {
      q = std::clamp(q, m->actuator_ctrlrange[2 * motor], m->actuator_ctrlrange[2 * motor + 1]);
    }
    if (!std::isfinite(q)) q = 0.0;
  }
  const ElasticTendonResult r =
      EvaluateElasticTendon(ti.law, d->ten_length[id], d->ten_velocity[id], q);
  s[kLength] = d->ten_length[id];
  s[kStretch] = r.stretch;
  s[kTension] = r.tension;
  s[kTendonEnergy] = r.energy;
  // Generalized force of the tension: -ten_J^T t (eq. 2.26 with T = -ten_J^T).
  if (r.tension > 0.0 && std::isfinite(r.tension)) AddTendonForce(m, d, id, -r.tension);
}

}  // namespace

void WriteInitialState(const PluginInstance& instance, mjData* d,
                       const ContactCoordinates* etas) {
  mjtNum* ud = d->userdata;
  std::fill(ud, ud + instance.userdata_size, 0.0);
  ud[kHeaderMagic] = kMagic;
  ud[kHeaderTime] = d->time;
  ud[kHeaderContacts] = static_cast<double>(instance.contacts.size());
  ud[kHeaderTendons] = static_cast<double>(instance.tendons.size());
  for (size_t k = 0; k < instance.contacts.size(); ++k) {
    const ContactCoordinates& eta = etas ? etas[k] : instance.contacts[k].eta0;
    mjtNum* s = ud + ContactOffset(static_cast<int>(k));
    s[kEta + 0] = eta.alpha_f(0);
    s[kEta + 1] = eta.alpha_f(1);
    s[kEta + 2] = eta.alpha_o(0);
    s[kEta + 3] = eta.alpha_o(1);
    s[kEta + 4] = eta.psi;
  }
}

void ComputePassive(const PluginInstance& instance, const mjModel* m, mjData* d) {
  mjtNum* ud = d->userdata;
  double dt = 0.0;
  if (ud[kHeaderMagic] != kMagic) {
    WriteInitialState(instance, d);  // fresh or reset mjData
  } else {
    const double elapsed = d->time - ud[kHeaderTime];
    dt = elapsed > 0.0 ? elapsed : 0.0;  // rewound clock (or NaN): re-stamp only
    ud[kHeaderTime] = d->time;
  }
  const int nc = static_cast<int>(instance.contacts.size());
  for (int k = 0; k < nc; ++k) {
    StepContact(instance.contacts[k], m, d, ud + ContactOffset(k), dt);
  }
  for (size_t j = 0; j < instance.tendons.size(); ++j) {
    StepTendon(instance.tendons[j], m, d, ud + TendonOffset(nc, static_cast<int>(j)));
  }
}

}  // namespace biomorph
