// Cholesky factorisation S = L L^T of a symmetric positive definite matrix with block-arrow
// structure: its coordinates (in the order given) split into k independent diagonal blocks
// followed by a hub that couples to all of them,
//
//       [ S_1            C_1^T ]          [ L_1                ]
//   S = [      ...        ...  ]      L = [       ...          ]
//       [           S_k  C_k^T ]          [            L_k     ]
//       [ C_1  ...  C_k  S_h   ]          [ M_1  ...  M_k  L_h ]
//
// with L_b = chol(S_b), M_b = C_b L_b^-T and L_h = chol(S_h - sum_b M_b M_b^T): the elimination of
// the blocks into the hub creates no fill outside the arrow, so the work is sum_b (n_b^3 / 3 +
// n_h n_b^2 + n_h^2 n_b) instead of n^3 / 3. (The force distribution's normal-equation matrix of a
// hand: one block per finger, the object as the hub; with no hub and one block it is a dense
// Cholesky.)
//
// Sized once (allocates); SetStructure, Compute and the solves never allocate.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace biomorph {

class BlockArrowCholesky {
 public:
  using Index = Eigen::Index;

  explicit BlockArrowCholesky(Index n = 0);

  // The blocks end (exclusive) at block_ends[0] < block_ends[1] < ... <= n (the first starts at 0);
  // the hub is block_ends.back() .. n - 1 (empty when the last block ends at n). Throws
  // std::invalid_argument for ends that are not increasing or out of range (count <= n).
  void SetStructure(const Index* block_ends, Index count);

  // Factor S (n x n; only the lower triangle of the arrow's blocks is read). False when a pivot is
  // not positive (S not positive definite); the factor is then unusable.
  bool Compute(const Eigen::Ref<const Eigen::MatrixXd>& S);

  // Smallest and largest diagonal entries of L (valid after a successful Compute).
  double min_pivot() const { return min_pivot_; }
  double max_pivot() const { return max_pivot_; }

  // X <- L^-1 X, X <- L^-T X, X <- S^-1 X (n rows, any number of columns). ForwardInPlace skips a
  // column's block that is zero (its image is zero), so right-hand sides confined to a few blocks
  // cost only their blocks and the hub.
  void ForwardInPlace(Eigen::Ref<Eigen::MatrixXd> X) const;
  void BackwardInPlace(Eigen::Ref<Eigen::MatrixXd> X) const;
  void SolveInPlace(Eigen::Ref<Eigen::MatrixXd> X) const;
  // Y <- Y L^-1 (Y: n columns), i.e. L^-T applied to the right-hand sides held as the rows of Y
  // (Y = X^T): every update is an axpy across the right-hand sides, which suits many of them.
  void RightSolveInPlace(Eigen::Ref<Eigen::MatrixXd> Y) const;
  // Y <- Y L^-T (Y: n columns), i.e. L^-1 applied to the right-hand sides held as the rows of Y:
  // the forward solve with every update an axpy across the right-hand sides. row_begin and row_end
  // (block_count() entries each, or both null for all rows) bound the rows that may be nonzero on
  // each block's columns: the others must be zero there, and they stay zero (the block's work covers
  // only its rows; the hub's covers every row).
  void RightTransposeSolveInPlace(Eigen::Ref<Eigen::MatrixXd> Y, const Index* row_begin = nullptr,
                                  const Index* row_end = nullptr) const;

  Index size() const { return n_; }
  Index block_count() const { return static_cast<Index>(block_count_); }
  Index hub_begin() const { return hub_begin_; }
  // The factor L (lower triangle of the arrow; every other entry is zero).
  const Eigen::MatrixXd& matrixL() const { return L_; }

 private:
  Index n_ = 0;
  Index block_count_ = 0, hub_begin_ = 0;
  std::vector<Index> ends_;  // n_ capacity
  Eigen::MatrixXd L_;
  double min_pivot_ = 0.0, max_pivot_ = 0.0;
  bool structure_changed_ = true;
};

}  // namespace biomorph
