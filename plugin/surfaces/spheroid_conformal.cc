#include "plugin/surfaces/spheroid_conformal.h"

#include <algorithm>
#include <cmath>

namespace biomorph {

namespace {

// A second-order forward jet: a value and its first two derivatives in one variable.
struct Jet {
  double v, d, dd;
};

Jet operator+(const Jet& x, const Jet& y) { return {x.v + y.v, x.d + y.d, x.dd + y.dd}; }
Jet operator*(double k, const Jet& x) { return {k * x.v, k * x.d, k * x.dd}; }
Jet operator*(const Jet& x, const Jet& y) {
  return {x.v * y.v, x.d * y.v + x.v * y.d, x.dd * y.v + 2.0 * x.d * y.d + x.v * y.dd};
}
// f(x) with f, f', f'' at x.v.
Jet Apply(const Jet& x, double f, double f1, double f2) { return {f, f1 * x.d, f2 * x.d * x.d + f1 * x.dd}; }
Jet Reciprocal(const Jet& x) {
  const double r = 1.0 / x.v;
  return Apply(x, r, -r * r, 2.0 * r * r * r);
}
Jet operator/(const Jet& x, const Jet& y) { return x * Reciprocal(y); }
Jet Sqrt(const Jet& x) {
  const double r = std::sqrt(x.v);
  return Apply(x, r, 0.5 / r, -0.25 / (r * x.v));
}
Jet Cosh(const Jet& x) { return Apply(x, std::cosh(x.v), std::sinh(x.v), std::cosh(x.v)); }
Jet Exp(const Jet& x) {
  const double e = std::exp(x.v);
  return Apply(x, e, e, e);
}

// The functions of sigma in [0, 1] that F needs, written without cancellation near the pole
// (m = 1 - sigma given exactly): with tau = tanh B,
//   D = cosh B (1 - sigma tau) = m cosh B + sigma exp(-B)   (= cosh B - sigma sinh B),
//   w^2 = a^2 m (1 + sigma) + c^2 sigma^2,  G = a D / w,  H = c sigma / w,
//   1 - s = m (1 + tau) / (1 - sigma tau) = m exp(B) / D,   s' = ds/dsigma = c^2 / (w^2 D^2).
class Profiles {
 public:
  Profiles(double a, double c, double k) : a_(a), c_(c), k_(k) {}

  // B(sigma) and its derivatives: B' = k / (1 - k sigma^2), B'' = 2 k^2 sigma / (1 - k sigma^2)^2.
  Jet B(double sigma) const {
    const double q = 1.0 - k_ * sigma * sigma;  // w^2 / a^2 > 0
    double b = 0.0;
    if (k_ > 0.0) {
      const double e = std::sqrt(k_);
      b = e * std::atanh(e * sigma);
    } else if (k_ < 0.0) {
      const double e = std::sqrt(-k_);
      b = -e * std::atan(e * sigma);
    }
    return {b, k_ / q, 2.0 * k_ * k_ * sigma / (q * q)};
  }

  struct Jets {
    Jet G, H, slope;  // slope: s' and s''
  };
  Jets At(double sigma, double m) const {
    const Jet x{sigma, 1.0, 0.0}, one_minus_x{m, -1.0, 0.0}, one{1.0, 0.0, 0.0};
    const Jet b = B(sigma);
    const Jet D = one_minus_x * Cosh(b) + x * Exp(-1.0 * b);
    const Jet w2 = a_ * a_ * (one_minus_x * (one + x)) + c_ * c_ * (x * x);
    const Jet w = Sqrt(w2);
    Jets j;
    j.G = a_ * (D / w);
    j.H = c_ * (x / w);
    j.slope = c_ * c_ * Reciprocal(w2 * D * D);
    return j;
  }

  // D, s and 1 - s at sigma in [0, 1] (m = 1 - sigma, b = B(sigma)).
  double D(double sigma, double m, double b) const { return m * std::cosh(b) + sigma * std::exp(-b); }
  double S(double sigma) const {
    const double tau = std::tanh(B(sigma).v);
    return (sigma - tau) / (1.0 - sigma * tau);
  }
  double OneMinusS(double sigma, double m) const {
    const double b = B(sigma).v;
    return m * std::exp(b) / D(sigma, m, b);
  }
  // s or 1 - s (complement) with the slope ds/dsigma, from one evaluation of B.
  void SAndSlope(double sigma, double m, bool complement, double* value, double* slope) const {
    const double b = B(sigma).v;
    const double e = std::exp(b);
    const double d = m * std::cosh(b) + sigma / e;
    if (complement) {
      *value = m * e / d;
    } else {
      const double tau = std::tanh(b);
      *value = (sigma - tau) / (1.0 - sigma * tau);
    }
    *slope = c_ * c_ / ((a_ * a_ * m * (1.0 + sigma) + c_ * c_ * sigma * sigma) * d * d);
  }
  double Slope(double sigma, double m) const {
    double value = 0.0, slope = 0.0;
    SAndSlope(sigma, m, true, &value, &slope);
    return slope;
  }

 private:
  double a_, c_, k_;
};

// The root in [lo, hi] of an increasing f (value and slope) by Newton from x, safeguarded by
// bisection.
template <class F>
double IncreasingRoot(const F& f, double x, double lo, double hi) {
  for (int iteration = 0; iteration < 200; ++iteration) {
    double value = 0.0, slope = 0.0;
    f(x, &value, &slope);
    if (value == 0.0) break;
    if (value > 0.0) {
      hi = x;
    } else {
      lo = x;
    }
    double next = x - value / slope;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    const double step = next - x;
    x = next;
    if (std::abs(step) <= 1e-16 * std::abs(x) || hi - lo <= 1e-16 * std::abs(x)) break;
  }
  return x;
}

}  // namespace

SpheroidConformalMap::SpheroidConformalMap(double equatorial_radius, double polar_semi_axis)
    : a_(equatorial_radius),
      c_(polar_semi_axis),
      k_((equatorial_radius - polar_semi_axis) * (equatorial_radius + polar_semi_axis) /
         (equatorial_radius * equatorial_radius)) {
  pole_slope_ = Profiles(a_, c_, k_).Slope(1.0, 0.0);
}

double SpheroidConformalMap::SOfSigma(double sigma) const {
  const Profiles profiles(a_, c_, k_);
  const double x = std::min(std::abs(sigma), 1.0);
  const double s = x < 0.5 ? profiles.S(x) : 1.0 - profiles.OneMinusS(x, 1.0 - x);
  return std::copysign(s, sigma);
}

double SpheroidConformalMap::SigmaOfS(double s) const {
  if (!std::isfinite(s)) return s;
  const double x = std::min(std::abs(s), 1.0);
  double sigma = 0.0, m = 0.0;
  Invert(x, 1.0 - x, &sigma, &m);
  return std::copysign(sigma, s);
}

void SpheroidConformalMap::Invert(double s, double n, double* sigma, double* m) const {
  const Profiles profiles(a_, c_, k_);
  if (k_ == 0.0 || s == 0.0 || n == 0.0) {
    *sigma = s;
    *m = n;
    return;
  }
  if (s < 0.5) {
    // s(sigma) = s, from sigma = s (exact for the sphere).
    *sigma = IncreasingRoot(
        [&](double x, double* value, double* slope) {
          profiles.SAndSlope(x, 1.0 - x, false, value, slope);
          *value -= s;
        },
        s, 0.0, 1.0);
    *m = 1.0 - *sigma;
  } else {
    // 1 - s(1 - m) = n, from a blend of (1 - s) ~ exp(2 B(1)) m at the pole and m = n at the equator.
    *m = IncreasingRoot(
        [&](double x, double* value, double* slope) {
          profiles.SAndSlope(1.0 - x, x, true, value, slope);
          *value -= n;
        },
        n / (n + (1.0 - n) * pole_slope_), 0.0, 1.0);
    *sigma = 1.0 - *m;
  }
}

SpheroidConformalMap::Profile SpheroidConformalMap::At(double s) const {
  const double x = std::min(std::abs(s), 1.0);
  return AtComplement(1.0 - x, s < 0.0 ? -1.0 : 1.0);
}

SpheroidConformalMap::Profile SpheroidConformalMap::AtComplement(double n, double sign) const {
  n = std::clamp(n, 0.0, 1.0);
  double sigma = 0.0, m = 0.0;
  Invert(1.0 - n, n, &sigma, &m);
  const Profiles::Jets j = Profiles(a_, c_, k_).At(sigma, m);
  // d/ds = (d/dsigma) / s'; d2/ds2 = (d2/dsigma2 - (d/ds) s'') / s'^2. On the side s < 0: G is even,
  // H odd (in s and in sigma).
  const double s1 = j.slope.v, s2 = j.slope.d;
  sign = sign < 0.0 ? -1.0 : 1.0;
  Profile p;
  p.sigma = sign * sigma;
  p.G = j.G.v;
  p.G_s = sign * j.G.d / s1;
  p.G_ss = (j.G.dd - j.G.d / s1 * s2) / (s1 * s1);
  p.H = sign * j.H.v;
  p.H_s = j.H.d / s1;
  p.H_ss = sign * (j.H.dd - j.H.d / s1 * s2) / (s1 * s1);
  return p;
}

ChartDerivatives SpheroidConformalMap::Compose(const ChartDerivatives& q) const {
  // 1 - |q_z| from q_x^2 + q_y^2 (exact near the poles, where 1 - |q_z| is all round-off).
  const Vec3& x = q.c;
  const double n = (x.x() * x.x() + x.y() * x.y()) / (1.0 + std::min(std::abs(x.z()), 1.0));
  const Profile p = AtComplement(n, x.z() < 0.0 ? -1.0 : 1.0);
  const double a = a_, c = c_;
  // DF[d] and D^2F[d, e] of F(x) = (a G(x_z) x_x, a G(x_z) x_y, c H(x_z)).
  auto dF = [&](const Vec3& d) {
    return Vec3(a * (p.G * d.x() + p.G_s * d.z() * x.x()), a * (p.G * d.y() + p.G_s * d.z() * x.y()),
                c * p.H_s * d.z());
  };
  auto d2F = [&](const Vec3& d, const Vec3& e) {
    const double zz = d.z() * e.z();
    return Vec3(a * (p.G_s * (d.z() * e.x() + e.z() * d.x()) + p.G_ss * zz * x.x()),
                a * (p.G_s * (d.z() * e.y() + e.z() * d.y()) + p.G_ss * zz * x.y()), c * p.H_ss * zz);
  };
  ChartDerivatives out;
  out.c = Vec3(a * p.G * x.x(), a * p.G * x.y(), c * p.H);
  out.c_u = dF(q.c_u);
  out.c_v = dF(q.c_v);
  out.c_uu = dF(q.c_uu) + d2F(q.c_u, q.c_u);
  out.c_uv = dF(q.c_uv) + d2F(q.c_u, q.c_v);
  out.c_vv = dF(q.c_vv) + d2F(q.c_v, q.c_v);
  return out;
}

void SpheroidConformalMap::SphereLatitudeOf(double v, double* sin_chi, double* cos_chi) const {
  // sin phi = a sin v / E, cos phi = c cos v / E (tan phi = (a / c) tan v), E = |(c cos v, a sin v)|,
  // 1 - sin phi = c^2 cos^2 v / (E (E + a sin v)) for v >= 0; cos chi = cos phi / D.
  const double cv = std::max(std::cos(v), 0.0), sv = std::abs(std::sin(v));
  const double E = std::hypot(c_ * cv, a_ * sv);
  const double sigma = std::min(a_ * sv / E, 1.0), m = c_ * c_ * cv * cv / (E * (E + a_ * sv));
  const Profiles profiles(a_, c_, k_);
  const double b = profiles.B(sigma).v;
  const double s = sigma < 0.5 ? profiles.S(sigma) : 1.0 - profiles.OneMinusS(sigma, m);
  *sin_chi = std::copysign(s, v);
  *cos_chi = (c_ * cv / E) / profiles.D(sigma, m, b);
}

double SpheroidNearestLatitude(double a, double c, double rho, double z) {
  const double zp = std::abs(z);
  rho = std::abs(rho);
  // d/dv of |(a cos v, c sin v) - (rho, z')|^2 / 2 and its derivative.
  const double k = c * c - a * a;
  auto g = [&](double v) { return k * std::sin(v) * std::cos(v) + a * rho * std::sin(v) - c * zp * std::cos(v); };
  auto g1 = [&](double v) { return k * std::cos(2.0 * v) + a * rho * std::cos(v) + c * zp * std::sin(v); };
  double lo = 0.0, hi = 0.5 * kPi;
  // g(0) = -c z' <= 0 and g(pi/2) = a rho >= 0. An end where g vanishes is the answer when it is a
  // minimum (g' >= 0 there); else the root is inside, where g has the end's other sign.
  if (zp == 0.0 && g1(lo) >= 0.0) return 0.0;
  if (rho == 0.0 && g1(hi) >= 0.0) return std::copysign(hi, z);
  double v = std::atan2(a * zp, c * rho);  // where the ray to (rho, z') meets the ellipse
  v = std::clamp(v, lo, hi);
  for (int iteration = 0; iteration < 200; ++iteration) {
    const double f = g(v);
    if (f == 0.0 && v > lo && v < hi) break;
    if (v <= lo) {
      // keep lo (g < 0 just above it)
    } else if (v >= hi) {
      // keep hi
    } else if (f < 0.0) {
      lo = v;
    } else {
      hi = v;
    }
    const double slope = g1(v);
    double next = v - f / slope;
    if (!(slope > 0.0) || !(next > lo && next < hi)) next = 0.5 * (lo + hi);
    const double step = next - v;
    v = next;
    if (std::abs(step) <= 1e-16 * (1.0 + std::abs(v)) || hi - lo <= 1e-16) break;
  }
  return std::copysign(v, z);
}

SpheroidConformalChart::SpheroidConformalChart(double equatorial_radius, double polar_semi_axis)
    : map_(equatorial_radius, polar_semi_axis) {}

ChartDerivatives SpheroidConformalChart::Chart(const Vec2& alpha) const {
  // The unit sphere's chart in S_1 = (y_S, z_S, x_S): a vector (x1, y1, z1) in S_1 is (z1, x1, y1)
  // in S.
  const double cu = std::cos(alpha.x()), su = std::sin(alpha.x());
  const double cv = std::cos(alpha.y()), sv = std::sin(alpha.y());
  auto in_S = [](double x1, double y1, double z1) { return Vec3(z1, x1, y1); };
  ChartDerivatives q;
  q.c = in_S(cv * cu, cv * su, sv);
  q.c_u = in_S(-cv * su, cv * cu, 0.0);
  q.c_v = in_S(-sv * cu, -sv * su, cv);
  q.c_uu = in_S(-cv * cu, -cv * su, 0.0);
  q.c_uv = in_S(sv * su, -sv * cu, 0.0);
  q.c_vv = in_S(-cv * cu, -cv * su, -sv);
  return map_.Compose(q);
}

ChartDomain SpheroidConformalChart::Domain() const {
  ChartDomain domain;
  domain.lower = Vec2(-kPi, -(0.5 * kPi - kPoleMargin));
  domain.upper = Vec2(kPi, 0.5 * kPi - kPoleMargin);
  domain.u_periodic = true;
  return domain;
}

Vec2 SpheroidConformalChart::Project(const Vec3& p_S, const Vec2& alpha_guess) const {
  const ChartDomain domain = Domain();
  Vec2 alpha(std::isfinite(alpha_guess.x()) ? alpha_guess.x() : 0.0,
             std::isfinite(alpha_guess.y()) ? alpha_guess.y() : 0.0);
  if (p_S.allFinite()) {
    const double rho = std::hypot(p_S.x(), p_S.y());
    const double v = SpheroidNearestLatitude(map_.a(), map_.c(), rho, p_S.z());
    double sin_chi = 0.0, cos_chi = 0.0;
    map_.SphereLatitudeOf(v, &sin_chi, &cos_chi);
    const double lambda = rho > 0.0 ? std::atan2(p_S.y(), p_S.x()) : 0.0;
    // q in S, then in S_1: (x1, y1, z1) = (q_y, q_z, q_x).
    const Vec3 q(cos_chi * std::cos(lambda), cos_chi * std::sin(lambda), sin_chi);
    const double x1 = q.y(), y1 = q.z(), z1 = q.x();
    const double r1 = std::hypot(x1, y1);
    if (r1 > 0.0) alpha.x() = std::atan2(y1, x1);
    alpha.y() = std::atan2(z1, r1);
  }
  alpha = domain.Wrap(alpha);
  alpha.y() = std::clamp(alpha.y(), domain.lower.y(), domain.upper.y());
  return alpha;
}

double SpheroidConformalChart::Regularity(const Vec2& alpha) const {
  return std::clamp(std::cos(alpha.y()), 0.0, 1.0);
}

}  // namespace biomorph
