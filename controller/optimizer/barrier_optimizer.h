// Newton's method on the barrier cost of the internal-force problem (thesis eqs. 3.30-3.36).
#pragma once

#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "controller/linalg/block_arrow_cholesky.h"
#include "controller/optimizer/barrier_problem.h"

namespace biomorph {

// Which constraint (eqs. 3.25-3.26, Tables 3.1-3.2).
enum class BarrierConstraintKind {
  kNone,               // no active constraint
  kContactMaxForce,    // sigma_1 = |p| - f_max
  kContactMinNormal,   // sigma_2 = f_min - p_n
  kContactFriction,    // sigma_3 = alpha |p| + beta |m| - p_n
  kTendonMax,          // nu_1 = t - t_max
  kTendonMin,          // nu_2 = t_min - t
};
const char* ToString(BarrierConstraintKind kind);

struct BarrierConstraintId {
  BarrierConstraintKind kind = BarrierConstraintKind::kNone;
  int index = -1;  // contact index for kContact*, tendon index for kTendon*
};

// The smallest margin -s over the active constraints (exact norms, no smoothing): negative means
// that constraint is violated. +inf with kind kNone if no constraint is active.
struct BarrierMargin {
  double value = 0.0;
  BarrierConstraintId worst;
};

enum class BarrierStatus {
  kConverged,            // every constraint satisfied: by the barrier minimiser, or (margin_phase)
                         // by the max-min margin phase's y when the minimiser violated one
  kConvergedInfeasible,  // no y satisfies every constraint (max_min_margin < 0, from the max-min
                         // margin phase); y is the barrier minimiser (smallest_margin < 0)
  kMaxIterations,        // iteration limit reached (e.g. unbounded problem; or the max-min margin
                         // phase's limit); y is the last barrier iterate
  kLineSearchFailed,     // no decrease along the Newton direction (barrier or phase); y as above
  kInvalidInput,         // non-finite problem data or start; y is the start (zero if non-finite)
  kNumericalFailure,     // the cost became non-finite (overflow); y is the last finite iterate
};
const char* ToString(BarrierStatus status);

struct BarrierResult {
  Eigen::VectorXd y;             // the minimiser (best effort; always finite)
  int iterations = 0;            // Newton steps (Hessian factorizations)
  bool converged = false;        // status is kConverged or kConvergedInfeasible
  double cost = 0.0;             // V(y) (eq. 3.30, smoothed norms); +inf for kInvalidInput
  double smallest_margin = 0.0;  // min over active constraints of -s at y (exact); -inf for kInvalidInput
  BarrierConstraintId worst;     // the constraint attaining smallest_margin
  double newton_decrement = 0.0; // lambda^2 / 2 = g^T H^-1 g / 2 at the last iterate
  BarrierStatus status = BarrierStatus::kInvalidInput;
  const char* invalid_field = nullptr;  // for kInvalidInput: the offending field (static string)
  int invalid_index = -1;               // and its flat (column-major) index (-1: the metric is not
                                        // positive definite)
  // The max-min margin phase (see BarrierOptimizer): whether it ran (the barrier iterate violated a
  // bound), its Newton steps, and when it converged the largest smallest margin over all y, capped
  // at kappa (exact to margin_tolerance * kappa; NaN when it did not run or failed). y is the
  // phase's y when that satisfies every bound.
  bool margin_phase = false;
  int margin_phase_iterations = 0;
  double max_min_margin = std::numeric_limits<double>::quiet_NaN();
};

struct BarrierOptions {
  int max_iterations = 100;
  // Stop when lambda^2 / 2 <= decrement_tolerance * V(y) (a relative test: both sides scale as
  // force^-2), then take that last full Newton step.
  double decrement_tolerance = 1e-12;
  double armijo = 1e-4;      // sufficient-decrease constant of the backtracking line search
  double backtrack = 0.5;    // step reduction factor
  int max_backtracks = 60;
  // The max-min margin phase: run when the barrier's result violates a bound (see BarrierOptimizer);
  // it stops once its duality gap is <= margin_tolerance * kappa, or after max_margin_iterations
  // Newton steps.
  bool margin_phase = true;
  double margin_tolerance = 1e-6;
  int max_margin_iterations = 300;
};

// Minimises V(y) = sum_k w_k V(s_k(y)) (eq. 3.30) by Newton's method (eq. 3.36 with a line search).
// V is convex and twice continuously differentiable; its Hessian is accumulated as Q M Q^T (each
// contact's positive semidefinite 4 x 4 Hessian in its own force and moment, each tendon's
// curvature, mapped to y), factored by Cholesky, and regularised by a multiple of the
// identity when it is singular to working precision. The step is the Newton step shortened by
// Armijo backtracking. With a banded problem (BarrierProblem::SetContactColumns, SetTendonColumns)
// every product with Ep, Em, Et and every Hessian term is restricted to its contact's or tendon's
// column range; with every range full the arithmetic is the dense one. Workspace is allocated at construction / Resize (or by Solve when the
// problem's sizes differ from the workspace's); solving never allocates otherwise.
//
// The force guarantee: the barrier minimiser can violate a bound although some y satisfies every
// bound (when the largest smallest margin is below about kappa sqrt(W / (6 w_min)), see
// barrier_problem.h). Then Solve runs the max-min margin phase (max_margin_phase.cc): it maximises
// the smallest exact margin t over (y, t), capped at kappa, by a log-barrier interior-point method
// from the barrier's result. If that margin is >= 0 its y is returned (status kConverged, every
// bound held); otherwise no y satisfies every bound (kConvergedInfeasible, max_min_margin < 0 the
// amount) and y stays the barrier minimiser, which violates only what must be violated. The phase
// costs nothing when the barrier minimiser is feasible.
//
// With a metric (BarrierProblem::SetInternalMetric: a basis E not orthonormal, Gamma = E^T Kbar^-1
// E) a Newton system that needs a shift is solved in Gamma's orthonormal coordinates (the shift a
// multiple of Gamma) and the phase's ball is measured in |.|_Gamma, so the forces E y do not depend
// on the basis; without one the arithmetic is the orthonormal basis's.
class BarrierOptimizer {
 public:
  BarrierOptimizer() { Resize(0, 0, 0); }
  BarrierOptimizer(int num_contacts, int num_tendons, int num_internal,
                   const BarrierOptions& options = BarrierOptions{});
  explicit BarrierOptimizer(const BarrierProblem& problem, const BarrierOptions& options = BarrierOptions{});

  void Resize(int num_contacts, int num_tendons, int num_internal);

  const BarrierOptions& options() const { return options_; }
  void set_options(const BarrierOptions& options);  // validates (throws std::invalid_argument)

  // Minimises from y_start (warm start: pass the previous step's result().y; aliasing is fine).
  // Returns a reference to result(), valid until the next call. Throws std::invalid_argument if
  // y_start does not have problem.num_internal() entries (a programming error); every data error
  // is reported through the status instead.
  const BarrierResult& Solve(const BarrierProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& y_start);
  const BarrierResult& result() const { return result_; }

  // Cost, gradient and Hessian (full symmetric) at y; grad and hess may be null. Resizes grad and
  // hess if needed. The problem data must be finite (see BarrierProblem::DataFinite).
  void Evaluate(const BarrierProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& y, double* cost,
                Eigen::VectorXd* grad, Eigen::MatrixXd* hess);

  // The exact constraint margins at y (no smoothing).
  BarrierMargin Margin(const BarrierProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& y);

 private:
  void EnsureSize(const BarrierProblem& problem);
  // Copies the transposed matrices (once per Solve / Evaluate); of a banded problem only each row's
  // column range, the rest of the transposes zero.
  void Prepare(const BarrierProblem& problem);
  // Column `row` of `transpose` = source's row `row` within `range`, zero outside it.
  void CopyRowInRange(const Eigen::MatrixXd& source, int row, const ColumnRange& range,
                      Eigen::MatrixXd& transpose);
  // Fills p_, m_, t_ = values at y (dense products with every range full; otherwise banded ones
  // from the transposes, which Prepare must have filled for this problem).
  void ComputeValues(const BarrierProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& y);
  // Fills dp_, dm_, dt_ = the rates Ep step, Em step, Et step (like ComputeValues).
  void ComputeRates(const BarrierProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& step);
  // p += Ep x, m += Em x, t += Et x, each row over its column range only (from the transposes).
  void AddBandedProducts(const BarrierProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& x,
                         Eigen::VectorXd& p, Eigen::VectorXd& m, Eigen::VectorXd& t) const;
  // Cost from the given stacked values (smoothed norms).
  double CostFromValues(const BarrierProblem& problem, const Eigen::VectorXd& p, const Eigen::VectorXd& m,
                        const Eigen::VectorXd& t) const;
  // Cost, gradient grad_ and lower triangle of hess_ from p_, m_, t_.
  double Derivatives(const BarrierProblem& problem);
  // Contact j's cost and its gradient g and Hessian hq in the contact's own coordinates
  // q = (p_x, p_y, p_z, m) (smoothed norms); false (and nothing set) if no constraint is active.
  bool ContactTerms(const BarrierProblem& problem, int j, double* cost, Eigen::Vector4d* g,
                    Eigen::Matrix4d* hq) const;
  // Adds contact j's gradient Q_j g and Hessian Q_j hq Q_j^T (lower triangle) to grad_ and hess_,
  // Q_j = [Ep_j^T Em_j^T] the e x 4 map from q to y, zero outside the contact's column range: only
  // the range's entries of grad_ and its block of hess_ change.
  void AddContactDerivatives(int j, const ColumnRange& range, const Eigen::Vector4d& g,
                             const Eigen::Matrix4d& hq);
  BarrierMargin MarginFromValues(const BarrierProblem& problem) const;
  // Newton direction step_ = -(H + reg I)^-1 grad_ (reg Gamma with a metric); false if no
  // factorization succeeded.
  bool NewtonDirection();
  // step = -(H + shift I)^-1 grad for the lower triangle `hess` (shifted in place when singular to
  // working precision: 1e-12 max(diag H), x100 per retry), its Cholesky factor left in `factor`
  // (sized for hess, one dense block); false if no factorization succeeded.
  static bool SolveNewtonSystem(Eigen::MatrixXd& hess, const Eigen::VectorXd& grad, BlockArrowCholesky& factor,
                                Eigen::VectorXd& step);
  // A Newton system's unknowns x with the metric M = L L^T (blockdiag(Gamma, 1) for the phase's
  // z = (y, t), Gamma for the barrier's y): the factor L and the workspace of the system in the
  // coordinates w = L^T x, in which M is the identity (an orthonormal basis's coordinates).
  struct MetricSystem {
    BlockArrowCholesky metric;  // L
    Eigen::MatrixXd hess;       // L^-1 H L^-T
    Eigen::VectorXd grad;       // L^-1 grad
    Eigen::VectorXd step;       // the step in w
    BlockArrowCholesky factor;  // of hess
    void Resize(int n);
  };
  // The same step with the metric's shift, -(H + shift M)^-1 grad: H as it stands when its
  // factorization passes the pivot test (the exact Newton step, basis independent), else through
  // SolveNewtonSystem in the coordinates w (shift 1e-12 max(diag L^-1 H L^-T), x100 per retry).
  static bool SolveNewtonSystem(Eigen::MatrixXd& hess, const Eigen::VectorXd& grad, BlockArrowCholesky& factor,
                                Eigen::VectorXd& step, MetricSystem& metric);
  // Factors problem.internal_metric() into barrier_metric_.metric; false if it is not positive
  // definite.
  bool FactorMetric(const BarrierProblem& problem);
  // Factors blockdiag(Gamma, 1) into phase_metric_.metric, for the max-min margin phase alone (after
  // a successful FactorMetric, so it is positive definite too).
  bool FactorPhaseMetric(const BarrierProblem& problem);
  // |y|_Gamma^2 = y^T Gamma y, leaving Gamma y in ball_metric_offset_ (with a metric only).
  double MetricSquaredNorm(const BarrierProblem& problem, const Eigen::VectorXd& y);
  static bool Active(double weight, double bound) { return weight > 0.0 && std::isfinite(bound); }
  // The max-min margin phase (max_margin_phase.cc), from y_ whose smallest margin is start_margin
  // (< 0): leaves its y in z_.head(e) and returns kConverged or why it stopped.
  BarrierStatus MaximiseMargin(const BarrierProblem& problem, double start_margin);
  double PhaseBarrier(const BarrierProblem& problem, const Eigen::VectorXd& p, const Eigen::VectorXd& m,
                      const Eigen::VectorXd& t, const Eigen::Ref<const Eigen::VectorXd>& y, double margin,
                      bool derivatives, int* columns, double* nu);
  // Consecutive factor columns of the phase's Hessian that share their nonzero rows: the range
  // `rows` of y and the margin row e (a contact's or a tendon's columns).
  struct PhaseGroup {
    int column = 0;
    int count = 0;
    ColumnRange rows;
  };
  // phase_hess_ = the lower triangle of phase_factors_ phase_factors_^T over the first `columns`
  // factor columns (with every range full by a dense rank update, otherwise group by group over
  // each group's rows) plus the ball's curvature on the diagonal.
  void PhaseHessian(const BarrierProblem& problem, int columns);
  void AddPhaseGroup(const PhaseGroup& group);  // one group's terms of the above

  BarrierOptions options_;
  int num_contacts_ = 0;
  int num_tendons_ = 0;
  int num_internal_ = 0;
  // Workspace.
  Eigen::VectorXd y_, step_;
  Eigen::VectorXd p_, m_, t_;                   // values at y_
  Eigen::VectorXd dp_, dm_, dt_;                // their rates along step_
  Eigen::VectorXd p_trial_, m_trial_, t_trial_; // values at a line-search trial point
  Eigen::VectorXd grad_;
  Eigen::MatrixXd EpT_, EmT_, EtT_;             // Ep^T, Em^T, Et^T
  Eigen::Matrix<double, Eigen::Dynamic, 4> contact_product_;  // Q_j hq of one contact (e x 4)
  Eigen::VectorXd tendon_curvature_;            // sum of w V'' of each tendon's bounds
  Eigen::MatrixXd hess_;                        // lower triangle
  BlockArrowCholesky hess_factor_;              // its Cholesky factor (one dense block)
  // The metric's Newton systems (used when the problem has one: metric_active_).
  MetricSystem barrier_metric_, phase_metric_;
  bool metric_active_ = false;
  // Max-min margin phase workspace, z = (y, t): e + 1 entries.
  Eigen::VectorXd z_, phase_step_, phase_trial_, phase_grad_, phase_column_, phase_center_;
  Eigen::VectorXd ball_offset_, ball_metric_offset_;   // e: y - y_b and Gamma (y - y_b) (with a metric)
  Eigen::Matrix<double, Eigen::Dynamic, 4> phase_cone_;  // du/dz, dv_1..3/dz of one cone term
  Eigen::MatrixXd phase_factors_;                      // Hessian = factors factors^T (+ ball)
  std::vector<PhaseGroup> phase_groups_;               // their groups (sized by Resize)
  int phase_group_count_ = 0;                          // groups in use
  Eigen::MatrixXd phase_hess_;                         // lower triangle
  BlockArrowCholesky phase_hess_factor_;               // its Cholesky factor (one dense block)
  double phase_radius_ = 0.0;
  double phase_ball_curvature_ = 0.0;
  BarrierResult result_;
};

}  // namespace biomorph
