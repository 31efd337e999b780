// Force distribution (thesis 2.7, eqs. 2.32-2.48). See force_distribution.h for the conventions.
#include "controller/distribution/force_distribution.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <utility>
#include <string>

#include "controller/linalg/axpy.h"
#include "controller/linalg/small_cholesky.h"
#include "plugin/geometry/double2.h"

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

// True when every entry of A is finite: x * 0 is 0 for a finite x and NaN for an infinite or NaN
// one, so one vectorised sum per column decides.
bool AllFinite(const Eigen::Ref<const Eigen::MatrixXd>& A) {
  double sum = 0.0;
  for (Eigen::Index j = 0; j < A.cols(); ++j) sum += (A.col(j).array() * 0.0).sum();
  return sum == 0.0;
}

// The smallest pivot of the fast path's factorisations, relative (see force_distribution.h).
constexpr double kNormalPivotRatio = 1e-5;

// The smallest pivot of the motor responses' Gram factor (columns of unit scale) for which the fast
// path forms E by Cholesky QR: its loss of orthogonality, about eps / pivot^2, stays below ~1e-13.
constexpr double kCholeskyQRPivot = 0.05;

// The first non-finite entry (column-major order) of A, or an ok status.
DistributionStatus FindNonFinite(const char* input, const Eigen::Ref<const Eigen::MatrixXd>& A) {
  if (AllFinite(A)) return Ok();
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

// A and B (same size) hold the same bits: equal values, and the cheap test of "unchanged" (a -0.0
// against a 0.0 reads as changed, which only costs a refactorisation).
bool SameBits(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B) {
  for (Eigen::Index j = 0; j < A.cols(); ++j) {
    if (std::memcmp(A.col(j).data(), B.col(j).data(), sizeof(double) * static_cast<size_t>(A.rows())) != 0) {
      return false;
    }
  }
  return true;
}

// Two 64-bit integers in one vector register: a lane-wise comparison of two Double2 (-1 true, 0 false).
typedef long long Long2 __attribute__((vector_size(16)));

// Column i of Gbar = [G T].
const double* InputColumn(const Eigen::Ref<const Eigen::MatrixXd>& G, const Eigen::Ref<const Eigen::MatrixXd>& T,
                          Eigen::Index i) {
  return i < G.cols() ? G.col(i).data() : T.col(i - G.cols()).data();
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
  is_hub_.assign(nv, 0);
  for (const Index k : options.hub_coordinates) {
    if (k < 0 || k >= nv || is_hub_[k]) {
      throw std::invalid_argument("ForceDistribution: option hub_coordinates lists " + std::to_string(k) +
                                  (k < 0 || k >= nv ? " (outside 0.." + std::to_string(nv - 1) + ")" : " twice"));
    }
    is_hub_[k] = 1;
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
  Gamma_.setZero(q, r);
  LtGam_.setZero(r, q);
  XtX_.setZero(q, q);
  motor_scale_.setZero(q);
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
  work_coordinates_.setZero(m);
  work_nv2_.setZero(nv);
  work_nv3_.setZero(nv);
  unit_nv_.setZero(nv);
  NQ_.setZero(nv, q);
  QZ_.setZero(m, h);
  // Factor identities once: sizes the storage and initialises every member of the LLT objects
  // (a default-sized Eigen::LLT leaves its status uninitialised, which a copy would read).
  llt_K_.compute(Eigen::MatrixXd::Identity(s, s));
  llt_Kt_.compute(Eigen::MatrixXd::Identity(r, r));
  b_basis_.Resize(m, nv);
  w_basis_.Resize(h, q);
  Bt_.setZero(nv, m);
  Sp_.setZero(nv, nv);
  arrow_ = BlockArrowCholesky(nv);
  parent_.setZero(nv);
  block_of_root_.setZero(nv);
  block_start_.setZero(nv);
  position_.setZero(nv);
  block_ends_.assign(nv, 0);
  row_nz_.setZero(nv, m);
  row_nnz_.setZero(m);
  row_values_.setZero(nv, m);
  Ypt_.setZero(q, nv);
  motor_begin_.assign(nv, 0);
  motor_end_.assign(nv, 0);
  Zp_.setZero(nv, q);
  gram_.setZero(q, q);
  gram_factor_.setZero(h, q);
  gram_diagonal_.setZero(q);
  chosen_.setZero(q);
  P_.setZero(m, h);
  gram_r_.setZero(h, h);
  Zt_.setZero(h, nv);
  Pt_.setZero(h, m);
  Btp_.setZero(nv, m);
  row_group_begin_.assign(m + 1, 0);
  segment_begin_.setZero(m);
  segment_end_.setZero(m);
  hub_segment_begin_.setZero(m);
  hub_segment_end_.setZero(m);
  block_of_position_.setZero(nv);
  banded_ = internal::BandedNullBasis(m, nv);
  tendon_gram_.setZero(r, r);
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
  DistributionStatus st;
  // G's and T's sizes here, their entries on the pass that copies them into Gbar (FactorGeometry).
  if (G.rows() != nv_ || G.cols() != s_) return Fail(SizeMismatch("G", G.rows(), G.cols(), nv_, s_));
  if (T.rows() != nv_ || T.cols() != r_) return Fail(SizeMismatch("T", T.rows(), T.cols(), nv_, r_));
  constants_accepted_ = false;
  // The stiffnesses and the motor map are usually the same every step: bit for bit the last
  // accepted ones (Kbar_, Gamma_, checked then) they are finite, and they are checked and factored
  // only when they differ.
  const bool same_stiffness = stiffness_factored_ && K.rows() == s_ && K.cols() == s_ && Kt.rows() == r_ &&
                              Kt.cols() == r_ && SameBits(K, Kbar_.topLeftCorner(s_, s_)) &&
                              SameBits(Kt, Kbar_.bottomRightCorner(r_, r_));
  const bool same_motors = same_stiffness && motors_factored_ && Gamma.rows() == q_ && Gamma.cols() == r_ &&
                           SameBits(Gamma, Gamma_);
  if (!same_stiffness) {
    if (!(st = CheckInput("K", K, s_, s_)).ok()) return Fail(st);
    if (!(st = CheckInput("Kt", Kt, r_, r_)).ok()) return Fail(st);
  }
  if (!same_motors && !(st = CheckInput("Gamma", Gamma, q_, r_)).ok()) return Fail(st);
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

  gr_valid_ = mx_valid_ = n_valid_ = false;
  // Lt^T Gamma^T (r x q): X = L^T Gamma_T^T = [0; Lt^T Gamma^T], the motor columns both paths use,
  // and X^T X; like the stiffnesses, formed again only when Gamma (or Kt) changed.
  if (!same_motors) {
    Gamma_ = Gamma;
    LtGam_.noalias() = llt_Kt_.matrixU() * Gamma.transpose();
    XtX_.noalias() = LtGam_.transpose() * LtGam_;
    for (Index j = 0; j < q_; ++j) motor_scale_(j) = XtX_(j, j) > 0.0 ? 1.0 / std::sqrt(XtX_(j, j)) : 0.0;
    // Do the motors move every tendon independently? The Cholesky of Lt^T Gamma^T's normalised
    // row Gram matrix, each pivot against the unit scale (the banded basis's premise).
    tendon_gram_.noalias() = LtGam_ * LtGam_.transpose();
    motors_cover_tendons_ = (tendon_gram_.diagonal().array() > 0.0).all();
    if (motors_cover_tendons_) {
      work_coordinates_.head(r_) = tendon_gram_.diagonal().cwiseSqrt().cwiseInverse();
      tendon_gram_ = work_coordinates_.head(r_).asDiagonal() * tendon_gram_ * work_coordinates_.head(r_).asDiagonal();
      motors_cover_tendons_ = SmallCholeskyInPlace(tendon_gram_, kNormalPivotRatio);
    }
    motors_factored_ = true;
  }
  constants_accepted_ = true;
  return FactorGeometry(G, T);
}

DistributionStatus ForceDistribution::UpdateGeometry(const MatrixRef& G, const MatrixRef& T) {
  if (!constants_accepted_) {
    DistributionStatus status;
    status.code = DistributionCode::kNotReady;
    return Fail(status);
  }
  if (G.rows() != nv_ || G.cols() != s_) return Fail(SizeMismatch("G", G.rows(), G.cols(), nv_, s_));
  if (T.rows() != nv_ || T.cols() != r_) return Fail(SizeMismatch("T", T.rows(), T.cols(), nv_, r_));
  gr_valid_ = mx_valid_ = n_valid_ = false;
  return FactorGeometry(G, T);
}

DistributionStatus ForceDistribution::FactorGeometry(const MatrixRef& G, const MatrixRef& T) {
  const Index m = s_ + r_;
  const Index h = m - nv_;  // dimension of the internal forces when Gbar has full row rank
  const double tol = options_.rank_tolerance;
  DistributionStatus st;

  // B = L^T Gbar^T D with unit columns (column i: the stiffness-weighted row i of Gbar, so the
  // units of the generalized coordinates drop out), held before the scaling as Bt = Gbar L (the
  // rows of B contiguous; D is applied where B is read: the fast path's permuted copy, the QR
  // path's B); its column-pivoted QR B = Q R P^T gives the rank. Diagonal stiffnesses (the usual
  // case: one spring per component) give a diagonal L, and the product is a column scaling
  // instead of an m x m x nv matrix product.
  // One pass over G and T (Gbar = [G T], eq. 2.32) for the squared row norms of Bt and the count
  // of Bt's nonzeros (its products only at the last pattern's entries while B keeps that pattern:
  // NormsOverPattern; a non-finite entry of G or T makes its row's norm non-finite: L is finite
  // with a positive diagonal). With diagonal stiffnesses Bt's column i is L_ii Gbar's and neither
  // is copied here: the fast path reads them at the pattern's entries, and Gbar and Bt are formed
  // densely for a new pattern or the QR path (FormBt) or on demand (Gbar()); otherwise both are
  // formed here.
  work_nv_.setZero();
  gbar_formed_ = bt_formed_ = false;
  if (stiffness_diagonal_) {
    if (!(pattern_valid_ && NormsOverPattern(G, T))) DenseNormsAndCount(G, T);
  } else {
    FormGbar(G, T);
    Bt_.noalias() = Gbar_ * Lbar_.triangularView<Eigen::Lower>();
    b_nonzeros_ = 0;
    for (Index i = 0; i < m; ++i) {
      work_nv_ += Bt_.col(i).cwiseAbs2();
      for (Index k = 0; k < nv_; ++k) b_nonzeros_ += Bt_(k, i) != 0.0;
    }
    bt_formed_ = true;
  }
  if (!work_nv_.allFinite()) {  // name the first non-finite entry (none: a norm overflowed)
    FormGbar(G, T);
    if (!(st = FindNonFinite("G", G)).ok()) return Fail(st);
    if (!(st = FindNonFinite("T", T)).ok()) return Fail(st);
  }
  for (Index k = 0; k < nv_; ++k) {
    const double norm = std::sqrt(work_nv_(k));
    column_scale_(k) = norm > 0.0 ? 1.0 / norm : 0.0;
  }
  normal_path_ = banded_path_ = motors_projected_ = false;
  if (options_.method == ForceDistributionMethod::kAuto && TryNormalEquations(G, T)) {
    status_ = Ok();
    return status_;
  }
  FormBt(G, T);
  B_.noalias() = Bt_.transpose() * column_scale_.asDiagonal();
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
  n_valid_ = true;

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
    // then L.
    QZ_.topRows(nv_).setZero();
    QZ_.bottomRows(h) = w_basis_.Q();
    for (Index k = nv_ - 1; k >= 0; --k) {
      QZ_.bottomRows(m - k).applyHouseholderOnTheLeft(QR.col(k).tail(m - k - 1), qr.hCoeffs().coeff(k),
                                                      work_m_.data());
    }
    // Q2 [U1 U2] has orthonormal columns, so E = L Q2 U1 and Ep = L Q2 U2 are orthonormal in the
    // Kbar^-1 metric and Kbar^-1-orthogonal to each other.
    MultiplyByL(QZ_, F_);
    E_.leftCols(e_) = F_.leftCols(e_);
    Ep_.leftCols(p_) = F_.rightCols(p_);
  } else {
    e_ = 0;
    p_ = 0;
  }

  status_ = Ok();
  return status_;
}

// The squared norms of Bt's rows (work_nv_, zeroed by the caller) and Bt's nonzero count
// (b_nonzeros_), diagonal stiffnesses: one pass over every entry of G and T.
void ForceDistribution::DenseNormsAndCount(const MatrixRef& G, const MatrixRef& T) {
  // Two coordinates per vector register (the compiler left this loop scalar).
  double* __restrict norms = work_nv_.data();
  Long2 zeros = {0, 0};  // minus the count of nonzeros, per lane (a true comparison is -1)
  const Double2 zero = {0.0, 0.0};
  Index nonzeros = 0;
  for (Index i = 0; i < s_ + r_; ++i) {
    const double* __restrict source = InputColumn(G, T, i);
    const double l = Lbar_(i, i);
    const Double2 ll = {l, l};
    Index k = 0;
    for (; k + 2 <= nv_; k += 2) {
      const Double2 y = ll * LoadDouble2(source + k);
      StoreDouble2(norms + k, LoadDouble2(norms + k) + y * y);
      zeros += y != zero;
    }
    for (; k < nv_; ++k) {
      const double y = l * source[k];
      norms[k] += y * y;
      nonzeros += y != 0.0;
    }
  }
  b_nonzeros_ = nonzeros - zeros[0] - zeros[1];
}

// The same norms and count when Bt still has the last pattern (row_nz_), read at the pattern's
// entries only; false (work_nv_ to be zeroed again) when it does not. Gbar's nonzeros are counted
// over every entry (a comparison, no product): when there are as many as the pattern has entries
// and L_ii Gbar is nonzero at each of those, Bt's nonzeros are the pattern's exactly, and the
// norms summed over the pattern (rows in the same order) are bitwise those of the dense pass,
// whose other terms are +0. A non-finite entry off the pattern counts as a nonzero, so it sends the
// update to the dense pass, which names it.
bool ForceDistribution::NormsOverPattern(const MatrixRef& G, const MatrixRef& T) {
  const Double2 zero = {0.0, 0.0};
  Long2 zeros_a = {0, 0}, zeros_b = {0, 0};  // minus the count of nonzeros, per lane
  Index nonzeros = 0;
  for (Index i = 0; i < s_ + r_; ++i) {
    const double* __restrict source = InputColumn(G, T, i);
    Index k = 0;
    for (; k + 4 <= nv_; k += 4) {
      zeros_a += LoadDouble2(source + k) != zero;
      zeros_b += LoadDouble2(source + k + 2) != zero;
    }
    for (; k < nv_; ++k) nonzeros += source[k] != 0.0;
  }
  nonzeros -= zeros_a[0] + zeros_a[1] + zeros_b[0] + zeros_b[1];
  const Index pattern_entries = row_nnz_.sum();
  if (nonzeros != pattern_entries) return false;
  double* __restrict norms = work_nv_.data();
  bool nonzero = true;
  for (Index i = 0; i < s_ + r_; ++i) {
    const double* source = InputColumn(G, T, i);
    const double l = Lbar_(i, i);
    const int* nz = row_nz_.col(i).data();
    for (int a = 0; a < row_nnz_(i); ++a) {
      const double y = l * source[nz[a]];
      norms[nz[a]] += y * y;
      nonzero &= y != 0.0;
    }
  }
  if (!nonzero) {
    work_nv_.setZero();
    return false;
  }
  b_nonzeros_ = pattern_entries;
  return true;
}

void ForceDistribution::FormGbar(const MatrixRef& G, const MatrixRef& T) {
  if (gbar_formed_) return;
  for (Index i = 0; i < s_ + r_; ++i) {
    const double* source = InputColumn(G, T, i);
    std::copy(source, source + nv_, Gbar_.col(i).data());
  }
  gbar_formed_ = true;
}

const Eigen::MatrixXd& ForceDistribution::Gbar() const {
  if (!gbar_formed_) {  // from the pattern's values (row_values_): B's pattern is Gbar's here
    Gbar_.setZero();
    for (Index i = 0; i < s_ + r_; ++i) {
      for (int a = 0; a < row_nnz_(i); ++a) Gbar_(row_nz_(a, i), i) = row_values_(a, i);
    }
    gbar_formed_ = true;
  }
  return Gbar_;
}

void ForceDistribution::FormBt(const MatrixRef& G, const MatrixRef& T) {
  if (bt_formed_) return;
  FormGbar(G, T);
  for (Index i = 0; i < s_ + r_; ++i) {
    const double l = Lbar_(i, i);
    const double* g = Gbar_.col(i).data();
    double* b = Bt_.col(i).data();
    for (Index k = 0; k < nv_; ++k) b[k] = l * g[k];
  }
  bt_formed_ = true;
}

void ForceDistribution::OrderCoordinates() {
  // Union-find: the non-hub coordinates one row of B touches are in one block.
  const Index m = s_ + r_;
  for (Index k = 0; k < nv_; ++k) parent_(k) = static_cast<int>(k);
  auto find = [this](int k) {
    while (parent_(k) != k) k = parent_(k) = parent_(parent_(k));
    return k;
  };
  for (Index i = 0; i < m; ++i) {
    const int* nz = row_nz_.col(i).data();
    int first = -1;
    for (int a = 0; a < row_nnz_(i); ++a) {
      if (is_hub_[nz[a]]) continue;
      if (first < 0) {
        first = find(nz[a]);
      } else {
        const int root = find(nz[a]);
        if (root != first) parent_(root) = first;
      }
    }
  }
  // Blocks in the order of their smallest coordinate, coordinates ascending within a block, the
  // hub last: count the blocks' sizes, then place.
  block_of_root_.setConstant(-1);
  block_start_.setZero();
  Index blocks = 0, hub = 0;
  for (Index k = 0; k < nv_; ++k) {
    if (is_hub_[k]) {
      ++hub;
      continue;
    }
    const int root = find(static_cast<int>(k));
    if (block_of_root_(root) < 0) block_of_root_(root) = static_cast<int>(blocks++);
    ++block_start_(block_of_root_(root));
  }
  Index end = 0;
  for (Index b = 0; b < blocks; ++b) {
    const int size = block_start_(b);
    block_start_(b) = static_cast<int>(end);
    end += size;
    block_ends_[b] = end;
  }
  block_count_ = blocks;
  Index next_hub = nv_ - hub;
  for (Index k = 0; k < nv_; ++k) {
    if (is_hub_[k]) {
      block_of_position_(next_hub) = -1;
      position_(k) = static_cast<int>(next_hub++);
    } else {
      const int b = block_of_root_(find(static_cast<int>(k)));
      block_of_position_(block_start_(b)) = b;
      position_(k) = block_start_(b)++;
    }
  }
}

// Inlined into the fast path, where its zeroing and sums join the surrounding loops.
[[gnu::always_inline]] inline void ForceDistribution::ProjectMotors() const {
  // Y = B^T X (X = [0; Lt^T Gamma^T] = L^T Gamma_T^T: only the tendon rows of B, and a motor's
  // column only where its tendons are), permuted and held transposed (Ypt: row j is motor j's
  // column of Y); then Ypt <- Ypt L_S^-T (Yp = L_S^-1 Y). motor_begin_ and motor_end_ bound the
  // motors whose columns touch each block, so the forward solve works on those rows in that block.
  Ypt_.setZero();
  for (Index b = 0; b < block_count_; ++b) {
    motor_begin_[b] = q_;
    motor_end_[b] = 0;
  }
  for (Index t = 0; t < r_; ++t) {
    const Index i = s_ + t;
    const double* b = Btp_.col(i).data();
    const int lo = segment_begin_(i), hi = segment_end_(i);
    const int hub_lo = hub_segment_begin_(i), hub_hi = hub_segment_end_(i);
    for (Index j = 0; j < q_; ++j) {
      const double x = LtGam_(t, j);
      if (x == 0.0) continue;
      for (int p = lo; p < hi; ++p) Ypt_(j, p) += x * b[p];
      for (int p = hub_lo; p < hub_hi; ++p) Ypt_(j, p) += x * b[p];
      if (hi > lo) {
        const int block = block_of_position_(lo);
        motor_begin_[block] = std::min(motor_begin_[block], j);
        motor_end_[block] = std::max(motor_end_[block], j + 1);
      }
    }
  }
  arrow_.RightTransposeSolveInPlace(Ypt_, motor_begin_.data(), motor_end_.data());
  motors_projected_ = true;
}

bool ForceDistribution::TryBandedBasis() {
  const Index h = s_ + r_ - nv_;
  if (!stiffness_diagonal_ || !motors_cover_tendons_ || h <= 0) return false;
  internal::PermutedRows rows;
  rows.rows = &Btp_;
  rows.segment_begin = segment_begin_.data();
  rows.segment_end = segment_end_.data();
  rows.hub_begin = hub_segment_begin_.data();
  rows.hub_end = hub_segment_end_.data();
  rows.block_of_position = block_of_position_.data();
  rows.first_tendon = s_;
  if (!banded_.Compute(rows, arrow_, block_ends_.data(), block_count_)) return false;
  // E = L U, row by row over each row's columns (L diagonal).
  const auto& U = banded_.U();
  E_.setZero();
  for (Index i = 0; i < s_ + r_; ++i) {
    const Index b = banded_.column_begin(i), w = banded_.column_end(i) - b;
    if (w > 0) E_.row(i).segment(b, w) = Lbar_(i, i) * U.row(i).segment(b, w);
  }
  return true;
}

bool ForceDistribution::TryNormalEquations(const MatrixRef& G, const MatrixRef& T) {
  const Index m = s_ + r_;
  const Index h = m - nv_;
  if (h < 0) return false;  // Gbar cannot have full row rank: the QR path names the motion
  if (h > q_) return false;  // e <= q < h: a preload subspace is left, which the QR path forms
  // The nonzero columns of every row of B (a contact joins two bodies, a tendon the few it
  // crosses): row i's are row_nz_(0..row_nnz_(i)-1, i). The pattern is the same from one update to
  // the next while the contacts and tendons are: B has the last pattern when it is nonzero at each
  // of the pattern's entries and has as many nonzeros as the pattern has entries (so none
  // elsewhere), and then the ordering and the segments are kept.
  // permute_rows: B's rows (D applied) in the permuted coordinates, each as its block segment and
  // its hub segment, written over the pattern's entries; true when each of those is nonzero (so
  // the check of the pattern's nonzeros costs no pass of its own).
  // B's entry (k, i) before D: Bt's, or L_ii Gbar's when Bt is not formed (the same product);
  // then Gbar's values on the pattern are kept (row_values_) for Gbar().
  auto permute_rows = [&]() {
    bool nonzero = true;
    for (Index i = 0; i < m; ++i) {
      const int* nz = row_nz_.col(i).data();
      double* column = Btp_.col(i).data();
      const double* source = bt_formed_ ? Bt_.col(i).data() : InputColumn(G, T, i);
      const double l = bt_formed_ ? 1.0 : Lbar_(i, i);
      double* kept = bt_formed_ ? nullptr : row_values_.col(i).data();  // Gbar's values, for Gbar()
      for (int a = 0; a < row_nnz_(i); ++a) {
        const double x = source[nz[a]];
        if (kept) kept[a] = x;
        const double v = l * x;
        nonzero &= v != 0.0;
        column[position_(nz[a])] = v * column_scale_(nz[a]);
      }
    }
    return nonzero;
  };
  bool same_pattern = pattern_valid_ && b_nonzeros_ == row_nnz_.sum() && permute_rows();
  if (!same_pattern) {
    pattern_valid_ = false;
    FormBt(G, T);
    for (Index i = 0; i < m; ++i) {
      int nnz = 0;
      const double* b = Bt_.col(i).data();
      int* nz = row_nz_.col(i).data();
      for (Index j = 0; j < nv_; ++j) {  // branch-free: the pattern is data, not control flow
        nz[nnz] = static_cast<int>(j);
        nnz += b[j] != 0.0;
      }
      row_nnz_(i) = nnz;
    }
    OrderCoordinates();
    // Each row's block segment and hub segment in the permuted coordinates; the entries of Btp_
    // between a segment's nonzeros are zeroed here (the values below write only the nonzeros, the
    // rest of the column is never read).
    for (Index i = 0; i < m; ++i) {
      const int* nz = row_nz_.col(i).data();
      int lo = static_cast<int>(nv_), hi = 0, hub_lo = static_cast<int>(nv_), hub_hi = 0;
      for (int a = 0; a < row_nnz_(i); ++a) {
        const int p = position_(nz[a]);
        if (block_of_position_(p) < 0) {
          hub_lo = std::min(hub_lo, p);
          hub_hi = std::max(hub_hi, p + 1);
        } else {
          lo = std::min(lo, p);
          hi = std::max(hi, p + 1);
        }
      }
      if (hi <= lo) lo = hi = 0;
      if (hub_hi <= hub_lo) hub_lo = hub_hi = 0;
      segment_begin_(i) = lo;
      segment_end_(i) = hi;
      hub_segment_begin_(i) = hub_lo;
      hub_segment_end_(i) = hub_hi;
      double* column = Btp_.col(i).data();
      for (int p = lo; p < hi; ++p) column[p] = 0.0;
      for (int p = hub_lo; p < hub_hi; ++p) column[p] = 0.0;
    }
    // Runs of consecutive rows with the same two segments (a contact's components).
    row_group_count_ = 0;
    for (Index i = 0; i < m; ++i) {
      const bool same = i > 0 && segment_begin_(i) == segment_begin_(i - 1) && segment_end_(i) == segment_end_(i - 1) &&
                        hub_segment_begin_(i) == hub_segment_begin_(i - 1) &&
                        hub_segment_end_(i) == hub_segment_end_(i - 1);
      if (!same) row_group_begin_[row_group_count_++] = i;
    }
    row_group_begin_[row_group_count_] = m;
    pattern_valid_ = true;
    permute_rows();
  }
  // S = B^T B = sum over rows of b_i b_i^T in the permuted order: the lower triangle of each row's
  // segments' outer products (block x block, hub x block, hub x hub), the arrow's parts only.
  const Index h0 = nv_ - static_cast<Index>(options_.hub_coordinates.size());
  {  // zero the arrow's lower triangle (the blocks, their hub rows, the hub), the only entries written or read
    Index o = 0;
    for (Index b = 0; b < block_count_; o = block_ends_[b], ++b) {
      for (Index c = o; c < block_ends_[b]; ++c) {
        Sp_.col(c).segment(c, block_ends_[b] - c).setZero();
        Sp_.col(c).tail(nv_ - h0).setZero();
      }
    }
    for (Index c = h0; c < nv_; ++c) Sp_.col(c).tail(nv_ - c).setZero();
  }
  // A run of rows with the same segments adds to each column of the lower triangle the combination
  // of its rows, held in registers across them; every entry takes the rows in ascending order, as
  // row by row would.
  const Index stride = Btp_.outerStride();
  for (Index g = 0; g < row_group_count_; ++g) {
    const Index i = row_group_begin_[g], count = row_group_begin_[g + 1] - i;
    const double* b = Btp_.col(i).data();
    const int lo = segment_begin_(i), hi = segment_end_(i);
    const int hub_lo = hub_segment_begin_(i), hub_hi = hub_segment_end_(i);
    for (int c = lo; c < hi; ++c) {
      double* column = Sp_.col(c).data();
      AddCombination(b + c, stride, b + c, stride, count, column + c, hi - c);
      AddCombination(b + c, stride, b + hub_lo, stride, count, column + hub_lo, hub_hi - hub_lo);
    }
    for (int c = hub_lo; c < hub_hi; ++c) {
      AddCombination(b + c, stride, b + c, stride, count, Sp_.col(c).data() + c, hub_hi - c);
    }
  }
  arrow_.SetStructure(block_ends_.data(), block_count_);
  if (!arrow_.Compute(Sp_)) return false;
  if (!(arrow_.min_pivot() > kNormalPivotRatio * arrow_.max_pivot())) return false;  // cond(B) above ~1e5

  if (options_.basis == ForceDistributionBasis::kBanded && TryBandedBasis()) {
    gbar_rank_ = nv_;
    e_ = h;
    p_ = 0;
    normal_path_ = banded_path_ = true;
    return true;
  }
  ProjectMotors();

  if (h > 0) {
    // P = X - B Z = Q2 W (Z = S^-1 Y; eq. 2.40 before the stiffness: Kbar Mx N = -L P), each column
    // relative to its motor's own square-root stiffness |X_j| as on the QR path. Its Gram matrix
    // P^T P = X^T X - Y^T S^-1 Y = X^T X - Yp^T Yp: the lower triangle of X^T X less the outer
    // products of Ypt's columns, each block's over its motors (two motors of different blocks meet
    // in the hub only) and the hub's over all. The diagonally pivoted Cholesky of that chooses P's
    // columns in the order of P's column-pivoted QR (the largest remaining norm; ties to the first,
    // columns swapped as the QR swaps them).
    for (Index j = 0; j < q_; ++j) gram_.col(j).tail(q_ - j) = XtX_.col(j).tail(q_ - j);
    // Column j of the lower triangle less sum_p Ypt(j, p) Ypt(j.., p) over coordinates begin..end-1
    // (motors j..end_motor-1), held in registers across the sum; each entry takes the coordinates'
    // terms in ascending order, the blocks' before the hub's.
    const Index ypt_stride = Ypt_.outerStride();
    auto subtract_coordinates = [&](Index begin, Index end, Index j, Index end_motor) {
      const double* y = Ypt_.data() + j + begin * ypt_stride;
      SubtractCombination(y, ypt_stride, y, ypt_stride, end - begin, &gram_(j, j), end_motor - j);
    };
    {
      Index o = 0;
      for (Index b = 0; b < block_count_; o = block_ends_[b], ++b) {
        for (Index j = motor_begin_[b]; j < motor_end_[b]; ++j) subtract_coordinates(o, block_ends_[b], j, motor_end_[b]);
      }
      for (Index j = 0; j < q_; ++j) subtract_coordinates(h0, nv_, j, q_);
    }
    for (Index j = 0; j < q_; ++j) {
      for (Index i = j; i < q_; ++i) gram_(i, j) = gram_(j, i) = gram_(i, j) * motor_scale_(i) * motor_scale_(j);
      chosen_(j) = static_cast<int>(j);
    }
    gram_diagonal_ = gram_.diagonal();
    for (Index k = 0; k < h; ++k) {
      Index biggest = k;
      double largest = -std::numeric_limits<double>::infinity();
      for (Index j = k; j < q_; ++j) {
        const double d = gram_diagonal_(chosen_(j));
        if (d > largest) {
          largest = d;
          biggest = j;
        }
      }
      std::swap(chosen_(k), chosen_(biggest));
      const int c = chosen_(k);
      // |R_kk| against the unit scale of the normalised columns (the QR path's reference).
      if (!(largest > kNormalPivotRatio * kNormalPivotRatio)) return false;  // a preload force, or nearly
      const double pivot = std::sqrt(largest);
      gram_factor_(k, c) = pivot;
      for (Index j = k + 1; j < q_; ++j) {
        const int o = chosen_(j);
        double v = gram_(o, c);
        if (k > 0) v -= gram_factor_.col(o).head(k).dot(gram_factor_.col(c).head(k));
        v /= pivot;
        gram_factor_(k, o) = v;
        gram_diagonal_(o) -= v * v;
      }
    }
    // Z of the h chosen columns (S^-1 Y = L_S^-T Yp), held transposed (Zt = Z^T: Zt <- Zt L_S^-1),
    // then P of those: P^T(:, i) = X^T(:, i) - Zt b_i over row i's two segments.
    auto Zt = Zt_.topRows(h);
    for (Index k = 0; k < h; ++k) Zt.row(k) = Ypt_.row(chosen_(k));
    arrow_.RightSolveInPlace(Zt);
    for (Index i = 0; i < m; ++i) {
      const double* b = Btp_.col(i).data();
      double* pt = Pt_.col(i).data();
      if (i >= s_) {
        for (Index k = 0; k < h; ++k) pt[k] = LtGam_(i - s_, chosen_(k));
      } else {
        for (Index k = 0; k < h; ++k) pt[k] = 0.0;
      }
      // Zt b_i by one matrix-vector product per segment (the zeros inside a segment cost less than
      // per-entry axpys would).
      Eigen::Map<Eigen::VectorXd> column(pt, h);
      auto subtract = [&](int begin, int end) {
        if (end <= begin) return;
        column.noalias() -= Zt.middleCols(begin, end - begin) * Eigen::Map<const Eigen::VectorXd>(b + begin, end - begin);
      };
      subtract(segment_begin_(i), segment_end_(i));
      subtract(hub_segment_begin_(i), hub_segment_end_(i));
    }
    // E = L Q with Q an orthonormal basis of range(P_sel) in pivot order (the thin QR P~ = Q R of
    // the chosen columns relative to their motors, positive diagonal), so E^T Kbar^-1 E = I. R is
    // the pivoted Cholesky factor above (R^T R = P~^T P~, R(l, k) = gram_factor_(l, chosen_(k))),
    // and Q = P~ R^-1 (Cholesky QR) when every pivot is well above the Gram matrix's round-off
    // (the loss of orthogonality is about eps / pivot^2); otherwise Gram-Schmidt forms Q.
    auto P = P_.leftCols(h);
    double smallest_pivot = std::numeric_limits<double>::infinity();
    auto R = gram_r_.topLeftCorner(h, h);
    for (Index k = 0; k < h; ++k) {
      P.col(k).noalias() = motor_scale_(chosen_(k)) * Pt_.row(k).transpose();
      R.col(k).head(k + 1) = gram_factor_.col(chosen_(k)).head(k + 1);
      smallest_pivot = std::min(smallest_pivot, R(k, k));
    }
    if (smallest_pivot > kCholeskyQRPivot) {
      for (Index k = 0; k < h; ++k) {  // Q_k = (P_k - sum_{l<k} Q_l R(l, k)) / R(k, k), Q_l in P's first columns
        auto column = P.col(k);
        if (k > 0) SubtractCombination(&R(0, k), 1, P.data(), P.outerStride(), k, column.data(), m);
        column *= 1.0 / R(k, k);
      }
      MultiplyByL(P, E_.leftCols(h));
    } else {
      Orthonormalise(P, F_.leftCols(h));
      MultiplyByL(F_.leftCols(h), E_.leftCols(h));
    }
  }
  gbar_rank_ = nv_;
  e_ = h;
  p_ = 0;
  normal_path_ = true;
  return true;
}

void ForceDistribution::Orthonormalise(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                       Eigen::Ref<Eigen::MatrixXd> Q) {
  // Classical Gram-Schmidt, reorthogonalised when the projection cancelled more than half of the
  // column's length (|q| < |a| / sqrt(2): the criterion of Daniel, Gragg, Kaufman and Stewart, under
  // which "twice is enough"); columns of A independent (L Q2 U has the condition number of L at most).
  for (Index j = 0; j < A.cols(); ++j) {
    auto q = Q.col(j);
    q = A.col(j);
    double norm = q.norm();
    for (int pass = 0; pass < 2 && j > 0; ++pass) {
      const double before = norm;
      work_m_.head(j).noalias() = Q.leftCols(j).transpose() * q;
      q.noalias() -= Q.leftCols(j) * work_m_.head(j);
      norm = q.norm();
      if (norm * norm >= 0.5 * before * before) break;
    }
    if (norm > 0.0) q /= norm;
  }
}

void ForceDistribution::ApplyWeightedRightInverse(const VectorRef& FB, Eigen::Ref<Eigen::VectorXd> out) const {
  const Index m = s_ + r_;
  if (normal_path_) {
    // Gbar_K^R FB = L B S^-1 D FB (S^-1 in the block-arrow order).
    for (Index k = 0; k < nv_; ++k) work_nv3_(position_(k)) = column_scale_(k) * FB(k);
    arrow_.SolveInPlace(work_nv3_);
    const double* x = work_nv3_.data();
    for (Index i = 0; i < m; ++i) {  // B x over row i's two segments
      const double* b = Btp_.col(i).data();
      double v = 0.0;
      for (int p = segment_begin_(i); p < segment_end_(i); ++p) v += b[p] * x[p];
      for (int p = hub_segment_begin_(i); p < hub_segment_end_(i); ++p) v += b[p] * x[p];
      work_m3_(i) = v;
    }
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

const Eigen::MatrixXd& ForceDistribution::MotionMatrix() const {
  if (!mx_valid_ && ready()) {
    // Mx = -[Gbar^T | Gamma_T^T], Gamma_T = [0 Gamma] (eq. 2.33 with the passive sign).
    Mx_.leftCols(nv_) = -Gbar().transpose();
    Mx_.rightCols(q_).topRows(s_).setZero();
    Mx_.rightCols(q_).bottomRows(r_) = -Gamma_.transpose();
    mx_valid_ = true;
  }
  return Mx_;
}

const Eigen::MatrixXd& ForceDistribution::NullSpace() const {
  if (!n_valid_ && ready() && normal_path_) {
    // N = [-D Z; I_q], Z = S^-1 B^T X = L_S^-T Yp for every motor (eqs. 2.38-2.39).
    if (!motors_projected_) ProjectMotors();
    Zp_ = Ypt_.transpose();
    arrow_.BackwardInPlace(Zp_);
    for (Index k = 0; k < nv_; ++k) N_.row(k).head(q_) = -column_scale_(k) * Zp_.row(position_(k));
    N_.bottomRows(q_).setIdentity();
    n_valid_ = true;
  }
  return N_;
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
  work_nv_.noalias() -= Gbar() * fbar_hat;
  ApplyWeightedRightInverse(work_nv_, work_m2_);
  fbar_p = fbar_hat + work_m2_;
  return Ok();
}

void ForceDistribution::InternalCoordinates(const VectorRef& f, Eigen::Ref<Eigen::VectorXd> y) const {
  if (!ready() || f.size() != m() || y.size() != e_) {
    y.setZero();
    return;
  }
  // Kbar^-1 f = L^-T L^-1 f, then y = E^T Kbar^-1 f.
  Eigen::VectorXd& w = work_coordinates_;
  if (stiffness_diagonal_) {
    w = f.cwiseQuotient(Kbar_.diagonal());
  } else {
    w = f;
    Lbar_.triangularView<Eigen::Lower>().solveInPlace(w);
    Lbar_.triangularView<Eigen::Lower>().transpose().solveInPlace(w);
  }
  if (banded_path_) {  // E = L U: y = (U^T U)^-1 U^T L^-1 f
    w = f.cwiseQuotient(Lbar_.diagonal());
    banded_.Coordinates(w, y);
    return;
  }
  y.noalias() = E_.leftCols(e_).transpose() * w;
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
