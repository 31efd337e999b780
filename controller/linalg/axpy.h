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

}  // namespace biomorph
