// Orthonormal bases of range(A) and of its orthogonal complement null(A^T) for a fixed-shape
// matrix A, by column-pivoted Householder QR with a relative rank tolerance. Sized once; Compute
// never allocates (Q is formed reflector by reflector, not by Eigen's blocked evaluation).
//
// Rank: the number of diagonal entries of R with |R_kk| > tolerance * max(|R_00|, reference)
// (with column pivoting |R_00| is the largest column norm). reference = 0 gives a purely relative
// test; a caller that has scaled the columns of A to a known size passes that size, so that a
// matrix whose columns are all round-off (relative to the scale) has rank 0, not full rank.
#pragma once

#include <Eigen/Core>
#include <Eigen/QR>

namespace biomorph {

// A view of consecutive columns of a const MatrixXd (what leftCols/rightCols return).
using ColumnBlock = Eigen::Block<const Eigen::MatrixXd, Eigen::Dynamic, Eigen::Dynamic, true>;

class OrthonormalBasis {
 public:
  OrthonormalBasis() { Resize(0, 0); }
  OrthonormalBasis(Eigen::Index rows, Eigen::Index cols) { Resize(rows, cols); }

  // Allocates for rows x cols matrices.
  void Resize(Eigen::Index rows, Eigen::Index cols);

  // Factor A (rows x cols as sized; throws std::invalid_argument otherwise). form_q = false skips
  // forming Q (only rank() is then valid).
  void Compute(const Eigen::Ref<const Eigen::MatrixXd>& A, double tolerance, bool form_q = true,
               double reference = 0.0);

  Eigen::Index rows() const { return rows_; }
  Eigen::Index cols() const { return cols_; }
  Eigen::Index rank() const { return rank_; }

  // Orthonormal basis of range(A): rows x rank.
  ColumnBlock Range() const { return Q_.leftCols(rank_); }
  // Orthonormal basis of range(A)^perp = null(A^T): rows x (rows - rank).
  ColumnBlock Complement() const { return Q_.rightCols(rows_ - rank_); }
  // The full orthogonal factor (rows x rows).
  const Eigen::MatrixXd& Q() const { return Q_; }
  // The factorisation A P = Q R itself (R in the upper triangle of qr().matrixQR(), P =
  // qr().colsPermutation()).
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd>& qr() const { return qr_; }

 private:
  Eigen::Index rows_ = 0, cols_ = 0, rank_ = 0;
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr_;
  Eigen::MatrixXd Q_;
  Eigen::VectorXd work_;
};

}  // namespace biomorph
