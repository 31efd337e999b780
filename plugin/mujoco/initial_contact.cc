#include "plugin/mujoco/initial_contact.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

namespace biomorph {
namespace {

// The grid point of the chart nearest to p_S (a coarse start for Surface::Project).
Vec2 GridNearest(const Surface& surface, const Vec3& p_S) {
  const ChartDomain domain = surface.Domain();
  constexpr int kSamples = 24;
  Vec2 lower, upper;
  for (int i = 0; i < 2; ++i) {
    lower(i) = std::isfinite(domain.lower(i)) ? domain.lower(i) : -1.0;
    upper(i) = std::isfinite(domain.upper(i)) ? domain.upper(i) : 1.0;
  }
  Vec2 best = 0.5 * (lower + upper);
  double best_distance = std::numeric_limits<double>::infinity();
  for (int i = 0; i < kSamples; ++i) {
    for (int j = 0; j < kSamples; ++j) {
      const Vec2 alpha(lower(0) + (i + 0.5) / kSamples * (upper(0) - lower(0)),
                       lower(1) + (j + 0.5) / kSamples * (upper(1) - lower(1)));
      const double distance = (surface.Point(alpha) - p_S).squaredNorm();
      if (distance < best_distance) {
        best_distance = distance;
        best = alpha;
      }
    }
  }
  return best;
}

// The contact conditions for two surfaces at z = (alpha_f, alpha_o): p_o - p_f along n_f and
// n_o parallel to n_f, i.e. (p_o - p_f).x_f, (p_o - p_f).y_f, n_o.x_f, n_o.y_f all zero. They
// hold at a touching point, and at the extremal-distance points of separated or slightly
// interpenetrating surfaces.
Eigen::Vector4d ContactResidual(const Surface& f, const RigidTransform& X_W_Sf, const Surface& o,
                                const RigidTransform& X_W_So, const Eigen::Vector4d& z) {
  const SurfaceGeometry gf = f.Geometry(z.head<2>());
  const SurfaceGeometry go = o.Geometry(z.tail<2>());
  const Vec3 d = X_W_So * go.point - X_W_Sf * gf.point;
  const Mat3 R_f = X_W_Sf.linear() * gf.gauss_frame;
  const Vec3 n_o = X_W_So.linear() * go.gauss_frame.col(2);
  return Eigen::Vector4d(d.dot(R_f.col(0)), d.dot(R_f.col(1)), n_o.dot(R_f.col(0)),
                         n_o.dot(R_f.col(1)));
}

// Newton on ContactResidual (finite-difference Jacobian, minimum-norm steps so that the free
// direction of a 1-DoF contact, e.g. along two parallel cylinders, keeps its starting value).
void PolishContact(const Surface& f, const RigidTransform& X_W_Sf, const Surface& o,
                   const RigidTransform& X_W_So, Vec2* alpha_f, Vec2* alpha_o) {
  const ChartDomain domain_f = f.Domain(), domain_o = o.Domain();
  auto clamp = [&](Eigen::Vector4d z) {
    Vec2 a = domain_f.Wrap(z.head<2>()), b = domain_o.Wrap(z.tail<2>());
    for (int i = 0; i < 2; ++i) {
      if (!(i == 0 && domain_f.u_periodic)) a(i) = std::clamp(a(i), domain_f.lower(i), domain_f.upper(i));
      if (!(i == 0 && domain_o.u_periodic)) b(i) = std::clamp(b(i), domain_o.lower(i), domain_o.upper(i));
    }
    z << a, b;
    return z;
  };
  Eigen::Vector4d z;
  z << *alpha_f, *alpha_o;
  Eigen::Vector4d r = ContactResidual(f, X_W_Sf, o, X_W_So, z);
  for (int iteration = 0; iteration < 50 && r.norm() > 1e-15; ++iteration) {
    Eigen::Matrix4d J;
    for (int k = 0; k < 4; ++k) {
      const double h = 1e-7 * (1.0 + std::abs(z(k)));
      Eigen::Vector4d plus = z, minus = z;
      plus(k) += h;
      minus(k) -= h;
      J.col(k) = (ContactResidual(f, X_W_Sf, o, X_W_So, plus) -
                  ContactResidual(f, X_W_Sf, o, X_W_So, minus)) /
                 (2.0 * h);
    }
    Eigen::CompleteOrthogonalDecomposition<Eigen::Matrix4d> solver(J);
    solver.setThreshold(1e-9);
    const Eigen::Vector4d step = solver.solve(-r);
    if (!step.allFinite()) break;
    // Damped: accept the full step when it reduces the residual, else halve it.
    double t = 1.0;
    Eigen::Vector4d trial = clamp(z + step);
    Eigen::Vector4d r_trial = ContactResidual(f, X_W_Sf, o, X_W_So, trial);
    while (!(r_trial.norm() < r.norm()) && t > 1e-6) {
      t *= 0.5;
      trial = clamp(z + t * step);
      r_trial = ContactResidual(f, X_W_Sf, o, X_W_So, trial);
    }
    if (!(r_trial.norm() < r.norm())) break;
    z = trial;
    r = r_trial;
    if (t * step.norm() < 1e-15) break;
  }
  *alpha_f = z.head<2>();
  *alpha_o = z.tail<2>();
}

}  // namespace

Vec2 NearestPoint(const Surface& surface, const Vec3& p_S) {
  return surface.Project(p_S, GridNearest(surface, p_S));
}

Mat3 SphereFrameFacing(const Vec3& n_G) {
  const Vec3 x = n_G.normalized();
  int k = 0;
  x.cwiseAbs().minCoeff(&k);
  const Vec3 z = (Vec3::Unit(k) - Vec3::Unit(k).dot(x) * x).normalized();
  Mat3 R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  return R;
}

double PsiFromFrames(const Mat3& R_W_Cf, const Mat3& R_W_Co) {
  // R_psi = [[c, -s], [-s, -c]] in the tangent block of R_Cf^T R_Co.
  const Mat3 R = R_W_Cf.transpose() * R_W_Co;
  return std::atan2(-(R(1, 0) + R(0, 1)), R(0, 0) - R(1, 1));
}

ContactSearchResult FindContactCoordinates(const Surface& surface_f, const RigidTransform& X_W_Sf,
                                           const Surface& surface_o, const RigidTransform& X_W_So,
                                           const ContactSearchInput& input) {
  const RigidTransform X_Sf_W = X_W_Sf.inverse();
  const RigidTransform X_So_W = X_W_So.inverse();
  Vec2 alpha_f, alpha_o;
  if (input.has_alpha[0]) {
    alpha_f = input.alpha[0];
  } else if (input.use_guess) {
    alpha_f = input.guess[0];
  } else {
    alpha_f = GridNearest(surface_f, X_Sf_W * X_W_So.translation());
    alpha_f = surface_f.Project(X_Sf_W * X_W_So.translation(), alpha_f);
  }
  if (input.has_alpha[1]) {
    alpha_o = input.alpha[1];
  } else if (input.use_guess) {
    alpha_o = input.guess[1];
  } else {
    const Vec3 p_f = X_W_Sf * surface_f.Point(alpha_f);
    alpha_o = GridNearest(surface_o, X_So_W * p_f);
  }

  // Alternating projection: each point becomes the nearest point of its surface to the other.
  // For two surfaces that touch at one point it converges only sublinearly, so it is stopped
  // early and the result polished by Newton on the contact conditions (PolishContact).
  if (!(input.has_alpha[0] && input.has_alpha[1])) {
    for (int iteration = 0; iteration < 100; ++iteration) {
      const Vec2 previous_f = alpha_f, previous_o = alpha_o;
      if (!input.has_alpha[1]) {
        alpha_o = surface_o.Project(X_So_W * (X_W_Sf * surface_f.Point(alpha_f)), alpha_o);
      }
      if (!input.has_alpha[0]) {
        alpha_f = surface_f.Project(X_Sf_W * (X_W_So * surface_o.Point(alpha_o)), alpha_f);
      }
      if (input.has_alpha[0] || input.has_alpha[1]) break;  // one projection is exact
      const double change = (alpha_f - previous_f).lpNorm<Eigen::Infinity>() +
                            (alpha_o - previous_o).lpNorm<Eigen::Infinity>();
      if (change < 1e-14) break;
    }
    if (!input.has_alpha[0] && !input.has_alpha[1]) {
      PolishContact(surface_f, X_W_Sf, surface_o, X_W_So, &alpha_f, &alpha_o);
    }
  }
  alpha_f = surface_f.Domain().Wrap(alpha_f);
  alpha_o = surface_o.Domain().Wrap(alpha_o);

  ContactSearchResult result;
  result.eta.alpha_f = alpha_f;
  result.eta.alpha_o = alpha_o;
  const SurfaceGeometry gf = surface_f.Geometry(alpha_f);
  const SurfaceGeometry go = surface_o.Geometry(alpha_o);
  const Vec3 p_f = X_W_Sf * gf.point, p_o = X_W_So * go.point;
  const Mat3 R_W_Cf = X_W_Sf.linear() * gf.gauss_frame;
  const Mat3 R_W_Co = X_W_So.linear() * go.gauss_frame;
  result.gap = (p_f - p_o).norm();
  result.normal_dot = R_W_Cf.col(2).dot(R_W_Co.col(2));
  const double psi_of_frames = PsiFromFrames(R_W_Cf, R_W_Co);
  result.eta.psi = input.has_psi ? input.psi : psi_of_frames;
  result.psi_error = std::remainder(result.eta.psi - psi_of_frames, 2.0 * kPi);
  return result;
}

}  // namespace biomorph
