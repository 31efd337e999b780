#include "tests/kinematics/contact_motion_harness.h"

#include <algorithm>
#include <cmath>

namespace biomorph::test {

namespace {

RigidTransform PoseO(const ContactMotionCase& motion_case, double t) {
  return motion_case.X_W_So0 * ExpSE3(t * motion_case.twist_O);
}

// dexp^-1_{-xi}(V) = V + [xi,V]/2 + [xi,[xi,V]]/12 - ad^4/720 (Bernoulli series; xi = O(h)).
Vec6 DexpInverseRight(const Vec6& xi, const Vec6& V) {
  const Mat6 ad = LieBracketMatrix(xi);
  const Vec6 a1 = ad * V;
  const Vec6 a2 = ad * a1;
  const Vec6 a4 = ad * (ad * a2);
  return V + 0.5 * a1 + a2 / 12.0 - a4 / 720.0;
}

struct Flat {  // the RK4 state in a chart: xi (pose of F relative to the step start), eta
  Vec6 xi = Vec6::Zero();
  Vec2 alpha_f = Vec2::Zero(), alpha_o = Vec2::Zero();
  double psi = 0.0;
};

Flat Axpy(const Flat& y, double h, const Flat& k) {
  Flat r;
  r.xi = y.xi + h * k.xi;
  r.alpha_f = y.alpha_f + h * k.alpha_f;
  r.alpha_o = y.alpha_o + h * k.alpha_o;
  r.psi = y.psi + h * k.psi;
  return r;
}

}  // namespace

ContactMotionState InitialState(const ContactMotionCase& mc) {
  ContactMotionState s;
  s.eta = mc.eta0;
  s.X_W_So = PoseO(mc, 0.0);
  const RigidTransform X_So_Co = GaussFrame(*mc.surface_o, mc.eta0.alpha_o);
  const RigidTransform X_Sf_Cf = GaussFrame(*mc.surface_f, mc.eta0.alpha_f);
  RigidTransform X_Co_Cf = RigidTransform::Identity();
  X_Co_Cf.linear() = PsiRotation(mc.eta0.psi);
  s.X_W_Sf = s.X_W_So * X_So_Co * X_Co_Cf * X_Sf_Cf.inverse();
  return s;
}

ContactViolation Violation(const ContactMotionCase& mc, const ContactMotionState& s) {
  const RigidTransform X_W_Cf = s.X_W_Sf * GaussFrame(*mc.surface_f, s.eta.alpha_f);
  const RigidTransform X_W_Co = s.X_W_So * GaussFrame(*mc.surface_o, s.eta.alpha_o);
  ContactViolation v;
  v.gap = (X_W_Cf.translation() - X_W_Co.translation()).norm() / mc.length_scale;
  v.normal = (X_W_Cf.linear().col(2) + X_W_Co.linear().col(2)).norm();
  const Mat3 R_Cf_Co = X_W_Cf.linear().transpose() * X_W_Co.linear();
  v.frame = (R_Cf_Co - PsiRotation(s.eta.psi)).norm();
  return v;
}

ContactKinematicsStatus Derivative(const ContactMotionCase& mc, double t,
                                   const ContactMotionState& s, Vec6* twist_F,
                                   ContactCoordinateRates* rates) {
  const SurfaceGeometry g_f = mc.surface_f->Geometry(s.eta.alpha_f);
  const SurfaceGeometry g_o = mc.surface_o->Geometry(s.eta.alpha_o);
  const Vec6 V_rel = mc.relative_twist(t);
  const ContactKinematicsStatus status =
      MontanaRates(g_f, g_o, s.eta.psi, V_rel, mc.options, rates);
  const RigidTransform X_Sf_Lf = GaussFrame(g_f);
  const RigidTransform X_So_Lo = GaussFrame(g_o);
  const RigidTransform X_Lf_Lo =
      (s.X_W_Sf * X_Sf_Lf).inverse() * (s.X_W_So * X_So_Lo);
  const Vec6 V_O_Lo = AdjointInverse(X_So_Lo) * mc.twist_O;
  const Vec6 V_F_Lf = Adjoint(X_Lf_Lo) * V_O_Lo + V_rel;
  *twist_F = Adjoint(X_Sf_Lf) * V_F_Lf;
  return status;
}

ContactMotionResult Simulate(const ContactMotionCase& mc, Integrator integrator, int steps,
                             std::vector<ContactMotionState>* states) {
  ContactMotionResult result;
  result.ok = true;
  ContactMotionState s = InitialState(mc);
  const double h = mc.duration / steps;
  auto note = [&result](ContactKinematicsStatus status) {
    if (status != ContactKinematicsStatus::kOk && result.ok) {
      result.ok = false;
      result.first_failure = status;
    }
  };
  auto track = [&](const ContactMotionState& state) {
    const ContactViolation v = Violation(mc, state);
    result.max_violation = std::max(result.max_violation, v.Total());
    result.max_parts.gap = std::max(result.max_parts.gap, v.gap);
    result.max_parts.normal = std::max(result.max_parts.normal, v.normal);
    result.max_parts.frame = std::max(result.max_parts.frame, v.frame);
  };
  track(s);
  if (states) states->assign(1, s);

  for (int i = 0; i < steps; ++i) {
    const double t0 = i * h;
    Vec6 twist;
    ContactCoordinateRates rates;
    note(Derivative(mc, t0, s, &twist, &rates));
    result.contact_path_f += h * (mc.surface_f->Geometry(s.eta.alpha_f).metric * rates.alpha_f_dot).norm();
    result.contact_path_o += h * (mc.surface_o->Geometry(s.eta.alpha_o).metric * rates.alpha_o_dot).norm();
    if (integrator == Integrator::kEuler) {
      s.X_W_Sf = s.X_W_Sf * ExpSE3(h * twist);
      s.eta.alpha_f += h * rates.alpha_f_dot;
      s.eta.alpha_o += h * rates.alpha_o_dot;
      s.eta.psi += h * rates.psi_dot;
    } else {
      const RigidTransform X0 = s.X_W_Sf;
      Flat y0;
      y0.alpha_f = s.eta.alpha_f;
      y0.alpha_o = s.eta.alpha_o;
      y0.psi = s.eta.psi;
      auto f = [&](double t, const Flat& y) {
        ContactMotionState stage;
        stage.X_W_Sf = X0 * ExpSE3(y.xi);
        stage.X_W_So = PoseO(mc, t);
        stage.eta.alpha_f = y.alpha_f;
        stage.eta.alpha_o = y.alpha_o;
        stage.eta.psi = y.psi;
        Vec6 V;
        ContactCoordinateRates r;
        note(Derivative(mc, t, stage, &V, &r));
        Flat k;
        k.xi = DexpInverseRight(y.xi, V);
        k.alpha_f = r.alpha_f_dot;
        k.alpha_o = r.alpha_o_dot;
        k.psi = r.psi_dot;
        return k;
      };
      const Flat k1 = f(t0, y0);
      const Flat k2 = f(t0 + 0.5 * h, Axpy(y0, 0.5 * h, k1));
      const Flat k3 = f(t0 + 0.5 * h, Axpy(y0, 0.5 * h, k2));
      const Flat k4 = f(t0 + h, Axpy(y0, h, k3));
      Flat y1 = y0;
      y1 = Axpy(y1, h / 6.0, k1);
      y1 = Axpy(y1, h / 3.0, k2);
      y1 = Axpy(y1, h / 3.0, k3);
      y1 = Axpy(y1, h / 6.0, k4);
      s.X_W_Sf = X0 * ExpSE3(y1.xi);
      s.eta.alpha_f = y1.alpha_f;
      s.eta.alpha_o = y1.alpha_o;
      s.eta.psi = y1.psi;
    }
    s.X_W_So = PoseO(mc, t0 + h);
    track(s);
    if (states) states->push_back(s);
  }
  result.final_state = s;
  return result;
}

}  // namespace biomorph::test
