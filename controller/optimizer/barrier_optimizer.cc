#include "controller/optimizer/barrier_optimizer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "controller/optimizer/barrier_function.h"
#include "plugin/geometry/double2.h"

namespace biomorph {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Regularisation of the Newton system: a Cholesky pivot below kPivotRatio * max(diag H) counts as
// singular to working precision; the first shift is kFirstShift * max(diag H), then x100 each try.
constexpr double kPivotRatio = 1e-14;
constexpr double kFirstShift = 1e-12;
constexpr int kMaxShifts = 12;

// The lower triangle's block [begin, end) x [begin, end) of the column-major H (leading dimension
// ld) plus sum_r s_r v_r c_r^T over four terms (v_r, c_r indexed like H's rows, read only within
// [begin, end)): column b gains sum_r (s_r c_r(b)) v_r(b:end). Eigen's rank update runs its packed
// matrix kernels, whose set-up outweighs the arithmetic at these sizes; this is one pass over the
// block's triangle per four terms, two columns b, b + 1 (b - begin even) at a time over the rows
// b..end - 1 (four rows per register with AVX, then pairs, then an odd last row), so the two
// columns share their loads of v_r. Column b + 1 thereby also gets its entry in row b, above the
// diagonal, which nothing reads. Every entry takes h += ((k0 x0 + k1 x1) + k2 x2) + k3 x3 whatever
// the width.
template <typename V>
inline int AddLowerProductRows(int a, int end, const double* v0, const double* v1, const double* v2,
                               const double* v3, const double (&k)[4], const double (&l)[4], double* h0,
                               double* h1) {
  using L = VectorLanes<V>;
  const V k0 = L::Splat(k[0]), k1 = L::Splat(k[1]), k2 = L::Splat(k[2]), k3 = L::Splat(k[3]);
  const V l0 = L::Splat(l[0]), l1 = L::Splat(l[1]), l2 = L::Splat(l[2]), l3 = L::Splat(l[3]);
  for (; a + L::kCount <= end; a += L::kCount) {
    const V x0 = L::Load(v0 + a), x1 = L::Load(v1 + a), x2 = L::Load(v2 + a), x3 = L::Load(v3 + a);
    L::Store(h0 + a, L::Load(h0 + a) + (k0 * x0 + k1 * x1 + k2 * x2 + k3 * x3));
    L::Store(h1 + a, L::Load(h1 + a) + (l0 * x0 + l1 * x1 + l2 * x2 + l3 * x3));
  }
  return a;
}

void AddLowerProducts(int begin, int end, int ld, const double* v0, const double* v1, const double* v2,
                      const double* v3, const double* c0, const double* c1, const double* c2,
                      const double* c3, double s0, double s1, double s2, double s3, double* hess) {
  int b = begin;
  for (; b + 2 <= end; b += 2) {
    const double k[4] = {s0 * c0[b], s1 * c1[b], s2 * c2[b], s3 * c3[b]};
    const double l[4] = {s0 * c0[b + 1], s1 * c1[b + 1], s2 * c2[b + 1], s3 * c3[b + 1]};
    double* h0 = hess + static_cast<Eigen::Index>(b) * ld;
    double* h1 = h0 + ld;
    int a = b;
    if (kVectorLanes == 4) a = AddLowerProductRows<Double4>(a, end, v0, v1, v2, v3, k, l, h0, h1);
    a = AddLowerProductRows<Double2>(a, end, v0, v1, v2, v3, k, l, h0, h1);
    if (a < end) {  // an odd width's last row
      h0[a] += k[0] * v0[a] + k[1] * v1[a] + k[2] * v2[a] + k[3] * v3[a];
      h1[a] += l[0] * v0[a] + l[1] * v1[a] + l[2] * v2[a] + l[3] * v3[a];
    }
  }
  if (b < end) {  // an odd width's last column: its diagonal entry
    const double k0 = s0 * c0[b], k1 = s1 * c1[b], k2 = s2 * c2[b], k3 = s3 * c3[b];
    hess[static_cast<Eigen::Index>(b) * ld + b] += k0 * v0[b] + k1 * v1[b] + k2 * v2[b] + k3 * v3[b];
  }
}

// The lower triangle's block [begin, end)^2 of H (leading dimension ld) plus s v v^T (one term).
void AddLowerProduct(int begin, int end, int ld, const double* __restrict v, double s,
                     double* __restrict hess) {
  for (int b = begin; b < end; ++b) {
    const double k = s * v[b];
    double* __restrict column = hess + static_cast<Eigen::Index>(b) * ld;
    for (int a = b; a < end; ++a) column[a] += k * v[a];
  }
}

// The smallest range holding both.
ColumnRange Union(const ColumnRange& a, const ColumnRange& b) {
  if (a.size() == 0) return b;
  if (b.size() == 0) return a;
  return ColumnRange{std::min(a.begin, b.begin), std::max(a.end, b.end)};
}

// The tendons' Hessian terms: the lower triangle of the e x e H plus sum_h s_h et_h et_h^T, et_h the
// columns of the e x nr column-major EtT (zero outside each tendon's range, see Prepare). Four
// tendons per pass over the union of their ranges, unless that union is so much wider than the
// ranges that one pass per tendon over its own range does less work (a four-term pass costs about
// kFusedCost single-term passes over the same triangle).
void AddTendonCurvatures(const BarrierProblem& problem, const double* EtT, const double* s, double* hess) {
  constexpr double kFusedCost = 2.0;
  const int e = problem.num_internal();
  const int nr = problem.num_tendons();
  auto single = [&](int h) {
    const ColumnRange& r = problem.tendon_columns(h);
    AddLowerProduct(r.begin, r.end, e, EtT + static_cast<Eigen::Index>(h) * e, s[h], hess);
  };
  int h = 0;
  for (; h + 4 <= nr; h += 4) {
    ColumnRange all;
    double separate = 0.0;  // sum of the squared widths
    for (int k = h; k < h + 4; ++k) {
      const ColumnRange& r = problem.tendon_columns(k);
      all = Union(all, r);
      separate += static_cast<double>(r.size()) * r.size();
    }
    if (kFusedCost * all.size() * all.size() > separate) {
      for (int k = h; k < h + 4; ++k) single(k);
      continue;
    }
    const double* t0 = EtT + static_cast<Eigen::Index>(h) * e;
    const double* t1 = t0 + e;
    const double* t2 = t1 + e;
    const double* t3 = t2 + e;
    AddLowerProducts(all.begin, all.end, e, t0, t1, t2, t3, t0, t1, t2, t3, s[h], s[h + 1], s[h + 2],
                     s[h + 3], hess);
  }
  for (; h < nr; ++h) single(h);
}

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
  EpT_.setZero(e, 3 * num_contacts);
  EmT_.setZero(e, num_contacts);
  EtT_.setZero(e, num_tendons);
  contact_product_.setZero(e, 4);
  tendon_curvature_.setZero(num_tendons);
  hess_.setZero(e, e);
  hess_factor_ = BlockArrowCholesky(e);  // one dense block
  z_.setZero(e + 1);
  phase_step_.setZero(e + 1);
  phase_trial_.setZero(e + 1);
  phase_grad_.setZero(e + 1);
  phase_column_.setZero(e + 1);
  phase_center_.setZero(e);
  ball_offset_.setZero(e);
  ball_metric_offset_.setZero(e);
  barrier_metric_.Resize(e);
  phase_metric_.Resize(e + 1);
  metric_active_ = false;
  phase_cone_.setZero(e + 1, 4);
  // Per contact at most 13 factor columns (the sigma_1 cone, sigma_2, two friction cones), one per
  // tendon bound, the cap on t and the ball.
  phase_factors_.setZero(e + 1, 13 * num_contacts + 2 * num_tendons + 2);
  phase_groups_.assign(4 * num_contacts + 2 * num_tendons + 2, PhaseGroup{});  // at most one per term
  phase_group_count_ = 0;
  phase_hess_.setZero(e + 1, e + 1);
  phase_hess_factor_ = BlockArrowCholesky(e + 1);
  result_ = BarrierResult{};
  result_.y.setZero(e);
}

void BarrierOptimizer::MetricSystem::Resize(int n) {
  metric = BlockArrowCholesky(n);
  hess.setZero(n, n);
  grad.setZero(n);
  step.setZero(n);
  factor = BlockArrowCholesky(n);
}

bool BarrierOptimizer::FactorMetric(const BarrierProblem& problem) {
  return barrier_metric_.metric.Compute(problem.internal_metric());
}

bool BarrierOptimizer::FactorPhaseMetric(const BarrierProblem& problem) {
  const int e = num_internal_;
  Eigen::MatrixXd& block = phase_metric_.hess;  // blockdiag(Gamma, 1), in the phase's workspace
  block.topLeftCorner(e, e) = problem.internal_metric();
  block.row(e).setZero();
  block.col(e).setZero();
  block(e, e) = 1.0;
  return phase_metric_.metric.Compute(block);
}

double BarrierOptimizer::MetricSquaredNorm(const BarrierProblem& problem, const Eigen::VectorXd& y) {
  ball_metric_offset_.noalias() = problem.internal_metric() * y;
  return y.dot(ball_metric_offset_);
}

void BarrierOptimizer::EnsureSize(const BarrierProblem& problem) {
  if (problem.num_contacts() != num_contacts_ || problem.num_tendons() != num_tendons_ ||
      problem.num_internal() != num_internal_) {
    Resize(problem.num_contacts(), problem.num_tendons(), problem.num_internal());
  }
}

void BarrierOptimizer::Prepare(const BarrierProblem& problem) {
  if (problem.all_columns_full()) {
    EpT_ = problem.Ep().transpose();
    EmT_ = problem.Em().transpose();
    EtT_ = problem.Et().transpose();
    return;
  }
  for (int j = 0; j < num_contacts_; ++j) {
    const ColumnRange& r = problem.contact_columns(j);
    for (int k = 0; k < 3; ++k) CopyRowInRange(problem.Ep(), 3 * j + k, r, EpT_);
    CopyRowInRange(problem.Em(), j, r, EmT_);
  }
  for (int h = 0; h < num_tendons_; ++h) CopyRowInRange(problem.Et(), h, problem.tendon_columns(h), EtT_);
}

void BarrierOptimizer::CopyRowInRange(const Eigen::MatrixXd& source, int row, const ColumnRange& range,
                                      Eigen::MatrixXd& transpose) {
  auto column = transpose.col(row);
  column.head(range.begin).setZero();
  column.segment(range.begin, range.size()) = source.row(row).segment(range.begin, range.size()).transpose();
  column.tail(num_internal_ - range.end).setZero();
}

void BarrierOptimizer::ComputeValues(const BarrierProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& y) {
  p_ = problem.p0();
  m_ = problem.m0();
  t_ = problem.t0();
  if (num_internal_ == 0) return;  // (Eigen's product kernels do not accept empty operands)
  if (!problem.all_columns_full()) {
    AddBandedProducts(problem, y, p_, m_, t_);
    return;
  }
  p_.noalias() += problem.Ep() * y;
  m_.noalias() += problem.Em() * y;
  t_.noalias() += problem.Et() * y;
}

void BarrierOptimizer::ComputeRates(const BarrierProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& step) {
  if (!problem.all_columns_full()) {
    dp_.setZero();
    dm_.setZero();
    dt_.setZero();
    AddBandedProducts(problem, step, dp_, dm_, dt_);
    return;
  }
  dp_.noalias() = problem.Ep() * step;
  dm_.noalias() = problem.Em() * step;
  dt_.noalias() = problem.Et() * step;
}

void BarrierOptimizer::AddBandedProducts(const BarrierProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& x,
                                         Eigen::VectorXd& p, Eigen::VectorXd& m, Eigen::VectorXd& t) const {
  for (int j = 0; j < num_contacts_; ++j) {
    const ColumnRange& r = problem.contact_columns(j);
    const auto x_r = x.segment(r.begin, r.size());
    for (int k = 0; k < 3; ++k) p(3 * j + k) += EpT_.col(3 * j + k).segment(r.begin, r.size()).dot(x_r);
    m(j) += EmT_.col(j).segment(r.begin, r.size()).dot(x_r);
  }
  for (int h = 0; h < num_tendons_; ++h) {
    const ColumnRange& r = problem.tendon_columns(h);
    t(h) += EtT_.col(h).segment(r.begin, r.size()).dot(x.segment(r.begin, r.size()));
  }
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
// with V' = -s^-3, V'' = 3 s^-4 inside (s < -kappa) and V' = 2 a s + b, V'' = 2 a outside. A
// contact's constraints depend on y only through its own q = (p, m) = q0 + Q_j^T y (Q_j = [Ep_j^T
// Em_j^T], e x 4), so its terms are formed in q (ContactTerms: a 4-vector g and a 4 x 4 hq) and
// mapped once: grad += Q_j g, Hess += Q_j hq Q_j^T (AddContactDerivatives). A tendon's bounds
// depend on t_h alone: grad += (sum w V' dt) Et_h^T, Hess += (sum w V'') Et_h^T Et_h. Each term
// touches only its contact's or tendon's column range of y (its block of the Hessian).
double BarrierOptimizer::Derivatives(const BarrierProblem& problem) {
  if (num_internal_ == 0) return CostFromValues(problem, p_, m_, t_);  // nothing to differentiate
  const BarrierFunction V(problem.kappa());
  double cost = 0.0;
  grad_.setZero();
  hess_.setZero();
  for (int j = 0; j < num_contacts_; ++j) {
    Eigen::Vector4d g;
    Eigen::Matrix4d hq;
    if (ContactTerms(problem, j, &cost, &g, &hq)) AddContactDerivatives(j, problem.contact_columns(j), g, hq);
  }
  for (int h = 0; h < num_tendons_; ++h) {
    const TendonLimits& limits = problem.tendon_limits(h);
    double first = 0.0;   // sum of w V' ds/dt
    double second = 0.0;  // sum of w V''
    if (Active(limits.weight_max, limits.t_max)) {
      const BarrierFunction::Value v = V.Evaluate(t_(h) - limits.t_max);
      cost += limits.weight_max * v.value;
      first += limits.weight_max * v.first;
      second += limits.weight_max * v.second;
    }
    if (Active(limits.weight_min, limits.t_min)) {
      const BarrierFunction::Value v = V.Evaluate(limits.t_min - t_(h));
      cost += limits.weight_min * v.value;
      first -= limits.weight_min * v.first;
      second += limits.weight_min * v.second;
    }
    const ColumnRange& r = problem.tendon_columns(h);
    if (first != 0.0) grad_.segment(r.begin, r.size()).noalias() += first * EtT_.col(h).segment(r.begin, r.size());
    tendon_curvature_(h) = second;
  }
  AddTendonCurvatures(problem, EtT_.data(), tendon_curvature_.data(), hess_.data());
  return cost;
}

// The derivatives in q of the contact's three constraints, with the smoothed norms
// n_p = sqrt(|p|^2 + eps^2), u = p / n_p, and n_m = sqrt((beta m)^2 + eps^2):
//   sigma_1: ds = (u, 0),                          d2s = (I - u u^T) / n_p in the p block;
//   sigma_2: ds = (0, 0, -1, 0),                   d2s = 0;
//   sigma_3: ds = (alpha u - e_z, beta^2 m / n_m), d2s = alpha (I - u u^T) / n_p in the p block
//            plus beta^2 eps^2 / n_m^3 in the m entry.
// (With eps = 0, Ep^T (I - u u^T) Ep / n_p is the thesis's Ep^T (I - p^ p^T) Ep / |p|.) The norm
// curvature's coefficient, sum of w V' times the norm's coefficient, is gathered in `curvature`.
bool BarrierOptimizer::ContactTerms(const BarrierProblem& problem, int j, double* cost, Eigen::Vector4d* g,
                                    Eigen::Matrix4d* hq) const {
  const ContactLimits& limits = problem.contact_limits(j);
  const bool use_max = Active(limits.weight_max, limits.f_max);
  const bool use_min = Active(limits.weight_min, limits.f_min);
  const bool use_friction = limits.weight_friction > 0.0;
  if (!use_max && !use_min && !use_friction) return false;
  const BarrierFunction V(problem.kappa());
  const double eps = problem.smoothing();
  const double eps2 = eps * eps;
  const Eigen::Vector3d p_j = p_.segment<3>(3 * j);
  const double norm_p = std::sqrt(p_j.squaredNorm() + eps2);
  const Eigen::Vector3d u = p_j / norm_p;
  g->setZero();
  hq->setZero();
  double curvature = 0.0;  // coefficient of d2 n_p
  if (use_max) {
    const double w = limits.weight_max;
    const BarrierFunction::Value v = V.Evaluate(norm_p - limits.f_max);
    *cost += w * v.value;
    g->head<3>() += (w * v.first) * u;
    hq->topLeftCorner<3, 3>() += (w * v.second) * u * u.transpose();
    curvature += w * v.first;
  }
  if (use_min) {
    const double w = limits.weight_min;
    const BarrierFunction::Value v = V.Evaluate(limits.f_min - p_j.z());
    *cost += w * v.value;
    (*g)(2) -= w * v.first;
    (*hq)(2, 2) += w * v.second;
  }
  if (use_friction) {
    const double w = limits.weight_friction;
    const double alpha = problem.alpha(j);
    Eigen::Vector4d ds(alpha * u(0), alpha * u(1), alpha * u(2) - 1.0, 0.0);
    double s = alpha * norm_p - p_j.z();
    double norm_m = 0.0;
    if (limits.beta > 0.0) {
      const double beta_m = limits.beta * m_(j);
      norm_m = std::sqrt(beta_m * beta_m + eps2);
      s += norm_m;
      ds(3) = limits.beta * beta_m / norm_m;
    }
    const BarrierFunction::Value v = V.Evaluate(s);
    *cost += w * v.value;
    *g += (w * v.first) * ds;
    *hq += (w * v.second) * ds * ds.transpose();
    curvature += w * v.first * alpha;
    if (limits.beta > 0.0) (*hq)(3, 3) += w * v.first * limits.beta * limits.beta * eps2 / (norm_m * norm_m * norm_m);
  }
  if (curvature > 0.0) {
    const double scale = curvature / norm_p;
    hq->topLeftCorner<3, 3>() += scale * (Eigen::Matrix3d::Identity() - u * u.transpose());
  }
  return true;
}

void BarrierOptimizer::AddContactDerivatives(int j, const ColumnRange& range, const Eigen::Vector4d& g,
                                             const Eigen::Matrix4d& hq) {
  const int e = num_internal_;
  const int end = range.end;
  const double* ex = EpT_.col(3 * j).data();  // d p_x / dy
  const double* ey = EpT_.col(3 * j + 1).data();
  const double* ez = EpT_.col(3 * j + 2).data();
  const double* em = EmT_.col(j).data();      // d m / dy
  double* grad = grad_.data();
  // One pass over the rows of Q_j in the range, four or two at a time: grad += Q_j g and
  // contact_product_ = Q_j hq (hq symmetric).
  double* w0 = contact_product_.col(0).data();
  double* w1 = contact_product_.col(1).data();
  double* w2 = contact_product_.col(2).data();
  double* w3 = contact_product_.col(3).data();
  const double g0 = g(0), g1 = g(1), g2 = g(2), g3 = g(3);
  const double h00 = hq(0, 0), h10 = hq(1, 0), h20 = hq(2, 0), h30 = hq(3, 0);
  const double h11 = hq(1, 1), h21 = hq(2, 1), h31 = hq(3, 1);
  const double h22 = hq(2, 2), h32 = hq(3, 2), h33 = hq(3, 3);
  // Rows a..end - 1 in chunks of the array type A's size (four with AVX, then two); each entry the
  // same sums in the same order whatever the chunk.
  auto rows = [&](auto chunk, int a) {
    using A = decltype(chunk);
    using Map = Eigen::Map<A>;
    using ConstMap = Eigen::Map<const A>;
    for (; a + A::SizeAtCompileTime <= end; a += A::SizeAtCompileTime) {
      const A x = ConstMap(ex + a), y = ConstMap(ey + a), z = ConstMap(ez + a), m = ConstMap(em + a);
      Map(grad + a) += g0 * x + g1 * y + g2 * z + g3 * m;
      Map(w0 + a) = h00 * x + h10 * y + h20 * z + h30 * m;
      Map(w1 + a) = h10 * x + h11 * y + h21 * z + h31 * m;
      Map(w2 + a) = h20 * x + h21 * y + h22 * z + h32 * m;
      Map(w3 + a) = h30 * x + h31 * y + h32 * z + h33 * m;
    }
    return a;
  };
  int a = range.begin;
  if (kVectorLanes == 4) a = rows(Eigen::Array4d(), a);
  a = rows(Eigen::Array2d(), a);
  for (; a < end; ++a) {  // an odd width's last row
    const double x = ex[a], y = ey[a], z = ez[a], m = em[a];
    grad[a] += g0 * x + g1 * y + g2 * z + g3 * m;
    w0[a] = h00 * x + h10 * y + h20 * z + h30 * m;
    w1[a] = h10 * x + h11 * y + h21 * z + h31 * m;
    w2[a] = h20 * x + h21 * y + h22 * z + h32 * m;
    w3[a] = h30 * x + h31 * y + h32 * z + h33 * m;
  }
  // Hess += (Q_j hq) Q_j^T, lower triangle of the range's block (symmetric since hq is).
  AddLowerProducts(range.begin, end, e, w0, w1, w2, w3, ex, ey, ez, em, 1.0, 1.0, 1.0, 1.0, hess_.data());
}

// The max-min margin phase's Hessian (max_margin_phase.cc). A group's factor columns are zero
// outside its rows and the margin row e, so with ranges they add only to the lower triangle of
// the rows' block, to row e within the rows, and to the entry (e, e).
void BarrierOptimizer::PhaseHessian(const BarrierProblem& problem, int columns) {
  const int e = num_internal_;
  phase_hess_.setZero();
  if (problem.all_columns_full()) {
    phase_hess_.selfadjointView<Eigen::Lower>().rankUpdate(phase_factors_.leftCols(columns));
  } else {
    for (int k = 0; k < phase_group_count_; ++k) AddPhaseGroup(phase_groups_[k]);
  }
  if (metric_active_) {  // the ball's 2 Gamma / Q
    phase_hess_.topLeftCorner(e, e).triangularView<Eigen::Lower>() += phase_ball_curvature_ * problem.internal_metric();
  } else {
    phase_hess_.diagonal().head(e).array() += phase_ball_curvature_;
  }
}

void BarrierOptimizer::AddPhaseGroup(const PhaseGroup& group) {
  const int e = num_internal_;
  const Eigen::Index ld = e + 1;
  const ColumnRange& r = group.rows;
  double* hess = phase_hess_.data();
  auto factor = [&](int c) { return phase_factors_.col(group.column + c).data(); };
  // The rows' block, four columns per pass (the last pass padded with zero-weight terms).
  for (int c = 0; c < group.count; c += 4) {
    const int n = std::min(4, group.count - c);
    const double* f[4];
    double s[4];
    for (int k = 0; k < 4; ++k) {
      f[k] = factor(c + std::min(k, n - 1));
      s[k] = k < n ? 1.0 : 0.0;
    }
    AddLowerProducts(r.begin, r.end, e + 1, f[0], f[1], f[2], f[3], f[0], f[1], f[2], f[3], s[0], s[1], s[2],
                     s[3], hess);
  }
  // The margin row within the rows, and its diagonal entry.
  for (int a = r.begin; a < r.end; ++a) {
    double sum = 0.0;
    for (int c = 0; c < group.count; ++c) sum += factor(c)[e] * factor(c)[a];
    hess[a * ld + e] += sum;
  }
  double diagonal = 0.0;
  for (int c = 0; c < group.count; ++c) diagonal += factor(c)[e] * factor(c)[e];
  hess[e * ld + e] += diagonal;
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
  if (metric_active_) return SolveNewtonSystem(hess_, grad_, hess_factor_, step_, barrier_metric_);
  return SolveNewtonSystem(hess_, grad_, hess_factor_, step_);
}

bool BarrierOptimizer::SolveNewtonSystem(Eigen::MatrixXd& hess, const Eigen::VectorXd& grad,
                                         BlockArrowCholesky& factor, Eigen::VectorXd& step) {
  double max_diag = hess.diagonal().maxCoeff();
  if (!(max_diag > 0.0)) max_diag = 1.0;  // no curvature at all: a pure gradient step
  double shift = 0.0;
  for (int attempt = 0; attempt <= kMaxShifts; ++attempt) {
    if (attempt > 0) {
      const double next = attempt == 1 ? kFirstShift * max_diag : shift * 100.0;
      hess.diagonal().array() += next - shift;
      shift = next;
    }
    if (!factor.Compute(hess)) continue;
    const double min_pivot = factor.min_pivot();
    if (!(min_pivot * min_pivot >= kPivotRatio * max_diag)) continue;
    step = -grad;
    factor.SolveInPlace(step);
    return step.allFinite();
  }
  return false;
}

bool BarrierOptimizer::SolveNewtonSystem(Eigen::MatrixXd& hess, const Eigen::VectorXd& grad,
                                         BlockArrowCholesky& factor, Eigen::VectorXd& step, MetricSystem& metric) {
  // H as it stands: without a shift the Newton step is the same whatever the basis.
  const double max_diag = hess.diagonal().maxCoeff();
  if (max_diag > 0.0 && factor.Compute(hess) && factor.min_pivot() * factor.min_pivot() >= kPivotRatio * max_diag) {
    step = -grad;
    factor.SolveInPlace(step);
    if (step.allFinite()) return true;
  }
  // In w = L^T x: L^-1 H L^-T (w, -) = -L^-1 grad, so the shift is a multiple of M.
  metric.hess = hess.selfadjointView<Eigen::Lower>();
  metric.metric.ForwardInPlace(metric.hess);
  metric.metric.RightTransposeSolveInPlace(metric.hess);
  metric.grad = grad;
  metric.metric.ForwardInPlace(metric.grad);
  if (!SolveNewtonSystem(metric.hess, metric.grad, metric.factor, metric.step)) return false;
  step = metric.step;
  metric.metric.BackwardInPlace(step);
  return step.allFinite();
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
  metric_active_ = finite && problem.has_internal_metric() && num_internal_ > 0;
  if (metric_active_ && !FactorMetric(problem)) {
    finite = false;
    field = "internal metric gram (not positive definite)";
    index = -1;
    metric_active_ = false;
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
    ComputeRates(problem, step_);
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
  Prepare(problem);
  ComputeValues(problem, y);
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
  if (!problem.all_columns_full()) Prepare(problem);  // the banded products read the transposes
  ComputeValues(problem, y);
  return MarginFromValues(problem);
}

}  // namespace biomorph
