#include "plugin/mujoco/bound_color.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace biomorph {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(BoundMargin, ClosedFormOnAFiniteInterval) {
  // [2, 6]: half width 2; margin = min(v - 2, 6 - v) / 2.
  EXPECT_DOUBLE_EQ(BoundMargin(4, 2, 6, 1), 1.0);
  EXPECT_DOUBLE_EQ(BoundMargin(2, 2, 6, 1), 0.0);
  EXPECT_DOUBLE_EQ(BoundMargin(6, 2, 6, 1), 0.0);
  EXPECT_DOUBLE_EQ(BoundMargin(3, 2, 6, 1), 0.5);
  EXPECT_DOUBLE_EQ(BoundMargin(5.5, 2, 6, 1), 0.25);
  EXPECT_DOUBLE_EQ(BoundMargin(1, 2, 6, 1), -0.5);
  EXPECT_DOUBLE_EQ(BoundMargin(8, 2, 6, 1), -1.0);
  // symmetric about the middle
  for (double x = 0; x < 2; x += 0.125) EXPECT_DOUBLE_EQ(BoundMargin(4 + x, 2, 6, 1), BoundMargin(4 - x, 2, 6, 1));
}

TEST(BoundMargin, OneSidedUsesScaleAndCapsAtOne) {
  EXPECT_DOUBLE_EQ(BoundMargin(0, 0, kInf, 10), 0.0);
  EXPECT_DOUBLE_EQ(BoundMargin(5, 0, kInf, 10), 0.5);
  EXPECT_DOUBLE_EQ(BoundMargin(50, 0, kInf, 10), 1.0);
  EXPECT_DOUBLE_EQ(BoundMargin(-2, 0, kInf, 10), -0.2);
  EXPECT_DOUBLE_EQ(BoundMargin(7, -kInf, 10, 4), 0.75);
  EXPECT_DOUBLE_EQ(BoundMargin(123, -kInf, kInf, 4), 1.0);
  EXPECT_EQ(BoundMargin(std::nan(""), 0, 1, 1), -1.0);
}

TEST(BoundMargin, RejectsInvalidBounds) {
  EXPECT_THROW(BoundMargin(0, 1, 0, 1), std::invalid_argument);
  EXPECT_THROW(BoundMargin(0, 0, 1, 0), std::invalid_argument);
  EXPECT_THROW(BoundMargin(0, std::nan(""), 1, 1), std::invalid_argument);
}

TEST(ContactForceMargin, NormalLowerBoundAndModuleUpperBound) {
  const Point3 n = {0, 0, 1};
  // fmin = 1, fmax = 9: half width 4.
  EXPECT_DOUBLE_EQ(ContactForceMargin({0, 0, 1}, n, 1, 9, 1), 0.0);   // normal force at fmin
  EXPECT_DOUBLE_EQ(ContactForceMargin({0, 0, 5}, n, 1, 9, 1), 1.0);   // middle
  EXPECT_DOUBLE_EQ(ContactForceMargin({3, 0, 4}, n, 1, 9, 1), 0.75);  // |f| = 5, fn = 4: min(3, 4) / 4
  EXPECT_DOUBLE_EQ(ContactForceMargin({0, 9, 3}, n, 1, 9, 1),         // |f| = sqrt(90) > 9: violated
                   (9 - std::sqrt(90.0)) / 4);
  EXPECT_LT(ContactForceMargin({0, 0, -1}, n, 0, kInf, 1), 0);        // pulling: below fmin = 0
  EXPECT_DOUBLE_EQ(ContactForceMargin({0, 0, 2}, n, 0, kInf, 4), 0.5);
}

TEST(MarginColor, RedAtBoundYellowHalfwayGreenInsideMagentaOutside) {
  const Rgba at_bound = MarginColor(0), half = MarginColor(0.5), inside = MarginColor(1), outside = MarginColor(-0.1);
  EXPECT_EQ(at_bound[0], 1.0f);
  EXPECT_EQ(at_bound[1], 0.0f);
  EXPECT_EQ(half[0], 1.0f);
  EXPECT_EQ(half[1], 1.0f);
  EXPECT_EQ(inside[0], 0.0f);
  EXPECT_EQ(inside[1], 1.0f);
  EXPECT_EQ(outside[0], 1.0f);
  EXPECT_EQ(outside[1], 0.0f);
  EXPECT_EQ(outside[2], 1.0f);
  EXPECT_EQ(MarginColor(std::nan(""))[2], 1.0f);
  EXPECT_EQ(MarginColor(3.0), inside);
  // green grows and red falls monotonically with the margin
  for (double m = 0; m < 1; m += 0.05) {
    EXPECT_LE(MarginColor(m)[1], MarginColor(m + 0.05)[1]);
    EXPECT_GE(MarginColor(m)[0], MarginColor(m + 0.05)[0]);
  }
  EXPECT_EQ(MarginColor(0.3, 0.25f)[3], 0.25f);
}

}  // namespace
}  // namespace biomorph
