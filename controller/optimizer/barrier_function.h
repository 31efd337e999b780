// The scalar barrier V(s) of one constraint s <= 0 with margin kappa (thesis eqs. 3.28-3.29).
#pragma once

namespace biomorph {

// V(s) = 1 / (2 s^2)          for s < -kappa   (the inverse-square barrier, inside the margin)
// V(s) = a s^2 + b s + c      for s >= -kappa  (its quadratic extension beyond the margin)
// with a = 3 / (2 kappa^4), b = 4 / kappa^3, c = 3 / kappa^2. The extraction of the thesis garbled
// a and b; these are the unique values that make V, V' and V''
// continuous at s = -kappa:
//   V(-kappa)   = 1 / (2 kappa^2)  on both sides,
//   V'(-kappa)  = 1 / kappa^3      (inside: -s^-3; outside: 2 a s + b),
//   V''(-kappa) = 3 / kappa^4      (inside: 3 s^-4; outside: 2 a).
// V > 0, V' > 0 and V'' > 0 everywhere, so V is strictly convex and increasing: composed with a
// convex constraint function it stays convex. V is finite everywhere, so a minimiser exists even
// when no point satisfies every constraint (the quadratic part then measures the violation).
class BarrierFunction {
 public:
  struct Value {
    double value;   // V(s)
    double first;   // V'(s)
    double second;  // V''(s)
  };

  // kappa > 0 (the caller validates it).
  explicit BarrierFunction(double kappa)
      : kappa_(kappa),
        a_(1.5 / (kappa * kappa * kappa * kappa)),
        b_(4.0 / (kappa * kappa * kappa)),
        c_(3.0 / (kappa * kappa)) {}

  double kappa() const { return kappa_; }
  double a() const { return a_; }
  double b() const { return b_; }
  double c() const { return c_; }

  double operator()(double s) const {
    if (s < -kappa_) return 0.5 / (s * s);
    return (a_ * s + b_) * s + c_;
  }

  Value Evaluate(double s) const {
    if (s < -kappa_) {
      const double inv = 1.0 / s;
      const double inv2 = inv * inv;
      return {0.5 * inv2, -inv2 * inv, 3.0 * inv2 * inv2};
    }
    return {(a_ * s + b_) * s + c_, 2.0 * a_ * s + b_, 2.0 * a_};
  }

 private:
  double kappa_;
  double a_;
  double b_;
  double c_;
};

}  // namespace biomorph
