// The margins in newtons and their colour map (plugin/mujoco/bound_color.h), against their stated
// values: closed forms of eqs. 3.20-3.24 and the colours at 0 N, half the scale, the scale and beyond.
#include "plugin/mujoco/bound_color.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace biomorph {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct BoundCase {
  const char* name;
  double value, lo, hi, margin;
};

TEST(BoundMargin, IsTheDistanceInNewtonsToTheNearestBound) {
  for (const BoundCase& c : {
           BoundCase{"in the middle of [1, 20]", 10.5, 1, 20, 9.5},
           BoundCase{"1 N above t_min", 2, 1, 20, 1},
           BoundCase{"1 N below t_max", 19, 1, 20, 1},
           BoundCase{"at t_min", 1, 1, 20, 0},
           BoundCase{"0.5 N below t_min", 0.5, 1, 20, -0.5},
           BoundCase{"3 N over t_max", 23, 1, 20, -3},
           BoundCase{"no upper bound", 7, 1, kInf, 6},
           BoundCase{"no lower bound", 7, -kInf, 10, 3},
           BoundCase{"no bound", 7, -kInf, kInf, kInf},
           BoundCase{"NaN is violated", std::nan(""), 0, 1, -kInf},
       }) {
    EXPECT_EQ(BoundMargin(c.value, c.lo, c.hi), c.margin) << c.name;
  }
}

TEST(BoundMargin, RejectsInvalidBounds) {
  EXPECT_THROW(BoundMargin(0, 1, 0), std::invalid_argument);
  EXPECT_THROW(BoundMargin(0, std::nan(""), 1), std::invalid_argument);
  EXPECT_THROW(BoundMargin(0, 0, std::nan("")), std::invalid_argument);
}

struct ContactCase {
  const char* name;
  Point3 force;
  double fmin, fmax, mu, margin;
};

TEST(ContactForceMargin, IsTheSmallestOfTheNormalModuleAndConeMargins) {
  const Point3 n = {0, 0, 1};
  for (const ContactCase& c : {
           ContactCase{"normal: 5 - 1", {0, 0, 5}, 1, 40, kInf, 4},
           ContactCase{"module: 40 - 37 (mcp at 37 of 40 N)", {0, 0, 37}, 0.5, 40, kInf, 3},
           ContactCase{"module of a slanted force: 4.5 - |(3, 0, 4)|", {3, 0, 4}, 0.3, 4.5, kInf, -0.5},
           ContactCase{"normal beats module: 4 - 3.5", {3, 0, 4}, 3.5, 100, kInf, 0.5},
           ContactCase{"cone: 0.9 4 - 3", {3, 0, 4}, 0, kInf, 0.9, 0.9 * 4 - 3},
           ContactCase{"outside the cone", {0, 5, 4}, 0, kInf, 1, -1},
           ContactCase{"module violated", {0, 9, 3}, 1, 9, kInf, 9 - std::sqrt(90.0)},
           ContactCase{"pulling: below f_min = 0", {0, 0, -1}, 0, kInf, kInf, -1},
           ContactCase{"no bounds", {1, 2, 3}, -kInf, kInf, kInf, kInf},
       }) {
    const double got = ContactForceMargin(c.force, n, c.fmin, c.fmax, c.mu);
    if (std::isinf(c.margin)) {
      EXPECT_EQ(got, c.margin) << c.name;
    } else {
      EXPECT_NEAR(got, c.margin, 1e-12) << c.name;
    }
  }
  // Any normal direction: a force along a tilted normal, 2 N over f_min.
  const double s = std::sqrt(0.5);
  EXPECT_NEAR(ContactForceMargin({0, 3 * s, 3 * s}, {0, s, s}, 1, kInf, 1), 2, 1e-12);
  EXPECT_EQ(ContactForceMargin({std::nan(""), 0, 1}, n, 0, 1, 1), -kInf);
  EXPECT_THROW(ContactForceMargin({0, 0, 1}, n, 2, 1, 1), std::invalid_argument);
  EXPECT_THROW(ContactForceMargin({0, 0, 1}, n, 0, 1, -0.1), std::invalid_argument);
}

struct ColourCase {
  const char* name;
  double margin;
  Rgba rgba;
};

TEST(MarginColor, RedAtZeroYellowAtOneNewtonGreenFromTwoMagentaViolated) {
  ASSERT_EQ(kMarginColorScale, 2.0);
  for (const ColourCase& c : {
           ColourCase{"no margin: red", 0.0, {1, 0, 0, 1}},
           ColourCase{"0.5 N: orange", 0.5, {1, 0.5f, 0, 1}},
           ColourCase{"1 N to spare: yellow", 1.0, {1, 1, 0, 1}},
           ColourCase{"1.5 N: yellow-green", 1.5, {0.5f, 1, 0, 1}},
           ColourCase{"2 N: green", 2.0, {0, 1, 0, 1}},
           ColourCase{"37 N: green", 37.0, {0, 1, 0, 1}},
           ColourCase{"no bound: green", kInf, {0, 1, 0, 1}},
           ColourCase{"violated by 0.01 N: magenta", -0.01, {1, 0, 1, 1}},
           ColourCase{"NaN: magenta", std::nan(""), {1, 0, 1, 1}},
       }) {
    const Rgba got = MarginColor(c.margin);
    for (int k = 0; k < 4; ++k) EXPECT_FLOAT_EQ(got[k], c.rgba[k]) << c.name << " channel " << k;
  }
  // green grows and red falls monotonically with the margin
  for (double m = 0; m < 2; m += 0.05) {
    EXPECT_LE(MarginColor(m)[1], MarginColor(m + 0.05)[1]);
    EXPECT_GE(MarginColor(m)[0], MarginColor(m + 0.05)[0]);
  }
  // another scale: yellow at half of it
  EXPECT_FLOAT_EQ(MarginColor(5.0, 10.0)[1], 1.0f);
  EXPECT_FLOAT_EQ(MarginColor(5.0, 10.0)[0], 1.0f);
  EXPECT_EQ(MarginColor(0.3, kMarginColorScale, 0.25f)[3], 0.25f);
  EXPECT_THROW(MarginColor(1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(MarginColor(1.0, kInf), std::invalid_argument);
}

}  // namespace
}  // namespace biomorph
