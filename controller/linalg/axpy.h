// The short axpys of the hand-written factorisations (block-arrow Cholesky, block-diagonal LU, the
// normal equations): y[0..n) +=/-= a x[0..n) for spans that do not overlap, which the compiler
// vectorises without run-time alias checks.
#pragma once

#include <Eigen/Core>

#include "plugin/geometry/double2.h"

namespace biomorph {

inline void SubtractScaled(double a, const double* __restrict x, double* __restrict y, Eigen::Index n) {
  for (Eigen::Index i = 0; i < n; ++i) y[i] -= a * x[i];
}

// y[0..n) -= a0 x0[0..n) + a1 x1[0..n): two axpys in one pass over y.
inline void SubtractScaled2(double a0, const double* __restrict x0, double a1, const double* __restrict x1,
                            double* __restrict y, Eigen::Index n) {
  for (Eigen::Index i = 0; i < n; ++i) y[i] -= a0 * x0[i] + a1 * x1[i];
}

namespace internal {

// The rows [0, Vectors * lanes) of a combination (Add: y += ..., else y -= ...), held in Vectors
// registers of type V across the sum; the terms one at a time, or (InPairs) two at a time,
// y -= a_k x_k + a_k+1 x_k+1, with an odd last term alone. Each entry takes the same operations in
// the same order whatever V is.
template <typename V, int Vectors, bool Add, bool InPairs>
inline void CombinationRows(const double* a, Eigen::Index a_stride, const double* x, Eigen::Index x_stride,
                            Eigen::Index count, double* __restrict y) {
  using L = VectorLanes<V>;
  constexpr int w = L::kCount;
  V acc[Vectors];
  for (int r = 0; r < Vectors; ++r) acc[r] = L::Load(y + w * r);
  Eigen::Index k = 0;
  if (InPairs) {
    for (; k + 2 <= count; k += 2) {
      const V cc0 = L::Splat(a[k * a_stride]), cc1 = L::Splat(a[(k + 1) * a_stride]);
      const double* x0 = x + k * x_stride;
      const double* x1 = x0 + x_stride;
      for (int r = 0; r < Vectors; ++r) {
        const V sum = cc0 * L::Load(x0 + w * r) + cc1 * L::Load(x1 + w * r);
        acc[r] = Add ? acc[r] + sum : acc[r] - sum;
      }
    }
  }
  for (; k < count; ++k) {
    const V cc = L::Splat(a[k * a_stride]);
    const double* xk = x + k * x_stride;
    for (int r = 0; r < Vectors; ++r) {
      const V term = cc * L::Load(xk + w * r);
      acc[r] = Add ? acc[r] + term : acc[r] - term;
    }
  }
  for (int r = 0; r < Vectors; ++r) L::Store(y + w * r, acc[r]);
}

// y[0..n) +=/-= sum_{k < count} a[k a_stride] x_k[0..n), x_k = x + k x_stride: sixteen, eight,
// (Lanes = 4) four, or two rows at a time in registers, then an odd last row. Lanes is the widest
// register taken (kVectorLanes: 4 with AVX); each entry of y is bitwise the same for either.
template <bool Add, bool InPairs, int Lanes = kVectorLanes>
inline void Combination(const double* a, Eigen::Index a_stride, const double* x, Eigen::Index x_stride,
                        Eigen::Index count, double* __restrict y, Eigen::Index n) {
  Eigen::Index i = 0;
  if (Lanes == 4) {
    for (; i + 16 <= n; i += 16) CombinationRows<Double4, 4, Add, InPairs>(a, a_stride, x + i, x_stride, count, y + i);
    for (; i + 8 <= n; i += 8) CombinationRows<Double4, 2, Add, InPairs>(a, a_stride, x + i, x_stride, count, y + i);
    for (; i + 4 <= n; i += 4) CombinationRows<Double4, 1, Add, InPairs>(a, a_stride, x + i, x_stride, count, y + i);
  } else {
    for (; i + 16 <= n; i += 16) CombinationRows<Double2, 8, Add, InPairs>(a, a_stride, x + i, x_stride, count, y + i);
    for (; i + 8 <= n; i += 8) CombinationRows<Double2, 4, Add, InPairs>(a, a_stride, x + i, x_stride, count, y + i);
  }
  for (; i + 2 <= n; i += 2) CombinationRows<Double2, 1, Add, InPairs>(a, a_stride, x + i, x_stride, count, y + i);
  if (i < n) {  // the odd last row, its terms grouped as above
    auto term = [&](Eigen::Index k) { return a[k * a_stride] * x[k * x_stride + i]; };
    double acc = y[i];
    Eigen::Index k = 0;
    if (InPairs) {
      for (; k + 2 <= count; k += 2) acc = Add ? acc + (term(k) + term(k + 1)) : acc - (term(k) + term(k + 1));
    }
    for (; k < count; ++k) acc = Add ? acc + term(k) : acc - term(k);
    y[i] = acc;
  }
}

}  // namespace internal

// y[0..n) -= sum_{k < count} a[k a_stride] x_k[0..n), x_k = x + k x_stride: a combination of
// columns held at a fixed stride, with y kept in registers across the sum (sixteen, eight, four or
// two rows at a time), so each column costs its loads and multiply-subtracts only; each entry of y takes
// the terms in the order of k. (Written with explicit vectors: left to itself the compiler
// vectorises across k, gathering the columns' entries pairwise.)
inline void SubtractCombination(const double* a, Eigen::Index a_stride, const double* x, Eigen::Index x_stride,
                                Eigen::Index count, double* __restrict y, Eigen::Index n) {
  internal::Combination<false, false>(a, a_stride, x, x_stride, count, y, n);
}

// y[0..n) += sum_{k < count} a[k a_stride] x_k[0..n), the same way.
inline void AddCombination(const double* a, Eigen::Index a_stride, const double* x, Eigen::Index x_stride,
                           Eigen::Index count, double* __restrict y, Eigen::Index n) {
  internal::Combination<true, false>(a, a_stride, x, x_stride, count, y, n);
}

// SubtractCombination with the terms taken two at a time: y -= a_k x_k + a_{k+1} x_{k+1} for
// k = 0, 2, ..., then an odd last term alone (each entry of y bitwise as SubtractScaled2 over the
// pairs and SubtractScaled on the last would leave it).
inline void SubtractCombinationInPairs(const double* a, Eigen::Index a_stride, const double* x,
                                       Eigen::Index x_stride, Eigen::Index count, double* __restrict y,
                                       Eigen::Index n) {
  internal::Combination<false, true>(a, a_stride, x, x_stride, count, y, n);
}

}  // namespace biomorph
