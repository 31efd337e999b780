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

// The first Width doubles (2, 4 or 6) of a short row, such as a row of a free body's 6 x 6 block
// (plugin/physics/implicit_step.cc), held in registers: four-lane ones when Lanes is 4 (the
// default where the build targets AVX), then two-lane ones. Every lane takes the scalar code's
// operations in its order (y + s x, y - s x, y + x, y - x, y s), so a kernel written on it gives bitwise
// the same results at either width (tests/geometry/double2_test.cc).
template <int Width, int Lanes = kVectorLanes>
struct RowSegment {
  static_assert(Width == 2 || Width == 4 || Width == 6, "2, 4 or 6 columns");
  static constexpr int kFours = Lanes == 4 ? Width / 4 : 0;
  static constexpr int kTwos = (Width - 4 * kFours) / 2;
  Double4 four[kFours > 0 ? kFours : 1];
  Double2 two[kTwos > 0 ? kTwos : 1];

  static RowSegment Zero() {
    RowSegment r;
    for (int i = 0; i < kFours; ++i) r.four[i] = Double4{0.0, 0.0, 0.0, 0.0};
    for (int i = 0; i < kTwos; ++i) r.two[i] = Double2{0.0, 0.0};
    return r;
  }
  static RowSegment Load(const double* p) {
    RowSegment r;
    for (int i = 0; i < kFours; ++i) r.four[i] = LoadDouble4(p + 4 * i);
    for (int i = 0; i < kTwos; ++i) r.two[i] = LoadDouble2(p + 4 * kFours + 2 * i);
    return r;
  }
  void Store(double* p) const {
    for (int i = 0; i < kFours; ++i) StoreDouble4(p + 4 * i, four[i]);
    for (int i = 0; i < kTwos; ++i) StoreDouble2(p + 4 * kFours + 2 * i, two[i]);
  }
  void AddScaled(double s, const RowSegment& x) {  // this + s x
    for (int i = 0; i < kFours; ++i) four[i] += s * x.four[i];
    for (int i = 0; i < kTwos; ++i) two[i] += s * x.two[i];
  }
  void SubtractScaled(double s, const RowSegment& x) {  // this - s x
    for (int i = 0; i < kFours; ++i) four[i] -= s * x.four[i];
    for (int i = 0; i < kTwos; ++i) two[i] -= s * x.two[i];
  }
  void Add(const RowSegment& x) {  // this + x
    for (int i = 0; i < kFours; ++i) four[i] += x.four[i];
    for (int i = 0; i < kTwos; ++i) two[i] += x.two[i];
  }
  void Subtract(const RowSegment& x) {  // this - x
    for (int i = 0; i < kFours; ++i) four[i] -= x.four[i];
    for (int i = 0; i < kTwos; ++i) two[i] -= x.two[i];
  }
  void Scale(double s) {  // this s
    for (int i = 0; i < kFours; ++i) four[i] *= s;
    for (int i = 0; i < kTwos; ++i) two[i] *= s;
  }
};

}  // namespace biomorph
