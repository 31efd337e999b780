// Test helpers for the barrier optimizer: random feasible instances built around a chosen point,
// an independent (templated, dual-number-differentiable) implementation of the cost and the exact
// constraints, and an independent slow minimiser (nonlinear conjugate gradients with an exact line
// search on the directional derivative).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "controller/optimizer/barrier_optimizer.h"
#include "controller/optimizer/barrier_problem.h"

namespace biomorph {
namespace testing {

constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------------
// Forward-mode dual numbers: v + d epsilon, epsilon^2 = 0.
struct Dual {
  double v = 0.0;
  double d = 0.0;
  Dual() = default;
  Dual(double value) : v(value) {}  // NOLINT: implicit from double on purpose
  Dual(double value, double derivative) : v(value), d(derivative) {}
};
inline Dual operator+(Dual a, Dual b) { return {a.v + b.v, a.d + b.d}; }
inline Dual operator-(Dual a, Dual b) { return {a.v - b.v, a.d - b.d}; }
inline Dual operator-(Dual a) { return {-a.v, -a.d}; }
inline Dual operator*(Dual a, Dual b) { return {a.v * b.v, a.d * b.v + a.v * b.d}; }
inline Dual operator/(Dual a, Dual b) { return {a.v / b.v, (a.d * b.v - a.v * b.d) / (b.v * b.v)}; }
inline Dual sqrt(Dual a) {
  const double r = std::sqrt(a.v);
  return {r, a.d / (2.0 * r)};
}
inline double Value(double x) { return x; }
inline double Value(const Dual& x) { return x.v; }
using std::sqrt;

// The barrier with its quadratic extension, constants obtained here by matching value, slope and
// curvature of 1/(2 s^2) at s = -kappa (not copied from the implementation).
template <class T>
T ReferenceBarrier(T s, double kappa) {
  const double k = kappa;
  if (Value(s) < -k) return 1.0 / (2.0 * s * s);
  const double v = 1.0 / (2.0 * k * k);      // 1/(2 s^2) at -k
  const double v1 = 1.0 / (k * k * k);       // -s^-3 at -k
  const double v2 = 3.0 / (k * k * k * k);   // 3 s^-4 at -k
  const double a = v2 / 2.0;                 // V'' = 2a
  const double b = v1 + 2.0 * a * k;         // V'(-k) = -2ak + b
  const double c = v - a * k * k + b * k;    // V(-k) = a k^2 - b k + c
  return (a * s + b) * s + c;
}

// The total cost (eq. 3.30) with the documented smoothing, written with plain loops.
template <class T>
T ReferenceCost(const BarrierProblem& problem, const std::vector<T>& y) {
  const int e = problem.num_internal();
  const double kappa = problem.kappa();
  const double eps = problem.smoothing();
  T cost = 0.0;
  for (int j = 0; j < problem.num_contacts(); ++j) {
    const ContactLimits& L = problem.contact_limits(j);
    T p[3];
    for (int r = 0; r < 3; ++r) {
      p[r] = problem.p0()(3 * j + r);
      for (int i = 0; i < e; ++i) p[r] = p[r] + problem.Ep()(3 * j + r, i) * y[i];
    }
    T m = problem.m0()(j);
    for (int i = 0; i < e; ++i) m = m + problem.Em()(j, i) * y[i];
    const T norm_p = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + eps * eps);
    if (L.weight_max > 0 && std::isfinite(L.f_max)) cost = cost + L.weight_max * ReferenceBarrier(norm_p - L.f_max, kappa);
    if (L.weight_min > 0 && std::isfinite(L.f_min)) cost = cost + L.weight_min * ReferenceBarrier(L.f_min - p[2], kappa);
    if (L.weight_friction > 0) {
      const double alpha = 1.0 / std::sqrt(1.0 + L.mu * L.mu);
      T s = alpha * norm_p - p[2];
      if (L.beta > 0) s = s + sqrt(L.beta * L.beta * m * m + eps * eps);
      cost = cost + L.weight_friction * ReferenceBarrier(s, kappa);
    }
  }
  for (int h = 0; h < problem.num_tendons(); ++h) {
    const TendonLimits& L = problem.tendon_limits(h);
    T t = problem.t0()(h);
    for (int i = 0; i < e; ++i) t = t + problem.Et()(h, i) * y[i];
    if (L.weight_max > 0 && std::isfinite(L.t_max)) cost = cost + L.weight_max * ReferenceBarrier(t - L.t_max, kappa);
    if (L.weight_min > 0 && std::isfinite(L.t_min)) cost = cost + L.weight_min * ReferenceBarrier(L.t_min - t, kappa);
  }
  return cost;
}

inline double ReferenceCost(const BarrierProblem& problem, const Eigen::VectorXd& y) {
  return ReferenceCost<double>(problem, std::vector<double>(y.data(), y.data() + y.size()));
}

// Directional derivative of the reference cost at y along d (one dual-number pass).
inline double ReferenceDirectional(const BarrierProblem& problem, const Eigen::VectorXd& y, const Eigen::VectorXd& d) {
  std::vector<Dual> yd(y.size());
  for (int i = 0; i < y.size(); ++i) yd[i] = Dual(y(i), d(i));
  return ReferenceCost<Dual>(problem, yd).d;
}

inline Eigen::VectorXd ReferenceGradient(const BarrierProblem& problem, const Eigen::VectorXd& y) {
  Eigen::VectorXd g(y.size());
  for (int i = 0; i < y.size(); ++i) g(i) = ReferenceDirectional(problem, y, Eigen::VectorXd::Unit(y.size(), i));
  return g;
}

// One exact constraint value (no smoothing).
struct ReferenceConstraint {
  BarrierConstraintKind kind;
  int index;
  double s;
};

inline std::vector<ReferenceConstraint> ReferenceConstraints(const BarrierProblem& problem, const Eigen::VectorXd& y) {
  std::vector<ReferenceConstraint> out;
  const Eigen::VectorXd p = problem.p0() + problem.Ep() * y;
  const Eigen::VectorXd m = problem.m0() + problem.Em() * y;
  const Eigen::VectorXd t = problem.t0() + problem.Et() * y;
  for (int j = 0; j < problem.num_contacts(); ++j) {
    const ContactLimits& L = problem.contact_limits(j);
    const double norm_p = p.segment<3>(3 * j).norm();
    const double p_n = p(3 * j + 2);
    if (L.weight_max > 0 && std::isfinite(L.f_max))
      out.push_back({BarrierConstraintKind::kContactMaxForce, j, norm_p - L.f_max});
    if (L.weight_min > 0 && std::isfinite(L.f_min))
      out.push_back({BarrierConstraintKind::kContactMinNormal, j, L.f_min - p_n});
    if (L.weight_friction > 0) {
      const double alpha = 1.0 / std::sqrt(1.0 + L.mu * L.mu);
      out.push_back({BarrierConstraintKind::kContactFriction, j, alpha * norm_p + L.beta * std::abs(m(j)) - p_n});
    }
  }
  for (int h = 0; h < problem.num_tendons(); ++h) {
    const TendonLimits& L = problem.tendon_limits(h);
    if (L.weight_max > 0 && std::isfinite(L.t_max)) out.push_back({BarrierConstraintKind::kTendonMax, h, t(h) - L.t_max});
    if (L.weight_min > 0 && std::isfinite(L.t_min)) out.push_back({BarrierConstraintKind::kTendonMin, h, L.t_min - t(h)});
  }
  return out;
}

inline double ReferenceMargin(const BarrierProblem& problem, const Eigen::VectorXd& y) {
  double margin = std::numeric_limits<double>::infinity();
  for (const ReferenceConstraint& c : ReferenceConstraints(problem, y)) margin = std::min(margin, -c.s);
  return margin;
}

// ---------------------------------------------------------------------------------------------
// A random problem built around a chosen point y_feasible at which every constraint holds with a
// margin of at least a few tenths of a newton (forces of a few newtons).
struct Instance {
  BarrierProblem problem;
  Eigen::VectorXd y_feasible;
};

inline Instance MakeFeasibleInstance(int nc, int nr, int e, unsigned seed, double kappa = 0.1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto uniform = [&rng](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  Instance inst;
  BarrierProblem& P = inst.problem;
  P.Resize(nc, nr, e);
  P.set_kappa(kappa);
  Eigen::VectorXd y0(e);
  for (int i = 0; i < e; ++i) y0(i) = 3.0 * normal(rng);
  Eigen::VectorXd p0(3 * nc), m0(nc), t0(nr);
  Eigen::MatrixXd Ep(3 * nc, e), Em(nc, e), Et(nr, e);
  for (int j = 0; j < nc; ++j) {
    for (int r = 0; r < 3; ++r)
      for (int i = 0; i < e; ++i) Ep(3 * j + r, i) = normal(rng);
    for (int i = 0; i < e; ++i) Em(j, i) = 0.02 * normal(rng);  // moment arms of ~2 cm
    ContactLimits L;
    L.mu = uniform(0.8, 1.5);
    L.beta = uniform(2.0, 10.0);
    const double p_n = uniform(4.0, 10.0);
    const double angle = uniform(0.0, 2.0 * kPi);
    const double p_t = uniform(0.0, 0.3) * L.mu * p_n;
    const Eigen::Vector3d p_target(p_t * std::cos(angle), p_t * std::sin(angle), p_n);
    const double m_target = uniform(-1.0, 1.0) * 0.05 * p_n / L.beta;
    L.f_max = p_target.norm() * uniform(1.5, 2.5);
    L.f_min = p_n * uniform(0.2, 0.5);
    L.weight_max = uniform(0.5, 2.0);
    L.weight_min = uniform(0.5, 2.0);
    L.weight_friction = uniform(0.5, 2.0);
    P.SetContactLimits(j, L);
    p0.segment<3>(3 * j) = p_target - Ep.middleRows<3>(3 * j) * y0;
    m0(j) = m_target - Em.row(j).dot(y0);
  }
  for (int h = 0; h < nr; ++h) {
    for (int i = 0; i < e; ++i) Et(h, i) = normal(rng);
    const double t_target = uniform(5.0, 15.0);
    TendonLimits L;
    L.t_min = t_target - uniform(2.0, 5.0);
    L.t_max = t_target + uniform(2.0, 5.0);
    L.weight_max = uniform(0.5, 2.0);
    L.weight_min = uniform(0.5, 2.0);
    P.SetTendonLimits(h, L);
    t0(h) = t_target - Et.row(h).dot(y0);
  }
  P.SetContactForces(p0, Ep);
  P.SetContactMoments(m0, Em);
  P.SetTendonTensions(t0, Et);
  inst.y_feasible = y0;
  return inst;
}

// A banded random problem: MakeFeasibleInstance's, with contact j's rows of Ep, Em and tendon h's
// row of Et zeroed outside a column range of about `width` columns (the offsets refitted so that
// y_feasible keeps the same forces), the ranges set in the problem. Contact 0 keeps the full range
// and, with three contacts or more, the last has an empty one (constant forces); the others start
// at random; the tendons' ranges sweep [0, e) evenly so that every column is covered.
inline Instance MakeBandedInstance(int nc, int nr, int e, int width, unsigned seed, double kappa = 0.1) {
  Instance inst = MakeFeasibleInstance(nc, nr, e, seed, kappa);
  BarrierProblem& P = inst.problem;
  const Eigen::VectorXd& y0 = inst.y_feasible;
  std::mt19937 rng(1000 + seed);
  width = std::min(width, e);
  Eigen::VectorXd p0 = P.p0(), m0 = P.m0(), t0 = P.t0();
  Eigen::MatrixXd Ep = P.Ep(), Em = P.Em(), Et = P.Et();
  auto keep_only = [e](auto&& row, int begin, int end) {
    row.head(begin).setZero();
    row.tail(e - end).setZero();
  };
  for (int j = 0; j < nc; ++j) {
    int begin = std::uniform_int_distribution<int>(0, e - width)(rng);
    int end = begin + width;
    if (j == 0) begin = 0, end = e;
    if (j == nc - 1 && nc >= 3) end = begin;
    const Eigen::Vector3d p_target = p0.segment<3>(3 * j) + Ep.middleRows<3>(3 * j) * y0;
    const double m_target = m0(j) + Em.row(j).dot(y0);
    for (int k = 0; k < 3; ++k) keep_only(Ep.row(3 * j + k), begin, end);
    keep_only(Em.row(j), begin, end);
    p0.segment<3>(3 * j) = p_target - Ep.middleRows<3>(3 * j) * y0;
    m0(j) = m_target - Em.row(j).dot(y0);
    P.SetContactColumns(j, begin, end);
  }
  for (int h = 0; h < nr; ++h) {
    const int begin = nr > 1 ? h * (e - width) / (nr - 1) : 0;
    const double t_target = t0(h) + Et.row(h).dot(y0);
    keep_only(Et.row(h), begin, begin + width);
    t0(h) = t_target - Et.row(h).dot(y0);
    P.SetTendonColumns(h, begin, begin + width);
  }
  P.SetContactForces(p0, Ep);
  P.SetContactMoments(m0, Em);
  P.SetTendonTensions(t0, Et);
  return inst;
}

// The problem with every column range full (the same data).
inline BarrierProblem WithFullColumns(BarrierProblem problem) {
  const int e = problem.num_internal();
  for (int j = 0; j < problem.num_contacts(); ++j) problem.SetContactColumns(j, 0, e);
  for (int h = 0; h < problem.num_tendons(); ++h) problem.SetTendonColumns(h, 0, e);
  return problem;
}

// The margin above which the barrier minimiser is guaranteed strictly feasible (see
// barrier_problem.h): kappa sqrt(W / (6 w_min)).
inline double StrictFeasibilityBound(const BarrierProblem& problem) {
  double total = 0.0;
  double smallest = std::numeric_limits<double>::infinity();
  auto add = [&](double w, bool active) {
    if (!active || !(w > 0)) return;
    total += w;
    smallest = std::min(smallest, w);
  };
  for (int j = 0; j < problem.num_contacts(); ++j) {
    const ContactLimits& L = problem.contact_limits(j);
    add(L.weight_max, std::isfinite(L.f_max));
    add(L.weight_min, std::isfinite(L.f_min));
    add(L.weight_friction, true);
  }
  for (int h = 0; h < problem.num_tendons(); ++h) {
    const TendonLimits& L = problem.tendon_limits(h);
    add(L.weight_max, std::isfinite(L.t_max));
    add(L.weight_min, std::isfinite(L.t_min));
  }
  return problem.kappa() * std::sqrt(total / (6.0 * smallest));
}

// ---------------------------------------------------------------------------------------------
// Independent slow minimiser: Polak-Ribiere+ conjugate gradients on the reference cost, gradient by
// dual numbers, exact line search (bisection on the directional derivative, which is monotone
// because the cost is convex), restart every e steps.
inline Eigen::VectorXd ReferenceMinimise(const BarrierProblem& problem, Eigen::VectorXd y, int max_iterations = 20000) {
  const int e = static_cast<int>(y.size());
  Eigen::VectorXd g = ReferenceGradient(problem, y);
  const double g0 = g.norm();
  Eigen::VectorXd d = -g;
  // Stop on a relative gradient of 1e-13, or when the gradient has not halved in 100 iterations
  // (round-off floor).
  double best = g0;
  int best_iteration = 0;
  for (int it = 0; it < max_iterations && g.norm() > 1e-13 * g0 && it - best_iteration < 100; ++it) {
    if (ReferenceDirectional(problem, y, d) >= 0.0) d = -g;
    double lo = 0.0;
    double hi = 1e-3 / std::max(1e-300, d.norm());
    for (int k = 0; k < 200 && ReferenceDirectional(problem, y + hi * d, d) < 0.0; ++k) {
      lo = hi;
      hi *= 2.0;
    }
    for (int k = 0; k < 200 && hi - lo > 1e-17 * hi; ++k) {
      const double mid = 0.5 * (lo + hi);
      if (ReferenceDirectional(problem, y + mid * d, d) < 0.0) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    const Eigen::VectorXd y_next = y + 0.5 * (lo + hi) * d;
    if ((y_next - y).norm() == 0.0) break;
    y = y_next;
    const Eigen::VectorXd g_next = ReferenceGradient(problem, y);
    double beta = std::max(0.0, g_next.dot(g_next - g) / g.squaredNorm());
    if ((it + 1) % e == 0) beta = 0.0;
    d = -g_next + beta * d;
    g = g_next;
    if (g.norm() < 0.5 * best) {
      best = g.norm();
      best_iteration = it;
    }
  }
  return y;
}

// Problem sizes the phase's tests run over (contacts, tendons, internal-force coefficients).
struct ProblemShape {
  const char* name;
  int nc, nr, e;
};
inline constexpr ProblemShape kPhaseShapes[] = {
    {"three contacts, four tendons, five coefficients", 3, 4, 5},
    {"six contacts, eight tendons, six coefficients", 6, 8, 6},
    {"two contacts, no tendon, four coefficients", 2, 0, 4},
    {"no contact, five tendons, three coefficients", 0, 5, 3},
    {"the hand's size: twelve contacts, 24 tendons, 18 coefficients", 12, 24, 18},
};

}  // namespace testing
}  // namespace biomorph
