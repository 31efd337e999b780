// The max-min margin phase of BarrierOptimizer::Solve: when the barrier minimiser violates a bound,
// the largest smallest margin over y, found by a primal log-barrier (interior-point) method.
//
// Problem: maximise t over z = (y, t) subject to every active constraint s_k(y) <= -t (the exact
// constraints of eqs. 3.25-3.26, no smoothing), t <= kappa (no more margin asked than the barrier's
// own) and |y - y_b| <= R (y_b the barrier's result; R = kBallRatio (|y_b| + kappa), large, only so
// that the feasible set is bounded when no upper bound is; |.| is the problem's metric |.|_Gamma
// when it has one, so that the ball is the same set of forces E y whatever the basis). Each constraint is written as a cone or a half-line:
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
// Every column of a term lives on its contact's or tendon's column range of y and on t, so the
// gradient and the factor columns are formed over those rows only, and with ranges the Hessian is
// summed over them (BarrierOptimizer::PhaseHessian, barrier_optimizer.cc); with every range full
// the factor columns are written out whole and summed by one dense rank update.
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
// (and, with a metric, a decrement below this that did not fall: see MaximiseMargin)
constexpr double kBallRatio = 1e3;            // R = kBallRatio (|y_b| + kappa)
// The phase's own backtracking (independent of the barrier's options).
constexpr double kArmijo = 1e-4;
constexpr double kBacktrack = 0.5;
constexpr int kMaxBacktracks = 60;

}  // namespace

// The terms of Phi at the values p, m, t (of y) and the margin variable `margin`. Returns +inf when
// a term is not strictly inside. With derivatives, fills phase_grad_ (without the -tau) and the
// Hessian factor columns (phase_factors_, count in *columns, their groups in phase_groups_), and
// *nu.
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
    phase_group_count_ = 0;
  }
  // Records the factor columns [first, first + count) as zero outside the rows r of y and e, joining
  // the previous group when that ends at `first` with the same rows (a contact's or tendon's terms).
  auto group = [this](int first, int count, const ColumnRange& r) {
    if (phase_group_count_ > 0) {
      PhaseGroup& last = phase_groups_[phase_group_count_ - 1];
      if (last.column + last.count == first && last.rows.begin == r.begin && last.rows.end == r.end) {
        last.count += count;
        return;
      }
    }
    phase_groups_[phase_group_count_++] = PhaseGroup{first, count, r};
  };
  // On z's rows r of y and the margin row e: dst += c src.
  auto add = [e](auto&& dst, double c, const auto& src, const ColumnRange& r) {
    dst.segment(r.begin, r.size()) += c * src.segment(r.begin, r.size());
    dst(e) += c * src(e);
  };

  // -log(s) for s = a^T z + c with a in phase_column_ (filled by the caller on the rows r and e when
  // derivatives).
  auto half_line = [&](double s, const ColumnRange& r) -> bool {
    if (!(s > 0.0)) return false;
    phi -= std::log(s);
    if (derivatives) {
      phase_grad_.segment(r.begin, r.size()) -= phase_column_.segment(r.begin, r.size()) / s;
      phase_grad_(e) -= phase_column_(e) / s;
      auto factor = phase_factors_.col(col);
      factor.segment(r.begin, r.size()) = phase_column_.segment(r.begin, r.size()) / s;
      factor(e) = phase_column_(e) / s;
      group(col++, 1, r);
      parameter += 1.0;
    }
    return true;
  };
  // -log(u^2 - |v|^2), u >= |v|, with du/dz, dv/dz in the columns of phase_cone_ (on the rows r and
  // e, when derivatives).
  auto cone = [&](double u, const Eigen::Vector3d& v, const ColumnRange& r) -> bool {
    const double norm_v = v.norm();
    const double gap = u - norm_v;
    if (!(gap > 0.0)) return false;
    const double D = gap * (u + norm_v);
    phi -= std::log(D);
    if (derivatives) {
      // Gradient: (-2 u / D) du + (2 / D) sum_k v_k dv_k.
      add(phase_grad_, -2.0 * u / D, phase_cone_.col(0), r);
      for (int k = 0; k < 3; ++k) add(phase_grad_, 2.0 * v(k) / D, phase_cone_.col(k + 1), r);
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
      const auto x0 = phase_cone_.col(0), x1 = phase_cone_.col(1), x2 = phase_cone_.col(2),
                 x3 = phase_cone_.col(3);
      const int first = r.begin, width = r.size();
      group(col, 4, r);
      for (int c = 0; c < 4; ++c) {
        auto factor = phase_factors_.col(col++);
        factor.segment(first, width) = F(0, c) * x0.segment(first, width) + F(1, c) * x1.segment(first, width) +
                                       F(2, c) * x2.segment(first, width) + F(3, c) * x3.segment(first, width);
        factor(e) = F(0, c) * x0(e) + F(1, c) * x1(e) + F(2, c) * x2(e) + F(3, c) * x3(e);
      }
      parameter += 2.0;
    }
    return true;
  };

  for (int j = 0; j < num_contacts_; ++j) {
    const ContactLimits& limits = problem.contact_limits(j);
    const Eigen::Vector3d p_j = p.segment<3>(3 * j);
    const ColumnRange& r = problem.contact_columns(j);
    // Contact j's rows of y, d p_k / dy.
    auto ep = [&](int k) { return EpT_.col(3 * j + k).segment(r.begin, r.size()); };
    auto rows = [&](int c) { return phase_cone_.col(c).segment(r.begin, r.size()); };
    if (Active(limits.weight_max, limits.f_max)) {  // sigma_1: f_max - t >= |p|
      if (derivatives) {
        rows(0).setZero();
        phase_cone_(e, 0) = -1.0;
        for (int k = 0; k < 3; ++k) {
          rows(k + 1) = ep(k);
          phase_cone_(e, k + 1) = 0.0;
        }
      }
      if (!cone(limits.f_max - margin, p_j, r)) return kOutside;
    }
    if (Active(limits.weight_min, limits.f_min)) {  // sigma_2: p_n - f_min - t >= 0
      if (derivatives) {
        phase_column_.segment(r.begin, r.size()) = ep(2);
        phase_column_(e) = -1.0;
      }
      if (!half_line(p_j.z() - limits.f_min - margin, r)) return kOutside;
    }
    if (limits.weight_friction > 0.0) {  // sigma_3: p_n - t -+ beta m >= alpha |p|
      const double alpha = problem.alpha(j);
      if (derivatives) {
        for (int k = 0; k < 3; ++k) {
          rows(k + 1) = alpha * ep(k);
          phase_cone_(e, k + 1) = 0.0;
        }
      }
      const int signs = limits.beta > 0.0 ? 2 : 1;
      for (int sign_index = 0; sign_index < signs; ++sign_index) {
        const double beta_signed = sign_index == 0 ? limits.beta : -limits.beta;
        const double beta_m = signs == 2 ? beta_signed * m(j) : 0.0;
        if (derivatives) {
          rows(0) = ep(2);
          if (signs == 2) rows(0) -= beta_signed * EmT_.col(j).segment(r.begin, r.size());
          phase_cone_(e, 0) = -1.0;
        }
        if (!cone(p_j.z() - margin - beta_m, alpha * p_j, r)) return kOutside;
      }
    }
  }
  for (int h = 0; h < num_tendons_; ++h) {
    const TendonLimits& limits = problem.tendon_limits(h);
    const ColumnRange& r = problem.tendon_columns(h);
    auto et = [&]() { return EtT_.col(h).segment(r.begin, r.size()); };  // d t_h / dy on its rows
    if (Active(limits.weight_max, limits.t_max)) {  // nu_1: t_max - t_h - t >= 0
      if (derivatives) {
        phase_column_.segment(r.begin, r.size()) = -et();
        phase_column_(e) = -1.0;
      }
      if (!half_line(limits.t_max - t(h) - margin, r)) return kOutside;
    }
    if (Active(limits.weight_min, limits.t_min)) {  // nu_2: t_h - t_min - t >= 0
      if (derivatives) {
        phase_column_.segment(r.begin, r.size()) = et();
        phase_column_(e) = -1.0;
      }
      if (!half_line(t(h) - limits.t_min - margin, r)) return kOutside;
    }
  }
  // The cap t <= kappa: its column is zero on y (no rows of y with ranges; written out whole for
  // the dense rank update otherwise).
  const ColumnRange all{0, e};
  const ColumnRange cap = problem.all_columns_full() ? all : ColumnRange{0, 0};
  if (derivatives) {
    phase_column_.segment(cap.begin, cap.size()).setZero();
    phase_column_(e) = -1.0;
  }
  if (!half_line(problem.kappa() - margin, cap)) return kOutside;
  // The ball |y - y_b| <= R: -log(R^2 - |d|^2), d = y - y_b; gradient 2 d / Q, Hessian
  // 2 I / Q + 4 d d^T / Q^2 (Q = R^2 - |d|^2): the identity part is added by the caller
  // (PhaseHessian, phase_ball_curvature_), the rank-one part is one factor column. With a metric
  // Gamma the norm is |d|_Gamma: gradient 2 Gamma d / Q, Hessian 2 Gamma / Q + 4 Gamma d d^T Gamma / Q^2.
  {
    double distance2;  // |d|^2 or |d|_Gamma^2
    if (metric_active_) {
      ball_offset_ = y - phase_center_;
      distance2 = MetricSquaredNorm(problem, ball_offset_);
    } else {
      distance2 = (y - phase_center_).squaredNorm();
    }
    const double Q = phase_radius_ * phase_radius_ - distance2;
    if (!(Q > 0.0)) return kOutside;
    phi -= std::log(Q);
    if (derivatives) {
      if (metric_active_) {
        phase_column_.head(e) = ball_metric_offset_;
      } else {
        phase_column_.head(e) = y - phase_center_;
      }
      phase_column_(e) = 0.0;
      phase_grad_.noalias() += (2.0 / Q) * phase_column_;
      group(col, 1, all);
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
  if (metric_active_ && !FactorPhaseMetric(problem)) return BarrierStatus::kNumericalFailure;
  phase_center_ = y_;
  phase_radius_ = kBallRatio * ((metric_active_ ? std::sqrt(MetricSquaredNorm(problem, y_)) : y_.norm()) + kappa);
  z_.head(e) = y_;
  z_(e) = std::min(start_margin, kappa) - delta;  // strictly inside every term
  const double tolerance = options_.margin_tolerance * kappa;
  double tau = 0.0;  // set to nu / delta at the first evaluation (the start's gap is about delta)
  for (;;) {
    double nu = 0.0;
    double previous_lambda2 = std::numeric_limits<double>::infinity();
    for (;;) {  // centring at tau: damped Newton on F = -tau t + Phi
      ComputeValues(problem, z_.head(e));
      int columns = 0;
      const double phi = PhaseBarrier(problem, p_, m_, t_, z_.head(e), z_(e), true, &columns, &nu);
      if (!std::isfinite(phi) || !phase_grad_.allFinite()) return BarrierStatus::kNumericalFailure;
      if (tau == 0.0) tau = nu / delta;
      phase_grad_(e) -= tau;
      PhaseHessian(problem, columns);
      const bool solved = metric_active_ ? SolveNewtonSystem(phase_hess_, phase_grad_, phase_hess_factor_,
                                                             phase_step_, phase_metric_)
                                         : SolveNewtonSystem(phase_hess_, phase_grad_, phase_hess_factor_, phase_step_);
      if (!solved) return BarrierStatus::kNumericalFailure;
      if (r.margin_phase_iterations >= options_.max_margin_iterations) return BarrierStatus::kMaxIterations;
      ++r.margin_phase_iterations;
      const double lambda2 = std::max(0.0, -phase_grad_.dot(phase_step_));
      if (0.5 * lambda2 <= kCentringTolerance) break;
      // Below kLooseCentring Newton's decrement falls quadratically (lambda+ <= (lambda / (1 -
      // lambda))^2, self-concordance), so one that did not fall is round-off: the gradient's
      // cancellation (-tau against sum of a_k / s_k) is formed in y's coordinates, whose round-off
      // a non-orthonormal basis amplifies up to cond(Gamma) times in the decrement, so that it
      // can stay above kCentringTolerance. Checked with a metric only (an orthonormal basis keeps
      // its arithmetic).
      if (metric_active_ && 0.5 * lambda2 <= kLooseCentring && lambda2 >= previous_lambda2) break;
      previous_lambda2 = lambda2;
      // Backtracking on F(z + a step) - F(z) = -tau a step_t + Phi(z + a step) - Phi(z) (the
      // difference is formed directly: -tau t alone is far larger than the decrease).
      ComputeRates(problem, phase_step_.head(e));  // (e > 0: Solve skips the phase otherwise)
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
