#include "plugin/mujoco/contact_plugin.h"

#include <algorithm>
#include <cmath>

#include "plugin/mujoco/initial_contact.h"
#include "plugin/mujoco/mujoco_eigen.h"
#include "plugin/physics/virtual_spring.h"

namespace biomorph {
namespace {

namespace cs = contact_state;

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

ContactStatus StatusOf(ContactKinematicsStatus status) {
  switch (status) {
    case ContactKinematicsStatus::kOk: return ContactStatus::kOk;
    case ContactKinematicsStatus::kSingularRelativeCurvature: return ContactStatus::kSingular;
    case ContactKinematicsStatus::kIndefiniteRelativeCurvature: return ContactStatus::kIndefinite;
    default: return ContactStatus::kSingularChart;
  }
}

ContactCoordinates ReadEta(const mjtNum* s) {
  ContactCoordinates eta;
  eta.alpha_f = Vec2(s[cs::kEta + 0], s[cs::kEta + 1]);
  eta.alpha_o = Vec2(s[cs::kEta + 2], s[cs::kEta + 3]);
  eta.psi = s[cs::kEta + 4];
  return eta;
}

void WriteEta(const ContactCoordinates& eta, mjtNum* s) {
  s[cs::kEta + 0] = eta.alpha_f(0);
  s[cs::kEta + 1] = eta.alpha_f(1);
  s[cs::kEta + 2] = eta.alpha_o(0);
  s[cs::kEta + 3] = eta.alpha_o(1);
  s[cs::kEta + 4] = eta.psi;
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

// The spring's deflection with the anchors at eta and the bodies where they are.
Vec6 DeflectionAt(const ContactModel& ci, const RigidTransform& X_W_Sf, const RigidTransform& X_W_So,
                  const ContactCoordinates& eta) {
  const RigidTransform X_W_Cf = FrameOf(X_W_Sf, ci.surface[0]->Geometry(eta.alpha_f));
  const RigidTransform X_W_Co = FrameOf(X_W_So, ci.surface[1]->Geometry(eta.alpha_o));
  return ContactDeflection(X_W_Cf, X_W_Co, eta.psi);
}

// The spring's energy there.
double EnergyAt(const ContactModel& ci, const RigidTransform& X_W_Sf, const RigidTransform& X_W_So,
                const ContactCoordinates& eta) {
  return VirtualSpringEnergy(ci.config.spring, DeflectionAt(ci, X_W_Sf, X_W_So, eta));
}

// passive_rolling (plugin/README.md). Montana's equations assume touching surfaces: with the
// contact pressed by h and sheared by t, advancing the anchors by their rates changes the
// spring's energy at fixed body poses at a rate P = dE/deta . eta' of about K h |w| |t|, energy no
// force paid for. It is removed by moving the coordinates eta = (alpha_f, alpha_o, psi) back
// along the gradient of the energy (forward differences, at most two first-order steps, each no
// longer than the rolling step itself) until the advance from eta0 to eta1 has raised the energy
// by no more than E1 - E0 - P dt.
//
// P dt is taken at eta1, where the anchors sit at the contact point of the bodies' present pose:
// P dt = dE/deta(eta1) . (eta1 - eta0) = 3 E1 - 4 Em + E0 to third order (Em at the midpoint).
// The rest of E1 - E0 is second order in the step and not a power: the pose step turned the old
// anchor on O off the contact point (a ball of radius R rolling by phi lifts it by R phi^2 / 2,
// relaxing the spring by K h R phi^2 / 2) and the advance brings it back; removing that round
// trip too made a ball on a 10 degree incline creep by h phi / (2 t) of each step (~10 h / R).
// The normal spring's share of P dt is capped at K h |t| theta (theta: the step's rolling angle,
// the tangential part of the relative rotation over dt): near t = 0 the step's integration error
// leaves a normal-spring power that does not vanish with t, and removing it along a gradient of
// size K |t| would slide the anchors without bound (a ball coasting after a torque: 8 h / R).
// Creep bound: the gradient along the anchors' relative slide is K |t|, so the capped share moves
// them back by at most h theta per step: the creep is at most h per radian rolled (h / R of the
// distance for a ball of radius R), plus the shear springs' share (the shear the advance itself
// made: measured < 1e-5 of the distance; tests/plugin/passive_rolling_creep_test.cc).
void RemoveRollingWork(const ContactModel& ci, const RigidTransform& X_W_Sf, const RigidTransform& X_W_So,
                       const ContactCoordinates& before, double rolling_angle, ContactCoordinates* eta) {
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
  // P dt = 3 E1 - 4 Em + E0, split into the shear springs' share (the normal deflection taken as
  // 0) and the normal spring's.
  const Vec6 d0 = DeflectionAt(ci, X_W_Sf, X_W_So, before);
  const Vec6 dm = DeflectionAt(ci, X_W_Sf, X_W_So, unpack(0.5 * (x0 + x)));
  const Vec6 d1 = DeflectionAt(ci, X_W_Sf, X_W_So, unpack(x));
  auto energy_of = [&ci](Vec6 dx, bool shear_only) {
    if (shear_only) dx(2) = 0.0;
    return VirtualSpringEnergy(ci.config.spring, dx);
  };
  auto power_dt = [&](bool shear_only) {
    return 3.0 * energy_of(d1, shear_only) - 4.0 * energy_of(dm, shear_only) + energy_of(d0, shear_only);
  };
  const double energy_before = energy_of(d0, false);
  double energy = energy_of(d1, false);
  const double shear_power_dt = power_dt(true);
  const double normal_power_dt = power_dt(false) - shear_power_dt;
  const double normal_cap = ci.config.spring.mu_t * std::max(-d1(2), 0.0) * d1.head<2>().norm() * rolling_angle;
  // Never more than the advance's whole rise: a falling energy is left alone.
  const double removed =
      std::min(shear_power_dt + std::min(normal_power_dt, normal_cap), energy - energy_before);
  if (!(removed > 0.0)) return;
  const double target = energy - removed;
  for (int iteration = 0; iteration < 2; ++iteration) {
    const double rise = energy - target;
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

void EvaluateContact(const ContactModel& ci, const mjModel* m, mjData* d, mjtNum* s, double dt,
                     ContactOutputs* out) {
  const ContactConfig& c = ci.config;
  ContactCoordinates eta = ReadEta(s);
  const RigidTransform X_W_Sf = SurfacePose(d, c.side[0]);
  const RigidTransform X_W_So = SurfacePose(d, c.side[1]);
  const BodyMotion motion_f = MotionOf(m, d, c.side[0].body);
  const BodyMotion motion_o = MotionOf(m, d, c.side[1].body);
  ContactStatus status = ContactStatus::kOk;

  if (s[cs::kSeated] == 0.0) {
    // Seat the anchors at this pose's contact point (contact_plugin.h); nothing to integrate.
    const ContactSearchResult found = SearchContact(ci, d);
    if (found.gap <= c.tolerance && found.normal_dot <= -std::cos(1e-2) && ci.domain[0].Contains(found.eta.alpha_f) &&
        ci.domain[1].Contains(found.eta.alpha_o)) {
      eta = found.eta;
    } else {
      eta = ci.eta0;
      status = ContactStatus::kNotSeated;
    }
    s[cs::kSeated] = 1.0;
  } else if (dt > 0.0 && s[cs::kSeparated] != 0.0) {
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
    if (!inside_f || !inside_o) status = ContactStatus::kOutOfDomain;
  } else if (dt > 0.0) {
    // Semi-implicit advance (contact_plugin.h): rate at the previous coordinates, current velocities.
    const SurfaceGeometry gf = ci.surface[0]->Geometry(eta.alpha_f);
    const SurfaceGeometry go = ci.surface[1]->Geometry(eta.alpha_o);
    const RigidTransform X_W_Lf = FrameOf(X_W_Sf, gf), X_W_Lo = FrameOf(X_W_So, go);
    Vec6 twist = RelativeTwist(X_W_Lf, motion_f.VelocityAt(X_W_Lf.translation()), motion_f.w,
                               X_W_Lo, motion_o.VelocityAt(X_W_Lo.translation()), motion_o.w);
    // Drift correction: the unconstrained rotations of the deflection (the misalignment of the
    // two normals; for a point contact also the spin, psi against the frames' own angle) have no
    // spring to hold them, so the integration error of eta would accumulate there and move the
    // anchors off the true contact point. The misalignment left by the previous call is rolled
    // (spun) away within this step: O turning by phi relative to F is the twist -phi / dt of L_f
    // relative to L_o (first order; exact rolling leaves phi = 0). A spin w_z moves psi only
    // where it is free (ContactMotion::kRollingSpin).
    const Vec6 free = Vec6::Ones() - ConstraintMask(c.spring);
    for (int k = 0; k < 3; ++k) twist(3 + k) -= free(3 + k) * s[cs::kMisalignment + k] / dt;
    ContactCoordinateRates rates;
    if (MontanaRates(gf, go, eta.psi, twist, ci.montana, &rates) == ContactKinematicsStatus::kOk) {
      const ContactCoordinates before = eta;
      eta.alpha_f += dt * rates.alpha_f_dot;
      eta.alpha_o += dt * rates.alpha_o_dot;
      eta.psi += dt * rates.psi_dot;
      if (c.passive_rolling) RemoveRollingWork(ci, X_W_Sf, X_W_So, before, dt * twist.segment<2>(3).norm(), &eta);
    }
    const bool inside_f = KeepInDomain(ci.domain[0], &eta.alpha_f);
    const bool inside_o = KeepInDomain(ci.domain[1], &eta.alpha_o);
    if (!inside_f || !inside_o) status = ContactStatus::kOutOfDomain;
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
    if (status == ContactStatus::kOk) status = StatusOf(kinematics);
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
      if (!KeepInDomain(ci.domain[1], &eta.alpha_o)) status = ContactStatus::kOutOfDomain;
    }
  }

  // Never hand MuJoCo a NaN: a degenerate evaluation applies nothing and says so.
  const bool finite = r.force.allFinite() && point.allFinite() && r.deflection.allFinite();
  if (!finite) {
    r = VirtualSpringResult();
    status = ContactStatus::kSingularChart;
  }

  WriteEta(eta, s);
  s[cs::kSeparated] = r.separated ? 1.0 : 0.0;
  const Vec6 free = Vec6::Ones() - ConstraintMask(c.spring);
  for (int k = 0; k < 3; ++k) s[cs::kMisalignment + k] = free(3 + k) * r.deflection(3 + k);
  out->eta_dot << rates.alpha_f_dot, rates.alpha_o_dot, rates.psi_dot;
  out->p_WC = finite ? point : Vec3::Zero();
  out->R_WC = R_Cf;
  out->force = r.force;
  out->deflection = r.deflection;
  out->slipping = r.slipping;
  out->status = status;
  out->energy = r.energy;

  if (finite && !r.separated) {
    ApplyWrench(m, d, ci.access[1], r.force_O_W, r.moment_O_W, point);
    ApplyWrench(m, d, ci.access[0], -r.force_O_W, -r.moment_O_W, point);
  }
}

}  // namespace

const char* ToString(ContactStatus status) {
  switch (status) {
    case ContactStatus::kOk: return "ok";
    case ContactStatus::kSingular: return "singular relative curvature";
    case ContactStatus::kIndefinite: return "indefinite relative curvature (the surfaces interpenetrate)";
    case ContactStatus::kOutOfDomain: return "a contact point left its chart domain (clamped)";
    case ContactStatus::kSingularChart: return "singular chart point or non-finite state (no force)";
    case ContactStatus::kNotSeated: return "no closed contact at the pose it was seated at";
  }
  return "unknown";
}

ContactPlugin::ContactPlugin(const mjModel* m, const mjData* d, int instance)
    : model_(BuildContactModel(m, d, instance)) {
  if (ReadIntegration(m, instance) != Integration::kExplicit) implicit_element_ = MakeContactElement(m, model_);
}

void ContactPlugin::Reset(mjtNum* state) {
  for (int i = 0; i < contact_state::kSize; ++i) state[i] = 0.0;
  WriteEta(model_.eta0, state);
  outputs_ = ContactOutputs();
  if (integrator_) integrator_->Reset();
}

void ContactPlugin::Compute(const mjModel* m, mjData* d, mjtNum* s) {
  double dt = 0.0;
  if (s[cs::kSeated] == 0.0) {
    s[cs::kStamp] = d->time;
  } else {
    const double elapsed = d->time - s[cs::kStamp];
    dt = elapsed > 0.0 ? elapsed : 0.0;  // a rewound clock (or NaN): re-stamp only
    s[cs::kStamp] = d->time;
  }
  try {
    EvaluateContact(model_, m, d, s, dt, &outputs_);
  } catch (...) {
    // A chart singularity (Surface::Geometry throws SurfaceError there): keep eta, apply nothing,
    // say so. Nothing may cross MuJoCo's C frames.
    outputs_ = ContactOutputs();
    outputs_.status = ContactStatus::kSingularChart;
    s[cs::kSeated] = 1.0;
  }
  LinearizeContact(m, d, model_, outputs_, s[cs::kSeparated] != 0.0, &implicit_element_);
  if (integrator_) integrator_->Latch(m, d);
}

RigidTransform ContactFrameAt(const ContactModel& model, const mjData* d, const ContactCoordinates& eta) {
  const RigidTransform X_W_Cf = FrameOf(SurfacePose(d, model.config.side[0]), model.surface[0]->Geometry(eta.alpha_f));
  const RigidTransform X_W_Co = FrameOf(SurfacePose(d, model.config.side[1]), model.surface[1]->Geometry(eta.alpha_o));
  RigidTransform X_W_C = X_W_Cf;
  X_W_C.translation() = 0.5 * (X_W_Cf.translation() + X_W_Co.translation());
  return X_W_C;
}

}  // namespace biomorph
