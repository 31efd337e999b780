// Cholesky factorisation in place of a small dense symmetric matrix, with a pivot test: for the
// few-row Gram matrices of the force distribution's checks and bases (the arrow-structured normal
// equations use block_arrow_cholesky.h). Neither function allocates.
#pragma once

#include <cmath>

#include <Eigen/Core>

namespace biomorph {

// A = L L^T in place, L in the lower triangle of A (n x n; only the lower triangle is read). False
// when a pivot is at or below min_pivot (A is then partly overwritten).
inline bool SmallCholeskyInPlace(Eigen::Ref<Eigen::MatrixXd> A, double min_pivot) {
  const Eigen::Index n = A.rows();
  for (Eigen::Index j = 0; j < n; ++j) {
    double d = A(j, j);
    for (Eigen::Index k = 0; k < j; ++k) d -= A(j, k) * A(j, k);
    if (!(d > min_pivot * min_pivot)) return false;
    const double pivot = std::sqrt(d);
    A(j, j) = pivot;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      double v = A(i, j);
      for (Eigen::Index k = 0; k < j; ++k) v -= A(i, k) * A(j, k);
      A(i, j) = v / pivot;
    }
  }
  return true;
}

// x <- (L L^T)^-1 x with L in the lower triangle of `factor` (SmallCholeskyInPlace's result).
inline void SmallCholeskySolve(const Eigen::Ref<const Eigen::MatrixXd>& factor, Eigen::Ref<Eigen::VectorXd> x) {
  factor.triangularView<Eigen::Lower>().solveInPlace(x);
  factor.triangularView<Eigen::Lower>().transpose().solveInPlace(x);
}

}  // namespace biomorph
