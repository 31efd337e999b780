// The generic parts of a surface: the geometric parameters from the chart derivatives
// (eqs. 1.39-1.41) and the nearest-point search.
#include "plugin/surfaces/surface.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

namespace biomorph {

namespace {

bool AllFinite(const ChartDerivatives& d) {
  return AllCoefficientsFinite(d.c, d.c_u, d.c_v, d.c_uu, d.c_uv, d.c_vv);
}

[[noreturn]] void ThrowSingular(const Surface& surface, const Vec2& alpha, const char* what) {
  std::ostringstream message;
  message.precision(17);
  message << surface.Kind() << ": chart singular at alpha = (" << alpha.x() << ", " << alpha.y()
          << "): " << what;
  throw SurfaceError(message.str());
}

// Unit Gauss frame vectors and the normal; throws where the chart is not regular.
void GaussVectors(const Surface& surface, const Vec2& alpha, const ChartDerivatives& d,
                  double* norm_u, double* norm_v, Vec3* n) {
  if (!AllFinite(d)) ThrowSingular(surface, alpha, "non-finite chart derivatives");
  *norm_u = d.c_u.norm();
  *norm_v = d.c_v.norm();
  const Vec3 cross = d.c_u.cross(d.c_v);
  const double norm_cross = cross.norm();
  // A regular chart has |c_u x c_v| = |c_u| |c_v| (orthogonal); at the poles of the sphere and
  // the ellipsoid |c_u| vanishes (to round-off: cos(pi/2) = 6e-17), so compare |c_u| and |c_v|
  // with each other as well as the cross product with both.
  const double shorter = std::min(*norm_u, *norm_v), longer = std::max(*norm_u, *norm_v);
  if (!(norm_cross > 1e-300) || !(norm_cross > 1e-12 * (*norm_u) * (*norm_v)) ||
      !(shorter > 1e-12 * longer)) {
    ThrowSingular(surface, alpha, "c_u x c_v vanishes (a pole of the chart)");
  }
  *n = cross / norm_cross;
}

}  // namespace

void ThrowSingularChart(const Surface& surface, const Vec2& alpha, double norm_u, double norm_v) {
  if (!alpha.allFinite() || !std::isfinite(norm_u) || !std::isfinite(norm_v)) {
    ThrowSingular(surface, alpha, "non-finite chart derivatives");
  }
  ThrowSingular(surface, alpha, "c_u x c_v vanishes (a pole of the chart)");
}

bool ChartDomain::Contains(const Vec2& alpha) const {
  if (!alpha.allFinite()) return false;
  const bool u_ok = u_periodic || (alpha.x() >= lower.x() && alpha.x() <= upper.x());
  return u_ok && alpha.y() >= lower.y() && alpha.y() <= upper.y();
}

Vec2 ChartDomain::Wrap(const Vec2& alpha) const {
  Vec2 wrapped = alpha;
  // Values already in [lower, upper) are returned unchanged (no round-off from the shift).
  if (u_periodic && std::isfinite(alpha.x()) &&
      !(alpha.x() >= lower.x() && alpha.x() < upper.x())) {
    const double period = upper.x() - lower.x();
    double u = std::fmod(alpha.x() - lower.x(), period);
    if (u < 0.0) u += period;
    if (u >= period) u -= period;  // fmod round-off
    wrapped.x() = lower.x() + u;
  }
  return wrapped;
}

SurfaceGeometry Surface::ChartGeometry(const Vec2& alpha) const {
  const ChartDerivatives d = Chart(alpha);
  double norm_u = 0.0, norm_v = 0.0;
  Vec3 n;
  GaussVectors(*this, alpha, d, &norm_u, &norm_v, &n);
  const Vec3 x = d.c_u / norm_u;
  const Vec3 y = d.c_v / norm_v;

  SurfaceGeometry g;
  g.point = d.c;
  g.gauss_frame.col(0) = x;  // eq. 1.40
  g.gauss_frame.col(1) = y;
  g.gauss_frame.col(2) = n;
  g.metric << norm_u, 0.0, 0.0, norm_v;  // eq. 1.39
  // Eq. 1.41, K = [x y]^T [n_u/|c_u|, n_v/|c_v|], evaluated through the Weingarten relations:
  // differentiating c_u.n = 0 and c_v.n = 0 gives c_u.n_u = -c_uu.n, c_u.n_v = c_v.n_u = -c_uv.n,
  // c_v.n_v = -c_vv.n. Symmetric by construction; a sphere with outward n has K = I/R.
  const double k_uu = -d.c_uu.dot(n) / (norm_u * norm_u);
  const double k_uv = -d.c_uv.dot(n) / (norm_u * norm_v);
  const double k_vv = -d.c_vv.dot(n) / (norm_v * norm_v);
  g.curvature << k_uu, k_uv, k_uv, k_vv;
  // Eq. 1.39, T = [c_v^T c_uu / (|c_u|^2 |c_v|), c_v^T c_uv / (|c_u| |c_v|^2)]
  //             = y^T [x_u / |c_u|, x_v / |c_v|]   (checked by tests/surfaces).
  g.torsion << y.dot(d.c_uu) / (norm_u * norm_u), y.dot(d.c_uv) / (norm_u * norm_v);
  return g;
}

Vec3 Surface::Normal(const Vec2& alpha) const {
  const ChartDerivatives d = Chart(alpha);
  double norm_u = 0.0, norm_v = 0.0;
  Vec3 n;
  GaussVectors(*this, alpha, d, &norm_u, &norm_v, &n);
  return n;
}

// Projected Newton on f(alpha) = |c(alpha) - p|^2 / 2 over the chart's box, with an active set
// for the bounds, a Gauss-Newton fallback where the Hessian is not positive definite, and a
// backtracking line search. Finds the local minimum of the basin alpha_guess is in.
Vec2 Surface::Project(const Vec3& p_S, const Vec2& alpha_guess) const {
  const ChartDomain domain = Domain();
  auto clamp = [&domain](Vec2 a) {
    a = domain.Wrap(a);
    if (!domain.u_periodic) a.x() = std::clamp(a.x(), domain.lower.x(), domain.upper.x());
    a.y() = std::clamp(a.y(), domain.lower.y(), domain.upper.y());
    return a;
  };
  // A non-finite guess restarts from the middle of the domain (finite halves of it).
  Vec2 start = alpha_guess;
  for (int i = 0; i < 2; ++i) {
    if (!std::isfinite(start[i])) {
      const double lo = domain.lower[i], hi = domain.upper[i];
      start[i] = (std::isfinite(lo) && std::isfinite(hi)) ? 0.5 * (lo + hi) : 0.0;
    }
  }
  Vec2 alpha = clamp(start);
  auto cost = [&](const Vec2& a) { return 0.5 * (Chart(a).c - p_S).squaredNorm(); };

  constexpr int kMaxIterations = 100;
  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    const ChartDerivatives d = Chart(alpha);
    const Vec3 r = d.c - p_S;
    const double f0 = 0.5 * r.squaredNorm();
    const Vec2 gradient(d.c_u.dot(r), d.c_v.dot(r));
    Mat2 gauss_newton;
    gauss_newton << d.c_u.dot(d.c_u), d.c_u.dot(d.c_v), d.c_u.dot(d.c_v), d.c_v.dot(d.c_v);
    Mat2 hessian = gauss_newton;
    hessian(0, 0) += d.c_uu.dot(r);
    hessian(0, 1) += d.c_uv.dot(r);
    hessian(1, 0) += d.c_uv.dot(r);
    hessian(1, 1) += d.c_vv.dot(r);

    // Bound-active coordinates: at a bound with the descent direction pointing outside.
    bool free[2];
    for (int i = 0; i < 2; ++i) {
      const bool periodic = (i == 0) && domain.u_periodic;
      const bool at_lower = !periodic && alpha[i] <= domain.lower[i] && gradient[i] > 0.0;
      const bool at_upper = !periodic && alpha[i] >= domain.upper[i] && gradient[i] < 0.0;
      free[i] = !(at_lower || at_upper);
    }
    Vec2 step = Vec2::Zero();
    auto solve = [&](const Mat2& h) -> bool {
      if (free[0] && free[1]) {
        const double det = h.determinant();
        if (!(h(0, 0) > 0.0) || !(det > 1e-14 * h(0, 0) * h(1, 1))) return false;
        step = -h.inverse() * gradient;
      } else if (free[0] || free[1]) {
        const int i = free[0] ? 0 : 1;
        if (!(h(i, i) > 0.0)) return false;
        step[i] = -gradient[i] / h(i, i);
      }
      return true;
    };
    if (!solve(hessian) && !solve(gauss_newton)) {
      // Degenerate metric (should not happen inside a regular domain): steepest descent.
      for (int i = 0; i < 2; ++i) step[i] = free[i] ? -gradient[i] : 0.0;
    }
    if (!step.allFinite() || step.norm() == 0.0) break;

    // Backtracking (Armijo) on the clamped trial point.
    double t = 1.0;
    Vec2 trial = clamp(alpha + step);
    double f_trial = cost(trial);
    const double slope = gradient.dot(step);  // < 0 for a descent step
    while (!(f_trial <= f0 + 1e-4 * t * slope) && t > 1e-12) {
      t *= 0.5;
      trial = clamp(alpha + t * step);
      f_trial = cost(trial);
    }
    if (!(f_trial <= f0)) break;  // no decrease possible: converged to round-off
    Vec2 displacement = trial - alpha;
    if (domain.u_periodic) {
      const double period = domain.upper.x() - domain.lower.x();
      displacement.x() = std::remainder(displacement.x(), period);
    }
    const double moved = displacement.cwiseAbs().maxCoeff();
    alpha = trial;
    if (moved < 1e-14 * (1.0 + alpha.cwiseAbs().maxCoeff())) break;
  }
  return alpha;
}

PlacedChart::PlacedChart(std::shared_ptr<const Surface> inner, const RigidTransform& X_S_Si)
    : inner_(std::move(inner)), X_S_Si_(X_S_Si) {}

ChartDerivatives PlacedChart::Chart(const Vec2& alpha) const {
  const ChartDerivatives d = inner_->Chart(alpha);
  const Mat3& R = X_S_Si_.linear();
  ChartDerivatives out;
  out.c = X_S_Si_ * d.c;
  out.c_u = R * d.c_u;
  out.c_v = R * d.c_v;
  out.c_uu = R * d.c_uu;
  out.c_uv = R * d.c_uv;
  out.c_vv = R * d.c_vv;
  return out;
}

SurfaceGeometry PlacedChart::Geometry(const Vec2& alpha) const {
  // A rigid placement keeps M, K and T (they are the chart's own, whatever its frame).
  SurfaceGeometry g = inner_->Geometry(alpha);
  g.point = X_S_Si_ * g.point;
  g.gauss_frame = X_S_Si_.linear() * g.gauss_frame;
  return g;
}

Vec2 PlacedChart::Project(const Vec3& p_S, const Vec2& alpha_guess) const {
  return inner_->Project(X_S_Si_.inverse() * p_S, alpha_guess);
}

}  // namespace biomorph
