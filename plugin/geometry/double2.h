// Two (or four) doubles in one vector register (the GCC and Clang vector extension: one SSE2
// register on x86-64, or one AVX register for Double4), loaded and stored unaligned. Arithmetic on
// it acts lane by lane, each lane the same operations in the same order as the scalar code it
// replaces, so a kernel gives bitwise the same results at either width (the build targets AVX
// without FMA, so a multiply and an add round separately: CMakeLists.txt, BIOMORPH_AVX). The
// hand-written kernels use it where the compiler, left to itself, vectorises the wrong loop or
// not at all.
#pragma once

#include <cstring>

namespace biomorph {

typedef double Double2 __attribute__((vector_size(16)));
typedef double Double4 __attribute__((vector_size(32)));

// The widest register the kernels use: 4 lanes when the build targets AVX (as MuJoCo's own
// wheel does), else 2. The kernels take their widest chunks in Double4 only then, since without
// AVX a Double4 is two SSE2 registers.
#if defined(__AVX__)
constexpr int kVectorLanes = 4;
#else
constexpr int kVectorLanes = 2;
#endif

inline Double2 LoadDouble2(const double* p) {
  Double2 v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}

inline void StoreDouble2(double* p, Double2 v) { std::memcpy(p, &v, sizeof(v)); }

inline Double4 LoadDouble4(const double* p) {
  Double4 v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}

inline void StoreDouble4(double* p, Double4 v) { std::memcpy(p, &v, sizeof(v)); }

// Loads, stores and broadcasts for a kernel written once over its register type V (Double2 or
// Double4); kCount is its number of lanes.
template <typename V>
struct VectorLanes;
template <>
struct VectorLanes<Double2> {
  static constexpr int kCount = 2;
  static Double2 Load(const double* p) { return LoadDouble2(p); }
  static void Store(double* p, Double2 v) { StoreDouble2(p, v); }
  static Double2 Splat(double c) { return Double2{c, c}; }
};
template <>
struct VectorLanes<Double4> {
  static constexpr int kCount = 4;
  static Double4 Load(const double* p) { return LoadDouble4(p); }
  static void Store(double* p, Double4 v) { StoreDouble4(p, v); }
  static Double4 Splat(double c) { return Double4{c, c, c, c}; }
};

}  // namespace biomorph
