// Force distribution (thesis 2.7, eqs. 2.32-2.48). See force_distribution.h for the conventions.
#include "controller/distribution/force_distribution.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace biomorph {
namespace {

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

bool IsDiagonal(const Eigen::Ref<const Eigen::MatrixXd>& A) {
  for (Eigen::Index j = 0; j < A.cols(); ++j) {
    for (Eigen::Index i = 0; i < A.rows(); ++i) {
      if (i != j && A(i, j) != 0.0) return false;
    }
  }
  return true;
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
  Lbar_.setZero(m, m);
  B_.setZero(m, nv);
  column_scale_.setZero(nv);
  GR_.setZero(m, nv);
  Mx_.setZero(m, nv + q);
  N_.setZero(nv + q, q);
  LtGam_.setZero(r, q);
  QtGam_.setZero(m, q);
  const Index h = std::max<Index>(m - nv, 0);
  W_.setZero(h, q);
  F_.setZero(m, h);
  E_.setZero(m, std::min(h, q));
  Ep_.setZero(m, h);
  work_nv_.setZero(nv);
  work_m_.setZero(m);
  work_m2_.setZero(m);
  work_m3_.setZero(m);
  work_nv2_.setZero(nv);
  unit_nv_.setZero(nv);
  NQ_.setZero(nv, q);
  QZ_.setZero(m, h);
  // Factor identities once: sizes the storage and initialises every member of the LLT objects
  // (a default-sized Eigen::LLT leaves its status uninitialised, which a copy would read).
  llt_K_.compute(Eigen::MatrixXd::Identity(s, s));
  llt_Kt_.compute(Eigen::MatrixXd::Identity(r, r));
  b_basis_.Resize(m, nv);
  w_basis_.Resize(h, q);
  S_.setZero(nv, nv);
  llt_S_.compute(Eigen::MatrixXd::Identity(nv, nv));  // sizes it (and its status, see above)
  Bt_.setZero(nv, m);
  row_nz_.setZero(nv, m);
  row_nnz_.setZero(m);
  Y_.setZero(nv, q);
  Zt_.setZero(q, nv);
  Pt_.setZero(q, m);
  P_.setZero(m, q);
  p_basis_.Resize(m, q);
}

DistributionStatus ForceDistribution::Fail(const DistributionStatus& status) {
  status_ = status;
  normal_path_ = false;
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
  const Index h = m - nv_;  // dimension of the internal forces when Gbar has full row rank
  const double tol = options_.rank_tolerance;
  DistributionStatus st;
  if (!(st = CheckInput("G", G, nv_, s_)).ok()) return Fail(st);
  if (!(st = CheckInput("T", T, nv_, r_)).ok()) return Fail(st);
  if (!(st = CheckInput("K", K, s_, s_)).ok()) return Fail(st);
  if (!(st = CheckInput("Kt", Kt, r_, r_)).ok()) return Fail(st);
  if (!(st = CheckInput("Gamma", Gamma, q_, r_)).ok()) return Fail(st);
  // The stiffnesses are usually the same every step: they are checked and factored only when they
  // differ from the last accepted ones (Kbar_ holds those).
  const bool same_stiffness = stiffness_factored_ && K == Kbar_.topLeftCorner(s_, s_) &&
                              Kt == Kbar_.bottomRightCorner(r_, r_);
  if (!same_stiffness) {
    stiffness_factored_ = false;
    if (!(st = CheckStiffness("K", K, llt_K_)).ok()) return Fail(st);
    if (!(st = CheckStiffness("Kt", Kt, llt_Kt_)).ok()) return Fail(st);
    // Kbar = blockdiag(K, Kt) = L L^T (eq. 2.33); the off-diagonal blocks stay 0.
    Kbar_.topLeftCorner(s_, s_) = K;
    Kbar_.bottomRightCorner(r_, r_) = Kt;
    Lbar_.topLeftCorner(s_, s_) = llt_K_.matrixL();
    Lbar_.bottomRightCorner(r_, r_) = llt_Kt_.matrixL();
    stiffness_diagonal_ = IsDiagonal(K) && IsDiagonal(Kt);
    stiffness_factored_ = true;
  }

  // Gbar = [G T] (eq. 2.32).
  Gbar_.leftCols(s_) = G;
  Gbar_.rightCols(r_) = T;
  // Mx = -[Gbar^T | Gamma_T^T], Gamma_T = [0 Gamma] (eq. 2.33 with the passive sign).
  Mx_.leftCols(nv_) = -Gbar_.transpose();
  Mx_.rightCols(q_).topRows(s_).setZero();
  Mx_.rightCols(q_).bottomRows(r_) = -Gamma.transpose();
  // Lt^T Gamma^T (r x q): X = L^T Gamma_T^T = [0; Lt^T Gamma^T], the motor columns both paths use.
  LtGam_.noalias() = llt_Kt_.matrixU() * Gamma.transpose();
  gr_valid_ = false;

  // B = L^T Gbar^T with unit columns (column i: the stiffness-weighted row i of Gbar, so the units
  // of the generalized coordinates drop out); its column-pivoted QR B D = Q R P^T gives the rank.
  // Diagonal stiffnesses (the usual case: one spring per component) give a diagonal L, and the
  // product is a row scaling instead of an m x m x nv matrix product.
  if (stiffness_diagonal_) {
    B_.noalias() = Lbar_.diagonal().asDiagonal() * Gbar_.transpose();
  } else {
    B_.noalias() = Lbar_.transpose() * Gbar_.transpose();
  }
  for (Index i = 0; i < nv_; ++i) {
    const double norm = B_.col(i).norm();
    column_scale_(i) = norm > 0.0 ? 1.0 / norm : 0.0;
    B_.col(i) *= column_scale_(i);
  }
  normal_path_ = false;
  if (options_.method == ForceDistributionMethod::kAuto && TryNormalEquations()) {
    status_ = Ok();
    return status_;
  }
  b_basis_.Compute(B_, tol, /*form_q=*/false, /*reference=*/1.0);
  gbar_rank_ = b_basis_.rank();
  const auto& qr = b_basis_.qr();
  const auto& QR = qr.matrixQR();
  const auto& perm = qr.colsPermutation().indices();
  if (gbar_rank_ < nv_) {
    // Name the first unresisted motion: x with B D x = 0, x = P [-R11^-1 R12 e_1; e_1] (in the
    // normalised coordinates), Gbar^T D x = 0.
    const Index rho = gbar_rank_;
    work_nv_.setZero();
    work_nv_.head(rho) = -QR.col(rho).head(rho);
    if (rho > 0) QR.topLeftCorner(rho, rho).triangularView<Eigen::Upper>().solveInPlace(work_nv_.head(rho));
    work_nv_(rho) = 1.0;
    DistributionStatus status;
    status.code = DistributionCode::kGbarRankDeficient;
    status.input = "Gbar";
    status.rank = rho;
    status.required_rank = nv_;
    Index k_max = 0;
    work_nv_.head(rho + 1).cwiseAbs().maxCoeff(&k_max);
    status.unresisted_coordinate = perm(k_max);
    Fail(status);
    gbar_rank_ = rho;  // keep the rank found for gbar_rank()
    return status;
  }

  // Everything below uses the reflectors of B D = Q R P^T directly (Q is never formed):
  //   Gbar_K^R = L Q1 R^-T P^T D (eq. 2.36 without forming Gbar Kbar Gbar^T), applied to a
  //   wrench in ParticularSolution as a triangular solve and nv reflectors on one vector;
  //   N's top block -S^-1 Gbar Kbar Gamma_T^T = -(Gbar_K^R)^T Gamma_T^T = -D P R^-1 Q1^T L^T Gamma_T^T;
  //   the internal forces L Q2 from the reflectors applied to [0; I_h] (below).
  const auto R = QR.topLeftCorner(nv_, nv_).triangularView<Eigen::Upper>();
  if (!QR.diagonal().head(nv_).allFinite()) {
    DistributionStatus status;
    status.code = DistributionCode::kIllConditioned;
    status.input = "Gbar";
    return Fail(status);
  }

  // Q^T L^T Gamma_T^T = Q^T [0; Lt^T Gamma^T] (m x q): its top nv rows give N, the others W.
  QtGam_.topRows(s_).setZero();
  QtGam_.bottomRows(r_) = LtGam_;
  for (Index k = 0; k < nv_; ++k) {
    QtGam_.bottomRows(m - k).applyHouseholderOnTheLeft(QR.col(k).tail(m - k - 1),
                                                       qr.hCoeffs().coeff(k), work_m_.data());
  }
  // N = [-S^-1 Gbar Kbar Gamma_T^T; I_q] spans null(Gbar Kbar Mx) = null(-[S, Gbar Kbar Gamma_T^T])
  // (S = Gbar Kbar Gbar^T); S^-1 Gbar Kbar = (Gbar_K^R)^T (eqs. 2.38-2.39).
  NQ_ = QtGam_.topRows(nv_);
  R.solveInPlace(NQ_);
  for (Index k = 0; k < nv_; ++k) {
    const Index i = perm(k);
    N_.row(i).head(q_) = -column_scale_(i) * NQ_.row(k);
  }
  N_.bottomRows(q_).setIdentity();
  if (!N_.allFinite()) {
    DistributionStatus status;
    status.code = DistributionCode::kIllConditioned;
    status.input = "Gbar";
    return Fail(status);
  }

  // Internal forces are f = L Q2 z (z in R^h). Kbar Mx N = -(I - Gbar_K^R Gbar) Kbar Gamma_T^T
  // = -L Q2 W with W = Q2^T L^T Gamma_T^T = Q2^T [0; Lt^T Gamma^T] (Lt: Kt = Lt Lt^T), so
  // E = orth(L Q2 range(W)) (eq. 2.40). The preload forces
  // (eq. 2.47) are those with Gamma_T f = 0: Gamma_T L Q2 z = W^T z = 0, z in null(W^T). So one
  // small QR of W splits the internal forces into E (range(W)) and Ep (its complement).
  if (h > 0) {
    // W = the last h rows of Q^T [0; Lt^T Gamma^T].
    W_ = QtGam_.bottomRows(h);  // h x q
    for (Index j = 0; j < q_; ++j) {  // relative to each motor's own (square-root) stiffness
      const double norm = LtGam_.col(j).norm();
      if (norm > 0.0) {
        W_.col(j) /= norm;
      } else {
        W_.col(j).setZero();
      }
    }
    w_basis_.Compute(W_, tol, /*form_q=*/true, /*reference=*/1.0);
    e_ = w_basis_.rank();
    p_ = h - e_;
    // F = L Q2 [U1 U2] (m x h): Q [0; U] by the reflectors from the last one (Q = H_0 ... H_{nv-1}),
    // then L; then orthonormalise its two column groups separately.
    QZ_.topRows(nv_).setZero();
    QZ_.bottomRows(h) = w_basis_.Q();
    for (Index k = nv_ - 1; k >= 0; --k) {
      QZ_.bottomRows(m - k).applyHouseholderOnTheLeft(QR.col(k).tail(m - k - 1), qr.hCoeffs().coeff(k),
                                                      work_m_.data());
    }
    MultiplyByL(QZ_, F_);
    Orthonormalise(F_.leftCols(e_), E_.leftCols(e_));
    Orthonormalise(F_.rightCols(p_), Ep_.leftCols(p_));
  } else {
    e_ = 0;
    p_ = 0;
  }

  status_ = Ok();
  return status_;
}

bool ForceDistribution::TryNormalEquations() {
  const Index m = s_ + r_;
  const Index h = m - nv_;
  if (h < 0) return false;  // Gbar cannot have full row rank: the QR path names the motion
  // The rows of B stored contiguously (Bt_ = B^T) and the nonzero columns of every row (a contact
  // joins two bodies, a tendon the few it crosses): row i's are row_nz_(0..row_nnz_(i)-1, i).
  Bt_ = B_.transpose();
  for (Index i = 0; i < m; ++i) {
    int nnz = 0;
    const double* b = Bt_.col(i).data();
    int* nz = row_nz_.col(i).data();
    for (Index j = 0; j < nv_; ++j) {
      if (b[j] != 0.0) nz[nnz++] = static_cast<int>(j);
    }
    row_nnz_(i) = nnz;
  }
  // S = B^T B = sum over rows of b_i b_i^T, upper triangle written down its columns.
  S_.setZero();
  for (Index i = 0; i < m; ++i) {
    const int nnz = row_nnz_(i);
    const int* nz = row_nz_.col(i).data();
    const double* b = Bt_.col(i).data();
    for (int a = 0; a < nnz; ++a) {
      const double ba = b[nz[a]];
      double* column = S_.col(nz[a]).data();
      for (int k = 0; k <= a; ++k) column[nz[k]] += ba * b[nz[k]];
    }
  }
  llt_S_.compute(S_);
  if (llt_S_.info() != Eigen::Success) return false;
  const auto pivots = llt_S_.matrixLLT().diagonal();
  if (!(pivots.minCoeff() > 1e-5 * pivots.maxCoeff())) return false;  // cond(B) above ~1e5

  // Z = S^-1 B^T X with X = [0; Lt^T Gamma^T] = L^T Gamma_T^T; N = [-D Z; I_q] (eqs. 2.38-2.39).
  Y_.noalias() = B_.bottomRows(r_).transpose() * LtGam_;
  llt_S_.solveInPlace(Y_);
  for (Index i = 0; i < nv_; ++i) N_.row(i).head(q_) = -column_scale_(i) * Y_.row(i);
  N_.bottomRows(q_).setIdentity();
  if (!N_.allFinite()) return false;

  Index e = 0;
  if (h > 0) {
    // Q2 W = X - B Z (eq. 2.40 before the stiffness: Kbar Mx N = -L (X - B Z)), each motor's
    // column relative to its own square-root stiffness as on the QR path. Formed transposed
    // (Pt_ = P^T, Zt_ = Z^T) so that every row of B is a few contiguous axpys.
    Zt_ = Y_.transpose();
    Pt_.leftCols(s_).setZero();
    Pt_.rightCols(r_) = LtGam_.transpose();
    for (Index i = 0; i < m; ++i) {
      const int* nz = row_nz_.col(i).data();
      const double* b = Bt_.col(i).data();
      for (int a = 0; a < row_nnz_(i); ++a) Pt_.col(i).noalias() -= b[nz[a]] * Zt_.col(nz[a]);
    }
    P_ = Pt_.transpose();
    for (Index j = 0; j < q_; ++j) {
      const double norm = LtGam_.col(j).norm();
      P_.col(j) *= norm > 0.0 ? 1.0 / norm : 0.0;
    }
    p_basis_.Compute(P_, options_.rank_tolerance, /*form_q=*/false, /*reference=*/1.0);
    e = p_basis_.rank();
    if (e != h) return false;  // a preload subspace (p > 0): the QR path forms Ep
    const auto& perm = p_basis_.qr().colsPermutation().indices();
    for (Index k = 0; k < e; ++k) MultiplyByL(P_.col(perm(k)), F_.col(k));
    Orthonormalise(F_.leftCols(e), E_.leftCols(e));
  }
  gbar_rank_ = nv_;
  e_ = e;
  p_ = 0;
  normal_path_ = true;
  return true;
}

void ForceDistribution::Orthonormalise(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                       Eigen::Ref<Eigen::MatrixXd> Q) {
  // Classical Gram-Schmidt with one reorthogonalisation (columns of A independent: L Q2 U has the
  // condition number of L at most).
  for (Index j = 0; j < A.cols(); ++j) {
    auto q = Q.col(j);
    q = A.col(j);
    for (int pass = 0; pass < 2; ++pass) {
      if (j > 0) {
        work_m_.head(j).noalias() = Q.leftCols(j).transpose() * q;
        q.noalias() -= Q.leftCols(j) * work_m_.head(j);
      }
    }
    const double norm = q.norm();
    if (norm > 0.0) q /= norm;
  }
}

void ForceDistribution::ApplyWeightedRightInverse(const VectorRef& FB, Eigen::Ref<Eigen::VectorXd> out) const {
  const Index m = s_ + r_;
  if (normal_path_) {
    // Gbar_K^R FB = L B S^-1 D FB.
    work_nv2_ = column_scale_.cwiseProduct(FB);
    llt_S_.solveInPlace(work_nv2_);
    work_m3_.noalias() = B_ * work_nv2_;
    MultiplyByL(work_m3_, out);
    return;
  }
  // Gbar_K^R FB = L Q1 R^-T P^T D FB (see Update).
  const auto& qr = b_basis_.qr();
  const auto& QR = qr.matrixQR();
  const auto& perm = qr.colsPermutation().indices();
  for (Index k = 0; k < nv_; ++k) work_nv2_(k) = column_scale_(perm(k)) * FB(perm(k));
  QR.topLeftCorner(nv_, nv_).triangularView<Eigen::Upper>().transpose().solveInPlace(work_nv2_);
  work_m3_.head(nv_) = work_nv2_;
  work_m3_.tail(m - nv_).setZero();
  for (Index k = nv_ - 1; k >= 0; --k) {
    work_m3_.tail(m - k).applyHouseholderOnTheLeft(QR.col(k).tail(m - k - 1), qr.hCoeffs().coeff(k),
                                                   &householder_scratch_);
  }
  MultiplyByL(work_m3_, out);
}

void ForceDistribution::MultiplyByL(const Eigen::Ref<const Eigen::MatrixXd>& x, Eigen::Ref<Eigen::MatrixXd> out) const {
  if (stiffness_diagonal_) {
    out.noalias() = Lbar_.diagonal().asDiagonal() * x;
  } else {
    out.noalias() = Lbar_.triangularView<Eigen::Lower>() * x;
  }
}

const Eigen::MatrixXd& ForceDistribution::WeightedRightInverse() const {
  if (!gr_valid_ && ready()) {
    for (Index i = 0; i < nv_; ++i) {
      unit_nv_.setZero();
      unit_nv_(i) = 1.0;
      ApplyWeightedRightInverse(unit_nv_, GR_.col(i));
    }
    gr_valid_ = true;
  }
  return GR_;
}

DistributionStatus ForceDistribution::CheckParticularInputs(const VectorRef& FB,
                                                            Eigen::Ref<Eigen::VectorXd> fbar_p) const {
  if (fbar_p.size() != m()) return SizeMismatch("fbar", fbar_p.size(), 1, m(), 1);
  fbar_p.setZero();
  if (!ready()) {
    DistributionStatus status;
    status.code = DistributionCode::kNotReady;
    return status;
  }
  if (FB.size() != nv_) return SizeMismatch("FB", FB.size(), 1, nv_, 1);
  return Ok();
}

DistributionStatus ForceDistribution::ParticularSolution(const VectorRef& FB,
                                                         Eigen::Ref<Eigen::VectorXd> fbar_p) {
  DistributionStatus st = CheckParticularInputs(FB, fbar_p);
  if (!st.ok()) return st;
  if (!(st = FindNonFinite("FB", FB)).ok()) return st;
  ApplyWeightedRightInverse(FB, fbar_p);
  return Ok();
}

DistributionStatus ForceDistribution::ParticularSolution(const VectorRef& FB,
                                                         const VectorRef& fbar_hat,
                                                         Eigen::Ref<Eigen::VectorXd> fbar_p) {
  DistributionStatus st = CheckParticularInputs(FB, fbar_p);
  if (!st.ok()) return st;
  if (fbar_hat.size() != m()) return SizeMismatch("fbar_hat", fbar_hat.size(), 1, m(), 1);
  if (!(st = FindNonFinite("FB", FB)).ok()) return st;
  if (!(st = FindNonFinite("fbar_hat", fbar_hat)).ok()) return st;
  // fbar_p = fbar^ + Gbar_K^R (FB - Gbar fbar^).
  work_nv_ = FB;
  work_nv_.noalias() -= Gbar_ * fbar_hat;
  ApplyWeightedRightInverse(work_nv_, work_m2_);
  fbar_p = fbar_hat + work_m2_;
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
