// The register-held combination kernel against the plain double loop it replaces, over every row
// count that exercises its sixteen-, eight- and two-row pieces and the odd last row, for strides
// that leave gaps between the columns and for coefficients read at a stride.
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "controller/linalg/axpy.h"

namespace biomorph {
namespace {

TEST(SubtractCombination, MatchesTheColumnByColumnSumForEveryLengthAndCount) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (Eigen::Index n = 0; n <= 41; ++n) {
    for (Eigen::Index count = 0; count <= 5; ++count) {
      const Eigen::Index x_stride = n + 3, a_stride = 2;
      std::vector<double> x(static_cast<size_t>(x_stride * (count + 1))), a(static_cast<size_t>(a_stride * (count + 1)));
      for (double& v : x) v = uniform(rng);
      for (double& v : a) v = uniform(rng);
      std::vector<double> y(static_cast<size_t>(n) + 1), expected;
      for (double& v : y) v = uniform(rng);
      expected = y;
      for (Eigen::Index i = 0; i < n; ++i) {
        for (Eigen::Index k = 0; k < count; ++k) expected[i] -= a[k * a_stride] * x[k * x_stride + i];
      }
      SubtractCombination(a.data(), a_stride, x.data(), x_stride, count, y.data(), n);
      for (Eigen::Index i = 0; i < n; ++i) {
        EXPECT_NEAR(y[i], expected[i], 1e-14) << "row " << i << " of " << n << ", " << count << " columns";
      }
      EXPECT_EQ(y[n], expected[n]) << "the entry after the last row is untouched (" << n << " rows)";
    }
  }
}

}  // namespace
}  // namespace biomorph
