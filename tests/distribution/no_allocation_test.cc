// ForceDistribution::Update, ParticularSolution and Compose do not allocate once constructed.
// Counts calls to malloc/calloc/realloc by interposing them in this executable (glibc); skipped
// under AddressSanitizer, which owns malloc.
#include <cstddef>
#include <random>

#include <gtest/gtest.h>

#include "controller/distribution/force_distribution.h"

#include "tests/distribution/random_hand.h"
#include "tests/malloc_counter.h"

namespace biomorph {
namespace {

#ifndef BIOMORPH_NO_MALLOC_HOOK
Eigen::MatrixXd Gaussian(std::mt19937& rng, int rows, int cols) {
  std::normal_distribution<double> normal;
  Eigen::MatrixXd A(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) A(i, j) = normal(rng);
  return A;
}
#endif

TEST(ForceDistributionNoAllocationTest, PerStepCallsDoNotAllocate) {
#ifdef BIOMORPH_NO_MALLOC_HOOK
  GTEST_SKIP() << "malloc is owned by the sanitizer";
#else
  std::mt19937 rng(21);
  // Sizes of a three-finger hand: 10 bodies, 12 contacts, 20 tendons, 12 motors; and a small one.
  const int sizes[][4] = {{60, 52, 20, 12}, {12, 10, 4, 4}};
  for (const ForceDistributionMethod method : {ForceDistributionMethod::kAuto, ForceDistributionMethod::kQR}) {
    for (const bool hub : {false, true}) {  // the block-arrow elimination with an object's six coordinates
    for (const auto& size : sizes) {
      const int nv = size[0], s = size[1], r = size[2], q = size[3];
      const Eigen::MatrixXd G = Gaussian(rng, nv, s), T = Gaussian(rng, nv, r);
      const Eigen::MatrixXd A = Gaussian(rng, s, s);
      const Eigen::MatrixXd K = A * A.transpose() + Eigen::MatrixXd::Identity(s, s);
      const Eigen::MatrixXd Kt = Eigen::MatrixXd::Identity(r, r) * 1e3;
      Eigen::MatrixXd Gamma = Eigen::MatrixXd::Zero(q, r);
      for (int i = 0; i < q; ++i) Gamma(i, i) = 1.0;
      const Eigen::VectorXd FB = Gaussian(rng, nv, 1), fhat = Gaussian(rng, s + r, 1);
      Eigen::VectorXd fbar_p(s + r), fbar(s + r), y = Gaussian(rng, q, 1);

      ForceDistributionOptions options;
      options.method = method;
      if (hub) options.hub_coordinates = {0, 1, 2, 3, 4, 5};
      ForceDistribution fd(nv, s, r, q, options);
      g_allocations = 0;
      g_counting = true;
      DistributionStatus st1 = fd.Update(G, T, K, Kt, Gamma);
      DistributionStatus st2 = fd.ParticularSolution(FB, fbar_p);
      DistributionStatus st3 = fd.ParticularSolution(FB, fhat, fbar_p);
      DistributionStatus st4 = fd.Compose(fbar_p, y.head(fd.active_dimension()), fbar);
      DistributionStatus st5 = fd.Update(G, T, K, Kt, Gamma);
      DistributionStatus st6 = fd.UpdateGeometry(G, T);
      g_counting = false;
      ASSERT_TRUE(st1.ok()) << st1.Describe();
      ASSERT_TRUE(st2.ok() && st3.ok() && st4.ok() && st5.ok() && st6.ok());
      EXPECT_EQ(g_allocations.load(), 0) << "nv = " << nv;
      // Both paths are covered: these sizes leave no preload subspace (q >= s + r - nv).
      EXPECT_EQ(fd.used_normal_equations(), method == ForceDistributionMethod::kAuto) << "nv = " << nv;
      EXPECT_LT((G * fbar_p.head(s) + T * fbar_p.tail(r) - FB).norm(), 1e-8 * FB.norm() * nv);
    }
    }
  }
#endif
}

// The banded basis (a hand whose fingers' tendons parametrise their internal forces): Update,
// UpdateGeometry, InternalCoordinates and Compose.
TEST(ForceDistributionNoAllocationTest, TheBandedBasisDoesNotAllocate) {
#ifdef BIOMORPH_NO_MALLOC_HOOK
  GTEST_SKIP() << "malloc is owned by the sanitizer";
#else
  std::mt19937 rng(23);
  for (const int fingers : {2, 5}) {
    const testing::RandomHand hand = testing::MakeRandomHand(rng, fingers, 4, 4, /*to_tip=*/true);
    const int s = static_cast<int>(hand.G.cols()), r = static_cast<int>(hand.T.cols()), m = s + r;
    ForceDistributionOptions options;
    options.basis = ForceDistributionBasis::kBanded;
    options.hub_coordinates = {0, 1, 2, 3, 4, 5};
    ForceDistribution fd(hand.nv, s, r, r, options);
    const Eigen::VectorXd FB = Gaussian(rng, hand.nv, 1), f = Gaussian(rng, m, 1);
    Eigen::VectorXd fbar_p(m), fbar(m), y(m - hand.nv);
    g_allocations = 0;
    g_counting = true;
    const DistributionStatus st1 = fd.Update(hand.G, hand.T, hand.K, hand.Kt, hand.Gamma);
    const DistributionStatus st2 = fd.UpdateGeometry(hand.G, hand.T);
    const DistributionStatus st3 = fd.ParticularSolution(FB, fbar_p);
    fd.InternalCoordinates(f, y);
    const DistributionStatus st4 = fd.Compose(fbar_p, y, fbar);
    g_counting = false;
    ASSERT_TRUE(st1.ok() && st2.ok() && st3.ok() && st4.ok());
    EXPECT_TRUE(fd.banded_basis()) << fingers << " fingers";
    EXPECT_EQ(g_allocations.load(), 0) << fingers << " fingers";
  }
#endif
}

}  // namespace
}  // namespace biomorph
