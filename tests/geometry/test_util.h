// Deterministic random rigid motions and twists, and an independent matrix exponential.
#pragma once

#include <cmath>
#include <random>

#include "plugin/geometry/types.h"

namespace biomorph {
namespace testing_geometry {

class Random {
 public:
  explicit Random(unsigned seed = 12345) : engine_(seed) {}
  double Uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(engine_);
  }
  Vec3 UnitVector() {
    std::normal_distribution<double> normal;
    Vec3 v(normal(engine_), normal(engine_), normal(engine_));
    return v.normalized();
  }
  Vec3 Vector(double scale) { return scale * Vec3(Uniform(-1, 1), Uniform(-1, 1), Uniform(-1, 1)); }
  Vec6 Twist(double scale_v, double scale_w) {
    Vec6 xi;
    xi << Vector(scale_v), Vector(scale_w);
    return xi;
  }
  // A rotation from a random unit quaternion (independent of se3.cc).
  Mat3 Rotation() {
    std::normal_distribution<double> normal;
    Eigen::Quaterniond q(normal(engine_), normal(engine_), normal(engine_), normal(engine_));
    return q.normalized().toRotationMatrix();
  }
  RigidTransform Pose(double translation_scale = 1.0) {
    RigidTransform g = RigidTransform::Identity();
    g.linear() = Rotation();
    g.translation() = Vector(translation_scale);
    return g;
  }

 private:
  std::mt19937 engine_;
};

// exp(A) by scaling and squaring with a Taylor series: a reference independent of Rodrigues.
template <typename Matrix>
Matrix MatrixExp(const Matrix& a) {
  int squarings = 0;
  double norm = a.cwiseAbs().rowwise().sum().maxCoeff();
  while (norm > 0.125) {
    norm *= 0.5;
    ++squarings;
  }
  const Matrix scaled = a / std::ldexp(1.0, squarings);
  Matrix term = Matrix::Identity(), sum = Matrix::Identity();
  for (int k = 1; k <= 18; ++k) {
    term = term * scaled / double(k);
    sum += term;
  }
  for (int i = 0; i < squarings; ++i) sum = sum * sum;
  return sum;
}

}  // namespace testing_geometry
}  // namespace biomorph
