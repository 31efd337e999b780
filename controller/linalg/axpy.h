// The short axpys of the hand-written factorisations (block-arrow Cholesky, block-diagonal LU, the
// normal equations): y[0..n) +=/-= a x[0..n) for spans that do not overlap, which the compiler
// vectorises without run-time alias checks.
#pragma once

#include <Eigen/Core>

namespace biomorph {

inline void AddScaled(double a, const double* __restrict x, double* __restrict y, Eigen::Index n) {
  for (Eigen::Index i = 0; i < n; ++i) y[i] += a * x[i];
}

inline void SubtractScaled(double a, const double* __restrict x, double* __restrict y, Eigen::Index n) {
  for (Eigen::Index i = 0; i < n; ++i) y[i] -= a * x[i];
}

// y[0..n) -= a0 x0[0..n) + a1 x1[0..n): two axpys in one pass over y.
inline void SubtractScaled2(double a0, const double* __restrict x0, double a1, const double* __restrict x1,
                            double* __restrict y, Eigen::Index n) {
  for (Eigen::Index i = 0; i < n; ++i) y[i] -= a0 * x0[i] + a1 * x1[i];
}

}  // namespace biomorph
