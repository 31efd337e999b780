// BlockDiagonalLU against a dense LU of the same matrix: solutions, the pivot-ratio test, the
// block validation.
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "controller/linalg/block_diagonal_lu.h"

namespace biomorph {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using Block = BlockDiagonalLU::Block;

// Three blocks of sizes 3, 5, 2 on rows and columns scattered over 0..9 (rows and columns
// permuted differently, as a finger's contact rows and bone columns are).
std::vector<Block> ScatteredBlocks() {
  return {Block{{7, 0, 4}, {2, 9, 5}}, Block{{1, 3, 5, 8, 9}, {0, 1, 3, 6, 8}}, Block{{2, 6}, {4, 7}}};
}

MatrixXd RandomBlockMatrix(std::mt19937& rng, const std::vector<Block>& blocks, int n) {
  std::normal_distribution<double> normal;
  MatrixXd A = MatrixXd::Zero(n, n);
  for (const Block& b : blocks) {
    for (Eigen::Index i : b.rows)
      for (Eigen::Index j : b.cols) A(i, j) = normal(rng);
  }
  return A;
}

TEST(BlockDiagonalLU, SolvesLikeADenseLU) {
  std::mt19937 rng(3);
  const std::vector<Block> blocks = ScatteredBlocks();
  BlockDiagonalLU lu(10, blocks);
  EXPECT_EQ(lu.block_count(), 3);
  for (int trial = 0; trial < 5; ++trial) {
    const MatrixXd A = RandomBlockMatrix(rng, blocks, 10);
    const VectorXd b = VectorXd::Random(10);
    lu.Compute(A);
    VectorXd x(10);
    lu.Solve(b, x);
    const VectorXd dense = A.partialPivLu().solve(b);
    EXPECT_LT((x - dense).norm(), 1e-10 * dense.norm());
    EXPECT_LT((A * x - b).norm(), 1e-12 * (A.norm() * x.norm() + b.norm()));
    EXPECT_GT(lu.pivot_ratio(), 0.0);
  }
  // The one-block form is a dense LU.
  BlockDiagonalLU dense(10, {Block{{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9}}});
  const MatrixXd A = MatrixXd::Random(10, 10) + 10 * MatrixXd::Identity(10, 10);
  dense.Compute(A);
  VectorXd x(10);
  const VectorXd b = VectorXd::Random(10);
  dense.Solve(b, x);
  EXPECT_LT((A * x - b).norm(), 1e-12 * (A.norm() * x.norm()));
  EXPECT_EQ(BlockDiagonalLU::Dense(10).block_count(), 1);
}

// ComputeFrom reads the entries through a view (here of A's transpose, as the controller reads A_h
// from G = J_c^T) and gives the factors of Compute on A itself: the same solution bit for bit, and
// it reads only the blocks' entries.
TEST(BlockDiagonalLU, FactoringThroughAnEntryViewEqualsFactoringTheMatrix) {
  std::mt19937 rng(5);
  const std::vector<Block> blocks = ScatteredBlocks();
  BlockDiagonalLU formed(10, blocks), viewed(10, blocks);
  const MatrixXd A = RandomBlockMatrix(rng, blocks, 10);
  const MatrixXd At = A.transpose();
  const VectorXd b = VectorXd::Random(10);
  formed.Compute(A);
  int reads = 0, outside = 0;
  viewed.ComputeFrom([&](Eigen::Index i, Eigen::Index j) {
    ++reads;
    outside += A(i, j) == 0.0;
    return At(j, i);
  });
  VectorXd x_formed(10), x_viewed(10);
  formed.Solve(b, x_formed);
  viewed.Solve(b, x_viewed);
  EXPECT_TRUE(x_viewed == x_formed);
  EXPECT_EQ(viewed.pivot_ratio(), formed.pivot_ratio());
  int entries = 0;
  for (const Block& block : blocks) entries += static_cast<int>(block.rows.size() * block.cols.size());
  EXPECT_EQ(reads, entries);
  EXPECT_EQ(outside, 0);
}

TEST(BlockDiagonalLU, ASingularBlockGivesARoundOffPivotRatio) {
  std::mt19937 rng(4);
  const std::vector<Block> blocks = ScatteredBlocks();
  MatrixXd A = RandomBlockMatrix(rng, blocks, 10);
  BlockDiagonalLU lu(10, blocks);
  lu.Compute(A);
  const double regular = lu.pivot_ratio();
  EXPECT_GT(regular, 1e-6);
  // Make the 5 x 5 block rank 4: its last column the sum of the two first.
  const Block& b = blocks[1];
  for (Eigen::Index i : b.rows) A(i, b.cols[4]) = A(i, b.cols[0]) + A(i, b.cols[1]);
  lu.Compute(A);
  EXPECT_LT(lu.pivot_ratio(), 1e-14);
  lu.Compute(MatrixXd::Zero(10, 10));
  EXPECT_EQ(lu.pivot_ratio(), 0.0);
}

TEST(BlockDiagonalLU, BadBlocksAreRejected) {
  EXPECT_THROW(BlockDiagonalLU(3, {Block{{0, 1}, {0}}, Block{{2}, {1, 2}}}), std::invalid_argument);  // not square
  EXPECT_THROW(BlockDiagonalLU(3, {Block{{0, 1}, {0, 1}}}), std::invalid_argument);                  // 2 left out
  EXPECT_THROW(BlockDiagonalLU(2, {Block{{0, 1}, {0, 1}}, Block{{1}, {0}}}), std::invalid_argument);  // twice
  EXPECT_THROW(BlockDiagonalLU(2, {Block{{0, 2}, {0, 1}}}), std::invalid_argument);                  // range
  BlockDiagonalLU lu(2, {Block{{0}, {1}}, Block{{1}, {0}}});
  EXPECT_THROW(lu.Compute(MatrixXd::Zero(3, 3)), std::invalid_argument);
}

}  // namespace
}  // namespace biomorph
