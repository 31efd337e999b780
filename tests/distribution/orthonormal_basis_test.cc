// OrthonormalBasis: rank, range and complement of matrices of known rank, against SVD.
#include "controller/distribution/orthonormal_basis.h"

#include <random>

#include <gtest/gtest.h>

#include <Eigen/SVD>

namespace biomorph {
namespace {

Eigen::MatrixXd Gaussian(std::mt19937& rng, int rows, int cols) {
  std::normal_distribution<double> normal;
  Eigen::MatrixXd A(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) A(i, j) = normal(rng);
  return A;
}

TEST(OrthonormalBasisTest, KnownRankRangeAndComplement) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 30; ++trial) {
    const int rows = 1 + trial % 9, cols = 1 + (trial * 7) % 11;
    const int k = std::min(rows, cols) - trial % 2;  // full rank or one less
    const Eigen::MatrixXd A = Gaussian(rng, rows, k) * Gaussian(rng, k, cols);
    OrthonormalBasis basis(rows, cols);
    basis.Compute(A, 1e-10);
    ASSERT_EQ(basis.rank(), k) << rows << " x " << cols;
    const Eigen::MatrixXd U = basis.Range(), C = basis.Complement();
    EXPECT_LT((U.transpose() * U - Eigen::MatrixXd::Identity(k, k)).norm(), 1e-12);
    EXPECT_LT((basis.Q().transpose() * basis.Q() - Eigen::MatrixXd::Identity(rows, rows)).norm(), 1e-12);
    EXPECT_LT((C.transpose() * A).norm(), 1e-10 * (1 + A.norm()));  // complement = null(A^T)
    if (k > 0) {
      Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullU);
      const Eigen::MatrixXd Us = svd.matrixU().leftCols(k);
      EXPECT_LT((U * U.transpose() - Us * Us.transpose()).norm(), 1e-9);
    }
  }
}

TEST(OrthonormalBasisTest, ZeroAndEmptyMatrices) {
  OrthonormalBasis basis(4, 3);
  basis.Compute(Eigen::MatrixXd::Zero(4, 3), 1e-10);
  EXPECT_EQ(basis.rank(), 0);
  EXPECT_EQ(basis.Complement().cols(), 4);
  OrthonormalBasis empty(5, 0);
  empty.Compute(Eigen::MatrixXd::Zero(5, 0), 1e-10);
  EXPECT_EQ(empty.rank(), 0);
  EXPECT_EQ(empty.Complement().cols(), 5);
  EXPECT_THROW(basis.Compute(Eigen::MatrixXd::Zero(3, 3), 1e-10), std::invalid_argument);
}

}  // namespace
}  // namespace biomorph
