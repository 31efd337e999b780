#include "controller/linalg/block_diagonal_lu.h"

#include <algorithm>
#include <stdexcept>
#include <cmath>
#include <string>
#include <utility>

#include "controller/linalg/axpy.h"

namespace biomorph {

BlockDiagonalLU::BlockDiagonalLU(Index n, const std::vector<Block>& blocks) : n_(n) {
  if (n < 0) throw std::invalid_argument("BlockDiagonalLU: negative size " + std::to_string(n));
  std::vector<int> row_seen(n, 0), col_seen(n, 0);
  for (size_t k = 0; k < blocks.size(); ++k) {
    const Block& block = blocks[k];
    if (block.rows.empty() || block.rows.size() != block.cols.size()) {
      throw std::invalid_argument("BlockDiagonalLU: block " + std::to_string(k) + " has " +
                                  std::to_string(block.rows.size()) + " rows and " +
                                  std::to_string(block.cols.size()) + " columns (must be square, non-empty)");
    }
    for (Index i : block.rows) {
      if (i < 0 || i >= n) throw std::invalid_argument("BlockDiagonalLU: row " + std::to_string(i) + " out of range");
      ++row_seen[i];
    }
    for (Index j : block.cols) {
      if (j < 0 || j >= n) throw std::invalid_argument("BlockDiagonalLU: column " + std::to_string(j) + " out of range");
      ++col_seen[j];
    }
  }
  for (Index i = 0; i < n; ++i) {
    if (row_seen[i] != 1 || col_seen[i] != 1) {
      throw std::invalid_argument("BlockDiagonalLU: row/column " + std::to_string(i) + " is in " +
                                  std::to_string(row_seen[i]) + "/" + std::to_string(col_seen[i]) +
                                  " blocks (must be in exactly one)");
    }
  }
  blocks_.resize(blocks.size());
  for (size_t k = 0; k < blocks.size(); ++k) {
    Factor& f = blocks_[k];
    const Index size = static_cast<Index>(blocks[k].rows.size());
    f.rows = blocks[k].rows;
    f.cols = blocks[k].cols;
    f.A.setIdentity(size, size);
    f.transposition.assign(size, 0);
    f.x.setZero(size);
  }
}

BlockDiagonalLU BlockDiagonalLU::Dense(Index n) {
  if (n == 0) return BlockDiagonalLU(0, {});
  Block all;
  for (Index i = 0; i < n; ++i) {
    all.rows.push_back(i);
    all.cols.push_back(i);
  }
  return BlockDiagonalLU(n, {all});
}

void BlockDiagonalLU::Compute(const Eigen::Ref<const Eigen::MatrixXd>& A) {
  if (A.rows() != n_ || A.cols() != n_) {
    throw std::invalid_argument("BlockDiagonalLU::Compute: matrix is " + std::to_string(A.rows()) + " x " +
                                std::to_string(A.cols()) + ", expected " + std::to_string(n_) + " x " +
                                std::to_string(n_));
  }
  ComputeFrom([&A](Index i, Index j) { return A(i, j); });
}

void BlockDiagonalLU::FactorBlocks() {
  double smallest = 0.0, largest = 0.0;
  bool first = true;
  for (Factor& f : blocks_) {
    const Index size = f.A.rows();
    // P A = L U, column by column: pivot, scale the column below it, update the trailing columns.
    double block_smallest = 0.0, block_largest = 0.0;
    for (Index k = 0; k < size; ++k) {
      Index p = k;
      double biggest = std::abs(f.A(k, k));
      for (Index i = k + 1; i < size; ++i) {
        const double v = std::abs(f.A(i, k));
        if (v > biggest) {
          biggest = v;
          p = i;
        }
      }
      f.transposition[k] = p;
      if (p != k) f.A.row(k).swap(f.A.row(p));
      block_smallest = k == 0 ? biggest : std::min(block_smallest, biggest);
      block_largest = std::max(block_largest, biggest);
      if (biggest == 0.0) continue;  // singular: pivot_ratio() reports it
      double* lk = &f.A(k, k);
      const double inverse = 1.0 / lk[0];
      const Index below = size - k - 1;
      for (Index i = 1; i <= below; ++i) lk[i] *= inverse;
      for (Index j = k + 1; j < size; ++j) {
        double* column = &f.A(k, j);
        const double a = column[0];
        if (a == 0.0) continue;
        SubtractScaled(a, lk + 1, column + 1, below);
      }
    }
    smallest = first ? block_smallest : std::min(smallest, block_smallest);
    largest = first ? block_largest : std::max(largest, block_largest);
    first = false;
  }
  pivot_ratio_ = largest > 0.0 ? smallest / largest : 0.0;
}

void BlockDiagonalLU::Solve(const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::Ref<Eigen::VectorXd> x) {
  for (Factor& f : blocks_) {
    const Index size = f.A.rows();
    double* y = f.x.data();
    for (Index a = 0; a < size; ++a) y[a] = b(f.rows[a]);
    for (Index k = 0; k < size; ++k) std::swap(y[k], y[f.transposition[k]]);
    for (Index k = 0; k < size; ++k) {  // L (unit lower) forward
      const double v = y[k];
      if (v == 0.0) continue;
      const double* lk = &f.A(k, k);
      for (Index i = 1; i < size - k; ++i) y[k + i] -= v * lk[i];
    }
    for (Index k = size - 1; k >= 0; --k) {  // U backward, column-oriented
      const double* uk = &f.A(0, k);
      const double v = y[k] /= uk[k];
      if (v == 0.0) continue;
      for (Index i = 0; i < k; ++i) y[i] -= v * uk[i];
    }
    for (Index a = 0; a < size; ++a) x(f.cols[a]) = f.x(a);
  }
}

}  // namespace biomorph
