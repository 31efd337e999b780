// BlockArrowCholesky against Eigen's dense Cholesky of the same matrices: the Cholesky factor of a
// positive definite matrix is unique, so the arrow's L must be Eigen's L (not just reproduce S),
// and every solve must agree with the dense one.
#include <algorithm>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include "controller/linalg/block_arrow_cholesky.h"

namespace biomorph {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;

// A random symmetric positive definite matrix with the arrow structure of `sizes` (the blocks)
// and `hub` coupling coordinates last: S = A A^T + I with A zero wherever the arrow is.
MatrixXd RandomArrow(std::mt19937& rng, const std::vector<Index>& sizes, Index hub) {
  std::normal_distribution<double> normal;
  Index n = hub;
  for (Index size : sizes) n += size;
  // A's columns: per block, a few columns touching that block and the hub (as a finger's contacts
  // and tendons touch the finger and, at the tip, the object), then a few touching the hub only.
  std::vector<MatrixXd> columns;
  Index offset = 0;
  for (Index size : sizes) {
    MatrixXd a = MatrixXd::Zero(n, size + 2);
    for (Index j = 0; j < a.cols(); ++j) {
      for (Index i = 0; i < size; ++i) a(offset + i, j) = normal(rng);
      if (j % 2 == 0) {
        for (Index i = n - hub; i < n; ++i) a(i, j) = normal(rng);
      }
    }
    columns.push_back(a);
    offset += size;
  }
  MatrixXd S = MatrixXd::Identity(n, n);
  for (const MatrixXd& a : columns) S += a * a.transpose();
  MatrixXd h = MatrixXd::Zero(n, hub);
  for (Index j = 0; j < hub; ++j)
    for (Index i = n - hub; i < n; ++i) h(i, j) = normal(rng);
  S += h * h.transpose();
  return S;
}

std::vector<Index> Ends(const std::vector<Index>& sizes) {
  std::vector<Index> ends;
  Index end = 0;
  for (Index size : sizes) ends.push_back(end += size);
  return ends;
}

struct Shape {
  const char* name;
  std::vector<Index> sizes;
  Index hub;
};

TEST(BlockArrowCholesky, FactorIsTheDenseCholeskyFactorAndSolvesAgree) {
  const std::vector<Shape> shapes = {
      {"three fingers of 18 around a 6-coordinate object", {18, 18, 18}, 6},
      {"uneven blocks and a small hub", {3, 5, 2, 1}, 4},
      {"blocks without a hub (block diagonal)", {4, 6}, 0},
      {"one block: a dense Cholesky", {9}, 0},
      {"hub only", {}, 7},
  };
  std::mt19937 rng(17);
  for (const Shape& shape : shapes) {
    SCOPED_TRACE(shape.name);
    const MatrixXd S = RandomArrow(rng, shape.sizes, shape.hub);
    const Index n = S.rows();
    BlockArrowCholesky arrow(n);
    const std::vector<Index> ends = Ends(shape.sizes);
    arrow.SetStructure(ends.data(), static_cast<Index>(ends.size()));
    EXPECT_EQ(arrow.hub_begin(), n - shape.hub);
    ASSERT_TRUE(arrow.Compute(S));
    const Eigen::LLT<MatrixXd> dense(S);
    const MatrixXd L_dense = dense.matrixL();
    EXPECT_LT((arrow.matrixL() - L_dense).norm(), 1e-12 * L_dense.norm());
    EXPECT_NEAR(arrow.min_pivot(), L_dense.diagonal().minCoeff(), 1e-12 * L_dense.norm());
    EXPECT_NEAR(arrow.max_pivot(), L_dense.diagonal().maxCoeff(), 1e-12 * L_dense.norm());

    const MatrixXd B = MatrixXd::Random(n, 5);
    MatrixXd X = B;
    arrow.SolveInPlace(X);
    const MatrixXd X_dense = dense.solve(B);
    EXPECT_LT((X - X_dense).norm(), 1e-10 * X_dense.norm());
    MatrixXd F = B;
    arrow.ForwardInPlace(F);
    const MatrixXd F_dense = L_dense.triangularView<Eigen::Lower>().solve(B);
    EXPECT_LT((F - F_dense).norm(), 1e-10 * F_dense.norm());
    MatrixXd G = B;
    arrow.BackwardInPlace(G);
    const MatrixXd G_dense = L_dense.transpose().triangularView<Eigen::Upper>().solve(B);
    EXPECT_LT((G - G_dense).norm(), 1e-10 * G_dense.norm());
    // The right solve is the backward solve on the transposed right-hand sides: Y L^-1 = (L^-T Y^T)^T.
    MatrixXd Y = B.transpose();
    arrow.RightSolveInPlace(Y);
    EXPECT_LT((Y.transpose() - G_dense).norm(), 1e-10 * G_dense.norm());
    // The forward solve on the transposed right-hand sides: Y L^-T = (L^-1 Y^T)^T.
    MatrixXd Yf = B.transpose();
    arrow.RightTransposeSolveInPlace(Yf);
    EXPECT_LT((Yf.transpose() - F_dense).norm(), 1e-10 * F_dense.norm());
  }
}

TEST(BlockArrowCholesky, RightHandSidesConfinedToOneBlockSkipTheOthersExactly) {
  // A column that is zero on a block stays zero there through the forward solve (the block is
  // skipped), and the result is the dense one.
  std::mt19937 rng(5);
  const std::vector<Index> sizes = {6, 6, 6};
  const MatrixXd S = RandomArrow(rng, sizes, 3);
  BlockArrowCholesky arrow(S.rows());
  const std::vector<Index> ends = Ends(sizes);
  arrow.SetStructure(ends.data(), 3);
  ASSERT_TRUE(arrow.Compute(S));
  MatrixXd B = MatrixXd::Zero(S.rows(), 2);
  B.col(0).segment(6, 6).setRandom();  // the second block only
  B.col(1).segment(14, 4).setRandom();  // the tail of the third block and the hub
  MatrixXd F = B;
  arrow.ForwardInPlace(F);
  const MatrixXd F_dense = Eigen::LLT<MatrixXd>(S).matrixL().solve(B);
  EXPECT_LT((F - F_dense).norm(), 1e-12 * F_dense.norm());
  EXPECT_EQ(F.col(0).head(6).norm(), 0.0);
  EXPECT_EQ(F.col(0).segment(12, 6).norm(), 0.0);
  EXPECT_EQ(F.col(1).head(12).norm(), 0.0);
}

TEST(BlockArrowCholesky, ManyRightHandSidesInAnyOrderOfBlocksMatchTheDenseSolves) {
  // The forward solve takes the columns four at a time: columns confined to different blocks in one
  // pass, a pass with fewer than four, columns reaching two blocks or only the hub, and a zero
  // column, each against the dense solve (the confined ones exactly zero outside their block).
  std::mt19937 rng(11);
  const std::vector<Index> sizes = {5, 7, 4};
  const MatrixXd S = RandomArrow(rng, sizes, 3);
  const Index n = S.rows();
  BlockArrowCholesky arrow(n);
  const std::vector<Index> ends = Ends(sizes);
  arrow.SetStructure(ends.data(), 3);
  ASSERT_TRUE(arrow.Compute(S));
  const std::vector<std::pair<Index, Index>> support = {
      {5, 7}, {0, 5}, {12, 4}, {5, 7}, {0, 12}, {16, 3}, {0, 0}, {12, 4}, {3, 2}, {0, 19}, {7, 5}};
  MatrixXd B = MatrixXd::Zero(n, static_cast<Index>(support.size()));
  for (size_t c = 0; c < support.size(); ++c) {
    B.col(static_cast<Index>(c)).segment(support[c].first, support[c].second).setRandom();
  }
  MatrixXd F = B;
  arrow.ForwardInPlace(F);
  const MatrixXd F_dense = Eigen::LLT<MatrixXd>(S).matrixL().solve(B);
  EXPECT_LT((F - F_dense).norm(), 1e-12 * F_dense.norm());
  EXPECT_EQ(F.col(0).head(5).norm(), 0.0);           // the second block's column: not the first block
  EXPECT_EQ(F.col(0).segment(12, 4).norm(), 0.0);    // nor the third
  EXPECT_EQ(F.col(2).head(12).norm(), 0.0);          // the third block's column
  EXPECT_EQ(F.col(6).norm(), 0.0);                   // the zero column
  MatrixXd Y = B.transpose();
  arrow.RightSolveInPlace(Y);
  const MatrixXd G_dense = Eigen::LLT<MatrixXd>(S).matrixU().solve(B);
  EXPECT_LT((Y.transpose() - G_dense).norm(), 1e-12 * G_dense.norm());
}

TEST(BlockArrowCholesky, ANonPositiveDefiniteMatrixIsRefused) {
  std::mt19937 rng(8);
  const std::vector<Index> sizes = {4, 4};
  MatrixXd S = RandomArrow(rng, sizes, 2);
  BlockArrowCholesky arrow(S.rows());
  const std::vector<Index> ends = Ends(sizes);
  arrow.SetStructure(ends.data(), 2);
  MatrixXd in_block = S;
  in_block(5, 5) = -1.0;  // the second block
  EXPECT_FALSE(arrow.Compute(in_block));
  // Positive blocks whose elimination leaves the hub indefinite.
  MatrixXd in_hub = S;
  in_hub.bottomRightCorner(2, 2) -= 1e3 * MatrixXd::Identity(2, 2);
  EXPECT_FALSE(arrow.Compute(in_hub));
  EXPECT_TRUE(arrow.Compute(S));  // and it recovers
}

TEST(BlockArrowCholesky, ABadStructureIsRefusedWithItsNumbers) {
  BlockArrowCholesky arrow(10);
  const Index decreasing[] = {4, 3};
  EXPECT_THROW(arrow.SetStructure(decreasing, 2), std::invalid_argument);
  const Index too_far[] = {4, 11};
  try {
    arrow.SetStructure(too_far, 2);
    FAIL() << "accepted a block ending past the size";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("block 1 ends at 11"), std::string::npos) << error.what();
  }
  EXPECT_THROW(arrow.Compute(MatrixXd::Identity(9, 9)), std::invalid_argument);
}

TEST(BlockArrowCholesky, RowRangesLeaveTheRowsOutsideABlockUntouchedAndMatchTheDenseSolve) {
  // Right-hand sides held as rows, each confined to one block and the hub (a motor's tendon row of
  // B^T), some on two blocks, one on the hub only: each block's row range covers the rows that
  // touch it (with rows inside the range that do not, which must come out as the dense solve's
  // zeros there), and the result is the dense forward solve.
  std::mt19937 rng(23);
  const std::vector<Index> sizes = {5, 7, 4};
  const Index hub = 3;
  const MatrixXd S = RandomArrow(rng, sizes, hub);
  const Index n = S.rows();
  BlockArrowCholesky arrow(n);
  const std::vector<Index> ends = Ends(sizes);
  arrow.SetStructure(ends.data(), 3);
  ASSERT_TRUE(arrow.Compute(S));
  // Row r: the blocks it touches (by index), and the hub except row 0 (row 3: the hub only).
  const std::vector<std::vector<int>> touches = {{0}, {0}, {1}, {}, {1}, {0, 1}, {2}, {2}, {1}};
  const Index rows = static_cast<Index>(touches.size());
  MatrixXd B = MatrixXd::Zero(rows, n);
  std::vector<Index> begin(3, rows), end(3, 0);
  const Index starts[3] = {0, 5, 12};
  for (Index r = 0; r < rows; ++r) {
    for (int b : touches[r]) {
      B.row(r).segment(starts[b], sizes[b]).setRandom();
      begin[b] = std::min(begin[b], r);
      end[b] = std::max(end[b], r + 1);
    }
    if (r != 0) B.row(r).tail(hub).setRandom();
  }
  for (int b = 0; b < 3; ++b) ASSERT_LT(begin[b], end[b]);
  MatrixXd Y = B;
  arrow.RightTransposeSolveInPlace(Y, begin.data(), end.data());
  const MatrixXd F_dense = Eigen::LLT<MatrixXd>(S).matrixL().solve(MatrixXd(B.transpose()));
  EXPECT_LT((Y.transpose() - F_dense).norm(), 1e-12 * F_dense.norm());
  EXPECT_EQ(Y.row(4).head(5).norm(), 0.0);         // inside block 0's range, not on block 0
  EXPECT_EQ(Y.row(6).head(12).norm(), 0.0);        // block 2's row: nothing on blocks 0 and 1
  EXPECT_EQ(Y.row(3).head(n - hub).norm(), 0.0);   // the hub-only row
  EXPECT_GT(Y.row(3).tail(hub).norm(), 0.0);
}

}  // namespace
}  // namespace biomorph
