// The data of the internal-force barrier problem (thesis eqs. 3.19-3.30): contact forces, moments
// about the normal and tendon tensions affine in the internal-force coefficients y, their bounds,
// the constraint weights and the barrier margin kappa.
#pragma once

#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace biomorph {

// Bounds and weights of one contact's three constraints (eq. 3.25, Table 3.1):
//   sigma_1 = |p| - f_max                       <= 0  (force module, eq. 3.20)
//   sigma_2 = f_min - p_n                       <= 0  (normal force, eq. 3.21)
//   sigma_3 = alpha |p| + beta |m| - p_n        <= 0  (friction cone plus torsion, eq. 3.22)
// with alpha = (1 + mu^2)^(-1/2): sigma_3 <= 0 with beta = 0 is |p_t| <= mu p_n.
// f_max = +inf removes sigma_1 and f_min = -inf removes sigma_2; a zero weight removes any of the
// three. mu = +inf gives alpha = 0 (sigma_3 then only asks p_n >= beta |m|).
struct ContactLimits {
  double f_min = 0.0;                                      // N, finite or -inf
  double f_max = std::numeric_limits<double>::infinity();  // N, > 0 or +inf
  double mu = 1.0;                                         // friction coefficient, >= 0
  double beta = 0.0;                                       // torsional coefficient, 1/m, >= 0
  double weight_max = 1.0;                                 // weight of sigma_1, >= 0
  double weight_min = 1.0;                                 // weight of sigma_2, >= 0
  double weight_friction = 1.0;                            // weight of sigma_3, >= 0
};

// Bounds and weights of one tendon's two constraints (eq. 3.26, Table 3.2):
//   nu_1 = t - t_max <= 0,  nu_2 = t_min - t <= 0.
// t_max = +inf removes nu_1, t_min = -inf removes nu_2; a zero weight removes either.
struct TendonLimits {
  double t_min = 0.0;                                      // N, finite or -inf
  double t_max = std::numeric_limits<double>::infinity();  // N, finite or +inf
  double weight_max = 1.0;                                 // weight of nu_1, >= 0
  double weight_min = 1.0;                                 // weight of nu_2, >= 0
};

// A contiguous range [begin, end) of the internal-force coefficients y (column indices of Ep, Em,
// Et).
struct ColumnRange {
  int begin = 0;
  int end = 0;
  int size() const { return end - begin; }
};

// The problem, sized once (constructor or Resize) and refilled every control step by the setters,
// which copy into the preallocated storage and never allocate. Layout (nc contacts, nr tendons,
// e internal-force coefficients):
//   p(y) = p0 + Ep y   stacked contact forces, 3 nc: contact j owns rows 3j..3j+2, components
//                      (x, y, z) in its contact frame, z the normal, compression positive;
//   m(y) = m0 + Em y   moments about the normals, nc;
//   t(y) = t0 + Et y   tendon tensions, nr (pulling positive).
// In the thesis's notation these rows are the contact-force, spin-moment and tension rows of
// fbar = fbar_p + E y (eq. 2.48): p0, m0, t0 from the particular solution, Ep, Em, Et from E.
//
// Banded bases: contact j's rows of Ep and Em and tendon h's row of Et may be declared zero outside
// a column range (SetContactColumns, SetTendonColumns; full [0, e) by default and after Resize).
// The caller promises that the entries outside the range are zero; the optimizer never reads them,
// so its results are those of the problem with those entries zero whatever they hold, and its
// work per Newton step falls with the ranges (the sum of their widths for the values, of their
// squares for the Hessian). The per-step data setters leave the ranges unchanged.
//
// The norms |p| and |m| are not differentiable at zero; the cost uses sqrt(|p|^2 + eps^2) in place
// of |p| and sqrt((beta m)^2 + eps^2) in place of beta |m| (the latter only when beta > 0), with
// eps = smoothing_ratio * kappa (a force, N; default ratio 1e-3). Since sqrt(x^2 + eps^2) <= |x| + eps
// and >= |x|, the smoothed constraints are slightly conservative: a point that satisfies a smoothed
// constraint satisfies the exact one. The reported margins use the exact norms.
//
// Existence of a minimiser: the cost tends to zero as every constraint value tends to -infinity, so
// if the internal forces can grow without bound while keeping every constraint satisfied (for
// example no finite f_max or t_max) there is no minimiser and the optimizer stops on its iteration
// limit. With a finite f_max on every contact, both tension bounds finite on every tendon and
// [Ep; Et] of full column rank the sublevel sets are bounded and a minimiser exists; it is unique
// because the Hessian, >= sum_k w_k V''(s_k) ds_k ds_k^T, is positive definite wherever the
// constraint gradients ds_k span R^e (the generic case). It is strictly feasible (every constraint < 0) whenever some y has all constraint values
// <= -M with M > kappa sqrt(W / (6 w_min)) (W: sum of the active weights, w_min: their minimum),
// since V(y) <= W / (2 M^2) < 3 w_min / kappa^2 <= the cost of any point violating a constraint.
class BarrierProblem {
 public:
  static constexpr double kDefaultKappa = 0.1;            // N
  static constexpr double kDefaultSmoothingRatio = 1e-3;  // eps / kappa

  BarrierProblem() { Resize(0, 0, 0); }
  BarrierProblem(int num_contacts, int num_tendons, int num_internal) {
    Resize(num_contacts, num_tendons, num_internal);
  }

  // Allocates the storage and resets everything to defaults: zero data, default limits
  // (ContactLimits{}, TendonLimits{}), kappa = kDefaultKappa, default smoothing ratio.
  void Resize(int num_contacts, int num_tendons, int num_internal);

  int num_contacts() const { return num_contacts_; }
  int num_tendons() const { return num_tendons_; }
  int num_internal() const { return num_internal_; }

  // --- Per-step data (any Eigen expression of the right size; throws std::invalid_argument on a
  // size mismatch). Values are not checked here: Solve reports non-finite data as a status.
  template <class V, class M>
  void SetContactForces(const Eigen::MatrixBase<V>& p0, const Eigen::MatrixBase<M>& Ep) {
    CheckSize("contact force offset p0", p0.rows(), p0.cols(), 3 * num_contacts_, 1);
    CheckSize("contact force matrix Ep", Ep.rows(), Ep.cols(), 3 * num_contacts_, num_internal_);
    p0_ = p0;
    Ep_ = Ep;
  }
  template <class V, class M>
  void SetContactMoments(const Eigen::MatrixBase<V>& m0, const Eigen::MatrixBase<M>& Em) {
    CheckSize("contact moment offset m0", m0.rows(), m0.cols(), num_contacts_, 1);
    CheckSize("contact moment matrix Em", Em.rows(), Em.cols(), num_contacts_, num_internal_);
    m0_ = m0;
    Em_ = Em;
  }
  template <class V, class M>
  void SetTendonTensions(const Eigen::MatrixBase<V>& t0, const Eigen::MatrixBase<M>& Et) {
    CheckSize("tendon tension offset t0", t0.rows(), t0.cols(), num_tendons_, 1);
    CheckSize("tendon tension matrix Et", Et.rows(), Et.cols(), num_tendons_, num_internal_);
    t0_ = t0;
    Et_ = Et;
  }
  // One contact at a time: p0_j (3), Ep_j (3 x e), m0_j, Em_j (1 x e).
  template <class V, class M, class R>
  void SetContact(int j, const Eigen::MatrixBase<V>& p0_j, const Eigen::MatrixBase<M>& Ep_j,
                  double m0_j, const Eigen::MatrixBase<R>& Em_j) {
    CheckIndex("contact", j, num_contacts_);
    CheckSize("contact force offset p0_j", p0_j.rows(), p0_j.cols(), 3, 1);
    CheckSize("contact force matrix Ep_j", Ep_j.rows(), Ep_j.cols(), 3, num_internal_);
    CheckSize("contact moment row Em_j", Em_j.rows(), Em_j.cols(), 1, num_internal_);
    p0_.template segment<3>(3 * j) = p0_j;
    Ep_.template middleRows<3>(3 * j) = Ep_j;
    m0_(j) = m0_j;
    Em_.row(j) = Em_j;
  }
  // One tendon at a time: t0_h, Et_h (1 x e).
  template <class R>
  void SetTendon(int h, double t0_h, const Eigen::MatrixBase<R>& Et_h) {
    CheckIndex("tendon", h, num_tendons_);
    CheckSize("tendon tension row Et_h", Et_h.rows(), Et_h.cols(), 1, num_internal_);
    t0_(h) = t0_h;
    Et_.row(h) = Et_h;
  }

  // --- The metric of y (optional, per-step data like the above). E need not be orthonormal in the
  // springs' metric: a banded basis has E^T Kbar^-1 E = Gamma != I (a change of basis E' = E T of an
  // orthonormal E has Gamma = T^T T). The barrier cost and its Newton steps are affine invariant,
  // but the optimizer's scale choices are not: the max-min margin phase's ball |y - y_b| <= R and
  // the shift that regularises a Newton system singular to working precision. Given Gamma they use
  // |y|_Gamma = sqrt(y^T Gamma y) and multiples of Gamma in place of |y| and of the identity, so the
  // forces E y do not depend on the basis (BarrierOptimizer). gram: e x e, symmetric positive
  // definite (its symmetric part is stored; throws std::invalid_argument on a size mismatch; values
  // are checked by Solve, which reports a non-finite or not positive definite metric as
  // kInvalidInput). An exact identity, like ClearInternalMetric and Resize, leaves no metric: the
  // optimizer's arithmetic is then that of an orthonormal basis, bit for bit. Never allocates.
  template <class M>
  void SetInternalMetric(const Eigen::MatrixBase<M>& gram) {
    CheckSize("internal metric gram", gram.rows(), gram.cols(), num_internal_, num_internal_);
    bool identity = true;
    for (int k = 0; k < num_internal_; ++k) {
      for (int i = k; i < num_internal_; ++i) {
        const double value = 0.5 * (gram(i, k) + gram(k, i));  // exact for a symmetric gram
        metric_(i, k) = value;
        metric_(k, i) = value;
        identity = identity && value == (i == k ? 1.0 : 0.0);
      }
    }
    has_metric_ = !identity;
    if (identity) metric_.setIdentity();
  }
  void ClearInternalMetric() {
    metric_.setIdentity();
    has_metric_ = false;
  }

  // --- Column ranges (validated: 0 <= begin <= end <= e and the index in range, else throws
  // std::invalid_argument naming the element and the values; never allocate).
  void SetContactColumns(int j, int begin, int end);
  void SetTendonColumns(int h, int begin, int end);

  // --- Configuration (validated: throws std::invalid_argument naming the element, field, value).
  void SetContactLimits(int j, const ContactLimits& limits);
  void SetAllContactLimits(const ContactLimits& limits);
  void SetTendonLimits(int h, const TendonLimits& limits);
  void SetAllTendonLimits(const TendonLimits& limits);
  void set_kappa(double kappa);                      // > 0, finite (N)
  void set_smoothing_ratio(double ratio);            // > 0, finite: eps = ratio * kappa

  // --- Read access.
  const Eigen::VectorXd& p0() const { return p0_; }
  const Eigen::MatrixXd& Ep() const { return Ep_; }
  const Eigen::VectorXd& m0() const { return m0_; }
  const Eigen::MatrixXd& Em() const { return Em_; }
  const Eigen::VectorXd& t0() const { return t0_; }
  const Eigen::MatrixXd& Et() const { return Et_; }
  const ContactLimits& contact_limits(int j) const { return contact_limits_[j]; }
  const TendonLimits& tendon_limits(int h) const { return tendon_limits_[h]; }
  const ColumnRange& contact_columns(int j) const { return contact_columns_[j]; }
  const ColumnRange& tendon_columns(int h) const { return tendon_columns_[h]; }
  // Whether a metric other than the identity is set, and the metric (e x e, symmetric; the identity
  // when none).
  bool has_internal_metric() const { return has_metric_; }
  const Eigen::MatrixXd& internal_metric() const { return metric_; }
  // Whether every contact's and tendon's range is the full [0, e).
  bool all_columns_full() const { return narrow_ranges_ == 0; }
  double alpha(int j) const { return alpha_(j); }  // (1 + mu_j^2)^(-1/2)
  double kappa() const { return kappa_; }
  double smoothing_ratio() const { return smoothing_ratio_; }
  double smoothing() const { return smoothing_ratio_ * kappa_; }  // eps, N

  // The first non-finite entry of the per-step data, if any: returns false and sets *field (a
  // static string) and *index (the flat column-major index in that field).
  bool DataFinite(const char** field, int* index) const;

 private:
  static void CheckSize(const char* what, Eigen::Index rows, Eigen::Index cols, Eigen::Index want_rows,
                        Eigen::Index want_cols);
  static void CheckIndex(const char* what, int index, int count);
  void SetColumns(const char* what, int index, int begin, int end, ColumnRange* range);

  int num_contacts_ = 0;
  int num_tendons_ = 0;
  int num_internal_ = 0;
  Eigen::VectorXd p0_;
  Eigen::MatrixXd Ep_;
  Eigen::VectorXd m0_;
  Eigen::MatrixXd Em_;
  Eigen::VectorXd t0_;
  Eigen::MatrixXd Et_;
  std::vector<ContactLimits> contact_limits_;  // sized by Resize, never resized by a setter
  std::vector<TendonLimits> tendon_limits_;
  std::vector<ColumnRange> contact_columns_;  // sized by Resize, like the limits
  std::vector<ColumnRange> tendon_columns_;
  int narrow_ranges_ = 0;                      // ranges other than [0, e)
  Eigen::MatrixXd metric_;                     // e x e, Gamma (the identity when none)
  bool has_metric_ = false;
  Eigen::VectorXd alpha_;
  double kappa_ = kDefaultKappa;
  double smoothing_ratio_ = kDefaultSmoothingRatio;
};

}  // namespace biomorph
