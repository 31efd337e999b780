// Force distribution (thesis 2.7, eqs. 2.32-2.48). See force_distribution.h for the conventions.
#include "controller/distribution/force_distribution.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace biomorph {
namespace {

// Relative pivot size below which B = L^T Gbar^T counts as numerically singular (Gbar having
// passed the rank test on unit rows, only an extreme stiffness spread gets here).
constexpr double kIllConditionedTolerance = 1e-13;

DistributionStatus Ok() { return DistributionStatus{}; }

DistributionStatus SizeMismatch(const char* input, Eigen::Index rows, Eigen::Index cols,
                                Eigen::Index expected_rows, Eigen::Index expected_cols) {
  DistributionStatus status;
  status.code = DistributionCode::kSizeMismatch;
  status.input = input;
  status.rows = rows;
  status.cols = cols;
  status.expected_rows = expected_rows;
  status.expected_cols = expected_cols;
  return status;
}

// The first non-finite entry (column-major order) of A, or an ok status.
DistributionStatus FindNonFinite(const char* input, const Eigen::Ref<const Eigen::MatrixXd>& A) {
  if (A.allFinite()) return Ok();
  for (Eigen::Index j = 0; j < A.cols(); ++j) {
    for (Eigen::Index i = 0; i < A.rows(); ++i) {
      if (!std::isfinite(A(i, j))) {
        DistributionStatus status;
        status.code = DistributionCode::kNonFinite;
        status.input = input;
        status.row = i;
        status.col = j;
        status.value = A(i, j);
        return status;
      }
    }
  }
  return Ok();
}

}  // namespace

ForceDistribution::ForceDistribution(Index nv, Index s, Index r, Index q,
                                     const ForceDistributionOptions& options)
    : nv_(nv), s_(s), r_(r), q_(q), options_(options) {
  if (nv < 1 || s < 0 || r < 0 || q < 0 || s + r < 1) {
    throw std::invalid_argument("ForceDistribution: sizes nv = " + std::to_string(nv) +
                                ", s = " + std::to_string(s) + ", r = " + std::to_string(r) +
                                ", q = " + std::to_string(q) +
                                " (need nv >= 1, s, r, q >= 0, s + r >= 1)");
  }
  if (!(options.rank_tolerance > 0.0 && options.rank_tolerance < 1.0)) {
    throw std::invalid_argument("ForceDistribution: option rank_tolerance must be in (0, 1), got " +
                                std::to_string(options.rank_tolerance));
  }
  if (!(options.symmetry_tolerance >= 0.0 && std::isfinite(options.symmetry_tolerance))) {
    throw std::invalid_argument(
        "ForceDistribution: option symmetry_tolerance must be finite and >= 0, got " +
        std::to_string(options.symmetry_tolerance));
  }
  const Index m = s + r;
  status_.code = DistributionCode::kNotReady;
  Gbar_.setZero(nv, m);
  Kbar_.setZero(m, m);
  GbarN_.setZero(nv, m);
  Lbar_.setZero(m, m);
  B_.setZero(m, nv);
  Y_.setZero(nv, m);
  GR_.setZero(m, nv);
  LtGam_.setZero(r, q);
  W_.setZero(m, q);
  LQ2_.setZero(m, m);
  Mx_.setZero(m, nv + q);
  KGam_.setZero(m, q);
  N_.setZero(nv + q, q);
  KMxN_.setZero(m, q);
  Wp_.setZero(m, nv + q);
  E_.setZero(m, q);
  Ep_.setZero(m, m);
  work_nv_.setZero(nv);
  llt_K_ = Eigen::LLT<Eigen::MatrixXd>(s);
  llt_Kt_ = Eigen::LLT<Eigen::MatrixXd>(r);
  rank_basis_.Resize(nv, m);
  b_basis_.Resize(m, nv);
  active_basis_.Resize(m, q);
  preload_basis_.Resize(m, nv + q);
}

DistributionStatus ForceDistribution::Fail(const DistributionStatus& status) {
  status_ = status;
  gbar_rank_ = 0;
  e_ = 0;
  p_ = 0;
  return status;
}

DistributionStatus ForceDistribution::CheckInput(const char* name, const MatrixRef& A, Index rows,
                                                 Index cols) const {
  if (A.rows() != rows || A.cols() != cols) return SizeMismatch(name, A.rows(), A.cols(), rows, cols);
  return FindNonFinite(name, A);
}

DistributionStatus ForceDistribution::CheckStiffness(const char* name, const MatrixRef& A,
                                                     Eigen::LLT<Eigen::MatrixXd>& llt) {
  const Index n = A.rows();
  if (n == 0) {
    llt.compute(A);  // an (empty) initialised factor for the block assembly
    return Ok();
  }
  const double scale = A.cwiseAbs().maxCoeff();
  for (Index j = 0; j < n; ++j) {
    for (Index i = 0; i < j; ++i) {
      if (std::abs(A(i, j) - A(j, i)) > options_.symmetry_tolerance * scale) {
        DistributionStatus status;
        status.code = DistributionCode::kNotSymmetric;
        status.input = name;
        status.row = i;
        status.col = j;
        return status;
      }
    }
  }
  llt.compute(A);
  bool positive = llt.info() == Eigen::Success;
  // The Cholesky factor of a semidefinite matrix can "succeed" with a zero or round-off pivot.
  if (positive) {
    const double d_max = llt.matrixLLT().diagonal().cwiseAbs().maxCoeff();
    const double d_min = llt.matrixLLT().diagonal().cwiseAbs().minCoeff();
    positive = d_min > 1e-12 * d_max;
  }
  if (!positive) {
    DistributionStatus status;
    status.code = DistributionCode::kNotPositiveDefinite;
    status.input = name;
    return status;
  }
  return Ok();
}

DistributionStatus ForceDistribution::Update(const MatrixRef& G, const MatrixRef& T,
                                             const MatrixRef& K, const MatrixRef& Kt,
                                             const MatrixRef& Gamma) {
  const Index m = s_ + r_;
  const double tol = options_.rank_tolerance;
  DistributionStatus st;
  if (!(st = CheckInput("G", G, nv_, s_)).ok()) return Fail(st);
  if (!(st = CheckInput("T", T, nv_, r_)).ok()) return Fail(st);
  if (!(st = CheckInput("K", K, s_, s_)).ok()) return Fail(st);
  if (!(st = CheckInput("Kt", Kt, r_, r_)).ok()) return Fail(st);
  if (!(st = CheckInput("Gamma", Gamma, q_, r_)).ok()) return Fail(st);
  if (!(st = CheckStiffness("K", K, llt_K_)).ok()) return Fail(st);
  if (!(st = CheckStiffness("Kt", Kt, llt_Kt_)).ok()) return Fail(st);

  // Gbar = [G T] (eq. 2.32), Kbar = blockdiag(K, Kt) (eq. 2.33); Kbar's off-diagonal blocks stay 0.
  Gbar_.leftCols(s_) = G;
  Gbar_.rightCols(r_) = T;
  Kbar_.topLeftCorner(s_, s_) = K;
  Kbar_.bottomRightCorner(r_, r_) = Kt;

  // rank(Gbar) on unit rows: a zero row (a coordinate nothing acts on) stays zero.
  for (Index i = 0; i < nv_; ++i) {
    const double norm = Gbar_.row(i).norm();
    if (norm > 0.0) {
      GbarN_.row(i) = Gbar_.row(i) / norm;
    } else {
      GbarN_.row(i).setZero();
    }
  }
  rank_basis_.Compute(GbarN_, tol, /*form_q=*/false, /*reference=*/1.0);
  gbar_rank_ = rank_basis_.rank();
  if (gbar_rank_ < nv_) {
    // Failure path: form Q once more to name the first unresisted motion (Gbar^T u = 0).
    rank_basis_.Compute(GbarN_, tol, /*form_q=*/true, /*reference=*/1.0);
    DistributionStatus status;
    status.code = DistributionCode::kGbarRankDeficient;
    status.input = "Gbar";
    status.rank = gbar_rank_;
    status.required_rank = nv_;
    rank_basis_.Complement().col(0).cwiseAbs().maxCoeff(&status.unresisted_coordinate);
    const Index rank = gbar_rank_;
    Fail(status);
    gbar_rank_ = rank;  // keep the rank found for gbar_rank()
    return status;
  }

  // Particular solution (eq. 2.36): Gbar_K^R = Kbar Gbar^T S^-1, S = Gbar Kbar Gbar^T, evaluated
  // without forming S (whose condition number is the square of B's): with Kbar = L L^T
  // (block Cholesky factors of K and Kt) and B = L^T Gbar^T = Q R P^T (column-pivoted QR,
  // Q = [Q1 Q2], Q1 m x nv), S = P R^T R P^T and Gbar_K^R = L Q1 R^-T P^T.
  Lbar_.topLeftCorner(s_, s_) = llt_K_.matrixL();
  Lbar_.bottomRightCorner(r_, r_) = llt_Kt_.matrixL();
  B_.noalias() = Lbar_.transpose() * Gbar_.transpose();
  b_basis_.Compute(B_, kIllConditionedTolerance);
  if (b_basis_.rank() < nv_) {
    DistributionStatus status;
    status.code = DistributionCode::kIllConditioned;
    status.input = "Gbar";
    status.rank = b_basis_.rank();
    status.required_rank = nv_;
    return Fail(status);
  }
  const auto& qr = b_basis_.qr();
  const auto Q1 = b_basis_.Q().leftCols(nv_);
  const auto Q2 = b_basis_.Q().rightCols(m - nv_);
  Y_.noalias() = Q1.transpose() * Lbar_.transpose();
  qr.matrixQR().topLeftCorner(nv_, nv_).triangularView<Eigen::Upper>().solveInPlace(Y_);
  // Gbar_K^R^T = P Y: row k of Y is row P.indices()(k) of P Y.
  for (Index k = 0; k < nv_; ++k) GR_.col(qr.colsPermutation().indices()(k)) = Y_.row(k).transpose();
  if (!GR_.allFinite()) {
    DistributionStatus status;
    status.code = DistributionCode::kIllConditioned;
    status.input = "Gbar";
    return Fail(status);
  }

  // Mx = -[Gbar^T | Gamma_T^T], Gamma_T = [0 Gamma] (eq. 2.33 with the passive sign).
  Mx_.leftCols(nv_) = -Gbar_.transpose();
  Mx_.rightCols(q_).topRows(s_).setZero();
  Mx_.rightCols(q_).bottomRows(r_) = -Gamma.transpose();

  // Active internal forces (eqs. 2.39-2.40). N = [-S^-1 Gbar Kbar Gamma_T^T; I_q] spans
  // null(Gbar Kbar Mx) = null(-[S, Gbar Kbar Gamma_T^T]); S^-1 Gbar Kbar = Gbar_K^R^T.
  KGam_.topRows(s_).setZero();
  KGam_.bottomRows(r_).noalias() = Kt * Gamma.transpose();  // Kbar Gamma_T^T
  N_.topRows(nv_).noalias() = -GR_.bottomRows(r_).transpose() * Gamma.transpose();
  N_.bottomRows(q_).setIdentity();
  // Kbar Mx N = -(I - Gbar_K^R Gbar) Kbar Gamma_T^T = -L Q2 Q2^T L^T Gamma_T^T, where
  // L^T Gamma_T^T = [0; Lt^T Gamma^T]: Gbar L Q2 = P R^T Q1^T Q2 = 0 to round-off.
  LtGam_.noalias() = llt_Kt_.matrixU() * Gamma.transpose();                  // r x q
  W_.topRows(m - nv_).noalias() = Q2.bottomRows(r_).transpose() * LtGam_;   // (m - nv) x q
  LQ2_.leftCols(m - nv_).noalias() = Lbar_ * Q2;
  KMxN_.noalias() = LQ2_.leftCols(m - nv_) * W_.topRows(m - nv_);
  KMxN_ = -KMxN_;
  // Rank of Kbar Mx N relative to each motor's own stiffness column.
  for (Index j = 0; j < q_; ++j) {
    const double norm = KGam_.col(j).norm();
    if (norm > 0.0) {
      E_.col(j) = KMxN_.col(j) / norm;
    } else {
      E_.col(j).setZero();
    }
  }
  active_basis_.Compute(E_, tol, /*form_q=*/true, /*reference=*/1.0);
  e_ = active_basis_.rank();
  E_.leftCols(e_) = active_basis_.Range();

  // Preload internal forces (eq. 2.47): null([Gbar; Gamma_T]) as the complement of
  // range([Gbar^T, Gamma_T^T]), on unit columns.
  Wp_.leftCols(nv_) = GbarN_.transpose();
  Wp_.rightCols(q_).topRows(s_).setZero();
  for (Index j = 0; j < q_; ++j) {
    const double norm = Gamma.row(j).norm();
    if (norm > 0.0) {
      Wp_.col(nv_ + j).tail(r_) = Gamma.row(j).transpose() / norm;
    } else {
      Wp_.col(nv_ + j).tail(r_).setZero();
    }
  }
  preload_basis_.Compute(Wp_, tol, /*form_q=*/true, /*reference=*/1.0);
  p_ = m - preload_basis_.rank();
  Ep_.leftCols(p_) = preload_basis_.Complement();

  status_ = Ok();
  return status_;
}

DistributionStatus ForceDistribution::ParticularSolution(const VectorRef& FB,
                                                         Eigen::Ref<Eigen::VectorXd> fbar_p) {
  if (fbar_p.size() != m()) return SizeMismatch("fbar", fbar_p.size(), 1, m(), 1);
  fbar_p.setZero();
  if (!ready()) {
    DistributionStatus status;
    status.code = DistributionCode::kNotReady;
    return status;
  }
  if (FB.size() != nv_) return SizeMismatch("FB", FB.size(), 1, nv_, 1);
  DistributionStatus st = FindNonFinite("FB", FB);
  if (!st.ok()) return st;
  fbar_p.noalias() = GR_ * FB;
  return Ok();
}

DistributionStatus ForceDistribution::ParticularSolution(const VectorRef& FB,
                                                         const VectorRef& fbar_hat,
                                                         Eigen::Ref<Eigen::VectorXd> fbar_p) {
  if (fbar_p.size() != m()) return SizeMismatch("fbar", fbar_p.size(), 1, m(), 1);
  fbar_p.setZero();
  if (!ready()) {
    DistributionStatus status;
    status.code = DistributionCode::kNotReady;
    return status;
  }
  if (FB.size() != nv_) return SizeMismatch("FB", FB.size(), 1, nv_, 1);
  if (fbar_hat.size() != m()) return SizeMismatch("fbar_hat", fbar_hat.size(), 1, m(), 1);
  DistributionStatus st = FindNonFinite("FB", FB);
  if (!st.ok()) return st;
  if (!(st = FindNonFinite("fbar_hat", fbar_hat)).ok()) return st;
  // fbar_p = fbar^ + Gbar_K^R (FB - Gbar fbar^).
  work_nv_ = FB;
  work_nv_.noalias() -= Gbar_ * fbar_hat;
  fbar_p = fbar_hat;
  fbar_p.noalias() += GR_ * work_nv_;
  return Ok();
}

DistributionStatus ForceDistribution::Compose(const VectorRef& fbar_p, const VectorRef& y,
                                              Eigen::Ref<Eigen::VectorXd> fbar) const {
  if (fbar.size() != m()) return SizeMismatch("fbar", fbar.size(), 1, m(), 1);
  if (!ready()) {
    fbar.setZero();
    DistributionStatus status;
    status.code = DistributionCode::kNotReady;
    return status;
  }
  if (fbar_p.size() != m()) return SizeMismatch("fbar_p", fbar_p.size(), 1, m(), 1);
  if (y.size() != e_) return SizeMismatch("y", y.size(), 1, e_, 1);
  DistributionStatus st = FindNonFinite("fbar_p", fbar_p);
  if (!st.ok()) return st;
  if (!(st = FindNonFinite("y", y)).ok()) return st;
  fbar = fbar_p;
  fbar.noalias() += E_.leftCols(e_) * y;  // eq. 2.48
  return Ok();
}

}  // namespace biomorph
