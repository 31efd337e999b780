// Two doubles in one vector register (the GCC and Clang vector extension: one SSE2 register on
// x86-64), loaded and stored unaligned. Arithmetic on it acts lane by lane, each lane the same
// operations in the same order as the scalar code it replaces; the hand-written kernels use it
// where the compiler, left to itself, vectorises the wrong loop or not at all.
#pragma once

#include <cstring>

namespace biomorph {

typedef double Double2 __attribute__((vector_size(16)));

inline Double2 LoadDouble2(const double* p) {
  Double2 v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}

inline void StoreDouble2(double* p, Double2 v) { std::memcpy(p, &v, sizeof(v)); }

}  // namespace biomorph
