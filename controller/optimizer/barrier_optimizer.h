// Newton's method on the barrier cost of the internal-force problem (thesis eqs. 3.30-3.36).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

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
  kConverged,            // Newton decrement below tolerance and every constraint satisfied
  kConvergedInfeasible,  // minimiser found, but it violates a constraint (smallest_margin < 0):
                         // no y satisfies every constraint, or none by enough for the weights
  kMaxIterations,        // iteration limit reached (e.g. unbounded problem); y is the last iterate
  kLineSearchFailed,     // no decrease along the Newton direction; y is the last iterate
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
  int invalid_index = -1;               // and its flat (column-major) index
};

struct BarrierOptions {
  int max_iterations = 100;
  // Stop when lambda^2 / 2 <= decrement_tolerance * V(y) (a relative test: both sides scale as
  // force^-2), then take that last full Newton step.
  double decrement_tolerance = 1e-12;
  double armijo = 1e-4;      // sufficient-decrease constant of the backtracking line search
  double backtrack = 0.5;    // step reduction factor
  int max_backtracks = 60;
};

// Minimises V(y) = sum_k w_k V(s_k(y)) (eq. 3.30) by Newton's method (eq. 3.36 with a line search).
// V is convex and twice continuously differentiable; its Hessian is accumulated as B^T B (each
// term is positive semidefinite), factored by Cholesky, and regularised by a multiple of the
// identity when it is singular to working precision. The step is the Newton step shortened by
// Armijo backtracking. Workspace is allocated at construction / Resize (or by Solve when the
// problem's sizes differ from the workspace's); solving never allocates otherwise.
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
  // Copies the transposed matrices (once per Solve / Evaluate).
  void Prepare(const BarrierProblem& problem);
  // Fills p_, m_, t_ = values at y_ (from the workspace y_).
  void ComputeValues(const BarrierProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& y);
  // Cost from the given stacked values (smoothed norms).
  double CostFromValues(const BarrierProblem& problem, const Eigen::VectorXd& p, const Eigen::VectorXd& m,
                        const Eigen::VectorXd& t) const;
  // Cost, gradient grad_ and lower triangle of hess_ from p_, m_, t_.
  double Derivatives(const BarrierProblem& problem);
  BarrierMargin MarginFromValues(const BarrierProblem& problem) const;
  // Newton direction step_ = -(H + reg I)^-1 grad_; false if no factorization succeeded.
  bool NewtonDirection();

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
  Eigen::VectorXd column_;                      // one constraint gradient
  Eigen::MatrixXd EpT_, EmT_, EtT_;             // Ep^T, Em^T, Et^T
  Eigen::MatrixXd factors_;                     // B^T: Hessian = factors_ factors_^T (eq. 3.33)
  Eigen::MatrixXd hess_;                        // lower triangle
  Eigen::LLT<Eigen::MatrixXd> llt_;
  BarrierResult result_;
};

}  // namespace biomorph
