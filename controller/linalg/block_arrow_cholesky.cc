// See block_arrow_cholesky.h.
#include "controller/linalg/block_arrow_cholesky.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "controller/linalg/axpy.h"

namespace biomorph {
namespace {

// In-place dense Cholesky of the diagonal block L(o..e-1, o..e-1) (lower triangle holds the matrix
// on entry, the factor on return; left-looking, column by column: column j less the combination of
// the columns before it, held in registers across them, two columns per term). False at a
// non-positive pivot.
bool FactorDiagonalBlock(Eigen::MatrixXd& L, Eigen::Index o, Eigen::Index e, double* min_pivot,
                         double* max_pivot) {
  const Eigen::Index ld = L.outerStride();
  for (Eigen::Index j = o; j < e; ++j) {
    double* column = &L(j, j);
    const Eigen::Index length = e - j;
    SubtractCombinationInPairs(&L(j, o), ld, &L(j, o), ld, j - o, column, length);
    const double d = column[0];
    if (!(d > 0.0) || !std::isfinite(d)) return false;
    const double pivot = std::sqrt(d);
    column[0] = pivot;
    const double inverse = 1.0 / pivot;
    for (Eigen::Index i = 1; i < length; ++i) column[i] *= inverse;
    *min_pivot = std::min(*min_pivot, pivot);
    *max_pivot = std::max(*max_pivot, pivot);
  }
  return true;
}

// x <- L_b^-1 x and x <- L_b^-T x for the diagonal block at o of size n (x: n entries).
void LowerSolve(const Eigen::MatrixXd& L, Eigen::Index o, Eigen::Index n, double* __restrict x) {
  // Two columns of L per pass over x (half the loads and stores of x).
  Eigen::Index j = 0;
  for (; j + 1 < n; j += 2) {
    const double* __restrict c0 = &L(o + j, o + j);
    const double* __restrict c1 = &L(o + j + 1, o + j + 1);
    const double v0 = x[j] /= c0[0];
    const double v1 = x[j + 1] = (x[j + 1] - v0 * c0[1]) / c1[0];
    if (v0 == 0.0 && v1 == 0.0) continue;
    SubtractScaled2(v0, c0 + 2, v1, c1 + 1, x + j + 2, n - j - 2);
  }
  if (j < n) x[j] /= L(o + j, o + j);
}
void LowerTransposeSolve(const Eigen::MatrixXd& L, Eigen::Index o, Eigen::Index n, double* __restrict x) {
  for (Eigen::Index j = n - 1; j >= 0; --j) {
    const double* column = &L(o + j, o + j);
    double v = x[j];
    for (Eigen::Index i = j + 1; i < n; ++i) v -= column[i - j] * x[i];
    x[j] = v / column[0];
  }
}

}  // namespace

BlockArrowCholesky::BlockArrowCholesky(Index n) : n_(n) {
  if (n < 0) throw std::invalid_argument("BlockArrowCholesky: negative size " + std::to_string(n));
  ends_.assign(static_cast<size_t>(std::max<Index>(n, 1)), 0);
  L_.setZero(n, n);
  const Index one_block = n;
  SetStructure(&one_block, n > 0 ? 1 : 0);
}

void BlockArrowCholesky::SetStructure(const Index* block_ends, Index count) {
  if (count < 0 || count > n_) {
    throw std::invalid_argument("BlockArrowCholesky: " + std::to_string(count) + " blocks for size " +
                                std::to_string(n_));
  }
  Index previous = 0;
  for (Index b = 0; b < count; ++b) {
    if (block_ends[b] <= previous || block_ends[b] > n_) {
      throw std::invalid_argument("BlockArrowCholesky: block " + std::to_string(b) + " ends at " +
                                  std::to_string(block_ends[b]) + " (after " + std::to_string(previous) +
                                  ", at most " + std::to_string(n_) + ")");
    }
    if (b >= block_count_ || ends_[b] != block_ends[b]) structure_changed_ = true;
    ends_[b] = previous = block_ends[b];
  }
  if (count != block_count_) structure_changed_ = true;
  block_count_ = count;
  hub_begin_ = previous;
}

bool BlockArrowCholesky::Compute(const Eigen::Ref<const Eigen::MatrixXd>& S) {
  if (S.rows() != n_ || S.cols() != n_) {
    throw std::invalid_argument("BlockArrowCholesky::Compute: matrix is " + std::to_string(S.rows()) + " x " +
                                std::to_string(S.cols()) + ", sized for " + std::to_string(n_));
  }
  if (structure_changed_) {
    L_.setZero();  // entries outside the new arrow are never written
    structure_changed_ = false;
  }
  min_pivot_ = std::numeric_limits<double>::infinity();
  max_pivot_ = 0.0;
  const Index h0 = hub_begin_, nh = n_ - hub_begin_;
  // The hub's own block: S_h, then minus M_b M_b^T for every block.
  for (Index c = h0; c < n_; ++c) L_.col(c).segment(c, n_ - c) = S.col(c).segment(c, n_ - c);
  Index o = 0;
  for (Index b = 0; b < block_count_; o = ends_[b], ++b) {
    const Index e = ends_[b];
    // L_b = chol(S_b).
    for (Index c = o; c < e; ++c) L_.col(c).segment(c, e - c) = S.col(c).segment(c, e - c);
    if (!FactorDiagonalBlock(L_, o, e, &min_pivot_, &max_pivot_)) return false;
    if (nh == 0) continue;
    // M_b = C_b L_b^-T, column by column (M_b L_b^T = C_b: M(:, j) = (C(:, j) - sum_{k<j} M(:, k)
    // L_b(j, k)) / L_b(j, j)), then S_h -= M_b M_b^T.
    // Each column held in registers across the sum over k (the terms in ascending k).
    const Index ld = L_.outerStride();
    for (Index j = o; j < e; ++j) {
      double* m = &L_(h0, j);
      const double* c = S.col(j).data() + h0;
      for (Index i = 0; i < nh; ++i) m[i] = c[i];
      SubtractCombination(&L_(j, o), ld, &L_(h0, o), ld, j - o, m, nh);
      const double inverse = 1.0 / L_(j, j);
      for (Index i = 0; i < nh; ++i) m[i] *= inverse;
    }
    for (Index c = 0; c < nh; ++c) {
      SubtractCombination(&L_(h0 + c, o), ld, &L_(h0 + c, o), ld, e - o, &L_(h0 + c, h0 + c), nh - c);
    }
  }
  return FactorDiagonalBlock(L_, h0, n_, &min_pivot_, &max_pivot_);
}

void BlockArrowCholesky::ForwardInPlace(Eigen::Ref<Eigen::MatrixXd> X) const {
  const Index h0 = hub_begin_, nh = n_ - hub_begin_;
  for (Index c = 0; c < X.cols(); ++c) {
    double* x = X.col(c).data();
    Index o = 0;
    for (Index b = 0; b < block_count_; o = ends_[b], ++b) {
      const Index nb = ends_[b] - o;
      double* xb = x + o;
      Index first = 0;
      while (first < nb && xb[first] == 0.0) ++first;
      if (first == nb) continue;  // L_b^-1 0 = 0 and M_b 0 = 0
      LowerSolve(L_, o + first, nb - first, xb + first);  // the leading zeros stay zero
      if (nh == 0) continue;  // no hub: no M_b to apply (and no row h0 to address)
      double* xh = x + h0;
      for (Index j = first; j < nb; ++j) {
        const double v = xb[j];
        if (v == 0.0) continue;
        SubtractScaled(v, &L_(h0, o + j), xh, nh);
      }
    }
    if (nh > 0) LowerSolve(L_, h0, nh, x + h0);
  }
}

void BlockArrowCholesky::BackwardInPlace(Eigen::Ref<Eigen::MatrixXd> X) const {
  const Index h0 = hub_begin_, nh = n_ - hub_begin_;
  for (Index c = 0; c < X.cols(); ++c) {
    double* x = X.col(c).data();
    if (nh > 0) LowerTransposeSolve(L_, h0, nh, x + h0);
    const double* xh = x + h0;
    Index o = 0;
    for (Index b = 0; b < block_count_; o = ends_[b], ++b) {
      const Index nb = ends_[b] - o;
      double* xb = x + o;
      for (Index j = 0; nh > 0 && j < nb; ++j) {
        const double* mj = &L_(h0, o + j);
        double v = xb[j];
        for (Index i = 0; i < nh; ++i) v -= mj[i] * xh[i];
        xb[j] = v;
      }
      LowerTransposeSolve(L_, o, nb, xb);
    }
  }
}

void BlockArrowCholesky::RightSolveInPlace(Eigen::Ref<Eigen::MatrixXd> Y) const {
  // Z L = Y column by column from the last: Z(:, j) = (Y(:, j) - sum_{i > j} Z(:, i) L(i, j)) / L(j, j),
  // the i > j of a block column being the block's own rows and the hub.
  const Index h0 = hub_begin_;
  auto column_step = [&](Index j, Index end) {  // rows i of L below j: j+1..end-1 and the hub
    auto z = Y.col(j);
    const double* l = L_.col(j).data();
    // Z(:, j) -= Z(:, i..) L(i.., j) over a contiguous run of rows i.
    auto subtract = [&](Index begin, Index stop) {
      if (stop <= begin) return;
      SubtractCombination(l + begin, 1, &Y(0, begin), Y.outerStride(), stop - begin, z.data(), Y.rows());
    };
    subtract(j + 1, end);
    if (end <= h0) subtract(h0, n_);
    z *= 1.0 / l[j];
  };
  for (Index j = n_ - 1; j >= h0; --j) column_step(j, n_);
  Index o = 0;
  for (Index b = 0; b < block_count_; o = ends_[b], ++b) {
    for (Index j = ends_[b] - 1; j >= o; --j) column_step(j, ends_[b]);
  }
}

void BlockArrowCholesky::RightTransposeSolveInPlace(Eigen::Ref<Eigen::MatrixXd> Y, const Index* row_begin,
                                                    const Index* row_end) const {
  // Column j of Y holds coordinate j of every right-hand side: y_j <- (y_j - sum_{t < j} L(j, t) y_t)
  // / L(j, j), t running over j's own block and, for a hub column, every block and the hub before it.
  const Index h0 = hub_begin_, stride = Y.outerStride();
  double* y = Y.data();
  // y_j[0..len) -= sum_{t = begin..end-1} L(j, t) y_t[0..len) (offset: the first row).
  auto subtract_run = [&](Index j, Index begin, Index end, Index offset, Index len) {
    if (end <= begin) return;
    SubtractCombination(&L_(j, begin), n_, y + begin * stride + offset, stride, end - begin, y + j * stride + offset, len);
  };
  auto scale = [&](Index j, Index offset, Index len) {
    double* target = y + j * stride + offset;
    const double inverse = 1.0 / L_(j, j);
    for (Index i = 0; i < len; ++i) target[i] *= inverse;
  };
  Index o = 0;
  for (Index b = 0; b < block_count_; o = ends_[b], ++b) {
    const Index first = row_begin ? row_begin[b] : 0, len = (row_end ? row_end[b] : Y.rows()) - first;
    if (len <= 0) continue;
    for (Index j = o; j < ends_[b]; ++j) {
      subtract_run(j, o, j, first, len);
      scale(j, first, len);
    }
    for (Index j = h0; j < n_; ++j) subtract_run(j, o, ends_[b], first, len);  // M_b's share of the hub
  }
  for (Index j = h0; j < n_; ++j) {
    subtract_run(j, h0, j, 0, Y.rows());
    scale(j, 0, Y.rows());
  }
}

void BlockArrowCholesky::SolveInPlace(Eigen::Ref<Eigen::MatrixXd> X) const {
  ForwardInPlace(X);
  BackwardInPlace(X);
}

}  // namespace biomorph
