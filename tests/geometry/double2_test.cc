// RowSegment (plugin/geometry/double2.h), the register-held leading 2, 4 or 6 doubles of a row that
// the implicit system's 6 x 6 kernels are written on, against the scalar loops it replaces, at
// two lanes and at four (as with AVX): every operation must give bitwise the loop's results on
// exactly the segment's entries, and a store must leave the entries after them alone.
#include <cstring>
#include <random>

#include <gtest/gtest.h>

#include "plugin/geometry/double2.h"

namespace biomorph {
namespace {

constexpr int kRow = 8;  // room past the widest segment for sentinels

struct Rows {
  double y[kRow], x[kRow];
  double s;
};

Rows RandomRows(std::mt19937* random) {
  std::uniform_real_distribution<double> value(-3.0, 3.0);
  Rows r;
  for (int i = 0; i < kRow; ++i) {
    r.y[i] = value(*random);
    r.x[i] = value(*random);
  }
  r.s = value(*random);
  return r;
}

bool Bitwise(double a, double b) { return std::memcmp(&a, &b, sizeof(a)) == 0; }

// Each operation on the segment, and the scalar loop of the same entry.
enum class Operation { kAddScaled, kSubtractScaled, kAdd, kSubtract, kScale, kLoadStore, kZero };

double Scalar(Operation op, double y, double x, double s) {
  switch (op) {
    case Operation::kAddScaled: return y + s * x;
    case Operation::kSubtractScaled: return y - s * x;
    case Operation::kAdd: return y + x;
    case Operation::kSubtract: return y - x;
    case Operation::kScale: return y * s;
    case Operation::kLoadStore: return y;
    case Operation::kZero: return 0.0;
  }
  return 0.0;
}

template <int Width, int Lanes>
void Apply(Operation op, const Rows& in, double* out) {
  using Segment = RowSegment<Width, Lanes>;
  Segment y = op == Operation::kZero ? Segment::Zero() : Segment::Load(in.y);
  const Segment x = Segment::Load(in.x);
  switch (op) {
    case Operation::kAddScaled: y.AddScaled(in.s, x); break;
    case Operation::kSubtractScaled: y.SubtractScaled(in.s, x); break;
    case Operation::kAdd: y.Add(x); break;
    case Operation::kSubtract: y.Subtract(x); break;
    case Operation::kScale: y.Scale(in.s); break;
    case Operation::kLoadStore:
    case Operation::kZero: break;
  }
  y.Store(out);
}

struct Case {
  const char* name;
  int width;
  void (*apply)(Operation, const Rows&, double*);
};

TEST(RowSegment, EveryOperationIsBitwiseTheScalarLoopOnItsEntriesAndTouchesNoOther) {
  const Case cases[] = {
      {"two doubles in two lanes", 2, Apply<2, 2>},
      {"four doubles in two lanes", 4, Apply<4, 2>},
      {"six doubles in two lanes", 6, Apply<6, 2>},
      {"two doubles with four lanes (one two-lane register)", 2, Apply<2, 4>},
      {"four doubles in four lanes", 4, Apply<4, 4>},
      {"six doubles in four lanes and two", 6, Apply<6, 4>},
  };
  const Operation operations[] = {Operation::kAddScaled, Operation::kSubtractScaled, Operation::kAdd,
                                  Operation::kSubtract,  Operation::kScale,          Operation::kLoadStore,
                                  Operation::kZero};
  std::mt19937 random(17);
  for (const Case& c : cases) {
    for (Operation op : operations) {
      for (int trial = 0; trial < 50; ++trial) {
        const Rows in = RandomRows(&random);
        double out[kRow];
        for (double& v : out) v = -1234.5;  // sentinels
        c.apply(op, in, out);
        for (int i = 0; i < kRow; ++i) {
          const double expected = i < c.width ? Scalar(op, in.y[i], in.x[i], in.s) : -1234.5;
          ASSERT_TRUE(Bitwise(out[i], expected))
              << c.name << ", operation " << static_cast<int>(op) << ", entry " << i << ": " << out[i]
              << " against " << expected;
        }
      }
    }
  }
}

}  // namespace
}  // namespace biomorph
