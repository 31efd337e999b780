// The scalar barrier V(s) (eqs. 3.28-3.29 corrected): C2 continuity at -kappa against the closed
// forms of both branches, derivative formulas against finite differences, positivity.
#include "controller/optimizer/barrier_function.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace biomorph {
namespace {

constexpr double kKappas[] = {1e-3, 0.05, 0.1, 1.0, 7.0};

TEST(BarrierFunction, ContinuousToSecondOrderAtMinusKappa) {
  for (double kappa : kKappas) {
    const BarrierFunction V(kappa);
    // Closed forms of the inside branch 1/(2 s^2) at s = -kappa ...
    const double inside_value = 1.0 / (2.0 * kappa * kappa);
    const double inside_first = 1.0 / (kappa * kappa * kappa);          // -s^-3
    const double inside_second = 3.0 / (kappa * kappa * kappa * kappa);  // 3 s^-4
    // ... and of the quadratic branch a s^2 + b s + c there.
    const double s = -kappa;
    const double outside_value = V.a() * s * s + V.b() * s + V.c();
    const double outside_first = 2.0 * V.a() * s + V.b();
    const double outside_second = 2.0 * V.a();
    EXPECT_NEAR(outside_value, inside_value, 1e-13 * inside_value) << kappa;
    EXPECT_NEAR(outside_first, inside_first, 1e-13 * inside_first) << kappa;
    EXPECT_NEAR(outside_second, inside_second, 1e-13 * inside_second) << kappa;

    // The class evaluates the quadratic branch at -kappa and the inverse square just below it.
    const BarrierFunction::Value at = V.Evaluate(-kappa);
    const BarrierFunction::Value below = V.Evaluate(std::nextafter(-kappa, -1e300));
    EXPECT_NEAR(at.value, inside_value, 1e-13 * inside_value);
    EXPECT_NEAR(at.first, inside_first, 1e-13 * inside_first);
    EXPECT_NEAR(at.second, inside_second, 1e-13 * inside_second);
    EXPECT_NEAR(below.value, at.value, 1e-12 * at.value);
    EXPECT_NEAR(below.first, at.first, 1e-12 * at.first);
    EXPECT_NEAR(below.second, at.second, 1e-12 * at.second);
    EXPECT_DOUBLE_EQ(V(-kappa), at.value);
  }
}

TEST(BarrierFunction, DerivativesMatchFiniteDifferencesOnEachBranch) {
  for (double kappa : kKappas) {
    const BarrierFunction V(kappa);
    // Points well inside each branch (central differences do not straddle -kappa).
    const double points[] = {-50.0 * kappa, -3.0 * kappa, -1.5 * kappa, -0.5 * kappa, 0.0, 2.0 * kappa, 40.0 * kappa};
    for (double s : points) {
      const double h = 1e-5 * kappa;
      const BarrierFunction::Value v = V.Evaluate(s);
      const double fd_first = (V(s + h) - V(s - h)) / (2.0 * h);
      const double fd_second = (V.Evaluate(s + h).first - V.Evaluate(s - h).first) / (2.0 * h);
      EXPECT_NEAR(v.first, fd_first, 1e-7 * std::abs(v.first)) << "kappa " << kappa << " s " << s;
      EXPECT_NEAR(v.second, fd_second, 1e-7 * std::abs(v.second)) << "kappa " << kappa << " s " << s;
      EXPECT_DOUBLE_EQ(v.value, V(s));
    }
  }
}

TEST(BarrierFunction, PositiveIncreasingConvexEverywhere) {
  for (double kappa : kKappas) {
    const BarrierFunction V(kappa);
    for (double x = -100.0; x <= 100.0; x += 0.37) {
      const BarrierFunction::Value v = V.Evaluate(x * kappa);
      EXPECT_GT(v.value, 0.0);
      EXPECT_GT(v.first, 0.0);
      EXPECT_GT(v.second, 0.0);
    }
  }
}

}  // namespace
}  // namespace biomorph
