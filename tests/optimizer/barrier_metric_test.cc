// The metric of y (BarrierProblem::SetInternalMetric): a problem in the basis E and the same
// problem in the basis E T (T invertible, conditioned ~1e3) with the metric T^T Gamma T give the same
// forces and the same max-min margin, through the barrier and through the max-min margin phase;
// an exact identity is no metric (the orthonormal arithmetic, bit for bit); the API's checks.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>

#include <Eigen/QR>
#include <gtest/gtest.h>

#include "controller/optimizer/barrier_optimizer.h"
#include "tests/optimizer/max_min_reference.h"
#include "tests/optimizer/optimizer_test_util.h"

namespace biomorph {
namespace {

using testing::Instance;
using testing::MakeBandedInstance;
using testing::MakeFeasibleInstance;
using testing::ReferenceMaxMin;

// A random e x e T = Q1 diag(s) Q2 (Q1, Q2 random orthogonal, s log-spaced from 1 to `condition`,
// so its condition number is `condition`); T = diag(s) (the scales shuffled) when `diagonal`, which
// keeps a banded problem banded.
Eigen::MatrixXd RandomTransform(int e, unsigned seed, double condition, bool diagonal) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::VectorXd s(e);
  for (int i = 0; i < e; ++i) s(i) = std::pow(condition, e > 1 ? static_cast<double>(i) / (e - 1) : 0.0);
  std::shuffle(s.data(), s.data() + e, rng);
  if (diagonal) return s.asDiagonal();
  auto orthogonal = [&]() {
    Eigen::MatrixXd A(e, e);
    for (int k = 0; k < A.size(); ++k) A.data()[k] = normal(rng);
    return Eigen::MatrixXd(Eigen::HouseholderQR<Eigen::MatrixXd>(A).householderQ());
  };
  return orthogonal() * s.asDiagonal() * orthogonal();
}

// P in the basis E T: Ep T, Em T, Et T (the same offsets, limits, kappa and column ranges), with the
// metric T^T Gamma T (Gamma: P's metric, the identity when none), unless `with_metric` is false.
BarrierProblem Transformed(const BarrierProblem& P, const Eigen::MatrixXd& T, bool with_metric = true) {
  BarrierProblem Q = P;
  Q.SetContactForces(P.p0(), P.Ep() * T);
  Q.SetContactMoments(P.m0(), P.Em() * T);
  Q.SetTendonTensions(P.t0(), P.Et() * T);
  if (with_metric) {
    Q.SetInternalMetric(T.transpose() * P.internal_metric() * T);
  } else {
    Q.ClearInternalMetric();
  }
  return Q;
}

// The stacked values (p, m, t) at y.
Eigen::VectorXd Forces(const BarrierProblem& P, const Eigen::VectorXd& y) {
  Eigen::VectorXd f(4 * P.num_contacts() + P.num_tendons());
  f << P.p0() + P.Ep() * y, P.m0() + P.Em() * y, P.t0() + P.Et() * y;
  return f;
}

struct Comparison {
  double forces = 0.0;  // |f' - f| / |f|
  double margin = 0.0;  // |M' - M| / max(|M|, 1e-3 kappa)
};

// Solves P and its transform from y = 0 and compares (the phase's results when it ran); with
// `same`, expects the same status and the phase in both.
Comparison Compare(const BarrierProblem& P, const BarrierProblem& Q, const char* what, bool same = true) {
  SCOPED_TRACE(what);
  BarrierOptimizer a(P), b(Q);
  const BarrierResult& r = a.Solve(P, Eigen::VectorXd::Zero(P.num_internal()));
  const BarrierResult& s = b.Solve(Q, Eigen::VectorXd::Zero(Q.num_internal()));
  if (same) {
    EXPECT_EQ(r.status, s.status) << ToString(r.status) << " against " << ToString(s.status);
    EXPECT_EQ(r.margin_phase, s.margin_phase);
  }
  const Eigen::VectorXd f = Forces(P, r.y), g = Forces(Q, s.y);
  Comparison c;
  c.forces = (g - f).norm() / f.norm();
  if (r.margin_phase) {
    c.margin = std::abs(s.max_min_margin - r.max_min_margin) /
               std::max(std::abs(r.max_min_margin), 1e-3 * P.kappa());
  }
  return c;
}


// Problems on which the barrier minimiser violates a bound (kappa a few times the max-min margin,
// as in max_margin_phase_test.cc: the phase returns a feasible y) and overloaded ones (the phase
// reports the max-min margin < 0), each in a random basis conditioned 1e3 with its metric.
TEST(BarrierMetric, ThePhaseGivesTheSameForcesAndMarginInATransformedBasisWithItsMetric) {
  int feasible = 0, infeasible = 0;
  double worst_forces = 0.0, worst_margin = 0.0, worst_without = 0.0;
  for (const testing::ProblemShape& c : testing::kPhaseShapes) {
    for (unsigned seed = 1; seed <= 3; ++seed) {
      SCOPED_TRACE(std::string(c.name) + ", seed " + std::to_string(seed));
      Instance inst = MakeFeasibleInstance(c.nc, c.nr, c.e, seed);
      BarrierProblem& P = inst.problem;
      const Eigen::MatrixXd T = RandomTransform(c.e, 100 + seed, 1e3, false);
      // Feasible, the phase needed (at the larger kappa more often).
      const double max_min = ReferenceMaxMin(P, inst.y_feasible).margin;
      Comparison k;
      for (double factor : {5.0, 20.0}) {
        P.set_kappa(factor * max_min);
        k = Compare(P, Transformed(P, T), "phase, feasible");
        worst_forces = std::max(worst_forces, k.forces);
        worst_margin = std::max(worst_margin, k.margin);
        EXPECT_LE(k.forces, 1e-8);
        EXPECT_LE(k.margin, 1e-8);
        feasible += BarrierOptimizer(P).Solve(P, Eigen::VectorXd::Zero(c.e)).margin_phase;
        worst_without = std::max(worst_without, Compare(P, Transformed(P, T, false), "no metric", false).forces);
      }
      // Overloaded: every tendon's offset 40 N higher (beyond its upper bound).
      BarrierProblem O = P;
      O.set_kappa(0.1);
      Eigen::VectorXd t0 = O.t0();
      t0.array() += 40.0;
      O.SetTendonTensions(t0, O.Et());
      k = Compare(O, Transformed(O, T), "phase, infeasible");
      EXPECT_LE(k.forces, 1e-8);
      EXPECT_LE(k.margin, 1e-8);
      worst_forces = std::max(worst_forces, k.forces);
      worst_margin = std::max(worst_margin, k.margin);
      infeasible += BarrierOptimizer(O).Solve(O, Eigen::VectorXd::Zero(c.e)).status ==
                    BarrierStatus::kConvergedInfeasible;
    }
  }
  std::printf("phase ran on %d feasible and %d infeasible problems; worst relative differences: forces %.2e, "
              "max-min margin %.2e (forces without the metric: %.2e)\n",
              feasible, infeasible, worst_forces, worst_margin, worst_without);
  EXPECT_GE(feasible, 10);
  EXPECT_GE(infeasible, 6);
}

// A banded problem scaled column by column (T diagonal, scales from 1 to 1e3: the basis stays
// banded, the ranges unchanged) with its metric, through the banded path.
TEST(BarrierMetric, ABandedProblemGivesTheSameForcesAndMarginWithItsColumnsScaled) {
  double worst = 0.0;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    Instance inst = MakeBandedInstance(20, 40, 34, 12, seed);
    BarrierProblem& P = inst.problem;
    P.set_kappa(5.0 * ReferenceMaxMin(P, inst.y_feasible).margin);
    const Eigen::MatrixXd T = RandomTransform(34, 200 + seed, 1e3, true);
    const BarrierProblem Q = Transformed(P, T);
    ASSERT_FALSE(Q.all_columns_full());
    const Comparison k = Compare(P, Q, "banded");
    EXPECT_LE(k.forces, 1e-8);
    EXPECT_LE(k.margin, 1e-8);
    worst = std::max({worst, k.forces, k.margin});
  }
  std::printf("banded, columns scaled: worst relative difference %.2e\n", worst);
}

// The barrier alone (no phase) in a transformed basis with its metric: the same forces.
TEST(BarrierMetric, TheBarrierMinimiserIsTheSameInATransformedBasisWithItsMetric) {
  BarrierOptions options;
  options.margin_phase = false;
  for (const testing::ProblemShape& c : testing::kPhaseShapes) {
    SCOPED_TRACE(c.name);
    Instance inst = MakeFeasibleInstance(c.nc, c.nr, c.e, 7);
    const BarrierProblem& P = inst.problem;
    const BarrierProblem Q = Transformed(P, RandomTransform(c.e, 7, 1e3, false));
    BarrierOptimizer a(P, options), b(Q, options);
    const BarrierResult& r = a.Solve(P, Eigen::VectorXd::Zero(c.e));
    const BarrierResult& s = b.Solve(Q, Eigen::VectorXd::Zero(c.e));
    EXPECT_EQ(r.status, BarrierStatus::kConverged);
    EXPECT_EQ(s.status, BarrierStatus::kConverged);
    const Eigen::VectorXd f = Forces(P, r.y);
    EXPECT_LE((Forces(Q, s.y) - f).norm(), 1e-10 * f.norm());
  }
}

// An exact identity is no metric: the same floating-point path as none, bit for bit (here with
// the phase).
TEST(BarrierMetric, AnExactIdentityIsNoMetric) {
  Instance inst = MakeFeasibleInstance(3, 4, 5, 2);
  BarrierProblem& P = inst.problem;
  P.set_kappa(5.0 * ReferenceMaxMin(P, inst.y_feasible).margin);
  BarrierProblem Q = P;
  Q.SetInternalMetric(Eigen::MatrixXd::Identity(5, 5));
  EXPECT_FALSE(Q.has_internal_metric());
  BarrierOptimizer a(P), b(Q);
  const BarrierResult& r = a.Solve(P, Eigen::VectorXd::Zero(5));
  const BarrierResult& s = b.Solve(Q, Eigen::VectorXd::Zero(5));
  EXPECT_TRUE(r.margin_phase);
  EXPECT_EQ((r.y - s.y).norm(), 0.0);
  EXPECT_EQ(r.max_min_margin, s.max_min_margin);
  EXPECT_EQ(r.margin_phase_iterations, s.margin_phase_iterations);
  // A metric set and cleared is none again; a symmetric one is stored as given.
  Eigen::MatrixXd gram = 2.0 * Eigen::MatrixXd::Identity(5, 5);
  gram(1, 0) = gram(0, 1) = 0.5;
  Q.SetInternalMetric(gram);
  EXPECT_TRUE(Q.has_internal_metric());
  EXPECT_EQ((Q.internal_metric() - gram).norm(), 0.0);
  Q.ClearInternalMetric();
  EXPECT_FALSE(Q.has_internal_metric());
  EXPECT_EQ((Q.internal_metric() - Eigen::MatrixXd::Identity(5, 5)).norm(), 0.0);
}

TEST(BarrierMetric, AMetricOfTheWrongSizeIsRejectedWithItsName) {
  BarrierProblem P(2, 3, 4);
  try {
    P.SetInternalMetric(Eigen::MatrixXd::Identity(3, 4));
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("internal metric gram"), std::string::npos) << error.what();
  }
}

// A non-finite or not positive definite metric: kInvalidInput naming it (never an exception).
TEST(BarrierMetric, ANonFiniteOrIndefiniteMetricIsReportedAsInvalidInput) {
  Instance inst = MakeFeasibleInstance(3, 4, 5, 1);
  BarrierProblem& P = inst.problem;
  BarrierOptimizer optimizer(P);
  Eigen::MatrixXd gram = Eigen::MatrixXd::Identity(5, 5);
  gram(3, 3) = NAN;
  P.SetInternalMetric(gram);
  const BarrierResult& r = optimizer.Solve(P, Eigen::VectorXd::Zero(5));
  EXPECT_EQ(r.status, BarrierStatus::kInvalidInput);
  ASSERT_NE(r.invalid_field, nullptr);
  EXPECT_EQ(std::string(r.invalid_field), "internal metric gram");
  EXPECT_EQ(r.invalid_index, 3 * 5 + 3);
  gram(3, 3) = -1.0;
  P.SetInternalMetric(gram);
  const BarrierResult& s = optimizer.Solve(P, Eigen::VectorXd::Zero(5));
  EXPECT_EQ(s.status, BarrierStatus::kInvalidInput);
  ASSERT_NE(s.invalid_field, nullptr);
  EXPECT_NE(std::string(s.invalid_field).find("not positive definite"), std::string::npos) << s.invalid_field;
  EXPECT_TRUE(s.y.allFinite());
  // The same problem with a valid metric again solves.
  gram(3, 3) = 3.0;
  P.SetInternalMetric(gram);
  EXPECT_EQ(optimizer.Solve(P, Eigen::VectorXd::Zero(5)).status, BarrierStatus::kConverged);
}

}  // namespace
}  // namespace biomorph
