// The force guarantee on the default hand's problem (models/hand3.xml at its initial pose, the
// controller's kappa = 0.5 N): an extra object wrench lambda w along several directions w; the
// largest feasible lambda is found by bisection on the independent max-min margin of
// max_min_reference.h (log-sum-exp, never the optimizer). Up to 99% of it every bound holds on the
// optimizer's forces; beyond 101% it reports "infeasible" with the independent max-min margin.
// Every test runs on both internal-force bases the controller can use (its setting basis=orthonormal,
// the default, and basis=banded): the same forces, the second's E banded and not orthonormal in
// Kbar^-1 (E^T Kbar^-1 E != I), laid out with its column ranges as the controller does.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "controller/optimizer/barrier_optimizer.h"
#include "tests/control/hand_scenario.h"
#include "tests/optimizer/max_min_reference.h"
#include "tests/optimizer/optimizer_test_util.h"

namespace biomorph {
namespace {

using testing::ReferenceMargin;
using testing::ReferenceMaxMin;

// The hand's problem data at its initial pose: fbar_p(lambda) = fbar_p + lambda Gbar_K^R FB_w
// (eq. 2.36 is linear in FB), E, and the contact / tendon bounds, laid out as the controller's
// FillBarrierProblem does (force rows, spin row last; each row's column range of a banded E).
struct HandProblem {
  Eigen::VectorXd fbar_p;
  Eigen::MatrixXd right_inverse;  // Gbar_K^R, m x nv
  Eigen::MatrixXd E;
  bool banded = false;
  Eigen::MatrixXd gram;  // E^T Kbar^-1 E (the identity to round-off for the orthonormal basis)
  std::vector<int> offset, spin;
  std::vector<ColumnRange> contact_columns, tendon_columns;  // of a banded E
  std::vector<ContactLimits> contacts;
  std::vector<TendonLimits> tendons;
  int s = 0, object_dof = 0, nv = 0;
  double kappa = 0.0;

  BarrierProblem At(const Eigen::VectorXd& fbar) const {
    const int nc = static_cast<int>(contacts.size()), nr = static_cast<int>(tendons.size());
    BarrierProblem P(nc, nr, static_cast<int>(E.cols()));
    for (int j = 0; j < nc; ++j) {
      P.SetContactLimits(j, contacts[j]);
      P.SetContact(j, fbar.segment<3>(offset[j]), E.middleRows(offset[j], 3), fbar(spin[j]), E.row(spin[j]));
      if (banded) P.SetContactColumns(j, contact_columns[j].begin, contact_columns[j].end);
    }
    for (int h = 0; h < nr; ++h) {
      P.SetTendonLimits(h, tendons[h]);
      P.SetTendon(h, fbar(s + h), E.row(s + h));
      if (banded) P.SetTendonColumns(h, tendon_columns[h].begin, tendon_columns[h].end);
    }
    if (banded) P.SetInternalMetric(gram);  // as the controller does for a banded basis
    P.set_kappa(kappa);
    return P;
  }
  // The problem under the object wrench lambda w (w: force N, torque N m; object dofs).
  BarrierProblem Loaded(const Eigen::Matrix<double, 6, 1>& w, double lambda) const {
    Eigen::VectorXd FB = Eigen::VectorXd::Zero(nv);
    FB.segment<6>(object_dof) = lambda * w;
    return At(fbar_p + right_inverse * FB);
  }
};

// The columns of E that rows [row, row + count) are nonzero in (the smallest range holding each
// row's range).
ColumnRange RowColumns(const ForceDistribution& distribution, int row, int count) {
  ColumnRange range;
  for (int i = row; i < row + count; ++i) {
    const ColumnRange r{static_cast<int>(distribution.internal_column_begin(i)),
                        static_cast<int>(distribution.internal_column_end(i))};
    if (r.size() <= 0) continue;
    range = range.size() <= 0 ? r : ColumnRange{std::min(range.begin, r.begin), std::max(range.end, r.end)};
  }
  return range;
}

HandProblem BuildHand(InternalBasis basis) {
  HandAtStart hand(HandModelPath(), [basis](ControllerSettings& settings) { settings.basis = basis; });
  hand.controller.UpdateNow(hand.m, hand.d);
  EXPECT_TRUE(hand.controller.report().ok) << hand.controller.report().message;
  const ControlUpdate& u = hand.controller.update();
  const ForceDistribution& distribution = u.distribution();
  HandProblem h;
  h.fbar_p = u.particular();
  h.right_inverse = distribution.WeightedRightInverse();
  h.E = distribution.ActiveInternalBasis();
  h.banded = distribution.banded_basis();
  EXPECT_EQ(h.banded, basis == InternalBasis::kBanded);
  h.gram = h.E.transpose() * distribution.Kbar().llt().solve(h.E);
  h.s = static_cast<int>(distribution.s());
  h.nv = static_cast<int>(distribution.nv());
  h.object_dof = u.object_dof();
  h.kappa = u.settings().kappa;
  const ContactJacobian& jac = u.contact_jacobian();
  for (int j = 0; j < hand.controller.plant().num_contacts(); ++j) {
    h.offset.push_back(jac.row_offset(j));
    h.spin.push_back(jac.row_offset(j) + jac.row_count(j) - 1);
    h.contact_columns.push_back(RowColumns(distribution, h.offset.back(), jac.row_count(j)));
    const ContactConfig& c = u.contact(j).config;
    ContactLimits limits;
    limits.f_min = c.fmin;
    limits.f_max = c.fmax;
    limits.mu = c.spring.friction;
    limits.beta = u.settings().beta;
    h.contacts.push_back(limits);
  }
  for (int t = 0; t < static_cast<int>(distribution.r()); ++t) {
    h.tendon_columns.push_back(RowColumns(distribution, h.s + t, 1));
    TendonLimits limits;
    limits.t_min = u.tendon(t).config.tmin;
    limits.t_max = u.tendon(t).config.tmax;
    h.tendons.push_back(limits);
  }
  return h;
}

// The hand's problem in either basis (built once per basis).
const HandProblem& DefaultHand(InternalBasis basis) {
  static const HandProblem orthonormal = BuildHand(InternalBasis::kOrthonormal);
  static const HandProblem banded = BuildHand(InternalBasis::kBanded);
  return basis == InternalBasis::kBanded ? banded : orthonormal;
}

struct LoadDirection {
  const char* name;
  Eigen::Matrix<double, 6, 1> w;  // per unit of lambda: force (N), torque (N m)
};
std::vector<LoadDirection> Directions() {
  auto w = [](double fx, double fy, double fz, double tx, double ty, double tz) {
    Eigen::Matrix<double, 6, 1> v;
    v << fx, fy, fz, tx, ty, tz;
    return v;
  };
  return {
      {"a push along +x", w(1, 0, 0, 0, 0, 0)},
      {"a pull along -y", w(0, -1, 0, 0, 0, 0)},
      {"a lift along +z", w(0, 0, 1, 0, 0, 0)},
      {"a press along -z", w(0, 0, -1, 0, 0, 0)},
      {"a twist about z (2 cm lever)", w(0, 0, 0, 0, 0, 0.02)},
      {"a diagonal push with a twist about x", w(0.577, 0.577, -0.577, 0.01, 0, 0)},
  };
}

// The independent max-min margin at lambda.
double IndependentMaxMin(const HandProblem& hand, const LoadDirection& d, double lambda) {
  const BarrierProblem P = hand.Loaded(d.w, lambda);
  return ReferenceMaxMin(P, Eigen::VectorXd::Zero(P.num_internal())).margin;
}

// The largest feasible lambda: the max-min margin is concave in lambda (the constraints are
// jointly convex in (y, lambda)) and positive at 0, so its root is found by doubling then bisection.
double LargestFeasibleLoad(const HandProblem& hand, const LoadDirection& d) {
  double lo = 0.0, hi = 1.0;
  while (IndependentMaxMin(hand, d, hi) >= 0.0) {
    lo = hi;
    hi *= 2.0;
    if (hi > 1e6) return hi;  // unbounded along d
  }
  while (hi - lo > 1e-7 * hi) {
    const double mid = 0.5 * (lo + hi);
    (IndependentMaxMin(hand, d, mid) >= 0.0 ? lo : hi) = mid;
  }
  return lo;
}

// Each test on the controller's two internal-force bases.
class ForceGuarantee : public ::testing::TestWithParam<InternalBasis> {
 protected:
  const HandProblem& Hand() const { return DefaultHand(GetParam()); }
};

TEST_P(ForceGuarantee, TheUnloadedHandIsStrictlyFeasible) {
  const HandProblem& hand = Hand();
  ASSERT_EQ(hand.kappa, 0.5);  // the measurement this test repeats was made at the model's kappa
  const BarrierProblem P = hand.At(hand.fbar_p);
  EXPECT_GT(ReferenceMaxMin(P, Eigen::VectorXd::Zero(P.num_internal())).margin, 0.5);
  const Eigen::VectorXd g = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(hand.gram).eigenvalues();
  std::printf("e = %d; E^T Kbar^-1 E has eigenvalues %.3g .. %.3g (condition number %.3g)\n",
              static_cast<int>(hand.E.cols()), g.minCoeff(), g.maxCoeff(), g.maxCoeff() / g.minCoeff());
}

// Cold (from y = 0) and warm (from the previous fraction's y, as in the control loop) solves.
TEST_P(ForceGuarantee, EveryBoundHoldsUpTo99PercentOfTheLargestFeasibleLoadAndInfeasibleIsReportedBeyond) {
  const HandProblem& hand = Hand();
  for (const LoadDirection& d : Directions()) {
    SCOPED_TRACE(d.name);
    const double largest = LargestFeasibleLoad(hand, d);
    ASSERT_LT(largest, 1e6);
    BarrierOptimizer optimizer(hand.At(hand.fbar_p));
    int phases = 0, most_phase_steps = 0;
    Eigen::VectorXd warm = Eigen::VectorXd::Zero(hand.E.cols());
    for (double fraction : {0.1, 0.5, 0.75, 0.9, 0.95, 0.99}) {
      SCOPED_TRACE("fraction " + std::to_string(fraction));
      const BarrierProblem P = hand.Loaded(d.w, fraction * largest);
      for (bool cold : {true, false}) {
        const BarrierResult& r = optimizer.Solve(P, cold ? Eigen::VectorXd::Zero(warm.size()) : warm);
        EXPECT_EQ(r.status, BarrierStatus::kConverged) << (cold ? "cold: " : "warm: ") << ToString(r.status);
        EXPECT_GE(r.smallest_margin, 0.0) << (cold ? "cold" : "warm");
        EXPECT_GE(ReferenceMargin(P, r.y), 0.0) << (cold ? "cold" : "warm");
        if (!cold) warm = r.y;
        phases += r.margin_phase;
        most_phase_steps = std::max(most_phase_steps, r.margin_phase_iterations);
      }
    }
    for (double fraction : {1.01, 1.05, 1.25}) {
      SCOPED_TRACE("fraction " + std::to_string(fraction));
      const BarrierProblem P = hand.Loaded(d.w, fraction * largest);
      const testing::MaxMin reference = ReferenceMaxMin(P, Eigen::VectorXd::Zero(warm.size()));
      const BarrierResult& r = optimizer.Solve(P, warm);
      EXPECT_EQ(r.status, BarrierStatus::kConvergedInfeasible) << ToString(r.status);
      EXPECT_LT(r.smallest_margin, 0.0);
      EXPECT_LT(r.max_min_margin, 0.0);
      EXPECT_LE(r.smallest_margin, r.max_min_margin + 1e-12);  // no y beats the max-min margin
      EXPECT_NEAR(r.max_min_margin, reference.margin, 1e-5 * P.kappa() + reference.tolerance);
      most_phase_steps = std::max(most_phase_steps, r.margin_phase_iterations);
    }
    std::printf("%-40s largest feasible load %.4f; the phase ran in %d of 12 feasible solves, at most %d Newton steps\n",
                d.name, largest, phases, most_phase_steps);
  }
}

// The barrier minimiser alone (no phase) violates a bound below 99% of the largest feasible load
// along some direction: the guarantee above is not the barrier's own. Prints where it starts.
TEST_P(ForceGuarantee, TheBarrierMinimiserAloneViolatesABoundWellBelowTheLargestFeasibleLoad) {
  const HandProblem& hand = Hand();
  BarrierOptions options;
  options.margin_phase = false;
  int violated = 0;
  for (const LoadDirection& d : Directions()) {
    const double largest = LargestFeasibleLoad(hand, d);
    BarrierOptimizer optimizer(hand.At(hand.fbar_p), options);
    double onset = NAN;
    for (int percent = 50; percent <= 99; ++percent) {
      const BarrierProblem P = hand.Loaded(d.w, percent * 0.01 * largest);
      if (optimizer.Solve(P, Eigen::VectorXd::Zero(hand.E.cols())).smallest_margin < 0.0) {
        onset = percent;
        break;
      }
    }
    std::printf("%-40s barrier alone violates a bound from %.0f%% of the largest feasible load\n", d.name, onset);
    if (std::isfinite(onset)) ++violated;
  }
  EXPECT_GE(violated, 3);  // measured: all six directions, from 75-81%
}

INSTANTIATE_TEST_SUITE_P(Bases, ForceGuarantee,
                         ::testing::Values(InternalBasis::kOrthonormal, InternalBasis::kBanded),
                         [](const ::testing::TestParamInfo<InternalBasis>& info) {
                           return std::string(info.param == InternalBasis::kBanded ? "Banded" : "Orthonormal");
                         });

}  // namespace
}  // namespace biomorph
