// The max-min margin phase of BarrierOptimizer::Solve: when the barrier minimiser violates a bound,
// the largest smallest margin over y, found by a primal log-barrier (interior-point) method.
//
// Problem: maximise t over z = (y, t) subject to every active constraint s_k(y) <= -t (the exact
// constraints of eqs. 3.25-3.26, no smoothing), t <= kappa (no more margin asked than the barrier's
// own) and |y - y_b| <= R (y_b the barrier's result; R large, only so that the feasible set is
// bounded when no upper bound is). Each constraint is written as a cone or a half-line:
//   sigma_1:  u = f_max - t >= |p|                                  (second-order cone)
//   sigma_2:  p_n - f_min - t >= 0                                  (half-line)
//   sigma_3:  u = p_n - t -+ beta m >= alpha |p|, both signs       (two cones; |m| = max(m, -m))
//   nu_1, nu_2:  t_max - t_h - t >= 0,  t_h - t_min - t >= 0        (half-lines)
// with the self-concordant barriers -log(u^2 - |v|^2) (parameter 2) and -log(s) (parameter 1); the
// ball has -log(R^2 - |y - y_b|^2) (parameter 1). For each barrier weight tau the centring step
// minimises F(z) = -tau t + Phi(z) by damped Newton; at the minimiser t_max_min - t <= nu / tau
// (nu: the sum of the parameters), so the phase stops once nu / tau <= margin_tolerance * kappa.
// The start z = (y_b, margin(y_b) - delta) is strictly inside every constraint, and the line search
// keeps every iterate strictly inside, so the exact margin of every iterate's y exceeds its t.
//
// The cone barrier's Hessian is written as F F^T without a factorization: with x = (u, v),
// J = diag(1, -1, -1, -1) and D = x^T J x, the Hessian of -log D is 2 Q_a with a = J x / D and
// Q_a = 2 a a^T - (a^T J a) J (the quadratic representation of the Lorentz cone's Jordan algebra);
// Q_a = Q_b^2 for b the Jordan square root of a, b_0 = sqrt((a_0 + sqrt(a^T J a)) / 2),
// b_1..3 = a_1..3 / (2 b_0), and Q_b is symmetric, so F = sqrt(2) Q_b.
#include <algorithm>
#include <cmath>
#include <limits>

#include "controller/optimizer/barrier_optimizer.h"

namespace biomorph {
namespace {

constexpr double kOutside = std::numeric_limits<double>::infinity();  // Phi outside the domain
constexpr double kTauGrowth = 50.0;           // barrier weight factor per centring
constexpr double kCentringTolerance = 1e-8;   // lambda^2 / 2 of F (dimensionless) to end a centring
constexpr double kLooseCentring = 1e-3;       // a failed line search below this counts as centred
constexpr double kBallRatio = 1e3;            // R = kBallRatio (|y_b| + kappa)
// The phase's own backtracking (independent of the barrier's options).
constexpr double kArmijo = 1e-4;
constexpr double kBacktrack = 0.5;
constexpr int kMaxBacktracks = 60;

}  // namespace

// The terms of Phi at the values p, m, t (of y) and the margin variable `margin`. Returns +inf when
// a term is not strictly inside. With derivatives, fills phase_grad_ (without the -tau) and the
// Hessian factor columns (phase_factors_, count in *columns), and *nu.
double BarrierOptimizer::PhaseBarrier(const BarrierProblem& problem, const Eigen::VectorXd& p,
                                      const Eigen::VectorXd& m, const Eigen::VectorXd& t,
                                      const Eigen::Ref<const Eigen::VectorXd>& y, double margin,
                                      bool derivatives, int* columns, double* nu) {
  const int e = num_internal_;
  double phi = 0.0;
  int col = 0;
  double parameter = 0.0;
  if (derivatives) {
    phase_grad_.setZero();
    phase_ball_curvature_ = 0.0;
  }

  // -log(s) for s = a^T z + c with a in phase_column_ (filled by the caller when derivatives).
  auto half_line = [&](double s) -> bool {
    if (!(s > 0.0)) return false;
    phi -= std::log(s);
    if (derivatives) {
      phase_grad_.noalias() -= phase_column_ / s;
      phase_factors_.col(col++) = phase_column_ / s;
      parameter += 1.0;
    }
    return true;
  };
  // -log(u^2 - |v|^2), u >= |v|, with du/dz, dv/dz in the columns of phase_cone_ (when derivatives).
  auto cone = [&](double u, const Eigen::Vector3d& v) -> bool {
    const double norm_v = v.norm();
    const double gap = u - norm_v;
    if (!(gap > 0.0)) return false;
    const double D = gap * (u + norm_v);
    phi -= std::log(D);
    if (derivatives) {
      // Gradient: (-2 u / D) du + (2 / D) sum_k v_k dv_k.
      phase_grad_.noalias() += (-2.0 * u / D) * phase_cone_.col(0);
      for (int k = 0; k < 3; ++k) phase_grad_.noalias() += (2.0 * v(k) / D) * phase_cone_.col(k + 1);
      // Hessian factor F = sqrt(2) Q_b (see the top of the file), a = (u, -v) / D, a^T J a = 1 / D.
      const double root_det_a = 1.0 / std::sqrt(D);
      const double b0 = std::sqrt(0.5 * (u / D + root_det_a));
      Eigen::Vector4d b;
      b << b0, -v / (2.0 * b0 * D);
      // Q_b = 2 b b^T - (b^T J b) J with b^T J b = sqrt(a^T J a) = 1 / sqrt(D) (the Jordan
      // determinant is multiplicative: det(b o b) = det(b)^2).
      Eigen::Matrix4d F = 2.0 * b * b.transpose();
      F.diagonal() += root_det_a * Eigen::Vector4d(-1.0, 1.0, 1.0, 1.0);
      F *= std::sqrt(2.0);
      for (int c = 0; c < 4; ++c) {
        phase_factors_.col(col++) = F(0, c) * phase_cone_.col(0) + F(1, c) * phase_cone_.col(1) +
                                    F(2, c) * phase_cone_.col(2) + F(3, c) * phase_cone_.col(3);
      }
      parameter += 2.0;
    }
    return true;
  };

  for (int j = 0; j < num_contacts_; ++j) {
    const ContactLimits& limits = problem.contact_limits(j);
    const Eigen::Vector3d p_j = p.segment<3>(3 * j);
    if (Active(limits.weight_max, limits.f_max)) {  // sigma_1: f_max - t >= |p|
      if (derivatives) {
        phase_cone_.col(0).setZero();
        phase_cone_(e, 0) = -1.0;
        for (int k = 0; k < 3; ++k) {
          phase_cone_.col(k + 1).head(e) = EpT_.col(3 * j + k);
          phase_cone_(e, k + 1) = 0.0;
        }
      }
      if (!cone(limits.f_max - margin, p_j)) return kOutside;
    }
    if (Active(limits.weight_min, limits.f_min)) {  // sigma_2: p_n - f_min - t >= 0
      if (derivatives) {
        phase_column_.head(e) = EpT_.col(3 * j + 2);
        phase_column_(e) = -1.0;
      }
      if (!half_line(p_j.z() - limits.f_min - margin)) return kOutside;
    }
    if (limits.weight_friction > 0.0) {  // sigma_3: p_n - t -+ beta m >= alpha |p|
      const double alpha = problem.alpha(j);
      if (derivatives) {
        for (int k = 0; k < 3; ++k) {
          phase_cone_.col(k + 1).head(e) = alpha * EpT_.col(3 * j + k);
          phase_cone_(e, k + 1) = 0.0;
        }
      }
      const int signs = limits.beta > 0.0 ? 2 : 1;
      for (int sign_index = 0; sign_index < signs; ++sign_index) {
        const double beta_signed = sign_index == 0 ? limits.beta : -limits.beta;
        const double beta_m = signs == 2 ? beta_signed * m(j) : 0.0;
        if (derivatives) {
          phase_cone_.col(0).head(e) = EpT_.col(3 * j + 2);
          if (signs == 2) phase_cone_.col(0).head(e) -= beta_signed * EmT_.col(j);
          phase_cone_(e, 0) = -1.0;
        }
        if (!cone(p_j.z() - margin - beta_m, alpha * p_j)) return kOutside;
      }
    }
  }
  for (int h = 0; h < num_tendons_; ++h) {
    const TendonLimits& limits = problem.tendon_limits(h);
    if (Active(limits.weight_max, limits.t_max)) {  // nu_1: t_max - t_h - t >= 0
      if (derivatives) {
        phase_column_.head(e) = -EtT_.col(h);
        phase_column_(e) = -1.0;
      }
      if (!half_line(limits.t_max - t(h) - margin)) return kOutside;
    }
    if (Active(limits.weight_min, limits.t_min)) {  // nu_2: t_h - t_min - t >= 0
      if (derivatives) {
        phase_column_.head(e) = EtT_.col(h);
        phase_column_(e) = -1.0;
      }
      if (!half_line(t(h) - limits.t_min - margin)) return kOutside;
    }
  }
  // The cap t <= kappa.
  if (derivatives) {
    phase_column_.setZero();
    phase_column_(e) = -1.0;
  }
  if (!half_line(problem.kappa() - margin)) return kOutside;
  // The ball |y - y_b| <= R: -log(R^2 - |d|^2), d = y - y_b; gradient 2 d / Q, Hessian
  // 2 I / Q + 4 d d^T / Q^2 (Q = R^2 - |d|^2): the identity part is added to the diagonal by the
  // caller (phase_ball_curvature_), the rank-one part is one factor column.
  {
    const double Q = phase_radius_ * phase_radius_ - (y - phase_center_).squaredNorm();
    if (!(Q > 0.0)) return kOutside;
    phi -= std::log(Q);
    if (derivatives) {
      phase_column_.head(e) = y - phase_center_;
      phase_column_(e) = 0.0;
      phase_grad_.noalias() += (2.0 / Q) * phase_column_;
      phase_factors_.col(col++) = (2.0 / Q) * phase_column_;
      phase_ball_curvature_ = 2.0 / Q;
      parameter += 1.0;
    }
  }
  if (columns != nullptr) *columns = col;
  if (nu != nullptr) *nu = parameter;
  return phi;
}

BarrierStatus BarrierOptimizer::MaximiseMargin(const BarrierProblem& problem, double start_margin) {
  BarrierResult& r = result_;
  const int e = num_internal_;
  const double kappa = problem.kappa();
  const double delta = std::max(kappa, -start_margin);
  phase_center_ = y_;
  phase_radius_ = kBallRatio * (y_.norm() + kappa);
  z_.head(e) = y_;
  z_(e) = std::min(start_margin, kappa) - delta;  // strictly inside every term
  const double tolerance = options_.margin_tolerance * kappa;
  double tau = 0.0;  // set to nu / delta at the first evaluation (the start's gap is about delta)
  for (;;) {
    double nu = 0.0;
    for (;;) {  // centring at tau: damped Newton on F = -tau t + Phi
      ComputeValues(problem, z_.head(e));
      int columns = 0;
      const double phi = PhaseBarrier(problem, p_, m_, t_, z_.head(e), z_(e), true, &columns, &nu);
      if (!std::isfinite(phi) || !phase_grad_.allFinite()) return BarrierStatus::kNumericalFailure;
      if (tau == 0.0) tau = nu / delta;
      phase_grad_(e) -= tau;
      phase_hess_.setZero();
      phase_hess_.selfadjointView<Eigen::Lower>().rankUpdate(phase_factors_.leftCols(columns));
      phase_hess_.diagonal().head(e).array() += phase_ball_curvature_;
      if (!SolveNewtonSystem(phase_hess_, phase_grad_, phase_hess_factor_, phase_step_))
        return BarrierStatus::kNumericalFailure;
      if (r.margin_phase_iterations >= options_.max_margin_iterations) return BarrierStatus::kMaxIterations;
      ++r.margin_phase_iterations;
      const double lambda2 = std::max(0.0, -phase_grad_.dot(phase_step_));
      if (0.5 * lambda2 <= kCentringTolerance) break;
      // Backtracking on F(z + a step) - F(z) = -tau a step_t + Phi(z + a step) - Phi(z) (the
      // difference is formed directly: -tau t alone is far larger than the decrease).
      dp_.noalias() = problem.Ep() * phase_step_.head(e);  // (e > 0: Solve skips the phase otherwise)
      dm_.noalias() = problem.Em() * phase_step_.head(e);
      dt_.noalias() = problem.Et() * phase_step_.head(e);
      double a = 1.0;
      bool accepted = false;
      for (int k = 0; k <= kMaxBacktracks; ++k) {
        p_trial_ = p_ + a * dp_;
        m_trial_ = m_ + a * dm_;
        t_trial_ = t_ + a * dt_;
        phase_trial_ = z_ + a * phase_step_;
        const double trial = PhaseBarrier(problem, p_trial_, m_trial_, t_trial_, phase_trial_.head(e),
                                          phase_trial_(e), false, nullptr, nullptr);
        const double change = -tau * a * phase_step_(e) + (trial - phi);
        if (change <= -kArmijo * a * lambda2) {  // false for +inf (outside) and NaN
          accepted = true;
          break;
        }
        a *= kBacktrack;
      }
      if (!accepted) {
        if (0.5 * lambda2 <= kLooseCentring) break;  // round-off floor: centred enough
        return BarrierStatus::kLineSearchFailed;
      }
      z_ = phase_trial_;
    }
    if (nu / tau <= tolerance) break;
    tau *= kTauGrowth;
  }
  return BarrierStatus::kConverged;
}

}  // namespace biomorph
