// Banded problems (BarrierProblem::SetContactColumns, SetTendonColumns): the optimizer restricted to
// each contact's and tendon's column range gives the dense optimizer's results up to summation
// order (Solve, with and without the max-min margin phase, Evaluate, Margin), never reads the
// entries outside the ranges, and the ranges are validated and reset by Resize.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "controller/optimizer/barrier_optimizer.h"
#include "tests/optimizer/optimizer_test_util.h"

namespace biomorph {
namespace {

using testing::Instance;
using testing::MakeBandedInstance;
using testing::WithFullColumns;

struct BandedCase {
  const char* name;
  int nc, nr, e, width;
};
constexpr BandedCase kBandedCases[] = {
    {"20 contacts, 40 tendons, 34 coefficients, ranges of 12", 20, 40, 34, 12},
    {"the hand's size: 12 contacts, 24 tendons, 18 coefficients, ranges of 7", 12, 24, 18, 7},
    {"four contacts, six tendons, nine coefficients, odd ranges of 3", 4, 6, 9, 3},
    {"two contacts, three tendons (no group of four), seven coefficients, ranges of 5", 2, 3, 7, 5},
    {"no contact, nine tendons, six coefficients, ranges of 2", 0, 9, 6, 2},
};

// Relative agreement: |a - b| <= tolerance * max(1, |b|) entry by entry (forces of a few newtons).
double Deviation(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return ((a - b).array().abs() / b.array().abs().max(1.0)).maxCoeff();
}
double Deviation(double a, double b) { return std::abs(a - b) / std::max(1.0, std::abs(b)); }

constexpr double kTolerance = 1e-12;
// When the max-min margin phase's y is returned it is the end of 40-50 Newton steps on ever
// stiffer barriers (tau up to ~1e8) towards a maximiser of a non-smooth max-min, which can be flat
// in some directions and where several constraints tie at the smallest margin: the summation
// order's round-off reaches y amplified (observed up to 1.3e-9), can move a centring's stopping
// test by a step (observed: 46 steps against 45), and decides which tied constraint is the worst.
// The margins agree closely (observed up to 1e-11).
constexpr double kPhaseYTolerance = 1e-8;
constexpr double kPhaseMarginTolerance = 1e-10;
constexpr int kPhaseIterationSlack = 2;

void ExpectSameResult(const BarrierResult& banded, const BarrierResult& dense) {
  EXPECT_EQ(banded.status, dense.status);
  EXPECT_EQ(banded.iterations, dense.iterations);
  EXPECT_EQ(banded.margin_phase, dense.margin_phase);
  const bool phase_y = dense.margin_phase && dense.status == BarrierStatus::kConverged;
  if (phase_y) {
    EXPECT_NEAR(banded.margin_phase_iterations, dense.margin_phase_iterations, kPhaseIterationSlack);
  } else {
    EXPECT_EQ(banded.margin_phase_iterations, dense.margin_phase_iterations);
    EXPECT_EQ(banded.worst.kind, dense.worst.kind);
    EXPECT_EQ(banded.worst.index, dense.worst.index);
  }
  const double y_tolerance = phase_y ? kPhaseYTolerance : kTolerance;
  const double margin_tolerance = phase_y ? kPhaseMarginTolerance : kTolerance;
  EXPECT_LE(Deviation(banded.y, dense.y), y_tolerance);
  EXPECT_LE(Deviation(banded.cost, dense.cost), y_tolerance);
  EXPECT_LE(Deviation(banded.smallest_margin, dense.smallest_margin), margin_tolerance);
  if (dense.margin_phase) {
    EXPECT_LE(Deviation(banded.max_min_margin, dense.max_min_margin), kPhaseMarginTolerance);
  }
}

// Tendon 0 fixed 1 N below its lower bound (its row zero, its range empty): no y satisfies every
// bound, so the phase runs and reports a max-min margin of -1 N.
void MakeInfeasible(BarrierProblem& problem) {
  Eigen::VectorXd t0 = problem.t0();
  Eigen::MatrixXd Et = problem.Et();
  Et.row(0).setZero();
  t0(0) = problem.tendon_limits(0).t_min - 1.0;
  problem.SetTendonTensions(t0, Et);
  problem.SetTendonColumns(0, 0, 0);
}

// For each problem: the barrier minimiser feasible (kappa = 0.1 N), the phase needed and
// succeeding (kappa = 20 N, far above the margins), and the phase proving infeasibility.
TEST(BarrierBanded, SolvesAsTheDenseProblemDoes) {
  for (const BandedCase& c : kBandedCases) {
    for (unsigned seed = 1; seed <= 3; ++seed) {
      for (int variant = 0; variant < 3; ++variant) {
        if (variant == 2 && c.nr == 0) continue;
        SCOPED_TRACE(std::string(c.name) + ", seed " + std::to_string(seed) + ", variant " +
                     std::to_string(variant));
        Instance inst = MakeBandedInstance(c.nc, c.nr, c.e, c.width, seed, variant == 0 ? 0.1 : 20.0);
        BarrierProblem& banded = inst.problem;
        if (variant == 2) MakeInfeasible(banded);
        ASSERT_FALSE(banded.all_columns_full());
        const BarrierProblem dense = WithFullColumns(banded);
        ASSERT_TRUE(dense.all_columns_full());
        BarrierOptimizer banded_optimizer(banded), dense_optimizer(dense);
        const Eigen::VectorXd zero = Eigen::VectorXd::Zero(c.e);
        const BarrierResult& b = banded_optimizer.Solve(banded, zero);
        const BarrierResult& d = dense_optimizer.Solve(dense, zero);
        ExpectSameResult(b, d);
        EXPECT_EQ(d.margin_phase, variant != 0);
        EXPECT_EQ(d.status, variant == 2 ? BarrierStatus::kConvergedInfeasible : BarrierStatus::kConverged);
        // A warm start from a nearby point.
        const Eigen::VectorXd start = d.y + 0.01 * Eigen::VectorXd::Ones(c.e);
        ExpectSameResult(banded_optimizer.Solve(banded, start), dense_optimizer.Solve(dense, start));
      }
    }
  }
}

// Cost, gradient and Hessian, at the construction point and at points further out (constraints on
// both branches of V, some violated), and the margins.
TEST(BarrierBanded, EvaluatesAsTheDenseProblemDoes) {
  for (const BandedCase& c : kBandedCases) {
    for (unsigned seed = 1; seed <= 3; ++seed) {
      SCOPED_TRACE(std::string(c.name) + ", seed " + std::to_string(seed));
      Instance inst = MakeBandedInstance(c.nc, c.nr, c.e, c.width, seed, 1.0);
      const BarrierProblem& banded = inst.problem;
      const BarrierProblem dense = WithFullColumns(banded);
      BarrierOptimizer optimizer(banded);
      std::mt19937 rng(seed);
      std::normal_distribution<double> normal(0.0, 1.0);
      for (double spread : {0.0, 0.3, 3.0}) {
        Eigen::VectorXd y = inst.y_feasible;
        for (int i = 0; i < c.e; ++i) y(i) += spread * normal(rng);
        double banded_cost = 0.0, dense_cost = 0.0;
        Eigen::VectorXd banded_grad, dense_grad;
        Eigen::MatrixXd banded_hess, dense_hess;
        optimizer.Evaluate(banded, y, &banded_cost, &banded_grad, &banded_hess);
        optimizer.Evaluate(dense, y, &dense_cost, &dense_grad, &dense_hess);
        EXPECT_LE(Deviation(banded_cost, dense_cost), kTolerance);
        const double grad_scale = dense_grad.cwiseAbs().maxCoeff();
        const double hess_scale = dense_hess.cwiseAbs().maxCoeff();
        EXPECT_GT(hess_scale, 0.0);
        EXPECT_LE((banded_grad - dense_grad).cwiseAbs().maxCoeff(), kTolerance * grad_scale);
        EXPECT_LE((banded_hess - dense_hess).cwiseAbs().maxCoeff(), kTolerance * hess_scale);
        EXPECT_EQ((banded_hess - banded_hess.transpose()).cwiseAbs().maxCoeff(), 0.0);
        const BarrierMargin banded_margin = optimizer.Margin(banded, y);
        const BarrierMargin dense_margin = optimizer.Margin(dense, y);
        EXPECT_LE(Deviation(banded_margin.value, dense_margin.value), kTolerance);
        EXPECT_EQ(banded_margin.worst.kind, dense_margin.worst.kind);
        EXPECT_EQ(banded_margin.worst.index, dense_margin.worst.index);
      }
    }
  }
}

// Large finite values outside every range (DataFinite accepts them) change nothing, bit for bit:
// the optimizer never reads them. Read, they would dominate every force.
TEST(BarrierBanded, NeverReadsTheEntriesOutsideTheRanges) {
  for (const BandedCase& c : kBandedCases) {
    for (int variant = 0; variant < 3; ++variant) {
      if (variant == 2 && c.nr == 0) continue;
      SCOPED_TRACE(std::string(c.name) + ", variant " + std::to_string(variant));
      Instance inst = MakeBandedInstance(c.nc, c.nr, c.e, c.width, 7, variant == 0 ? 0.1 : 20.0);
      BarrierProblem& clean = inst.problem;
      if (variant == 2) MakeInfeasible(clean);
      BarrierProblem garbage = clean;
      Eigen::MatrixXd Ep = clean.Ep(), Em = clean.Em(), Et = clean.Et();
      int planted = 0;
      auto plant = [&](auto&& row, const ColumnRange& r, double value) {
        for (int i = 0; i < c.e; ++i) {
          if (i >= r.begin && i < r.end) continue;
          row(i) = (i % 2 == 0 ? value : -0.7 * value);
          ++planted;
        }
      };
      for (int j = 0; j < c.nc; ++j) {
        for (int k = 0; k < 3; ++k) plant(Ep.row(3 * j + k), clean.contact_columns(j), 1e300);
        plant(Em.row(j), clean.contact_columns(j), 3e299);
      }
      for (int h = 0; h < c.nr; ++h) plant(Et.row(h), clean.tendon_columns(h), 1e300);
      ASSERT_GT(planted, 0);
      garbage.SetContactForces(clean.p0(), Ep);
      garbage.SetContactMoments(clean.m0(), Em);
      garbage.SetTendonTensions(clean.t0(), Et);

      BarrierOptimizer clean_optimizer(clean), garbage_optimizer(garbage);
      const Eigen::VectorXd zero = Eigen::VectorXd::Zero(c.e);
      const BarrierResult& a = clean_optimizer.Solve(clean, zero);
      const BarrierResult& b = garbage_optimizer.Solve(garbage, zero);
      EXPECT_EQ(b.status, a.status);
      EXPECT_EQ(b.iterations, a.iterations);
      EXPECT_EQ(b.margin_phase, a.margin_phase);
      EXPECT_EQ(b.margin_phase_iterations, a.margin_phase_iterations);
      EXPECT_TRUE(b.y == a.y);
      EXPECT_EQ(b.cost, a.cost);
      EXPECT_EQ(b.smallest_margin, a.smallest_margin);
      if (a.margin_phase) {
        EXPECT_EQ(b.max_min_margin, a.max_min_margin);
      }
      EXPECT_EQ(a.status, variant == 2 ? BarrierStatus::kConvergedInfeasible : BarrierStatus::kConverged);

      double clean_cost = 0.0, garbage_cost = 0.0;
      Eigen::VectorXd clean_grad, garbage_grad;
      Eigen::MatrixXd clean_hess, garbage_hess;
      clean_optimizer.Evaluate(clean, inst.y_feasible, &clean_cost, &clean_grad, &clean_hess);
      garbage_optimizer.Evaluate(garbage, inst.y_feasible, &garbage_cost, &garbage_grad, &garbage_hess);
      EXPECT_EQ(garbage_cost, clean_cost);
      EXPECT_TRUE(garbage_grad == clean_grad);
      EXPECT_TRUE(garbage_hess == clean_hess);
      EXPECT_EQ(garbage_optimizer.Margin(garbage, inst.y_feasible).value,
                clean_optimizer.Margin(clean, inst.y_feasible).value);
    }
  }
}

// Each bad call throws std::invalid_argument naming the element and the offending values, and
// leaves the range as it was.
TEST(BarrierBanded, RejectsInvalidColumnRanges) {
  BarrierProblem P(3, 2, 6);
  P.SetContactColumns(1, 2, 5);
  struct Bad {
    const char* name;
    bool contact;
    int index, begin, end;
    const char* message;  // expected in what()
  };
  const Bad cases[] = {
      {"contact index below zero", true, -1, 0, 6, "contact index -1"},
      {"contact index past the end", true, 3, 0, 6, "contact index 3"},
      {"tendon index past the end", false, 2, 0, 6, "tendon index 2"},
      {"begin after end", true, 1, 4, 3, "contact 1: columns [4, 3)"},
      {"end past e", true, 1, 2, 7, "contact 1: columns [2, 7)"},
      {"begin below zero", false, 0, -1, 3, "tendon 0: columns [-1, 3)"},
      {"tendon end past e", false, 1, 0, 9, "tendon 1: columns [0, 9)"},
  };
  for (const Bad& c : cases) {
    SCOPED_TRACE(c.name);
    try {
      if (c.contact) {
        P.SetContactColumns(c.index, c.begin, c.end);
      } else {
        P.SetTendonColumns(c.index, c.begin, c.end);
      }
      ADD_FAILURE() << "no exception";
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find(c.message), std::string::npos) << error.what();
    }
  }
  EXPECT_EQ(P.contact_columns(1).begin, 2);
  EXPECT_EQ(P.contact_columns(1).end, 5);
  EXPECT_EQ(P.tendon_columns(0).begin, 0);
  EXPECT_EQ(P.tendon_columns(0).end, 6);
  // The extremes are valid: an empty range at either end, the full range.
  P.SetTendonColumns(0, 6, 6);
  P.SetTendonColumns(1, 0, 0);
  P.SetContactColumns(2, 0, 6);
  EXPECT_EQ(P.tendon_columns(0).size(), 0);
}

// Resize resets every range to the full [0, e) of the new size; the data setters leave the ranges
// alone; all_columns_full follows the ranges.
TEST(BarrierBanded, ResizeResetsTheRangesAndTheDataSettersKeepThem) {
  BarrierProblem P(3, 2, 6);
  EXPECT_TRUE(P.all_columns_full());
  P.SetContactColumns(0, 1, 4);
  P.SetTendonColumns(1, 0, 5);
  EXPECT_FALSE(P.all_columns_full());
  P.SetContactForces(Eigen::VectorXd::Ones(9), Eigen::MatrixXd::Ones(9, 6));
  P.SetContactMoments(Eigen::VectorXd::Ones(3), Eigen::MatrixXd::Ones(3, 6));
  P.SetTendonTensions(Eigen::VectorXd::Ones(2), Eigen::MatrixXd::Ones(2, 6));
  P.SetContact(0, Eigen::Vector3d::Ones(), Eigen::MatrixXd::Ones(3, 6), 1.0, Eigen::RowVectorXd::Ones(6));
  P.SetTendon(1, 1.0, Eigen::RowVectorXd::Ones(6));
  EXPECT_EQ(P.contact_columns(0).begin, 1);
  EXPECT_EQ(P.contact_columns(0).end, 4);
  EXPECT_EQ(P.tendon_columns(1).end, 5);
  // Back to full by the setters.
  P.SetContactColumns(0, 0, 6);
  EXPECT_FALSE(P.all_columns_full());
  P.SetTendonColumns(1, 0, 6);
  EXPECT_TRUE(P.all_columns_full());

  P.SetContactColumns(2, 3, 3);
  P.Resize(4, 3, 8);
  EXPECT_TRUE(P.all_columns_full());
  for (int j = 0; j < 4; ++j) {
    EXPECT_EQ(P.contact_columns(j).begin, 0);
    EXPECT_EQ(P.contact_columns(j).end, 8);
  }
  for (int h = 0; h < 3; ++h) {
    EXPECT_EQ(P.tendon_columns(h).begin, 0);
    EXPECT_EQ(P.tendon_columns(h).end, 8);
  }
}

}  // namespace
}  // namespace biomorph
