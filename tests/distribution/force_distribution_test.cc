// Force distribution (thesis 2.7, eqs. 2.32-2.48) against the physics of an independently written
// spring network (tests/distribution/spring_network.h): the particular solution is the
// quasi-static response to a load, the active internal forces are what motor displacements
// produce at equilibrium; plus the algebraic invariants on random matrices.
#include "controller/distribution/force_distribution.h"

#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "tests/distribution/random_hand.h"
#include "tests/distribution/spring_network.h"

namespace biomorph {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using testing::HandLikeNetwork;
using testing::MakeRandomHand;
using testing::RandomHand;
using testing::RandomMatrix;
using testing::RandomNetwork;
using testing::SpringNetwork;

// Numerical rank and orthonormal range basis by SVD (a different decomposition than the library's
// column-pivoted QR).
int SvdRank(const MatrixXd& A, double tol = 1e-9) {
  if (A.size() == 0) return 0;
  Eigen::JacobiSVD<MatrixXd> svd(A);
  const auto& sv = svd.singularValues();
  int rank = 0;
  for (int i = 0; i < sv.size(); ++i) rank += sv(i) > tol * sv(0);
  return rank;
}
int SvdRankAbsolute(const MatrixXd& A, double tol) {
  if (A.size() == 0) return 0;
  Eigen::JacobiSVD<MatrixXd> svd(A);
  return static_cast<int>((svd.singularValues().array() > tol).count());
}
MatrixXd SvdRange(const MatrixXd& A, double tol = 1e-9) {
  Eigen::JacobiSVD<MatrixXd> svd(A, Eigen::ComputeFullU);
  return svd.matrixU().leftCols(SvdRank(A, tol));
}
MatrixXd SvdNull(const MatrixXd& A, double tol = 1e-9) {
  Eigen::JacobiSVD<MatrixXd> svd(A, Eigen::ComputeFullV);
  return svd.matrixV().rightCols(A.cols() - SvdRank(A, tol));
}
MatrixXd Projector(const MatrixXd& orthonormal) { return orthonormal * orthonormal.transpose(); }
// The Euclidean orthogonal projector onto range(A) (A of full column rank; E and Ep are
// orthonormal in the Kbar^-1 metric, not the Euclidean one).
MatrixXd RangeProjector(const MatrixXd& A) {
  const Eigen::HouseholderQR<MatrixXd> qr(A);
  return Projector(qr.householderQ() * MatrixXd::Identity(A.rows(), A.cols()));
}
// B^T Kbar^-1 A (the metric the internal-force bases are orthonormal in).
MatrixXd KbarInner(const MatrixXd& Kbar, const MatrixXd& B, const MatrixXd& A) {
  return B.transpose() * Kbar.llt().solve(A);
}

// Row-scaled copy (unit rows) for rank tests independent of coordinate units.
MatrixXd UnitRows(MatrixXd A) {
  for (int i = 0; i < A.rows(); ++i) {
    const double n = A.row(i).norm();
    if (n > 0) A.row(i) /= n;
  }
  return A;
}

MatrixXd GammaT(const MatrixXd& Gamma, int s) {
  MatrixXd GT = MatrixXd::Zero(Gamma.rows(), s + Gamma.cols());
  GT.rightCols(Gamma.cols()) = Gamma;
  return GT;
}

VectorXd RandomWrench(std::mt19937& rng, int nv) {
  VectorXd FB = RandomMatrix(rng, nv, 1);
  for (int i = 0; i < nv; ++i) {
    if (i % 6 >= 3) FB(i) *= 0.01;  // moments ~ N * cm
  }
  return FB;
}

ForceDistribution MakeAndUpdate(const SpringNetwork& net) {
  ForceDistribution fd(net.nv(), net.s(), net.r(), net.q());
  const DistributionStatus status = fd.Update(net.G(), net.T(), net.K(), net.Kt(), net.Gamma);
  EXPECT_TRUE(status.ok()) << status.Describe();
  return fd;
}

// The checks shared by the hand-like and the random networks.
void CheckAgainstNetwork(const SpringNetwork& net, std::mt19937& rng, const std::string& name) {
  SCOPED_TRACE(name);
  ForceDistribution fd = MakeAndUpdate(net);
  ASSERT_TRUE(fd.ready());
  const int nv = net.nv(), m = net.s() + net.r(), q = net.q();
  const MatrixXd Gbar = fd.Gbar();
  ASSERT_EQ(SvdRank(UnitRows(Gbar)), nv) << "the network is not well posed";
  EXPECT_EQ(fd.gbar_rank(), nv);

  // Particular solution: the quasi-static response of the compliant system (motors fixed) to the
  // load -FB, from energy minimisation; without and with the network's preload.
  const VectorXd fhat = net.Preload();
  const VectorXd zero_q = VectorXd::Zero(q);
  for (int trial = 0; trial < 3; ++trial) {
    const VectorXd FB = RandomWrench(rng, nv);
    VectorXd fbar_p(m), fbar_pre(m);
    ASSERT_TRUE(fd.ParticularSolution(FB, fbar_p).ok());
    ASSERT_TRUE(fd.ParticularSolution(FB, fhat, fbar_pre).ok());
    const double scale = fbar_p.norm();
    EXPECT_LT((Gbar * fbar_p - FB).norm(), 1e-10 * (FB.norm() + Gbar.norm() * scale));
    EXPECT_LT((Gbar * fbar_pre - FB).norm(), 1e-10 * (FB.norm() + Gbar.norm() * fbar_pre.norm()));

    const VectorXd dtheta = net.Equilibrium(FB, zero_q);
    // Without preload the network's response to -FB is from zero force:
    SpringNetwork bare = net;
    for (auto& c : bare.contacts) c.fhat.setZero();
    for (auto& t : bare.tendons) t.that = 0.0;
    const VectorXd f_bare = bare.Forces(bare.Equilibrium(FB, zero_q), zero_q);
    EXPECT_LT((fbar_p - f_bare).norm(), 1e-7 * scale) << "fbar_p\n"
                                                       << fbar_p.transpose() << "\nnetwork\n"
                                                       << f_bare.transpose();
    const VectorXd f_total = net.Forces(dtheta, zero_q);
    EXPECT_LT((fbar_pre - f_total).norm(), 1e-7 * f_total.norm());

    // Minimum complementary energy: fbar_p is Kbar^-1-orthogonal to the internal forces.
    const MatrixXd internal = SvdNull(Gbar);
    const VectorXd w = fd.Kbar().llt().solve(fbar_p);
    EXPECT_LT((internal.transpose() * w).norm(), 1e-9 * w.norm());
  }

  // Active internal forces.
  const auto E = fd.ActiveInternalBasis();
  const auto Ep = fd.PreloadBasis();
  const int e = static_cast<int>(E.cols()), p = static_cast<int>(Ep.cols());
  EXPECT_LT((Gbar * E).norm(), 1e-10 * Gbar.norm());
  EXPECT_LT((KbarInner(fd.Kbar(), E, E) - MatrixXd::Identity(e, e)).norm(), 1e-12);
  EXPECT_EQ(SvdRank(E), e);
  MatrixXd stacked(nv + q, m);
  stacked << UnitRows(Gbar), GammaT(net.Gamma, net.s());
  const int rank_stacked = SvdRank(stacked);
  EXPECT_EQ(e, rank_stacked - nv);
  EXPECT_EQ(p, m - rank_stacked);
  EXPECT_EQ(e + p, m - nv);
  if (rank_stacked == m) {
    EXPECT_EQ(e, m - nv) << "all internal forces controllable";
  }

  // Motor displacements: at the new equilibrium (no added load) the force change is internal,
  // lies in range(E), equals Kbar Mx [dtheta; dq], and the responses to the q unit motor moves
  // span all of range(E). Scales: a motor's own stiffness times its displacement (a motor whose
  // tendon alone resists some motion produces no internal force at all).
  SpringNetwork bare = net;
  for (auto& c : bare.contacts) c.fhat.setZero();
  for (auto& t : bare.tendons) t.that = 0.0;
  MatrixXd responses(m, q);
  for (int i = 0; i < q; ++i) {
    VectorXd dq = VectorXd::Zero(q);
    dq(i) = 1e-3;
    const VectorXd dtheta = bare.Equilibrium(VectorXd::Zero(nv), dq);
    const VectorXd f = bare.Forces(dtheta, dq);
    const double scale = (fd.Kbar() * GammaT(net.Gamma, net.s()).transpose() * dq).norm();
    responses.col(i) = f / scale;
    EXPECT_LT((Gbar * f).norm(), 1e-8 * Gbar.norm() * scale);
    EXPECT_LT((f - E * KbarInner(fd.Kbar(), E, f)).norm(), 1e-7 * scale);
    VectorXd motion(nv + q);
    motion << dtheta, dq;
    EXPECT_LT((fd.Kbar() * fd.MotionMatrix() * motion - f).norm(), 1e-7 * scale)
        << "sign of Mx: Kbar Mx [dtheta; dq] is the spring-force change";
  }
  const int rank_responses = SvdRankAbsolute(responses, 1e-7);
  EXPECT_EQ(rank_responses, e);
  if (e > 0 && rank_responses == e) {
    Eigen::JacobiSVD<MatrixXd> svd(responses, Eigen::ComputeFullU);
    const MatrixXd range = svd.matrixU().leftCols(e);
    EXPECT_LT((Projector(range) - RangeProjector(E)).norm(), 1e-6);
  }
  // Conversely every E y is reached: E y = Kbar Mx N z for some z (least squares, zero residual),
  // and N is the null space of Gbar Kbar Mx (bodies stay in equilibrium).
  const MatrixXd KMx = fd.Kbar() * fd.MotionMatrix();
  const MatrixXd& N = fd.NullSpace();
  EXPECT_LT((Gbar * KMx * N).norm(), 1e-9 * (Gbar * KMx).norm() * N.norm());
  if (e > 0) {
    const VectorXd y = RandomMatrix(rng, e, 1);
    const MatrixXd KMxN = KMx * N;
    const VectorXd z = KMxN.completeOrthogonalDecomposition().solve(E * y);
    EXPECT_LT((KMxN * z - E * y).norm(), 1e-8 * y.norm());
  }

  // Preload subspace: internal, loads no motor, Kbar^-1-orthogonal to E.
  if (p > 0) {
    EXPECT_LT((Gbar * Ep).norm(), 1e-10 * Gbar.norm());
    EXPECT_LT((GammaT(net.Gamma, net.s()) * Ep).norm(), 1e-12);
    EXPECT_LT((KbarInner(fd.Kbar(), Ep, Ep) - MatrixXd::Identity(p, p)).norm(), 1e-12);
    if (e > 0) {
      const MatrixXd cross = E.transpose() * fd.Kbar().llt().solve(MatrixXd(Ep));
      EXPECT_LT(cross.norm(), 1e-9 * fd.Kbar().inverse().norm());
    }
  }

  // Compose (eq. 2.48).
  const VectorXd FB = RandomWrench(rng, nv);
  VectorXd fbar_p(m), fbar(m);
  ASSERT_TRUE(fd.ParticularSolution(FB, fbar_p).ok());
  const VectorXd y = RandomMatrix(rng, e, 1);
  ASSERT_TRUE(fd.Compose(fbar_p, y, fbar).ok());
  EXPECT_LT((fbar - fbar_p - E * y).norm(), 1e-12 * (fbar.norm() + 1));
  EXPECT_LT((Gbar * fbar - FB).norm(), 1e-9 * (FB.norm() + Gbar.norm() * fbar.norm()));
}

TEST(ForceDistributionTest, HandLikeFingerAllControllable) {
  std::mt19937 rng(1);
  const SpringNetwork net = HandLikeNetwork(4);
  CheckAgainstNetwork(net, rng, "hand-like, 4 motors");
  ForceDistribution fd = MakeAndUpdate(net);
  EXPECT_EQ(fd.active_dimension(), 2);  // s + r - nv = 10 + 4 - 12
  EXPECT_EQ(fd.preload_dimension(), 0);
}

TEST(ForceDistributionTest, HandLikeFingerWithPreload) {
  std::mt19937 rng(2);
  CheckAgainstNetwork(HandLikeNetwork(4, /*with_preload=*/true), rng, "hand-like, preload");
}

TEST(ForceDistributionTest, HandLikeFingerOneMotor) {
  std::mt19937 rng(3);
  const SpringNetwork net = HandLikeNetwork(1);
  CheckAgainstNetwork(net, rng, "hand-like, 1 motor");
  ForceDistribution fd = MakeAndUpdate(net);
  EXPECT_EQ(fd.active_dimension(), 1);
  EXPECT_EQ(fd.preload_dimension(), 1);
}

TEST(ForceDistributionTest, RandomNetworks) {
  std::mt19937 rng(4);
  int checked = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const int n = 1 + trial % 3;
    const int tendons = 2 + trial % 4;
    std::mt19937 net_rng(100 + trial);
    std::uniform_int_distribution<int> motors(1, tendons);
    const SpringNetwork net = RandomNetwork(net_rng, n, /*extra_contacts=*/n, tendons, motors(net_rng));
    MatrixXd Gbar(net.nv(), net.s() + net.r());
    Gbar << net.G(), net.T();
    if (SvdRank(UnitRows(Gbar)) < net.nv()) continue;  // not well posed: covered elsewhere
    CheckAgainstNetwork(net, rng, "random network " + std::to_string(trial));
    ++checked;
  }
  EXPECT_GE(checked, 8);
}

// Random dense matrices (no physical structure): algebraic invariants and the thesis's recipe for
// N = null(Gbar Kbar Mx) by SVD.
TEST(ForceDistributionTest, RandomMatricesInvariants) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const int nv = 6 * (1 + trial % 3);
    const int blocks = nv / 4 + 1 + trial % 3;
    std::vector<int> sizes;
    int s = 0;
    for (int b = 0; b < blocks; ++b) {
      sizes.push_back(4 + (b + trial) % 2);
      s += sizes.back();
    }
    const int r = 1 + trial % 5;
    const int q = (trial % 2 == 0) ? r : std::max(1, r - 2);
    SCOPED_TRACE("nv " + std::to_string(nv) + " s " + std::to_string(s) + " r " +
                 std::to_string(r) + " q " + std::to_string(q));
    const MatrixXd G = RandomMatrix(rng, nv, s), T = RandomMatrix(rng, nv, r);
    MatrixXd K = MatrixXd::Zero(s, s);
    for (int b = 0, row = 0; b < blocks; row += sizes[b], ++b) {
      const MatrixXd A = RandomMatrix(rng, sizes[b], sizes[b]);
      K.block(row, row, sizes[b], sizes[b]) = A * A.transpose() + MatrixXd::Identity(sizes[b], sizes[b]);
    }
    MatrixXd Kt = MatrixXd::Zero(r, r);
    for (int j = 0; j < r; ++j) Kt(j, j) = 0.5 + std::abs(RandomMatrix(rng, 1, 1)(0));
    MatrixXd Gamma = MatrixXd::Zero(q, r);
    for (int i = 0; i < q; ++i) Gamma(i, i) = 1.0;

    ForceDistribution fd(nv, s, r, q);
    const DistributionStatus status = fd.Update(G, T, K, Kt, Gamma);
    ASSERT_TRUE(status.ok()) << status.Describe();
    const int m = s + r;
    MatrixXd Gbar(nv, m);
    Gbar << G, T;
    EXPECT_EQ((fd.Gbar() - Gbar).norm(), 0.0);
    const VectorXd FB = RandomMatrix(rng, nv, 1);
    VectorXd fbar_p(m);
    ASSERT_TRUE(fd.ParticularSolution(FB, fbar_p).ok());
    EXPECT_LT((Gbar * fbar_p - FB).norm(), 1e-10 * (1 + Gbar.norm() * fbar_p.norm()));
    // Closed form with an independent inverse.
    MatrixXd Kbar = MatrixXd::Zero(m, m);
    Kbar.topLeftCorner(s, s) = K;
    Kbar.bottomRightCorner(r, r) = Kt;
    const VectorXd direct = Kbar * Gbar.transpose() * (Gbar * Kbar * Gbar.transpose()).inverse() * FB;
    EXPECT_LT((fbar_p - direct).norm(), 1e-9 * direct.norm());

    const auto E = fd.ActiveInternalBasis();
    const auto Ep = fd.PreloadBasis();
    const int e = static_cast<int>(E.cols());
    EXPECT_LT((Gbar * E).norm(), 1e-10 * Gbar.norm());
    EXPECT_LT((KbarInner(Kbar, E, E) - MatrixXd::Identity(e, e)).norm(), 1e-12);
    EXPECT_EQ(e + Ep.cols(), m - nv);
    EXPECT_EQ(e, std::min(q, m - nv));  // generic
    // Full rank and well conditioned: the fast path exactly when no preload subspace is left.
    EXPECT_EQ(fd.used_normal_equations(), Ep.cols() == 0);

    // Thesis recipe: N by SVD of Gbar Kbar Mx, E = range(Kbar Mx N).
    const MatrixXd KMx = Kbar * fd.MotionMatrix();
    const MatrixXd N_svd = SvdNull(Gbar * KMx);
    EXPECT_EQ(N_svd.cols(), q);
    if (e > 0) {
      const MatrixXd E_svd = SvdRange(KMx * N_svd);
      EXPECT_EQ(E_svd.cols(), e);
      EXPECT_LT((Projector(E_svd) - RangeProjector(E)).norm(), 1e-8);
    }
    // Mx as settled: [[-G^T, 0], [-T^T, -Gamma^T]].
    MatrixXd Mx = MatrixXd::Zero(m, nv + q);
    Mx.topLeftCorner(s, nv) = -G.transpose();
    Mx.bottomLeftCorner(r, nv) = -T.transpose();
    Mx.bottomRightCorner(r, q) = -Gamma.transpose();
    EXPECT_EQ((fd.MotionMatrix() - Mx).norm(), 0.0);
  }
}

// The two methods are independent computations of the same quantities: the normal equations
// (Cholesky of B^T B over B's sparse rows) and the column-pivoted QR of B. They agree, and kAuto
// takes the fast path exactly when Gbar has full rank and there is no preload subspace.
TEST(ForceDistributionTest, NormalEquationsAndQRAgree) {
  std::mt19937 rng(11);
  std::vector<std::pair<std::string, SpringNetwork>> nets = {
      {"hand-like, 4 motors", HandLikeNetwork(4)}, {"hand-like, 1 motor", HandLikeNetwork(1)}};
  for (int trial = 0; trial < 8; ++trial) {
    std::mt19937 net_rng(200 + trial);
    const int n = 1 + trial % 3, tendons = 3 + trial % 3;
    nets.emplace_back("random network " + std::to_string(trial),
                      RandomNetwork(net_rng, n, /*extra_contacts=*/n, tendons, tendons));
  }
  int fast = 0;
  for (const auto& [name, net] : nets) {
    SCOPED_TRACE(name);
    ForceDistributionOptions qr_options;
    qr_options.method = ForceDistributionMethod::kQR;
    ForceDistribution automatic(net.nv(), net.s(), net.r(), net.q());
    ForceDistribution qr(net.nv(), net.s(), net.r(), net.q(), qr_options);
    const DistributionStatus a = automatic.Update(net.G(), net.T(), net.K(), net.Kt(), net.Gamma);
    const DistributionStatus b = qr.Update(net.G(), net.T(), net.K(), net.Kt(), net.Gamma);
    ASSERT_EQ(a.ok(), b.ok()) << a.Describe() << " / " << b.Describe();
    if (!a.ok()) continue;
    EXPECT_FALSE(qr.used_normal_equations());
    EXPECT_EQ(automatic.used_normal_equations(), qr.preload_dimension() == 0);
    fast += automatic.used_normal_equations();
    EXPECT_EQ(automatic.active_dimension(), qr.active_dimension());
    EXPECT_EQ(automatic.preload_dimension(), qr.preload_dimension());
    const int m = static_cast<int>(automatic.m());
    for (int trial = 0; trial < 2; ++trial) {
      const VectorXd FB = RandomWrench(rng, net.nv());
      VectorXd fa(m), fq(m);
      ASSERT_TRUE(automatic.ParticularSolution(FB, fa).ok());
      ASSERT_TRUE(qr.ParticularSolution(FB, fq).ok());
      EXPECT_LT((fa - fq).norm(), 1e-9 * fq.norm());
    }
    EXPECT_LT((automatic.WeightedRightInverse() - qr.WeightedRightInverse()).norm(),
              1e-9 * qr.WeightedRightInverse().norm());
    EXPECT_LT((automatic.NullSpace() - qr.NullSpace()).norm(), 1e-9 * qr.NullSpace().norm());
    if (qr.active_dimension() > 0) {
      EXPECT_LT((RangeProjector(automatic.ActiveInternalBasis()) - RangeProjector(qr.ActiveInternalBasis())).norm(),
                1e-8);
    }
  }
  EXPECT_GE(fast, 1) << "networks that took the normal equations";
}

// The object as the hub of the normal equations (the controller's choice) against the same
// normal equations eliminated as one dense block: identical results to round-off, E column by
// column (the same motor columns are chosen in the same order), and E spanning the SVD's
// internal-force subspace.
TEST(ForceDistributionTest, BlockArrowEliminationMatchesTheDenseOne) {
  std::mt19937 rng(31);
  struct Case {
    int fingers, bones, tendons;
  };
  for (const Case c : {Case{2, 2, 4}, Case{3, 2, 4}, Case{3, 3, 4}, Case{5, 3, 4}}) {
    SCOPED_TRACE(std::to_string(c.fingers) + " fingers of " + std::to_string(c.bones) + " bones");
    const RandomHand hand = MakeRandomHand(rng, c.fingers, c.bones, c.tendons);
    const int nv = hand.nv, s = static_cast<int>(hand.G.cols()), r = static_cast<int>(hand.T.cols()), q = r;
    ForceDistributionOptions hub_options;
    for (int k = 0; k < 6; ++k) hub_options.hub_coordinates.push_back(k);
    ForceDistribution arrow(nv, s, r, q, hub_options), dense(nv, s, r, q);
    ASSERT_TRUE(arrow.Update(hand.G, hand.T, hand.K, hand.Kt, hand.Gamma).ok());
    ASSERT_TRUE(dense.Update(hand.G, hand.T, hand.K, hand.Kt, hand.Gamma).ok());
    ASSERT_TRUE(arrow.used_normal_equations());
    ASSERT_TRUE(dense.used_normal_equations());
    ASSERT_EQ(arrow.active_dimension(), s + r - nv);
    ASSERT_EQ(dense.active_dimension(), s + r - nv);
    const VectorXd FB = RandomWrench(rng, nv);
    VectorXd fa(s + r), fd(s + r);
    ASSERT_TRUE(arrow.ParticularSolution(FB, fa).ok());
    ASSERT_TRUE(dense.ParticularSolution(FB, fd).ok());
    EXPECT_LT((fa - fd).norm(), 1e-10 * fd.norm());
    EXPECT_LT((arrow.Gbar() * fa - FB).norm(), 1e-10 * (FB.norm() + arrow.Gbar().norm() * fa.norm()));
    const MatrixXd Ea = arrow.ActiveInternalBasis(), Ed = dense.ActiveInternalBasis();
    EXPECT_LT((Ea - Ed).norm(), 1e-9);
    EXPECT_LT((RangeProjector(Ea) - Projector(SvdNull(arrow.Gbar()))).norm(), 1e-8);
    EXPECT_LT((arrow.NullSpace() - dense.NullSpace()).norm(), 1e-9 * dense.NullSpace().norm());
    EXPECT_LT((arrow.WeightedRightInverse() - dense.WeightedRightInverse()).norm(),
              1e-9 * dense.WeightedRightInverse().norm());
  }
  EXPECT_THROW(ForceDistribution(12, 10, 4, 4, [] {
                 ForceDistributionOptions o;
                 o.hub_coordinates = {3, 3};
                 return o;
               }()),
               std::invalid_argument);
}

// One ForceDistribution updated first on one hand and then on a hand whose B has another sparsity
// pattern (it keeps the ordering and segments of the last pattern while that holds) against a
// fresh one on the second hand: bitwise the same results (the same ordering, scaling and operations
// whether the pattern was kept or found anew). The pattern changes are a nonzero that vanishes (one
// fewer per row), a new nonzero within the row's block (one more), both in one row (the same count,
// another set), and a tendon that crosses into another finger (two blocks merge, so the ordering
// changes).
TEST(ForceDistributionTest, AnUpdateAfterThePatternChangedMatchesAFreshOne) {
  struct Case {
    const char* name;
    void (*change)(RandomHand&);
  };
  // Hand of 3 fingers of 3 bones: coordinates 6 + 18 f + 6 b .. (finger f, bone b); contact row 0
  // is finger 0's first joint (bone 0 only), tendon column 0 crosses finger 0's bone 0.
  const Case cases[] = {
      {"the values only (the same pattern)", [](RandomHand&) {}},
      {"a nonzero vanishes", [](RandomHand& hand) { hand.G(6, 0) = 0.0; }},
      {"a nonzero appears in the row's block", [](RandomHand& hand) { hand.G(12, 0) = 0.7; }},
      {"one nonzero moves within the block", [](RandomHand& hand) {
         hand.G(6, 0) = 0.0;
         hand.G(12, 0) = 0.7;
       }},
      {"a tendon crosses into another finger", [](RandomHand& hand) { hand.T(6 + 18 + 3, 0) = 0.5; }},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    std::mt19937 rng(53);
    const RandomHand first = MakeRandomHand(rng, 3, 3, 4);
    RandomHand second = MakeRandomHand(rng, 3, 3, 4);
    c.change(second);
    const int nv = first.nv, s = static_cast<int>(first.G.cols()), r = static_cast<int>(first.T.cols()), q = r;
    ForceDistributionOptions hub_options;
    for (int k = 0; k < 6; ++k) hub_options.hub_coordinates.push_back(k);
    ForceDistribution reused(nv, s, r, q, hub_options), fresh(nv, s, r, q, hub_options);
    ASSERT_TRUE(reused.Update(first.G, first.T, first.K, first.Kt, first.Gamma).ok());
    ASSERT_TRUE(reused.used_normal_equations());
    ASSERT_TRUE(reused.Update(second.G, second.T, second.K, second.Kt, second.Gamma).ok());
    ASSERT_TRUE(fresh.Update(second.G, second.T, second.K, second.Kt, second.Gamma).ok());
    ASSERT_TRUE(reused.used_normal_equations());
    ASSERT_TRUE(fresh.used_normal_equations());
    const VectorXd FB = RandomWrench(rng, nv);
    VectorXd fr(s + r), ff(s + r);
    ASSERT_TRUE(reused.ParticularSolution(FB, fr).ok());
    ASSERT_TRUE(fresh.ParticularSolution(FB, ff).ok());
    EXPECT_EQ((fr - ff).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_LT((reused.Gbar() * fr - FB).norm(), 1e-10 * (FB.norm() + reused.Gbar().norm() * fr.norm()));
    EXPECT_EQ((MatrixXd(reused.ActiveInternalBasis()) - MatrixXd(fresh.ActiveInternalBasis())).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_LT((reused.Gbar() * MatrixXd(reused.ActiveInternalBasis())).norm(), 1e-9 * reused.Gbar().norm());
    EXPECT_EQ((reused.NullSpace() - fresh.NullSpace()).cwiseAbs().maxCoeff(), 0.0);
    // Gbar() is the inputs, bitwise, whether the update copied them (a new pattern) or kept only
    // their values at the pattern's entries (the same pattern).
    MatrixXd inputs(nv, s + r);
    inputs << second.G, second.T;
    EXPECT_EQ((reused.Gbar() - inputs).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ((fresh.Gbar() - inputs).cwiseAbs().maxCoeff(), 0.0);
  }
}

// While B keeps its pattern the update reads G and T at the pattern's entries only (and counts the
// rest's nonzeros): a non-finite entry on the pattern or off it is still named, and the next clean
// update answers as a fresh one does, bitwise.
TEST(ForceDistributionTest, ANonFiniteEntryIsNamedOnOrOffTheKeptPattern) {
  struct Case {
    const char* name;
    int row, col;  // of G; row 0 of Gbar touches bone 0 of finger 0 only (coordinates 6..11)
    double value;
  };
  const Case cases[] = {
      {"a NaN on the pattern", 7, 0, std::nan("")},
      {"an infinity on the pattern", 6, 0, INFINITY},
      {"a NaN off the pattern", 40, 0, std::nan("")},
      {"an infinity off the pattern", 2, 0, -INFINITY},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    std::mt19937 rng(59);
    const RandomHand first = MakeRandomHand(rng, 3, 3, 4);
    const RandomHand second = MakeRandomHand(rng, 3, 3, 4);
    const int nv = first.nv, s = static_cast<int>(first.G.cols()), r = static_cast<int>(first.T.cols()), q = r;
    ASSERT_NE(first.G(7, 0), 0.0);
    ASSERT_EQ(first.G(40, 0), 0.0);
    ASSERT_EQ(first.G(2, 0), 0.0);
    ForceDistributionOptions hub_options;
    for (int k = 0; k < 6; ++k) hub_options.hub_coordinates.push_back(k);
    ForceDistribution kept(nv, s, r, q, hub_options), fresh(nv, s, r, q, hub_options);
    ASSERT_TRUE(kept.Update(first.G, first.T, first.K, first.Kt, first.Gamma).ok());
    ASSERT_TRUE(kept.used_normal_equations());
    MatrixXd bad = second.G;
    bad(c.row, c.col) = c.value;
    const DistributionStatus st = kept.UpdateGeometry(bad, second.T);
    EXPECT_EQ(st.code, DistributionCode::kNonFinite) << st.Describe();
    EXPECT_STREQ(st.input, "G");
    EXPECT_EQ(st.row, c.row);
    EXPECT_EQ(st.col, c.col);
    EXPECT_FALSE(kept.ready());
    ASSERT_TRUE(kept.UpdateGeometry(second.G, second.T).ok());
    ASSERT_TRUE(fresh.Update(second.G, second.T, first.K, first.Kt, first.Gamma).ok());
    EXPECT_EQ((MatrixXd(kept.ActiveInternalBasis()) - MatrixXd(fresh.ActiveInternalBasis())).cwiseAbs().maxCoeff(), 0.0);
  }
}

// UpdateGeometry keeps the last Update's K, Kt and Gamma: on a second hand it gives bitwise what
// Update with those constants gives, on both paths; it refuses (kNotReady) before any Update and
// after an Update that rejected its constants, and answers again once one accepts them.
TEST(ForceDistributionTest, AGeometryUpdateIsAnUpdateWithTheLastConstants) {
  std::mt19937 rng(61);
  const RandomHand first = MakeRandomHand(rng, 3, 3, 4);
  const RandomHand second = MakeRandomHand(rng, 3, 3, 4);
  const int nv = first.nv, s = static_cast<int>(first.G.cols()), r = static_cast<int>(first.T.cols()), q = r;
  for (const ForceDistributionMethod method : {ForceDistributionMethod::kAuto, ForceDistributionMethod::kQR}) {
    SCOPED_TRACE(method == ForceDistributionMethod::kAuto ? "normal equations" : "QR path");
    ForceDistributionOptions options;
    options.method = method;
    for (int k = 0; k < 6; ++k) options.hub_coordinates.push_back(k);
    ForceDistribution geometry(nv, s, r, q, options), full(nv, s, r, q, options);
    EXPECT_EQ(geometry.UpdateGeometry(first.G, first.T).code, DistributionCode::kNotReady);
    EXPECT_FALSE(geometry.ready());
    ASSERT_TRUE(geometry.Update(first.G, first.T, first.K, first.Kt, first.Gamma).ok());
    ASSERT_TRUE(geometry.UpdateGeometry(second.G, second.T).ok());
    ASSERT_TRUE(full.Update(second.G, second.T, first.K, first.Kt, first.Gamma).ok());
    EXPECT_EQ(geometry.used_normal_equations(), method == ForceDistributionMethod::kAuto);
    const VectorXd FB = RandomWrench(rng, nv);
    VectorXd fg(s + r), ff(s + r);
    ASSERT_TRUE(geometry.ParticularSolution(FB, fg).ok());
    ASSERT_TRUE(full.ParticularSolution(FB, ff).ok());
    EXPECT_EQ((fg - ff).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ((MatrixXd(geometry.ActiveInternalBasis()) - MatrixXd(full.ActiveInternalBasis())).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ((geometry.NullSpace() - full.NullSpace()).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_LT((geometry.Gbar() * fg - FB).norm(), 1e-10 * (FB.norm() + geometry.Gbar().norm() * fg.norm()));
    // Rejected constants (K not positive definite) leave nothing to keep.
    MatrixXd K_bad = first.K;
    K_bad(0, 0) = -1.0;
    EXPECT_EQ(geometry.Update(first.G, first.T, K_bad, first.Kt, first.Gamma).code, DistributionCode::kNotPositiveDefinite);
    EXPECT_EQ(geometry.UpdateGeometry(second.G, second.T).code, DistributionCode::kNotReady);
    // A geometry failure (here a G of the wrong size) keeps them.
    ASSERT_TRUE(geometry.Update(first.G, first.T, first.K, first.Kt, first.Gamma).ok());
    EXPECT_EQ(geometry.UpdateGeometry(second.G.leftCols(s - 1), second.T).code, DistributionCode::kSizeMismatch);
    ASSERT_TRUE(geometry.UpdateGeometry(second.G, second.T).ok());
    ASSERT_TRUE(geometry.ParticularSolution(FB, fg).ok());
    EXPECT_EQ((fg - ff).cwiseAbs().maxCoeff(), 0.0);
  }
}

// The fast path's E column by column from an independent recipe: the internal-force projector
// from a Householder QR of B = L Gbar^T (Pi = I - Q1 Q1^T), the motor responses P = Pi X (X =
// [0; Lt^T Gamma^T], each column relative to |X_j|), their order from Eigen's column-pivoted QR of
// P, and E = L Q with Q the thin QR of P in that order (positive diagonal): Gram-Schmidt of L P in
// the Kbar^-1 metric. (The library orders P's columns by a pivoted Cholesky of P^T P, takes R from
// it and eliminates blocks into the hub.) Then the properties any basis must have: Gbar E = 0,
// E^T Kbar^-1 E = I, and the span of L P's columns (the motor responses, eq. 2.40).
TEST(ForceDistributionTest, FastPathBasisIsKbarGramSchmidtOfTheMotorResponsesInPivotedQROrder) {
  std::mt19937 rng(41);
  struct Case {
    int fingers, bones, tendons;
  };
  int checked = 0;
  for (const Case c : {Case{2, 2, 4}, Case{3, 3, 4}, Case{4, 3, 4}}) {
    SCOPED_TRACE(std::to_string(c.fingers) + " fingers of " + std::to_string(c.bones) + " bones");
    const RandomHand hand = MakeRandomHand(rng, c.fingers, c.bones, c.tendons);
    const int nv = hand.nv, s = static_cast<int>(hand.G.cols()), r = static_cast<int>(hand.T.cols()), q = r;
    const int m = s + r, h = m - nv;
    ForceDistributionOptions hub_options;
    for (int k = 0; k < 6; ++k) hub_options.hub_coordinates.push_back(k);
    ForceDistribution fd(nv, s, r, q, hub_options);
    ASSERT_TRUE(fd.Update(hand.G, hand.T, hand.K, hand.Kt, hand.Gamma).ok());
    ASSERT_TRUE(fd.used_normal_equations());
    ASSERT_EQ(fd.active_dimension(), h);

    VectorXd L(m);
    L << hand.K.diagonal().cwiseSqrt(), hand.Kt.diagonal().cwiseSqrt();
    MatrixXd Gbar(nv, m);
    Gbar << hand.G, hand.T;
    const MatrixXd B = L.asDiagonal() * Gbar.transpose();
    const Eigen::HouseholderQR<MatrixXd> qr_b(B);
    const MatrixXd Q1 = qr_b.householderQ() * MatrixXd::Identity(m, nv);
    const MatrixXd Pi = MatrixXd::Identity(m, m) - Q1 * Q1.transpose();
    MatrixXd X = MatrixXd::Zero(m, q);
    X.bottomRows(r) = hand.Kt.diagonal().cwiseSqrt().asDiagonal() * hand.Gamma.transpose();
    MatrixXd P = Pi * X;
    for (int j = 0; j < q; ++j) P.col(j) /= X.col(j).norm();
    const Eigen::ColPivHouseholderQR<MatrixXd> qr_p(P);
    MatrixXd F(m, h);
    for (int k = 0; k < h; ++k) F.col(k) = P.col(qr_p.colsPermutation().indices()(k));
    const Eigen::HouseholderQR<MatrixXd> qr_f(F);
    MatrixXd Q = qr_f.householderQ() * MatrixXd::Identity(m, h);
    for (int k = 0; k < h; ++k) {
      if (qr_f.matrixQR()(k, k) < 0.0) Q.col(k) *= -1.0;
    }
    const MatrixXd E = fd.ActiveInternalBasis();
    EXPECT_LT((E - L.asDiagonal() * Q).norm(), 1e-8 * L.maxCoeff());
    EXPECT_LT((Gbar * E).norm(), 1e-10 * Gbar.norm() * L.maxCoeff());
    EXPECT_LT((KbarInner(fd.Kbar(), E, E) - MatrixXd::Identity(h, h)).norm(), 1e-12);
    EXPECT_LT((RangeProjector(E) - RangeProjector(L.asDiagonal() * F)).norm(), 1e-9);
    ++checked;
  }
  EXPECT_EQ(checked, 3);
}

TEST(ForceDistributionTest, RankDeficientGbarIsReportedNotNaN) {
  // The finger without its tendons: both flexion rotations are unresisted (rank 10 < 12).
  SpringNetwork net = HandLikeNetwork(4);
  ForceDistribution fd(net.nv(), net.s(), net.r(), net.q());
  MatrixXd T = net.T();
  T.setZero();  // the tendons go slack in the model (zero Jacobian)
  DistributionStatus status = fd.Update(net.G(), T, net.K(), net.Kt(), net.Gamma);
  EXPECT_EQ(status.code, DistributionCode::kGbarRankDeficient);
  EXPECT_EQ(status.rank, 10);
  EXPECT_EQ(status.required_rank, 12);
  EXPECT_GE(status.unresisted_coordinate, 0);
  EXPECT_LT(status.unresisted_coordinate, 12);
  EXPECT_NE(status.Describe().find("rank 10 < nv = 12"), std::string::npos) << status.Describe();
  EXPECT_FALSE(fd.ready());
  EXPECT_EQ(fd.gbar_rank(), 10);
  EXPECT_EQ(fd.active_dimension(), 0);
  VectorXd fbar(fd.m());
  fbar.setConstant(7.0);
  EXPECT_EQ(fd.ParticularSolution(VectorXd::Ones(12), fbar).code, DistributionCode::kNotReady);
  EXPECT_TRUE(fbar.allFinite());
  EXPECT_EQ(fbar.norm(), 0.0);

  // A coordinate nothing acts on (zero row) is named.
  MatrixXd G = net.G();
  MatrixXd T2 = net.T();
  G.row(7).setZero();
  T2.row(7).setZero();
  status = fd.Update(G, T2, net.K(), net.Kt(), net.Gamma);
  EXPECT_EQ(status.code, DistributionCode::kGbarRankDeficient);
  EXPECT_EQ(status.unresisted_coordinate, 7);
  EXPECT_NE(status.Describe().find("coordinate 7, body 1"), std::string::npos) << status.Describe();

  // Fewer force components than coordinates.
  ForceDistribution small(12, 4, 2, 1);
  std::mt19937 rng(9);
  status = small.Update(RandomMatrix(rng, 12, 4), MatrixXd::Ones(12, 2),
                        MatrixXd::Identity(4, 4), MatrixXd::Identity(2, 2), MatrixXd::Ones(1, 2));
  EXPECT_EQ(status.code, DistributionCode::kGbarRankDeficient);
  EXPECT_EQ(status.rank, 5);

  // Recovery: a good update afterwards works.
  status = fd.Update(net.G(), net.T(), net.K(), net.Kt(), net.Gamma);
  EXPECT_TRUE(status.ok()) << status.Describe();
  EXPECT_EQ(fd.active_dimension(), 2);
}

TEST(ForceDistributionTest, BadInputsAreReported) {
  const SpringNetwork net = HandLikeNetwork(4);
  ForceDistribution fd(net.nv(), net.s(), net.r(), net.q());
  const MatrixXd G = net.G(), T = net.T(), K = net.K(), Kt = net.Kt(), Gamma = net.Gamma;

  DistributionStatus st = fd.Update(G.topRows(11), T, K, Kt, Gamma);
  EXPECT_EQ(st.code, DistributionCode::kSizeMismatch);
  EXPECT_STREQ(st.input, "G");
  EXPECT_NE(st.Describe().find("'G' is 11 x 10, expected 12 x 10"), std::string::npos) << st.Describe();

  MatrixXd Tn = T;
  Tn(3, 2) = std::nan("");
  st = fd.Update(G, Tn, K, Kt, Gamma);
  EXPECT_EQ(st.code, DistributionCode::kNonFinite);
  EXPECT_STREQ(st.input, "T");
  EXPECT_EQ(st.row, 3);
  EXPECT_EQ(st.col, 2);

  MatrixXd Ka = K;
  Ka(0, 1) = 1.0;
  st = fd.Update(G, T, Ka, Kt, Gamma);
  EXPECT_EQ(st.code, DistributionCode::kNotSymmetric);
  EXPECT_STREQ(st.input, "K");

  MatrixXd Ktn = Kt;
  Ktn(2, 2) = -1.0;
  st = fd.Update(G, T, K, Ktn, Gamma);
  EXPECT_EQ(st.code, DistributionCode::kNotPositiveDefinite);
  EXPECT_STREQ(st.input, "Kt");
  Ktn(2, 2) = 0.0;
  EXPECT_EQ(fd.Update(G, T, K, Ktn, Gamma).code, DistributionCode::kNotPositiveDefinite);

  st = fd.Update(G, T, K, Kt, Gamma.topRows(3));
  EXPECT_EQ(st.code, DistributionCode::kSizeMismatch);
  EXPECT_STREQ(st.input, "Gamma");

  ASSERT_TRUE(fd.Update(G, T, K, Kt, Gamma).ok());
  VectorXd fbar(fd.m());
  VectorXd FB = VectorXd::Ones(12);
  FB(5) = INFINITY;
  st = fd.ParticularSolution(FB, fbar);
  EXPECT_EQ(st.code, DistributionCode::kNonFinite);
  EXPECT_STREQ(st.input, "FB");
  EXPECT_TRUE(fbar.allFinite());
  EXPECT_EQ(fd.ParticularSolution(VectorXd::Ones(11), fbar).code, DistributionCode::kSizeMismatch);
  VectorXd y(3);
  EXPECT_EQ(fd.Compose(fbar, y, fbar).code, DistributionCode::kSizeMismatch);

  EXPECT_THROW(ForceDistribution(0, 4, 1, 1), std::invalid_argument);
  EXPECT_THROW(ForceDistribution(6, 0, 0, 0), std::invalid_argument);
  ForceDistributionOptions bad;
  bad.rank_tolerance = 0.0;
  EXPECT_THROW(ForceDistribution(6, 4, 4, 1, bad), std::invalid_argument);
}

}  // namespace
}  // namespace biomorph
