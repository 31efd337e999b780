// The banded internal-force basis (ForceDistributionOptions::basis = kBanded, banded_null_basis.h)
// on random hands: what it spans against an SVD null space of Gbar, its Gram matrix, the zeros
// outside each row's columns, the coordinates of a force in it against the orthonormal basis's, how its band stays
// the same width as fingers are added, and the fallbacks when a premise fails.
#include "controller/distribution/force_distribution.h"

#include <algorithm>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "tests/distribution/random_hand.h"

namespace biomorph {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using testing::MakeRandomHand;
using testing::RandomHand;

ForceDistributionOptions HandOptions(ForceDistributionBasis basis) {
  ForceDistributionOptions options;
  options.basis = basis;
  for (int k = 0; k < 6; ++k) options.hub_coordinates.push_back(k);
  return options;
}

MatrixXd Gbar(const RandomHand& hand) {
  MatrixXd Gbar(hand.nv, hand.G.cols() + hand.T.cols());
  Gbar << hand.G, hand.T;
  return Gbar;
}

// The orthogonal projector onto range(A), by SVD.
MatrixXd SvdRangeProjector(const MatrixXd& A) {
  const Eigen::JacobiSVD<MatrixXd> svd(A, Eigen::ComputeThinU);
  const int rank = static_cast<int>((svd.singularValues().array() > 1e-9 * svd.singularValues()(0)).count());
  const MatrixXd U = svd.matrixU().leftCols(rank);
  return U * U.transpose();
}

// The orthogonal projector onto null(A), by SVD.
MatrixXd SvdNullProjector(const MatrixXd& A) {
  const Eigen::JacobiSVD<MatrixXd> svd(A, Eigen::ComputeFullV);
  const int rank = static_cast<int>((svd.singularValues().array() > 1e-9 * svd.singularValues()(0)).count());
  const MatrixXd V = svd.matrixV().rightCols(A.cols() - rank);
  return V * V.transpose();
}

struct Case {
  int fingers, bones, tendons;
};
std::string Name(const Case& c) {
  return std::to_string(c.fingers) + " fingers of " + std::to_string(c.bones) + " bones, " +
         std::to_string(c.tendons) + " tendons each";
}

// Four bones of 5-component joints and a 4-component tip: as many contact components as the
// finger's coordinates, so each finger's tendons parametrise its own internal forces; every
// tendon runs to the fingertip bone (as a hand's flexors and extensors do), so each finger loads
// the object in four well-separated directions.
const Case kCases[] = {{2, 4, 4}, {3, 4, 4}, {3, 4, 6}, {5, 4, 5}, {6, 4, 4}};

TEST(BandedBasisTest, SpansTheInternalForcesAndIsZeroOutsideEachRowsColumns) {
  std::mt19937 rng(7);
  for (const Case& c : kCases) {
    SCOPED_TRACE(Name(c));
    const RandomHand hand = MakeRandomHand(rng, c.fingers, c.bones, c.tendons, /*to_tip=*/true);
    const int s = static_cast<int>(hand.G.cols()), r = static_cast<int>(hand.T.cols()), m = s + r;
    const int h = m - hand.nv;
    ForceDistribution fd(hand.nv, s, r, r, HandOptions(ForceDistributionBasis::kBanded));
    ASSERT_TRUE(fd.Update(hand.G, hand.T, hand.K, hand.Kt, hand.Gamma).ok());
    ASSERT_TRUE(fd.used_normal_equations());
    ASSERT_TRUE(fd.banded_basis());
    ASSERT_EQ(fd.active_dimension(), h);
    ASSERT_EQ(fd.preload_dimension(), 0);
    const MatrixXd E = fd.ActiveInternalBasis();
    const MatrixXd Gb = Gbar(hand);
    EXPECT_LT((Gb * E).norm(), 1e-10 * Gb.norm() * E.norm());
    // The same subspace as the SVD's null(Gbar): E has full column rank h and lies in it.
    EXPECT_LT((SvdRangeProjector(E) - SvdNullProjector(Gb)).norm(), 1e-8);
    // Its Gram matrix in the springs' metric, as the optimizer's metric reads it.
    const MatrixXd gram = E.transpose() * fd.Kbar().inverse() * E;
    EXPECT_LT((fd.InternalGram() - gram).norm(), 1e-10 * gram.norm());
    for (int i = 0; i < m; ++i) {
      const int begin = static_cast<int>(fd.internal_column_begin(i)), end = static_cast<int>(fd.internal_column_end(i));
      ASSERT_LE(0, begin);
      ASSERT_LE(begin, end);
      ASSERT_LE(end, h);
      if (begin > 0) {
        EXPECT_EQ(E.row(i).head(begin).cwiseAbs().maxCoeff(), 0.0) << "row " << i;
      }
      if (end < h) {
        EXPECT_EQ(E.row(i).tail(h - end).cwiseAbs().maxCoeff(), 0.0) << "row " << i;
      }
    }
  }
}

// Each grasp force goes through a few neighbouring fingers, so the widest row's columns stay the
// same as fingers are added (at most three fingers' internal forces), and the sum over rows of
// the squared widths (an optimizer's Hessian work) grows linearly: 4 to 12 fingers.
TEST(BandedBasisTest, TheBandKeepsItsWidthAsFingersAreAdded) {
  std::mt19937 rng(11);
  std::vector<double> work_of;
  for (const int fingers : {4, 6, 8, 10, 12}) {
    SCOPED_TRACE(std::to_string(fingers) + " fingers");
    const RandomHand hand = MakeRandomHand(rng, fingers, 4, 4, /*to_tip=*/true);
    const int s = static_cast<int>(hand.G.cols()), r = static_cast<int>(hand.T.cols()), m = s + r;
    ForceDistribution fd(hand.nv, s, r, r, HandOptions(ForceDistributionBasis::kBanded));
    ASSERT_TRUE(fd.Update(hand.G, hand.T, hand.K, hand.Kt, hand.Gamma).ok());
    ASSERT_TRUE(fd.banded_basis());
    long widest = 0, work = 0;
    for (int i = 0; i < m; ++i) {
      const long w = fd.internal_column_end(i) - fd.internal_column_begin(i);
      widest = std::max(widest, w);
      work += w * w;
    }
    EXPECT_LE(widest, 3 * 4) << "h = " << fd.active_dimension();
    work_of.push_back(static_cast<double>(work));
  }
  // Two more fingers add the same work each time from six on (dense rows would add ever more: the
  // whole work grows as fingers^3, h ~ 4 fingers).
  const double step = work_of[2] - work_of[1];
  for (size_t k = 3; k < work_of.size(); ++k) EXPECT_NEAR(work_of[k] - work_of[k - 1], step, 0.1 * step) << k;
}

// The same internal force in both bases: f = E_o y_o in the orthonormal basis has banded
// coordinates y_b = InternalCoordinates(f) with E_b y_b = f; a force outside the subspace gets
// the same projection in both. The particular solutions are bitwise the same (the basis does not
// enter them).
TEST(BandedBasisTest, ItsCoordinatesGiveTheSameForcesAsTheOrthonormalBasis) {
  std::mt19937 rng(13);
  std::normal_distribution<double> normal;
  for (const Case& c : kCases) {
    SCOPED_TRACE(Name(c));
    const RandomHand hand = MakeRandomHand(rng, c.fingers, c.bones, c.tendons, /*to_tip=*/true);
    const int s = static_cast<int>(hand.G.cols()), r = static_cast<int>(hand.T.cols()), m = s + r;
    const int h = m - hand.nv;
    ForceDistribution banded(hand.nv, s, r, r, HandOptions(ForceDistributionBasis::kBanded));
    ForceDistribution orthonormal(hand.nv, s, r, r, HandOptions(ForceDistributionBasis::kOrthonormal));
    ASSERT_TRUE(banded.Update(hand.G, hand.T, hand.K, hand.Kt, hand.Gamma).ok());
    ASSERT_TRUE(orthonormal.Update(hand.G, hand.T, hand.K, hand.Kt, hand.Gamma).ok());
    ASSERT_TRUE(banded.banded_basis());
    ASSERT_FALSE(orthonormal.banded_basis());
    VectorXd y_o(h), y_b(h), y_back(h);
    for (int k = 0; k < h; ++k) y_o(k) = normal(rng);
    const VectorXd f = orthonormal.ActiveInternalBasis() * y_o;
    banded.InternalCoordinates(f, y_b);
    EXPECT_LT((banded.ActiveInternalBasis() * y_b - f).norm(), 1e-9 * f.norm());
    VectorXd any(m);
    for (int i = 0; i < m; ++i) any(i) = normal(rng) * std::sqrt(banded.Kbar()(i, i));
    banded.InternalCoordinates(any, y_b);
    orthonormal.InternalCoordinates(any, y_back);
    const VectorXd pb = banded.ActiveInternalBasis() * y_b, po = orthonormal.ActiveInternalBasis() * y_back;
    EXPECT_LT((pb - po).norm(), 1e-9 * po.norm());
    VectorXd FB(hand.nv), fp_b(m), fp_o(m);
    for (int k = 0; k < hand.nv; ++k) FB(k) = normal(rng);
    ASSERT_TRUE(banded.ParticularSolution(FB, fp_b).ok());
    ASSERT_TRUE(orthonormal.ParticularSolution(FB, fp_o).ok());
    EXPECT_EQ(fp_b, fp_o);
  }
}

// When a premise fails the orthonormal basis comes instead: every row's columns are all e, and
// E^T Kbar^-1 E = I.
TEST(BandedBasisTest, WithoutItsPremisesTheOrthonormalBasisIsBuilt) {
  std::mt19937 rng(17);
  struct Fallback {
    const char* why;
    RandomHand hand;
  };
  std::vector<Fallback> cases;
  // Three bones: 19 contact components on 18 coordinates, one more internal force per finger than
  // its tendons.
  cases.push_back({"a finger with more internal forces than tendons", MakeRandomHand(rng, 3, 3, 6)});
  {
    RandomHand hand = MakeRandomHand(rng, 3, 4, 4, /*to_tip=*/true);
    hand.K(0, 1) = hand.K(1, 0) = 0.1 * hand.K(0, 0);
    cases.push_back({"a stiffness that is not diagonal", hand});
  }
  {
    RandomHand hand = MakeRandomHand(rng, 3, 4, 4, /*to_tip=*/true);
    hand.Gamma(0, 1) = 1.0;  // motors 0 and 1 both pull tendons 0 and 1 together
    hand.Gamma.row(1) = hand.Gamma.row(0);
    cases.push_back({"two tendons only moved together", hand});
  }
  for (const Fallback& c : cases) {
    SCOPED_TRACE(c.why);
    const RandomHand& hand = c.hand;
    const int s = static_cast<int>(hand.G.cols()), r = static_cast<int>(hand.T.cols());
    ForceDistribution fd(hand.nv, s, r, r, HandOptions(ForceDistributionBasis::kBanded));
    ASSERT_TRUE(fd.Update(hand.G, hand.T, hand.K, hand.Kt, hand.Gamma).ok());
    EXPECT_FALSE(fd.banded_basis());
    const int e = static_cast<int>(fd.active_dimension());
    ASSERT_GT(e, 0);
    const MatrixXd E = fd.ActiveInternalBasis();
    EXPECT_LT((E.transpose() * fd.Kbar().inverse() * E - MatrixXd::Identity(e, e)).norm(), 1e-9);
    for (int i = 0; i < s + r; ++i) {
      EXPECT_EQ(fd.internal_column_begin(i), 0);
      EXPECT_EQ(fd.internal_column_end(i), e);
    }
  }
}

}  // namespace
}  // namespace biomorph
