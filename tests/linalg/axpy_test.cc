// The register-held combination kernels against the plain double loops they replace, over every
// row count that exercises their sixteen-, eight-, four- and two-row pieces and the odd last row,
// at the build's register width and at each of the two widths (two lanes, four lanes as with AVX), for
// strides that leave gaps between the columns and for coefficients read at a stride. The results
// must be bitwise the loops': the force distribution and the block-arrow Cholesky state that their
// results are bitwise those of the row-by-row updates the kernels replaced, which holds because
// each entry takes the same terms in the same order.
#include <functional>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "controller/linalg/axpy.h"

namespace biomorph {
namespace {

using Kernel = std::function<void(const double* a, Eigen::Index a_stride, const double* x, Eigen::Index x_stride,
                                  Eigen::Index count, double* y, Eigen::Index n)>;
// Entry y_i of the plain loop, over the columns k in order.
using Reference = std::function<double(double y_i, const std::vector<double>& a, Eigen::Index a_stride,
                                       const std::vector<double>& x, Eigen::Index x_stride, Eigen::Index count,
                                       Eigen::Index i)>;

struct Case {
  const char* name;
  Kernel kernel;
  Reference reference;
};

// The kernel of the given sign and term grouping at a given widest register (2 or 4 lanes).
template <bool Add, bool InPairs, int Lanes>
void AtWidth(const double* a, Eigen::Index a_stride, const double* x, Eigen::Index x_stride, Eigen::Index count,
             double* y, Eigen::Index n) {
  internal::Combination<Add, InPairs, Lanes>(a, a_stride, x, x_stride, count, y, n);
}

TEST(CombinationKernels, AreBitwiseTheColumnByColumnLoopForEveryLengthAndCount) {
  const Reference subtract = [](double y, const std::vector<double>& a, Eigen::Index as, const std::vector<double>& x,
                                 Eigen::Index xs, Eigen::Index count, Eigen::Index i) {
    for (Eigen::Index k = 0; k < count; ++k) y -= a[k * as] * x[k * xs + i];
    return y;
  };
  const Reference add = [](double y, const std::vector<double>& a, Eigen::Index as, const std::vector<double>& x,
                            Eigen::Index xs, Eigen::Index count, Eigen::Index i) {
    for (Eigen::Index k = 0; k < count; ++k) y += a[k * as] * x[k * xs + i];
    return y;
  };
  const Reference subtract_in_pairs = [](double y, const std::vector<double>& a, Eigen::Index as,
                                         const std::vector<double>& x, Eigen::Index xs, Eigen::Index count,
                                         Eigen::Index i) {
    Eigen::Index k = 0;
    for (; k + 2 <= count; k += 2) y -= a[k * as] * x[k * xs + i] + a[(k + 1) * as] * x[(k + 1) * xs + i];
    if (k < count) y -= a[k * as] * x[k * xs + i];
    return y;
  };
  const Case cases[] = {
      {"SubtractCombination: y -= a_k x_k, one term at a time", SubtractCombination, subtract},
      {"AddCombination: y += a_k x_k, one term at a time", AddCombination, add},
      {"SubtractCombinationInPairs: y -= a_k x_k + a_k+1 x_k+1, then an odd last term", SubtractCombinationInPairs,
       subtract_in_pairs},
      {"subtract, two lanes at most", AtWidth<false, false, 2>, subtract},
      {"subtract, four lanes", AtWidth<false, false, 4>, subtract},
      {"add, two lanes at most", AtWidth<true, false, 2>, add},
      {"add, four lanes", AtWidth<true, false, 4>, add},
      {"subtract in pairs, two lanes at most", AtWidth<false, true, 2>, subtract_in_pairs},
      {"subtract in pairs, four lanes", AtWidth<false, true, 4>, subtract_in_pairs},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);
    for (Eigen::Index n = 0; n <= 41; ++n) {
      for (Eigen::Index count = 0; count <= 7; ++count) {
        const Eigen::Index x_stride = n + 3, a_stride = 2;
        std::vector<double> x(static_cast<size_t>(x_stride * (count + 1))), a(static_cast<size_t>(a_stride * (count + 1)));
        for (double& v : x) v = uniform(rng);
        for (double& v : a) v = uniform(rng);
        std::vector<double> y(static_cast<size_t>(n) + 1);
        for (double& v : y) v = uniform(rng);
        std::vector<double> expected = y;
        for (Eigen::Index i = 0; i < n; ++i) expected[i] = c.reference(y[i], a, a_stride, x, x_stride, count, i);
        c.kernel(a.data(), a_stride, x.data(), x_stride, count, y.data(), n);
        for (Eigen::Index i = 0; i < n; ++i) {
          ASSERT_EQ(y[i], expected[i]) << "row " << i << " of " << n << ", " << count << " columns";
        }
        ASSERT_EQ(y[n], expected[n]) << "the entry after the last row is untouched (" << n << " rows)";
      }
    }
  }
}

}  // namespace
}  // namespace biomorph
