// LU factorisation of a square matrix whose rows and columns split into independent square blocks
// (A(R_b, C_b) for block b, zero elsewhere), each block factored alone with partial pivoting.
//
// The controller's hand Jacobian A_h (eq. 3.12) is one: a finger's contacts touch only that
// finger's bones (the fingertip also touches the object, whose columns are A_o), so the default
// hand's 54 x 54 A_h is three 18 x 18 blocks, and three small LUs replace one large one (~1/9 of
// the work). With a single block holding everything it is a plain dense LU.
//
// The blocks are given once (from the model's structure); Compute reads only their entries, so an
// entry outside every block is taken as zero. Each block is factored by a plain right-looking LU
// with partial pivoting (the largest |entry| of the column, the first of equals: Eigen's
// PartialPivLU's choice), written out for the small blocks it serves. Constructed once
// (allocates); Compute and Solve never allocate.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace biomorph {

class BlockDiagonalLU {
 public:
  using Index = Eigen::Index;
  struct Block {
    std::vector<Index> rows, cols;  // as many rows as columns
  };

  // n x n matrices split into `blocks`. Throws std::invalid_argument unless every block is square
  // and non-empty and every row and every column of 0..n-1 belongs to exactly one block.
  BlockDiagonalLU(Index n, const std::vector<Block>& blocks);
  // One block holding every row and column: a dense LU.
  static BlockDiagonalLU Dense(Index n);

  // Factor A (n x n; only the blocks' entries are read).
  void Compute(const Eigen::Ref<const Eigen::MatrixXd>& A);
  // Factor the n x n matrix whose entry (i, j) is entry(i, j), called once for each of the blocks'
  // entries (so A need not be formed: a view of another matrix's entries will do).
  template <typename Entry>
  void ComputeFrom(Entry entry) {
    for (Factor& f : blocks_) {
      const Index size = f.A.rows();
      for (Index b = 0; b < size; ++b) {
        for (Index a = 0; a < size; ++a) f.A(a, b) = entry(f.rows[a], f.cols[b]);
      }
    }
    FactorBlocks();
  }
  // Smallest |U_kk| over all blocks divided by the largest (0 for a zero matrix): the regularity
  // test of a partially pivoted LU.
  double pivot_ratio() const { return pivot_ratio_; }
  // x = A^-1 b for the last Compute (b and x of size n; may not alias).
  void Solve(const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::Ref<Eigen::VectorXd> x);

  Index size() const { return n_; }
  Index block_count() const { return static_cast<Index>(blocks_.size()); }
  const std::vector<Index>& block_rows(Index b) const { return blocks_[b].rows; }
  const std::vector<Index>& block_cols(Index b) const { return blocks_[b].cols; }

 private:
  struct Factor {
    std::vector<Index> rows, cols;
    Eigen::MatrixXd A;              // the block, then its factors L (unit, below) and U in place
    std::vector<Index> transposition;  // row k was swapped with row transposition[k] >= k
    Eigen::VectorXd x;
  };
  void FactorBlocks();  // each block's A, gathered, into its factors

  Index n_ = 0;
  std::vector<Factor> blocks_;
  double pivot_ratio_ = 0.0;
};

}  // namespace biomorph
