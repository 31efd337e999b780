// The warm start's extrapolation of the internal forces (controller/optimizer/warm_start.h):
// exact for forces polynomial in time up to its order, of lower order while fewer samples are
// held, and restarted by Interrupt and Clear.
#include "controller/optimizer/warm_start.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace biomorph {
namespace {

// Forces polynomial in the update index k: entry i is sum_j c_ij k^j, degree `degree`.
Eigen::VectorXd Polynomial(int degree, double k) {
  Eigen::VectorXd f(3);
  for (int i = 0; i < 3; ++i) {
    double value = 0.0;
    for (int j = 0; j <= degree; ++j) value += (1.0 + i - 0.7 * j) * std::pow(k, j);
    f(i) = value;
  }
  return f;
}

struct Case {
  int degree, order;
  bool exact;  // the extrapolation of this order is exact for this degree
};
std::string Name(const Case& c) {
  return "degree " + std::to_string(c.degree) + ", order " + std::to_string(c.order);
}

// After samples at k = 0..4, the prediction at k = 5 is the polynomial's value there when the
// order reaches its degree, and misses it otherwise (by at least a tenth of a unit force here).
TEST(InternalForceHistory, ExtrapolatesPolynomialsUpToItsOrderExactly) {
  for (const Case& c : {Case{0, 0, true}, Case{1, 0, false}, Case{1, 1, true}, Case{2, 1, false}, Case{2, 2, true},
                        Case{3, 2, false}, Case{1, 2, true}}) {
    SCOPED_TRACE(Name(c));
    InternalForceHistory history(3);
    for (int k = 0; k < 5; ++k) history.Push(Polynomial(c.degree, k));
    EXPECT_EQ(history.count(), InternalForceHistory::kMaxOrder + 1);
    Eigen::VectorXd predicted(3);
    history.Predict(c.order, predicted);
    const double miss = (predicted - Polynomial(c.degree, 5)).cwiseAbs().maxCoeff();
    if (c.exact) {
      EXPECT_LE(miss, 1e-12 * Polynomial(c.degree, 5).cwiseAbs().maxCoeff());
    } else {
      EXPECT_GT(miss, 0.1);
    }
  }
}

// With fewer samples than the order needs, the highest order they allow: none gives zero, one
// repeats it, two extrapolate linearly.
TEST(InternalForceHistory, TakesTheHighestOrderItsSamplesAllow) {
  InternalForceHistory history(3);
  Eigen::VectorXd predicted = Eigen::VectorXd::Constant(3, 7.0);
  history.Predict(2, predicted);
  EXPECT_EQ(predicted, Eigen::VectorXd::Zero(3));
  history.Push(Polynomial(2, 0));
  history.Predict(2, predicted);
  EXPECT_EQ(predicted, Polynomial(2, 0));
  history.Push(Polynomial(2, 1));
  history.Predict(2, predicted);
  EXPECT_EQ(predicted, 2.0 * Polynomial(2, 1) - Polynomial(2, 0));
}

// Interrupt keeps the latest sample alone (the next prediction repeats it), Clear none.
TEST(InternalForceHistory, InterruptKeepsTheLatestSampleAndClearNone) {
  InternalForceHistory history(3);
  for (int k = 0; k < 4; ++k) history.Push(Polynomial(2, k));
  history.Interrupt();
  EXPECT_EQ(history.count(), 1);
  Eigen::VectorXd predicted(3);
  history.Predict(2, predicted);
  EXPECT_EQ(predicted, Polynomial(2, 3));
  history.Push(Polynomial(2, 4));
  history.Predict(2, predicted);
  EXPECT_EQ(predicted, 2.0 * Polynomial(2, 4) - Polynomial(2, 3));
  history.Clear();
  EXPECT_EQ(history.count(), 0);
  history.Predict(0, predicted);
  EXPECT_EQ(predicted, Eigen::VectorXd::Zero(3));
}

TEST(InternalForceHistory, RejectsAnOrderOrASizeItDoesNotHold) {
  InternalForceHistory history(3);
  Eigen::VectorXd predicted(3), wrong(2);
  EXPECT_THROW(history.Predict(3, predicted), std::invalid_argument);
  EXPECT_THROW(history.Predict(-1, predicted), std::invalid_argument);
  EXPECT_THROW(history.Predict(0, wrong), std::invalid_argument);
  EXPECT_THROW(history.Push(wrong), std::invalid_argument);
}

}  // namespace
}  // namespace biomorph
