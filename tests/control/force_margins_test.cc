// The exact bound margins (controller/checks/force_margins.h) against closed forms.
#include "controller/checks/force_margins.h"

#include <cmath>

#include <gtest/gtest.h>

namespace biomorph {
namespace {

TEST(ForceMargins, ContactMarginsMatchTheConstraintDefinitions) {
  const ContactBounds bounds{0.5, 10.0, 0.8};
  const Vec3 p(3.0, 4.0, 12.0);  // |p_t| = 5, |p| = 13
  const ContactMargins m = EvaluateContactMargins(p, bounds);
  EXPECT_DOUBLE_EQ(m.normal, 12.0 - 0.5);
  EXPECT_DOUBLE_EQ(m.friction, 0.8 * 12.0 - 5.0);
  EXPECT_DOUBLE_EQ(m.module, 10.0 - 13.0);
  EXPECT_DOUBLE_EQ(m.Smallest(), -3.0);
}

TEST(ForceMargins, FrictionMarginIsZeroOnTheConeAndNegativeOutside) {
  const ContactBounds bounds{0.0, INFINITY, 0.5};
  EXPECT_NEAR(EvaluateContactMargins(Vec3(1.0, 0.0, 2.0), bounds).friction, 0.0, 1e-15);
  EXPECT_LT(EvaluateContactMargins(Vec3(0.0, 1.01, 2.0), bounds).friction, 0.0);
  EXPECT_LT(EvaluateContactMargins(Vec3(0.0, 0.0, -1.0), bounds).normal, 0.0);  // tensile
  EXPECT_TRUE(std::isinf(EvaluateContactMargins(Vec3(0.0, 0.0, 1.0), bounds).module));
}

TEST(ForceMargins, TendonMargins) {
  const TendonMargins m = EvaluateTendonMargins(7.0, {1.0, 60.0});
  EXPECT_DOUBLE_EQ(m.lower, 6.0);
  EXPECT_DOUBLE_EQ(m.upper, 53.0);
  EXPECT_DOUBLE_EQ(EvaluateTendonMargins(0.0, {1.0, 60.0}).Smallest(), -1.0);
}

TEST(ForceMargins, WorstMarginKeepsTheSmallestAndWhere) {
  WorstMargin worst;
  worst.Consider(3.0, "contact", "a", "normal", 0.1);
  worst.Consider(-1.0, "tendon", "b", "lower", 0.2);
  worst.Consider(2.0, "contact", "c", "friction", 0.3);
  EXPECT_DOUBLE_EQ(worst.value, -1.0);
  EXPECT_EQ(worst.where, "tendon b lower");
  EXPECT_DOUBLE_EQ(worst.time, 0.2);
  worst.Consider(NAN, "contact", "d", "module", 0.4);  // a NaN is the worst of all
  EXPECT_TRUE(std::isinf(worst.value));
  EXPECT_EQ(worst.where, "contact d module");
}

}  // namespace
}  // namespace biomorph
