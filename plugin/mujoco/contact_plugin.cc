#include "plugin/mujoco/contact_plugin.h"

#include <algorithm>
#include <cmath>

#include "plugin/geometry/se3.h"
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

// A contact's constants with its two surfaces in the charts its coordinates are in.
struct Charted {
  const ContactModel& model;
  const Surface& f;
  const Surface& o;
  const ChartDomain& domain_f;
  const ChartDomain& domain_o;
};

// The state's chart index of one side (0 for anything but a valid index).
int ChartOf(const ContactModel& ci, const mjtNum* s, int side) {
  const double k = s[cs::kChart + side];
  const int n = static_cast<int>(ci.charts[side].size());
  return (k >= 0.0 && k < n) ? static_cast<int>(k) : 0;
}

Charted ChartsOf(const ContactModel& ci, const int chart[2]) {
  return Charted{ci, *ci.charts[0][chart[0]], *ci.charts[1][chart[1]], ci.chart_domains[0][chart[0]],
                 ci.chart_domains[1][chart[1]]};
}

// The spring's deflection with the anchors at eta and the bodies where they are.
Vec6 DeflectionAt(const Charted& ci, const RigidTransform& X_W_Sf, const RigidTransform& X_W_So,
                  const ContactCoordinates& eta) {
  const RigidTransform X_W_Cf = FrameOf(X_W_Sf, ci.f.Geometry(eta.alpha_f));
  const RigidTransform X_W_Co = FrameOf(X_W_So, ci.o.Geometry(eta.alpha_o));
  return ContactDeflection(X_W_Cf, X_W_Co, eta.psi);
}

// The spring's energy there.
double EnergyAt(const Charted& ci, const RigidTransform& X_W_Sf, const RigidTransform& X_W_So,
                const ContactCoordinates& eta) {
  return VirtualSpringEnergy(ci.model.config.spring, DeflectionAt(ci, X_W_Sf, X_W_So, eta));
}

// Atlas (surfaces/surface.h): a contact point whose chart's regularity has fallen below
// kSwitchRegularity = cos 50 degrees (a sphere's point beyond 50 degrees of latitude; a spheroid's
// beyond 50 degrees of conformal latitude) moves to the most regular chart of its surface's atlas
// at that point (the other chart: within 40 degrees of its equator there, so the point travels at
// least 10 degrees before it could switch again; every point is within 45 degrees of one of the
// two equators, for the spheroid on the unit sphere of its conformal atlas). The point and its normal stay; psi is
// advanced by the turn theta of the Gauss frame's x axis (ChangeChart, kinematics), so the frames'
// relation, the deflection and the wrench are unchanged in the world (their components in C_f turn
// with C_f when f switches). Returns true on a switch.
constexpr double kSwitchRegularity = 0.6427876096865394;  // cos(50 deg)

bool SwitchChart(const ContactModel& ci, int side, int* chart, Vec2* alpha, double* psi) {
  const std::vector<std::shared_ptr<const Surface>>& charts = ci.charts[side];
  if (charts.size() < 2) return false;
  const Surface& current = *charts[*chart];
  double best_regularity = current.Regularity(*alpha);
  if (!(best_regularity < kSwitchRegularity)) return false;
  int best = *chart;
  ChartChange best_change;
  for (int k = 0; k < static_cast<int>(charts.size()); ++k) {
    if (k == *chart) continue;
    const ChartChange change = ChangeChart(current, *alpha, *charts[k]);
    if (change.regularity > best_regularity) {
      best = k;
      best_regularity = change.regularity;
      best_change = change;
    }
  }
  if (best == *chart) return false;
  *psi = WrapAngle(*psi + best_change.theta);
  *alpha = best_change.alpha;
  *chart = best;
  return true;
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
void RemoveRollingWork(const Charted& ci, const RigidTransform& X_W_Sf, const RigidTransform& X_W_So,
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
    return VirtualSpringEnergy(ci.model.config.spring, dx);
  };
  auto power_dt = [&](bool shear_only) {
    return 3.0 * energy_of(d1, shear_only) - 4.0 * energy_of(dm, shear_only) + energy_of(d0, shear_only);
  };
  const double energy_before = energy_of(d0, false);
  double energy = energy_of(d1, false);
  const double shear_power_dt = power_dt(true);
  const double normal_power_dt = power_dt(false) - shear_power_dt;
  const double normal_cap = ci.model.config.spring.mu_t * std::max(-d1(2), 0.0) * d1.head<2>().norm() * rolling_angle;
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

// The relative pose X_So_Sf kept in the state (position, then the unit quaternion w, x, y, z).
RigidTransform ReadPose(const mjtNum* s) {
  RigidTransform X = RigidTransform::Identity();
  X.translation() = Vec3(s[cs::kPose + 0], s[cs::kPose + 1], s[cs::kPose + 2]);
  X.linear() = Eigen::Quaterniond(s[cs::kPose + 3], s[cs::kPose + 4], s[cs::kPose + 5], s[cs::kPose + 6])
                   .normalized()
                   .toRotationMatrix();
  return X;
}

void WritePose(const RigidTransform& X, mjtNum* s) {
  const Eigen::Quaterniond q(X.linear());
  for (int i = 0; i < 3; ++i) s[cs::kPose + i] = X.translation()(i);
  s[cs::kPose + 3] = q.w();
  s[cs::kPose + 4] = q.x();
  s[cs::kPose + 5] = q.y();
  s[cs::kPose + 6] = q.z();
}

// Relative rotations below this (rad) are round-off.
constexpr double kStill = 1e-12;

// One evaluation on the working copy s of the state (contact_plugin.h): the coordinates carried to
// the present pose, the spring evaluated there and its wrench applied. commit: the evaluation
// after a completed step, whose state is kept (it alone rolls the misalignment away).
void EvaluateContact(const ContactModel& ci, const mjModel* m, const mjData* d, mjtNum* s, bool commit, bool want_rate,
                     GeometryMemo memo[2], MontanaMemo* montana_memo, ContactOutputs* out, ContactWrench* wrench) {
  const ContactConfig& c = ci.config;
  ContactCoordinates eta = ReadEta(s);
  int chart[2] = {ChartOf(ci, s, 0), ChartOf(ci, s, 1)};
  const RigidTransform X_W_Sf = SurfacePose(d, c.side[0]);
  const RigidTransform X_W_So = SurfacePose(d, c.side[1]);
  const RigidTransform X_So_Sf = X_W_So.inverse() * X_W_Sf;
  const BodyMotion motion_f = MotionOf(m, d, c.side[0].body);
  const BodyMotion motion_o = MotionOf(m, d, c.side[1].body);
  ContactStatus status = ContactStatus::kOk;
  bool moved = true;  // the pose to keep is the present one

  if (s[cs::kSeated] == 0.0) {
    // Seat the anchors at this pose's contact point (contact_plugin.h); nothing to integrate. The
    // search runs in chart 0 (the configured coordinates' chart); a point near a singular point of
    // it then moves to its atlas's best chart, and the searched sides are refined there.
    const ContactSearchResult found = SearchContact(ci, d);
    chart[0] = chart[1] = 0;
    if (found.gap <= c.tolerance && found.normal_dot <= -std::cos(1e-2) && ci.domain[0].Contains(found.eta.alpha_f) &&
        ci.domain[1].Contains(found.eta.alpha_o)) {
      eta = found.eta;
      const bool switched_f = SwitchChart(ci, 0, &chart[0], &eta.alpha_f, &eta.psi);
      const bool switched_o = SwitchChart(ci, 1, &chart[1], &eta.alpha_o, &eta.psi);
      if ((switched_f && !c.has_alpha[0]) || (switched_o && !c.has_alpha[1])) {
        ContactSearchInput refine;
        refine.use_guess = true;
        refine.guess[0] = eta.alpha_f;
        refine.guess[1] = eta.alpha_o;
        for (int k = 0; k < 2; ++k) {
          refine.has_alpha[k] = c.has_alpha[k];
          refine.alpha[k] = k == 0 ? eta.alpha_f : eta.alpha_o;
        }
        refine.has_psi = c.has_psi;
        refine.psi = eta.psi;
        const Charted charted = ChartsOf(ci, chart);
        eta = FindContactCoordinates(charted.f, X_W_Sf, charted.o, X_W_So, refine).eta;
      }
    } else {
      eta = ci.eta0;
      status = ContactStatus::kNotSeated;
    }
    s[cs::kSeated] = 1.0;
  } else if (s[cs::kSeparated] != 0.0) {
    // An open unilateral contact has no anchors to roll: they are re-seated at the surfaces'
    // nearest points each step (and psi at the present relative orientation), so that the
    // contact closes again without a tangential or spin jump.
    const Charted charted = ChartsOf(ci, chart);
    ContactSearchInput input;
    input.use_guess = true;
    input.guess[0] = eta.alpha_f;
    input.guess[1] = eta.alpha_o;
    eta = FindContactCoordinates(charted.f, X_W_Sf, charted.o, X_W_So, input).eta;
    const bool inside_f = KeepInDomain(charted.domain_f, &eta.alpha_f);
    const bool inside_o = KeepInDomain(charted.domain_o, &eta.alpha_o);
    if (!inside_f || !inside_o) status = ContactStatus::kOutOfDomain;
  } else {
    // Pose-driven advance (contact_plugin.h): the relative displacement since the pose the
    // coordinates belong to, as a screw xi (the body twist of S_f relative to S_o, in S_f, per
    // step), along which Montana's equations are integrated to second order.
    const Charted charted = ChartsOf(ci, chart);
    // The plugin's contacts roll (kRolling, kRolling1Dof, kRollingSpin): Montana's rolling forms
    // take the relative rotation alone, so only the rotation part of the screw is computed (the
    // rotation part of Log in SE(3) is Log in SO(3)); its translation would enter kSliding only.
    Vec6 xi = Vec6::Zero();
    xi.tail<3>() = LogSO3(ReadPose(s).linear().transpose() * X_So_Sf.linear());
    // A pose within round-off of the committed one (a repeated mj_forward: MuJoCo renormalises
    // the free joints' quaternions, and the stored quaternion has its own round-off) is that pose:
    // no advance, and the committed pose stays, so that slower motions add up until they count.
    moved = xi.tail<3>().norm() > kStill;
    if (!moved) xi.setZero();
    const SurfaceGeometry gf = memo[0].Get(charted.f, eta.alpha_f);
    const SurfaceGeometry go = memo[1].Get(charted.o, eta.alpha_o);
    if (commit) {
      // Drift correction: the unconstrained rotations of the deflection (the misalignment of the
      // two normals; for a point contact also the spin, psi against the frames' own angle) have
      // no spring to hold them, so the integration error of eta would accumulate there and move
      // the anchors off the true contact point. The misalignment phi (in C_f) left by the last
      // committed evaluation is rolled (spun) away within this step: O turning by phi relative to
      // F is the rotation -phi of L_f relative to L_o, i.e. the twist Ad(X_Sf_Lf) (0, -phi) in S_f
      // (exact rolling leaves phi = 0). A spin moves psi only where it is free (kRollingSpin).
      const Vec6 free = Vec6::Ones() - ConstraintMask(c.spring);
      Vec3 phi_Lf;
      for (int k = 0; k < 3; ++k) phi_Lf(k) = free(3 + k) * s[cs::kMisalignment + k];
      const Vec3 phi_Sf = gf.gauss_frame * phi_Lf;
      xi.head<3>() -= gf.point.cross(phi_Sf);
      xi.tail<3>() -= phi_Sf;
    }
    // The first stage takes the map at eta, which the last evaluation's reported eta' prepared.
    ContactCoordinates advanced;
    if (xi.squaredNorm() > 0.0 &&
        AdvanceAlongScrew(charted.f, charted.o, gf,
                          montana_memo->Get(charted.f, eta.alpha_f, gf, charted.o, eta.alpha_o, go, eta.psi, ci.montana),
                          eta, xi, ci.montana, &advanced) == ContactKinematicsStatus::kOk) {
      const ContactCoordinates before = eta;
      eta = advanced;
      if (c.passive_rolling) {
        // The step's rolling angle: the tangential part of the relative rotation, in C_f.
        const double rolling_angle = TwistAtContact(gf, xi).segment<2>(3).norm();
        RemoveRollingWork(charted, X_W_Sf, X_W_So, before, rolling_angle, &eta);
      }
    }
    const bool inside_f = KeepInDomain(charted.domain_f, &eta.alpha_f);
    const bool inside_o = KeepInDomain(charted.domain_o, &eta.alpha_o);
    if (!inside_f || !inside_o) status = ContactStatus::kOutOfDomain;
    eta.psi = WrapAngle(eta.psi);
    // A point that came near a singular point of its chart moves to a better one.
    SwitchChart(ci, 0, &chart[0], &eta.alpha_f, &eta.psi);
    SwitchChart(ci, 1, &chart[1], &eta.alpha_o, &eta.psi);
  }
  if (moved) WritePose(X_So_Sf, s);
  const Charted charted = ChartsOf(ci, chart);

  // The springs at the current coordinates (eqs. 2.13-2.22).
  const SurfaceGeometry gf = memo[0].Get(charted.f, eta.alpha_f);
  const SurfaceGeometry go = memo[1].Get(charted.o, eta.alpha_o);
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
  // F's and O's material velocities at their own anchors (world).
  const Vec3 v_anchor_f = motion_f.VelocityAt(X_W_Cf.translation());
  const Vec3 v_anchor_o = motion_o.VelocityAt(X_W_Co.translation());
  const Vec6 twist = RelativeTwist(X_W_Cf, v_anchor_f, motion_f.w, X_W_Co, v_anchor_o, motion_o.w);
  ContactCoordinateRates rates;
  const ContactKinematicsStatus kinematics = ApplyMontana(
      montana_memo->Get(charted.f, eta.alpha_f, gf, charted.o, eta.alpha_o, go, eta.psi, ci.montana), twist, &rates);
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
      if (!KeepInDomain(charted.domain_o, &eta.alpha_o)) status = ContactStatus::kOutOfDomain;
    }
  }

  // Never hand MuJoCo a NaN: a degenerate evaluation applies nothing and says so.
  const bool finite = r.force.allFinite() && point.allFinite() && r.deflection.allFinite();
  if (!finite) {
    r = VirtualSpringResult();
    status = ContactStatus::kSingularChart;
  }

  // The frames' motion: C_f and C_o move with their bodies and along their surfaces at eta' (the
  // anchors' velocities on the surfaces and the Gauss frames' turning, in the frames' own axes).
  // (After a slip move of alpha_o the frames are those of the spring's evaluation, the deflection
  // the moved one: they differ by the move, in the rates' second order.)
  Vec3 a_f, w_Gf, a_o, w_Go;
  GaussFrameMotion(gf, rates.alpha_f_dot, &a_f, &w_Gf);
  GaussFrameMotion(go, rates.alpha_o_dot, &a_o, &w_Go);
  const Mat3 R_Co = X_W_Co.linear();
  const Vec3 w_WCf = motion_f.w + R_Cf * w_Gf, w_WCo = motion_o.w + R_Co * w_Go;
  const Vec3 v_WCf = v_anchor_f + R_Cf * a_f, v_WCo = v_anchor_o + R_Co * a_o;
  // Under backward_euler: the deflection's own rate, for the implicit step's constant.
  out->deflection_rate_set = false;
  if (want_rate && finite && !r.separated) {
    out->deflection_rate =
        ContactDeflectionRate(X_W_Cf, X_W_Co, eta.psi, r.deflection, w_WCf, v_WCf, w_WCo, v_WCo, rates.psi_dot);
    out->deflection_rate_set = out->deflection_rate.allFinite();
  }

  WriteEta(eta, s);
  s[cs::kChart + 0] = chart[0];
  s[cs::kChart + 1] = chart[1];
  s[cs::kSeparated] = r.separated ? 1.0 : 0.0;
  const Vec6 free = Vec6::Ones() - ConstraintMask(c.spring);
  for (int k = 0; k < 3; ++k) s[cs::kMisalignment + k] = free(3 + k) * r.deflection(3 + k);
  out->eta_dot << rates.alpha_f_dot, rates.alpha_o_dot, rates.psi_dot;
  out->p_WC = finite ? point : Vec3::Zero();
  out->R_WC = R_Cf;
  const Vec3 v_WC = 0.5 * (v_WCf + v_WCo);
  const bool moving = finite && v_WC.allFinite() && w_WCf.allFinite();
  out->v_WC = moving ? v_WC : Vec3::Zero();
  out->w_WC = moving ? w_WCf : Vec3::Zero();
  out->force = r.force;
  out->deflection = r.deflection;
  out->slipping = r.slipping;
  out->status = status;
  out->energy = r.energy;

  wrench->apply = finite && !r.separated;
  wrench->force_O_W = r.force_O_W;
  wrench->moment_O_W = r.moment_O_W;
  wrench->point = point;
}

// Calls visit(i) for every biomorph.contact instance i of d (made: its plugin_data set), in id
// order, while visit returns true.
template <typename Visit>
void ForEachContactInstance(const mjModel* m, const mjData* d, Visit visit) {
  int contact_slot = -1;
  if (!mjp_getPlugin(kContactPluginName, &contact_slot)) return;
  for (int i = 0; i < m->nplugin; ++i) {
    if (m->plugin[i] == contact_slot && d->plugin_data[i] && !visit(i)) return;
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
  batch_.members.assign(m->nplugin, nullptr);
  batch_.states.assign(m->nplugin, nullptr);
  const Integration integration = ReadIntegration(m, instance);
  if (integration != Integration::kExplicit) implicit_element_ = MakeContactElement(m, model_);
  implicit_element_.wants_rate = integration == Integration::kBackwardEuler && implicit_element_.rows > 0;
}

void ContactPlugin::Reset(mjtNum* state) {
  for (int i = 0; i < contact_state::kSize; ++i) state[i] = 0.0;
  WriteEta(model_.eta0, state);
  outputs_ = ContactOutputs();
  if (integrator_) integrator_->Reset();
}

void ContactPlugin::Compute(const mjModel* m, mjData* d, mjtNum* state) {
  if (batch_.runner) EvaluateBatch(m, d);
  if (evaluated_) {
    evaluated_ = false;  // the batch evaluated this instance already
  } else {
    Evaluate(m, d, state);
  }
  if (wrench_.apply) {
    ApplyWrench(m, d, model_.access[1], wrench_.force_O_W, wrench_.moment_O_W, wrench_.point);
    ApplyWrench(m, d, model_.access[0], -wrench_.force_O_W, -wrench_.moment_O_W, wrench_.point);
  }
  if (integrator_) integrator_->Latch(m, d);
}

void ContactPlugin::Evaluate(const mjModel* m, const mjData* d, mjtNum* state) {
  // The evaluation works on a copy of the state; the evaluation after a completed step (or the
  // seating one) keeps it (contact_plugin.h).
  const bool commit = state[cs::kSeated] == 0.0 || state[cs::kStepCompleted] != 0.0;
  mjtNum s[cs::kSize];
  for (int i = 0; i < cs::kSize; ++i) s[i] = state[i];
  try {
    EvaluateContact(model_, m, d, s, commit, implicit_element_.wants_rate, memo_, &montana_memo_, &outputs_,
                    &wrench_);
  } catch (...) {
    // A chart singularity (Surface::Geometry throws SurfaceError there): keep eta, apply nothing,
    // say so. Nothing may cross MuJoCo's C frames. The coordinates stay with the present pose.
    for (int i = 0; i < cs::kSize; ++i) s[i] = state[i];
    outputs_ = ContactOutputs();
    outputs_.status = ContactStatus::kSingularChart;
    wrench_.apply = false;
    s[cs::kSeated] = 1.0;
    WritePose(SurfacePose(d, model_.config.side[1]).inverse() * SurfacePose(d, model_.config.side[0]), s);
  }
  LinearizeContact(m, d, model_, outputs_, s[cs::kSeparated] != 0.0, &implicit_element_);
  if (!commit) return;
  s[cs::kStamp] = d->time;
  s[cs::kStepCompleted] = 0.0;
  for (int i = 0; i < cs::kSize; ++i) state[i] = s[i];
}

void ContactPlugin::EvaluateBatch(const mjModel* m, mjData* d) {
  // Every contact instance of d, in id order, gathered at the first batch (all made by then: MuJoCo
  // makes the instances before the first evaluation) and the same for d's lifetime.
  if (batch_.count == 0) {
    ForEachContactInstance(m, d, [&](int i) {
      batch_.members[batch_.count] = reinterpret_cast<ContactPlugin*>(d->plugin_data[i]);
      batch_.states[batch_.count] = d->plugin_state + m->plugin_stateadr[i];
      return ++batch_.count < static_cast<int>(batch_.members.size());
    });
  }
  struct Task {
    ContactBatch* batch;
    const mjModel* m;
    const mjData* d;
  } task{&batch_, m, d};
  batch_.runner->RunHalves(
      [](void* context, int half) {
        const Task& t = *static_cast<const Task*>(context);
        const int n = t.batch->count, begin = half == 0 ? 0 : n / 2, end = half == 0 ? n / 2 : n;
        for (int k = begin; k < end; ++k) {
          t.batch->members[k]->Evaluate(t.m, t.d, t.batch->states[k]);
          t.batch->members[k]->evaluated_ = true;
        }
      },
      &task);
}

void ContactPlugin::StepCompleted(mjtNum* state) { state[cs::kStepCompleted] = 1.0; }

RigidTransform ContactFrameAt(const ContactModel& model, const mjData* d, const ContactCoordinates& eta,
                              const int chart[2]) {
  const int k_f = chart[0] >= 0 && chart[0] < static_cast<int>(model.charts[0].size()) ? chart[0] : 0;
  const int k_o = chart[1] >= 0 && chart[1] < static_cast<int>(model.charts[1].size()) ? chart[1] : 0;
  const RigidTransform X_W_Cf = FrameOf(SurfacePose(d, model.config.side[0]), model.charts[0][k_f]->Geometry(eta.alpha_f));
  const RigidTransform X_W_Co = FrameOf(SurfacePose(d, model.config.side[1]), model.charts[1][k_o]->Geometry(eta.alpha_o));
  RigidTransform X_W_C = X_W_Cf;
  X_W_C.translation() = 0.5 * (X_W_Cf.translation() + X_W_Co.translation());
  return X_W_C;
}

void SetContactEvaluationRunner(const mjModel* m, mjData* d, EvaluationRunner* runner) {
  ForEachContactInstance(m, d, [&](int i) {
    reinterpret_cast<ContactPlugin*>(d->plugin_data[i])->set_evaluation_runner(runner);
    return false;  // the first contact instance runs the batch
  });
}

}  // namespace biomorph
