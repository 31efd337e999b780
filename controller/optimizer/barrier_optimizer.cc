#include "controller/optimizer/barrier_optimizer.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "controller/optimizer/barrier_function.h"

namespace biomorph {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Regularisation of the Newton system: a Cholesky pivot below kPivotRatio * max(diag H) counts as
// singular to working precision; the first shift is kFirstShift * max(diag H), then x100 each try.
constexpr double kPivotRatio = 1e-14;
constexpr double kFirstShift = 1e-12;
constexpr int kMaxShifts = 12;

}  // namespace

const char* ToString(BarrierConstraintKind kind) {
  switch (kind) {
    case BarrierConstraintKind::kNone: return "none";
    case BarrierConstraintKind::kContactMaxForce: return "contact max force (sigma_1)";
    case BarrierConstraintKind::kContactMinNormal: return "contact min normal force (sigma_2)";
    case BarrierConstraintKind::kContactFriction: return "contact friction (sigma_3)";
    case BarrierConstraintKind::kTendonMax: return "tendon max tension (nu_1)";
    case BarrierConstraintKind::kTendonMin: return "tendon min tension (nu_2)";
  }
  return "unknown";
}

const char* ToString(BarrierStatus status) {
  switch (status) {
    case BarrierStatus::kConverged: return "converged";
    case BarrierStatus::kConvergedInfeasible: return "converged, infeasible";
    case BarrierStatus::kMaxIterations: return "maximum iterations";
    case BarrierStatus::kLineSearchFailed: return "line search failed";
    case BarrierStatus::kInvalidInput: return "invalid input";
    case BarrierStatus::kNumericalFailure: return "numerical failure";
  }
  return "unknown";
}

BarrierOptimizer::BarrierOptimizer(int num_contacts, int num_tendons, int num_internal,
                                   const BarrierOptions& options) {
  set_options(options);
  Resize(num_contacts, num_tendons, num_internal);
}

BarrierOptimizer::BarrierOptimizer(const BarrierProblem& problem, const BarrierOptions& options)
    : BarrierOptimizer(problem.num_contacts(), problem.num_tendons(), problem.num_internal(), options) {}

void BarrierOptimizer::set_options(const BarrierOptions& options) {
  auto reject = [](const char* field, double value, const char* requirement) {
    std::ostringstream message;
    message << "BarrierOptions: " << field << " = " << value << " is invalid (" << requirement << ")";
    throw std::invalid_argument(message.str());
  };
  if (options.max_iterations < 0) reject("max_iterations", options.max_iterations, ">= 0");
  if (!std::isfinite(options.decrement_tolerance) || options.decrement_tolerance < 0.0)
    reject("decrement_tolerance", options.decrement_tolerance, "finite, >= 0");
  if (!(options.armijo > 0.0 && options.armijo < 0.5)) reject("armijo", options.armijo, "in (0, 0.5)");
  if (!(options.backtrack > 0.0 && options.backtrack < 1.0))
    reject("backtrack", options.backtrack, "in (0, 1)");
  if (options.max_backtracks < 0) reject("max_backtracks", options.max_backtracks, ">= 0");
  if (!(options.margin_tolerance > 0.0 && options.margin_tolerance < 1.0))
    reject("margin_tolerance", options.margin_tolerance, "in (0, 1)");
  if (options.max_margin_iterations < 0) reject("max_margin_iterations", options.max_margin_iterations, ">= 0");
  options_ = options;
}

void BarrierOptimizer::Resize(int num_contacts, int num_tendons, int num_internal) {
  if (num_contacts < 0 || num_tendons < 0 || num_internal < 0)
    throw std::invalid_argument("BarrierOptimizer::Resize: negative size");
  num_contacts_ = num_contacts;
  num_tendons_ = num_tendons;
  num_internal_ = num_internal;
  const int e = num_internal;
  y_.setZero(e);
  step_.setZero(e);
  p_.setZero(3 * num_contacts);
  m_.setZero(num_contacts);
  t_.setZero(num_tendons);
  dp_.setZero(3 * num_contacts);
  dm_.setZero(num_contacts);
  dt_.setZero(num_tendons);
  p_trial_.setZero(3 * num_contacts);
  m_trial_.setZero(num_contacts);
  t_trial_.setZero(num_tendons);
  grad_.setZero(e);
  column_.setZero(e);
  EpT_.setZero(e, 3 * num_contacts);
  EmT_.setZero(e, num_contacts);
  EtT_.setZero(e, num_tendons);
  // Per contact at most 7 Hessian factors (sigma_1, sigma_2, sigma_3, the curvature of beta |m|,
  // three for the curvature of |p|); one per tendon.
  factors_.setZero(e, 7 * num_contacts + num_tendons);
  hess_.setZero(e, e);
  llt_.compute(Eigen::MatrixXd::Identity(e, e));  // sizes the factorization's storage
  z_.setZero(e + 1);
  phase_step_.setZero(e + 1);
  phase_trial_.setZero(e + 1);
  phase_grad_.setZero(e + 1);
  phase_column_.setZero(e + 1);
  phase_center_.setZero(e);
  phase_cone_.setZero(e + 1, 4);
  // Per contact at most 13 factor columns (the sigma_1 cone, sigma_2, two friction cones), one per
  // tendon bound, the cap on t and the ball.
  phase_factors_.setZero(e + 1, 13 * num_contacts + 2 * num_tendons + 2);
  phase_hess_.setZero(e + 1, e + 1);
  phase_llt_.compute(Eigen::MatrixXd::Identity(e + 1, e + 1));
  result_ = BarrierResult{};
  result_.y.setZero(e);
}

void BarrierOptimizer::EnsureSize(const BarrierProblem& problem) {
  if (problem.num_contacts() != num_contacts_ || problem.num_tendons() != num_tendons_ ||
      problem.num_internal() != num_internal_) {
    Resize(problem.num_contacts(), problem.num_tendons(), problem.num_internal());
  }
}

void BarrierOptimizer::Prepare(const BarrierProblem& problem) {
  EpT_ = problem.Ep().transpose();
  EmT_ = problem.Em().transpose();
  EtT_ = problem.Et().transpose();
}

void BarrierOptimizer::ComputeValues(const BarrierProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& y) {
  p_ = problem.p0();
  m_ = problem.m0();
  t_ = problem.t0();
  if (num_internal_ == 0) return;  // (Eigen's product kernels do not accept empty operands)
  p_.noalias() += problem.Ep() * y;
  m_.noalias() += problem.Em() * y;
  t_.noalias() += problem.Et() * y;
}

double BarrierOptimizer::CostFromValues(const BarrierProblem& problem, const Eigen::VectorXd& p,
                                        const Eigen::VectorXd& m, const Eigen::VectorXd& t) const {
  const BarrierFunction V(problem.kappa());
  const double eps = problem.smoothing();
  const double eps2 = eps * eps;
  double cost = 0.0;
  for (int j = 0; j < num_contacts_; ++j) {
    const ContactLimits& limits = problem.contact_limits(j);
    const Eigen::Vector3d p_j = p.segment<3>(3 * j);
    const double norm_p = std::sqrt(p_j.squaredNorm() + eps2);  // smoothed |p|
    if (Active(limits.weight_max, limits.f_max)) cost += limits.weight_max * V(norm_p - limits.f_max);
    if (Active(limits.weight_min, limits.f_min)) cost += limits.weight_min * V(limits.f_min - p_j.z());
    if (limits.weight_friction > 0.0) {
      double s = problem.alpha(j) * norm_p - p_j.z();
      if (limits.beta > 0.0) {
        const double beta_m = limits.beta * m(j);
        s += std::sqrt(beta_m * beta_m + eps2);  // smoothed beta |m|
      }
      cost += limits.weight_friction * V(s);
    }
  }
  for (int h = 0; h < num_tendons_; ++h) {
    const TendonLimits& limits = problem.tendon_limits(h);
    if (Active(limits.weight_max, limits.t_max)) cost += limits.weight_max * V(t(h) - limits.t_max);
    if (Active(limits.weight_min, limits.t_min)) cost += limits.weight_min * V(limits.t_min - t(h));
  }
  return cost;
}

// Cost (eq. 3.30), gradient (eqs. 3.31-3.32) and Hessian (eqs. 3.33-3.34), corrected. For one
// constraint s(y) with weight w:
//   grad = w V'(s) ds,   Hess = w V''(s) ds ds^T + w V'(s) d2s,
// with V' = -s^-3, V'' = 3 s^-4 inside (s < -kappa) and V' = 2 a s + b, V'' = 2 a outside. The
// constraint derivatives, with the smoothed norms n_p = sqrt(|p|^2 + eps^2) and
// n_m = sqrt((beta m)^2 + eps^2):
//   d n_p = Ep^T p / n_p,                     d2 n_p = Ep^T (I - p p^T / n_p^2) Ep / n_p,
//   d n_m = beta^2 m Em^T / n_m,              d2 n_m = beta^2 eps^2 Em^T Em / n_m^3,
//   sigma_1: ds = d n_p, sigma_2: ds = -Ep_z^T, sigma_3: ds = alpha d n_p + d n_m - Ep_z^T.
// (With eps = 0, d2 n_p is the thesis's Ep^T (I - p^ p^T) Ep / |p|.) Every Hessian term is written
// as F F^T with the columns of F stored in factors_: V'' ds ds^T gives the column sqrt(w V'') ds;
// the norm curvature c d2 n_p, c = sum of w V' times the norm's coefficient, gives the three columns
// sqrt(c / n_p) Ep^T (I - k p p^T) with k = 1 / (n_p (n_p + eps)), because
// (I - k p p^T)^2 = I - p p^T / n_p^2.
double BarrierOptimizer::Derivatives(const BarrierProblem& problem) {
  if (num_internal_ == 0) return CostFromValues(problem, p_, m_, t_);  // nothing to differentiate
  const BarrierFunction V(problem.kappa());
  const double eps = problem.smoothing();
  const double eps2 = eps * eps;
  // The transposed copies made by Prepare: the rows of Ep, Em, Et are contiguous columns here.
  const Eigen::MatrixXd& EpT = EpT_;
  const Eigen::MatrixXd& EmT = EmT_;
  const Eigen::MatrixXd& EtT = EtT_;
  double cost = 0.0;
  grad_.setZero();
  int col = 0;
  for (int j = 0; j < num_contacts_; ++j) {
    const ContactLimits& limits = problem.contact_limits(j);
    const Eigen::Vector3d p_j = p_.segment<3>(3 * j);
    const auto ex = EpT.col(3 * j);      // d p_x / dy
    const auto ey = EpT.col(3 * j + 1);  // d p_y / dy
    const auto ez = EpT.col(3 * j + 2);  // d p_n / dy
    const double norm_p = std::sqrt(p_j.squaredNorm() + eps2);
    const bool use_max = Active(limits.weight_max, limits.f_max);
    const bool use_min = Active(limits.weight_min, limits.f_min);
    const bool use_friction = limits.weight_friction > 0.0;
    double curvature = 0.0;  // coefficient of d2 n_p
    if (use_max || use_friction) {
      const Eigen::Vector3d u = p_j / norm_p;
      column_ = u.x() * ex + u.y() * ey + u.z() * ez;  // d n_p = Ep_j^T p / n_p
    }
    if (use_max) {
      const double w = limits.weight_max;
      const BarrierFunction::Value v = V.Evaluate(norm_p - limits.f_max);
      cost += w * v.value;
      grad_.noalias() += (w * v.first) * column_;
      factors_.col(col++) = std::sqrt(w * v.second) * column_;
      curvature += w * v.first;
    }
    if (use_min) {
      const double w = limits.weight_min;
      const BarrierFunction::Value v = V.Evaluate(limits.f_min - p_j.z());
      cost += w * v.value;
      grad_.noalias() -= (w * v.first) * ez;
      factors_.col(col++) = std::sqrt(w * v.second) * ez;
    }
    if (use_friction) {
      const double w = limits.weight_friction;
      const double alpha = problem.alpha(j);
      auto ds = factors_.col(col++);
      double s = alpha * norm_p - p_j.z();
      ds = alpha * column_ - ez;
      double norm_m = 0.0;
      if (limits.beta > 0.0) {
        const double beta_m = limits.beta * m_(j);
        norm_m = std::sqrt(beta_m * beta_m + eps2);
        s += norm_m;
        ds += (limits.beta * beta_m / norm_m) * EmT.col(j);
      }
      const BarrierFunction::Value v = V.Evaluate(s);
      cost += w * v.value;
      grad_.noalias() += (w * v.first) * ds;
      ds *= std::sqrt(w * v.second);
      curvature += w * v.first * alpha;
      if (limits.beta > 0.0) {
        const double coefficient = std::sqrt(w * v.first / (norm_m * norm_m * norm_m)) * limits.beta * eps;
        factors_.col(col++) = coefficient * EmT.col(j);
      }
    }
    if (curvature > 0.0) {
      const double scale = std::sqrt(curvature / norm_p);
      const double k = 1.0 / (norm_p * (norm_p + eps));
      // Columns r = x, y, z: scale (Ep_j^T e_r - k (Ep_j^T p) p_r), with Ep_j^T p = n_p column_.
      const double c = scale * k * norm_p;
      factors_.col(col++) = scale * ex - (c * p_j.x()) * column_;
      factors_.col(col++) = scale * ey - (c * p_j.y()) * column_;
      factors_.col(col++) = scale * ez - (c * p_j.z()) * column_;
    }
  }
  for (int h = 0; h < num_tendons_; ++h) {
    const TendonLimits& limits = problem.tendon_limits(h);
    double first = 0.0;   // sum of w V' ds/dt
    double second = 0.0;  // sum of w V''
    bool any = false;
    if (Active(limits.weight_max, limits.t_max)) {
      const BarrierFunction::Value v = V.Evaluate(t_(h) - limits.t_max);
      cost += limits.weight_max * v.value;
      first += limits.weight_max * v.first;
      second += limits.weight_max * v.second;
      any = true;
    }
    if (Active(limits.weight_min, limits.t_min)) {
      const BarrierFunction::Value v = V.Evaluate(limits.t_min - t_(h));
      cost += limits.weight_min * v.value;
      first -= limits.weight_min * v.first;
      second += limits.weight_min * v.second;
      any = true;
    }
    if (any) {
      grad_.noalias() += first * EtT.col(h);
      factors_.col(col++) = std::sqrt(second) * EtT.col(h);
    }
  }
  hess_.setZero();
  if (col > 0) hess_.selfadjointView<Eigen::Lower>().rankUpdate(factors_.leftCols(col));
  return cost;
}

BarrierMargin BarrierOptimizer::MarginFromValues(const BarrierProblem& problem) const {
  BarrierMargin margin;
  margin.value = kInf;
  auto consider = [&margin](double s, BarrierConstraintKind kind, int index) {
    if (-s < margin.value) {
      margin.value = -s;
      margin.worst.kind = kind;
      margin.worst.index = index;
    }
  };
  for (int j = 0; j < num_contacts_; ++j) {
    const ContactLimits& limits = problem.contact_limits(j);
    const Eigen::Vector3d p_j = p_.segment<3>(3 * j);
    const double norm_p = p_j.norm();
    if (Active(limits.weight_max, limits.f_max))
      consider(norm_p - limits.f_max, BarrierConstraintKind::kContactMaxForce, j);
    if (Active(limits.weight_min, limits.f_min))
      consider(limits.f_min - p_j.z(), BarrierConstraintKind::kContactMinNormal, j);
    if (limits.weight_friction > 0.0)
      consider(problem.alpha(j) * norm_p + limits.beta * std::abs(m_(j)) - p_j.z(),
               BarrierConstraintKind::kContactFriction, j);
  }
  for (int h = 0; h < num_tendons_; ++h) {
    const TendonLimits& limits = problem.tendon_limits(h);
    if (Active(limits.weight_max, limits.t_max))
      consider(t_(h) - limits.t_max, BarrierConstraintKind::kTendonMax, h);
    if (Active(limits.weight_min, limits.t_min))
      consider(limits.t_min - t_(h), BarrierConstraintKind::kTendonMin, h);
  }
  return margin;
}

bool BarrierOptimizer::NewtonDirection() {
  if (num_internal_ == 0) return true;
  return SolveNewtonSystem(hess_, grad_, llt_, step_);
}

bool BarrierOptimizer::SolveNewtonSystem(Eigen::MatrixXd& hess, const Eigen::VectorXd& grad,
                                         Eigen::LLT<Eigen::MatrixXd>& llt, Eigen::VectorXd& step) {
  double max_diag = hess.diagonal().maxCoeff();
  if (!(max_diag > 0.0)) max_diag = 1.0;  // no curvature at all: a pure gradient step
  double shift = 0.0;
  for (int attempt = 0; attempt <= kMaxShifts; ++attempt) {
    if (attempt > 0) {
      const double next = attempt == 1 ? kFirstShift * max_diag : shift * 100.0;
      hess.diagonal().array() += next - shift;
      shift = next;
    }
    llt.compute(hess);
    if (llt.info() != Eigen::Success) continue;
    const double min_pivot = llt.matrixLLT().diagonal().minCoeff();
    if (!(min_pivot * min_pivot >= kPivotRatio * max_diag)) continue;
    step = -grad;
    llt.solveInPlace(step);
    return step.allFinite();
  }
  return false;
}

const BarrierResult& BarrierOptimizer::Solve(const BarrierProblem& problem,
                                             const Eigen::Ref<const Eigen::VectorXd>& y_start) {
  EnsureSize(problem);
  if (y_start.size() != num_internal_) {
    std::ostringstream message;
    message << "BarrierOptimizer::Solve: y_start has size " << y_start.size() << ", expected "
            << num_internal_;
    throw std::invalid_argument(message.str());
  }
  BarrierResult& r = result_;
  r.iterations = 0;
  r.converged = false;
  r.newton_decrement = 0.0;
  r.invalid_field = nullptr;
  r.invalid_index = -1;
  r.margin_phase = false;
  r.margin_phase_iterations = 0;
  r.max_min_margin = std::numeric_limits<double>::quiet_NaN();

  // Non-finite data or start: report, never propagate.
  const char* field = nullptr;
  int index = -1;
  bool finite = problem.DataFinite(&field, &index);
  if (finite) {
    for (int k = 0; k < num_internal_; ++k) {
      if (!std::isfinite(y_start(k))) {
        finite = false;
        field = "start y_start";
        index = k;
        break;
      }
    }
  }
  if (!finite) {
    const bool start_finite = y_start.allFinite();
    if (start_finite) {
      r.y = y_start;
    } else {
      r.y.setZero();
    }
    r.status = BarrierStatus::kInvalidInput;
    r.cost = kInf;
    r.smallest_margin = -kInf;
    r.worst = BarrierConstraintId{};
    r.invalid_field = field;
    r.invalid_index = index;
    return r;
  }

  y_ = y_start;  // copy first: y_start may alias result_.y
  Prepare(problem);
  BarrierStatus status = BarrierStatus::kMaxIterations;
  bool converged = false;
  while (r.iterations < options_.max_iterations) {
    ComputeValues(problem, y_);
    const double cost = Derivatives(problem);
    if (!std::isfinite(cost) || !grad_.allFinite() || !NewtonDirection()) {
      status = BarrierStatus::kNumericalFailure;
      break;
    }
    ++r.iterations;
    // Newton decrement lambda^2 = g^T H^-1 g = -g^T step >= 0.
    const double lambda2 = std::max(0.0, -grad_.dot(step_));
    r.newton_decrement = 0.5 * lambda2;
    if (r.newton_decrement <= options_.decrement_tolerance * cost) {
      y_ += step_;  // the last Newton step squares the remaining error
      converged = true;
      break;
    }
    // Armijo backtracking along step_ (eq. 3.36 with a step length). The values are affine in y:
    // p(y + tau step) = p + tau dp, so each trial costs O(nc + nr).
    dp_.noalias() = problem.Ep() * step_;
    dm_.noalias() = problem.Em() * step_;
    dt_.noalias() = problem.Et() * step_;
    double tau = 1.0;
    bool accepted = false;
    for (int b = 0; b <= options_.max_backtracks; ++b) {
      p_trial_ = p_ + tau * dp_;
      m_trial_ = m_ + tau * dm_;
      t_trial_ = t_ + tau * dt_;
      const double trial = CostFromValues(problem, p_trial_, m_trial_, t_trial_);
      if (trial <= cost - options_.armijo * tau * lambda2) {  // false for NaN
        accepted = true;
        break;
      }
      tau *= options_.backtrack;
    }
    if (!accepted) {
      status = BarrierStatus::kLineSearchFailed;
      break;
    }
    y_ += tau * step_;
  }

  ComputeValues(problem, y_);
  r.cost = CostFromValues(problem, p_, m_, t_);
  if (!std::isfinite(r.cost)) {
    status = BarrierStatus::kNumericalFailure;
    converged = false;
  }
  BarrierMargin margin = MarginFromValues(problem);
  if (converged) status = margin.value >= 0.0 ? BarrierStatus::kConverged : BarrierStatus::kConvergedInfeasible;
  if (margin.value < 0.0 && options_.margin_phase && num_internal_ > 0 && status != BarrierStatus::kNumericalFailure) {
    // The force guarantee: is there a y satisfying every bound? (see the class comment)
    r.margin_phase = true;
    const BarrierStatus phase = MaximiseMargin(problem, margin.value);
    ComputeValues(problem, z_.head(num_internal_));
    const BarrierMargin phase_margin = MarginFromValues(problem);
    if (phase == BarrierStatus::kConverged) r.max_min_margin = phase_margin.value;
    if (phase_margin.value >= 0.0) {  // every bound held: these forces
      y_ = z_.head(num_internal_);
      r.cost = CostFromValues(problem, p_, m_, t_);
      margin = phase_margin;
      converged = true;
      status = BarrierStatus::kConverged;
    } else if (phase != BarrierStatus::kConverged) {  // no verdict: the barrier's y, the phase's status
      converged = false;
      status = phase;
    }
  }
  r.smallest_margin = margin.value;
  r.worst = margin.worst;
  r.converged = converged;
  r.status = status;
  r.y = y_;
  return r;
}

void BarrierOptimizer::Evaluate(const BarrierProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& y,
                                double* cost, Eigen::VectorXd* grad, Eigen::MatrixXd* hess) {
  EnsureSize(problem);
  if (y.size() != num_internal_) throw std::invalid_argument("BarrierOptimizer::Evaluate: wrong size of y");
  ComputeValues(problem, y);
  Prepare(problem);
  double value;
  if (grad == nullptr && hess == nullptr) {
    value = CostFromValues(problem, p_, m_, t_);
  } else {
    value = Derivatives(problem);
    if (grad != nullptr) *grad = grad_;
    if (hess != nullptr) *hess = hess_.selfadjointView<Eigen::Lower>();
  }
  if (cost != nullptr) *cost = value;
}

BarrierMargin BarrierOptimizer::Margin(const BarrierProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& y) {
  EnsureSize(problem);
  if (y.size() != num_internal_) throw std::invalid_argument("BarrierOptimizer::Margin: wrong size of y");
  ComputeValues(problem, y);
  return MarginFromValues(problem);
}

}  // namespace biomorph
