// Contact coordinates and Montana's equations (thesis 1.3.2, eqs. 1.42-1.46, 2.7).
// See contact_kinematics.h for the conventions; tests/kinematics settles them by invariants.
#include "plugin/kinematics/contact_kinematics.h"

#include <algorithm>
#include <cmath>

namespace biomorph {

const char* ToString(ContactKinematicsStatus status) {
  switch (status) {
    case ContactKinematicsStatus::kOk:
      return "ok";
    case ContactKinematicsStatus::kSingularRelativeCurvature:
      return "singular relative curvature K_f + K~_o";
    case ContactKinematicsStatus::kIndefiniteRelativeCurvature:
      return "relative curvature K_f + K~_o not positive semidefinite (interpenetration)";
    case ContactKinematicsStatus::kSingularChart:
      return "singular chart at the contact point (metric not invertible)";
    case ContactKinematicsStatus::kNonFiniteInput:
      return "non-finite geometry, psi or relative twist";
  }
  return "unknown contact kinematics status";
}

void GaussFrameMotion(const SurfaceGeometry& g, const Vec2& alpha_dot, Vec3* velocity, Vec3* angular_velocity) {
  const Vec2 a = g.metric * alpha_dot;
  const Vec2 n_rate = g.curvature * a;
  *velocity = Vec3(a(0), a(1), 0.0);
  *angular_velocity = Vec3(-n_rate(1), n_rate(0), g.torsion.dot(a));
}

Mat3 PsiRotation(double psi) {  // thesis 2.4 (eq. 2.7)
  const double c = std::cos(psi), s = std::sin(psi);
  Mat3 R;
  R << c, -s, 0.0,  //
      -s, -c, 0.0,  //
      0.0, 0.0, -1.0;
  return R;
}

Mat2 PsiRotation2(double psi) {  // eq. 1.44
  const double c = std::cos(psi), s = std::sin(psi);
  Mat2 R;
  R << c, -s, -s, -c;
  return R;
}

double PsiFromRotation(const Mat3& R_Cf_Co) {
  return std::atan2(-(R_Cf_Co(0, 1) + R_Cf_Co(1, 0)), R_Cf_Co(0, 0) - R_Cf_Co(1, 1));
}

RigidTransform GaussFrame(const SurfaceGeometry& geometry) {
  RigidTransform X_SC = RigidTransform::Identity();
  X_SC.linear() = geometry.gauss_frame;
  X_SC.translation() = geometry.point;
  return X_SC;
}

RigidTransform GaussFrame(const Surface& surface, const Vec2& alpha) {
  return GaussFrame(surface.Geometry(alpha));
}

Vec6 RelativeTwist(const RigidTransform& X_W_Lf, const Vec3& v_F_W, const Vec3& w_F_W,
                   const RigidTransform& X_W_Lo, const Vec3& v_O_W, const Vec3& w_O_W) {
  // X_Lo_Lf = X_W_Lo^-1 X_W_Lf; its body velocity is
  //   w = R_W_Lf^T (w_F - w_O),
  //   v = R_W_Lf^T (v_F - v_O - w_O x (p_Lf - p_Lo))   (O's material point at L_f's origin).
  const Mat3 R_Lf_W = X_W_Lf.linear().transpose();
  const Vec3 p_LoLf_W = X_W_Lf.translation() - X_W_Lo.translation();
  Vec6 twist;
  twist.head<3>() = R_Lf_W * (v_F_W - v_O_W - w_O_W.cross(p_LoLf_W));
  twist.tail<3>() = R_Lf_W * (w_F_W - w_O_W);
  return twist;
}

namespace {

bool Finite(const SurfaceGeometry& g) {
  return AllCoefficientsFinite(g.point, g.gauss_frame, g.metric, g.curvature, g.torsion);
}

// Inverse of a diagonal metric; false where it is (numerically) singular.
bool InvertMetric(const Mat2& M, Vec2* M_inv_diagonal) {
  const double m0 = M(0, 0), m1 = M(1, 1);
  const double scale = std::max(std::abs(m0), std::abs(m1));
  if (!(scale > 0.0) || !(std::abs(m0) > 1e-12 * scale) || !(std::abs(m1) > 1e-12 * scale)) {
    return false;
  }
  *M_inv_diagonal = Vec2(1.0 / m0, 1.0 / m1);
  return true;
}

}  // namespace

void PrepareMontana(const SurfaceGeometry& geometry_f, const SurfaceGeometry& geometry_o, double psi,
                    const MontanaOptions& options, MontanaMap* map) {
  map->motion = options.motion;
  if (!Finite(geometry_f) || !Finite(geometry_o) || !std::isfinite(psi) ||
      !std::isfinite(options.curvature_tolerance) || !std::isfinite(options.hinge_relative_tolerance)) {
    map->status = ContactKinematicsStatus::kNonFiniteInput;
    return;
  }
  if (!InvertMetric(geometry_f.metric, &map->M_f_inv) || !InvertMetric(geometry_o.metric, &map->M_o_inv)) {
    map->status = ContactKinematicsStatus::kSingularChart;
    return;
  }

  // Eq. 1.44: K~_o = R_psi K_o R_psi, the curvature of o in C_f's tangent axes.
  const Mat2 R_psi = PsiRotation2(psi);
  const Mat2 K_f = 0.5 * (geometry_f.curvature + geometry_f.curvature.transpose());
  const Mat2 K_o = 0.5 * (geometry_o.curvature + geometry_o.curvature.transpose());
  const Mat2 K_o_tilde = R_psi * K_o * R_psi;
  Mat2 K_rel = K_f + K_o_tilde;
  K_rel(0, 1) = K_rel(1, 0) = 0.5 * (K_rel(0, 1) + K_rel(1, 0));

  // The symmetric 2x2 eigen-decomposition (closed form) decides definiteness and gives the
  // (pseudo-)inverse: lambda = m -+ r, m = (k00 + k11) / 2, r = hypot((k00 - k11) / 2, k01).
  const double k00 = K_rel(0, 0), k01 = K_rel(0, 1), k11 = K_rel(1, 1);
  const double mean = 0.5 * (k00 + k11), radius = std::hypot(0.5 * (k00 - k11), k01);
  const Vec2 lambda(mean - radius, mean + radius);  // ascending
  const double threshold =
      std::max(options.curvature_tolerance, 1e-10 * lambda.cwiseAbs().maxCoeff());
  if (lambda(0) < -threshold) {
    map->status = ContactKinematicsStatus::kIndefiniteRelativeCurvature;
    return;
  }

  Mat2 K_rel_inv = Mat2::Zero();
  if (options.motion == ContactMotion::kRolling1Dof) {
    if (!(lambda(1) > threshold)) {
      map->status = ContactKinematicsStatus::kSingularRelativeCurvature;
      return;
    }
    const double hinge_threshold =
        std::max(threshold, options.hinge_relative_tolerance * lambda(1));
    // The unit eigenvector of lambda(1): (K - lambda(0) I) has it as its column space; take the
    // longer column (both vanish only for K = lambda I, where any direction is one).
    const Vec2 c0(k00 - lambda(0), k01), c1(k01, k11 - lambda(0));
    Vec2 e1 = c0.squaredNorm() >= c1.squaredNorm() ? c0 : c1;
    const double length = e1.norm();
    e1 = length > 0.0 ? Vec2(e1 / length) : Vec2(1.0, 0.0);
    const Vec2 e0(-e1.y(), e1.x());
    K_rel_inv = (e1 * e1.transpose()) / lambda(1);
    if (lambda(0) > hinge_threshold) K_rel_inv += (e0 * e0.transpose()) / lambda(0);
  } else {
    if (!(lambda(0) > threshold)) {
      map->status = ContactKinematicsStatus::kSingularRelativeCurvature;
      return;
    }
    // K^-1 = adj(K) / det(K), det = lambda(0) lambda(1) (positive here).
    K_rel_inv << k11, -k01, -k01, k00;
    K_rel_inv /= lambda(0) * lambda(1);
  }
  map->status = ContactKinematicsStatus::kOk;
  map->K_rel_inv = K_rel_inv;
  map->R_psi = R_psi;
  map->K_f = K_f;
  map->K_o_tilde = K_o_tilde;
  map->torsion_f = geometry_f.torsion;
  map->torsion_o = geometry_o.torsion;
}

ContactKinematicsStatus ApplyMontana(const MontanaMap& map, const Vec6& relative_twist,
                                     ContactCoordinateRates* rates) {
  *rates = ContactCoordinateRates{};
  if (!relative_twist.allFinite()) return ContactKinematicsStatus::kNonFiniteInput;
  if (map.status != ContactKinematicsStatus::kOk) return map.status;
  const Vec3 v = relative_twist.head<3>();
  const Vec3 w = relative_twist.tail<3>();
  const Vec2 rolling(-w.y(), w.x());  // [-w_y, w_x]
  Vec2 speed_f, speed_o;               // M_f alpha_f', M_o alpha_o'
  double w_z = 0.0;
  if (map.motion == ContactMotion::kSliding) {  // eq. 1.45
    const Vec2 v_t(v.x(), v.y());
    speed_f = map.K_rel_inv * (rolling - map.K_o_tilde * v_t);
    speed_o = map.R_psi * (map.K_rel_inv * (rolling + map.K_f * v_t));
    w_z = w.z();
  } else {  // eq. 1.46 / 2.7
    speed_f = map.K_rel_inv * rolling;
    speed_o = map.R_psi * speed_f;
    // A point contact spins freely: the relative spin enters psi' as in eq. 1.45.
    if (map.motion == ContactMotion::kRollingSpin) w_z = w.z();
  }
  rates->alpha_f_dot = map.M_f_inv.cwiseProduct(speed_f);
  rates->alpha_o_dot = map.M_o_inv.cwiseProduct(speed_o);
  rates->psi_dot = w_z + map.torsion_f.dot(speed_f) + map.torsion_o.dot(speed_o);
  if (!rates->alpha_f_dot.allFinite() || !rates->alpha_o_dot.allFinite() ||
      !std::isfinite(rates->psi_dot)) {
    *rates = ContactCoordinateRates{};
    return ContactKinematicsStatus::kNonFiniteInput;
  }
  return ContactKinematicsStatus::kOk;
}

ContactKinematicsStatus MontanaRates(const SurfaceGeometry& geometry_f,
                                     const SurfaceGeometry& geometry_o, double psi,
                                     const Vec6& relative_twist, const MontanaOptions& options,
                                     ContactCoordinateRates* rates) {
  MontanaMap map;
  PrepareMontana(geometry_f, geometry_o, psi, options, &map);
  return ApplyMontana(map, relative_twist, rates);
}

namespace {

// Both surfaces' geometry at eta (for the convenience overloads and the midpoint stage):
// kNonFiniteInput for a non-finite eta, kSingularChart where a chart is singular
// (Surface::Geometry throws there).
ContactKinematicsStatus GeometriesAt(const Surface& surface_f, const Surface& surface_o,
                                     const ContactCoordinates& eta, SurfaceGeometry* geometry_f,
                                     SurfaceGeometry* geometry_o) {
  if (!eta.alpha_f.allFinite() || !eta.alpha_o.allFinite() || !std::isfinite(eta.psi)) {
    return ContactKinematicsStatus::kNonFiniteInput;
  }
  try {
    *geometry_f = surface_f.Geometry(eta.alpha_f);
    *geometry_o = surface_o.Geometry(eta.alpha_o);
  } catch (const SurfaceError&) {
    return ContactKinematicsStatus::kSingularChart;
  }
  return ContactKinematicsStatus::kOk;
}

}  // namespace

ContactKinematicsStatus MontanaRates(const Surface& surface_f, const Surface& surface_o,
                                     const ContactCoordinates& eta, const Vec6& relative_twist,
                                     const MontanaOptions& options, ContactCoordinateRates* rates) {
  *rates = ContactCoordinateRates{};
  SurfaceGeometry geometry_f, geometry_o;
  const ContactKinematicsStatus status = GeometriesAt(surface_f, surface_o, eta, &geometry_f, &geometry_o);
  if (status != ContactKinematicsStatus::kOk) return status;
  return MontanaRates(geometry_f, geometry_o, eta.psi, relative_twist, options, rates);
}

ChartChange ChangeChart(const Surface& from, const Vec2& alpha_from, const Surface& to) {
  const SurfaceGeometry g = from.Geometry(alpha_from);
  ChartChange change;
  change.alpha = to.Domain().Wrap(to.Project(g.point, Vec2::Zero()));
  const Mat3 R_to = to.Geometry(change.alpha).gauss_frame;
  change.theta = std::atan2(R_to.col(0).dot(g.gauss_frame.col(1)), R_to.col(0).dot(g.gauss_frame.col(0)));
  change.regularity = to.Regularity(change.alpha);
  return change;
}

Vec6 TwistAtContact(const SurfaceGeometry& geometry_f, const Vec6& xi_Sf) {
  // Ad(X_Sf_Lf)^-1 xi: w_L = R^T w_S, v_L = R^T (v_S + w_S x p), (R, p) = X_Sf_Lf.
  const Mat3& R_Sf_Lf = geometry_f.gauss_frame;
  const Vec3 w_S = xi_Sf.tail<3>();
  Vec6 twist;
  twist.head<3>() = R_Sf_Lf.transpose() * (xi_Sf.head<3>() + w_S.cross(geometry_f.point));
  twist.tail<3>() = R_Sf_Lf.transpose() * w_S;
  return twist;
}

ContactKinematicsStatus AdvanceAlongScrew(const Surface& surface_f, const Surface& surface_o,
                                          const SurfaceGeometry& geometry_f, const MontanaMap& map_at_eta,
                                          const ContactCoordinates& eta, const Vec6& xi_Sf,
                                          const MontanaOptions& options, ContactCoordinates* advanced) {
  *advanced = eta;
  if (!xi_Sf.allFinite() || !eta.alpha_f.allFinite() || !eta.alpha_o.allFinite() || !std::isfinite(eta.psi)) {
    return ContactKinematicsStatus::kNonFiniteInput;
  }
  // k1 = F(eta) by the given map; k2 = F(eta + k1 / 2), its geometry evaluated here (the twist
  // depends on f's Gauss frame, so not through the convenience overload).
  ContactCoordinateRates k1, k2;
  ContactKinematicsStatus status = ApplyMontana(map_at_eta, TwistAtContact(geometry_f, xi_Sf), &k1);
  if (status != ContactKinematicsStatus::kOk) return status;
  ContactCoordinates middle = eta;
  middle.alpha_f += 0.5 * k1.alpha_f_dot;
  middle.alpha_o += 0.5 * k1.alpha_o_dot;
  middle.psi += 0.5 * k1.psi_dot;
  SurfaceGeometry gf, go;
  status = GeometriesAt(surface_f, surface_o, middle, &gf, &go);
  if (status != ContactKinematicsStatus::kOk) return status;
  status = MontanaRates(gf, go, middle.psi, TwistAtContact(gf, xi_Sf), options, &k2);
  if (status != ContactKinematicsStatus::kOk) return status;
  advanced->alpha_f = eta.alpha_f + k2.alpha_f_dot;
  advanced->alpha_o = eta.alpha_o + k2.alpha_o_dot;
  advanced->psi = eta.psi + k2.psi_dot;
  return ContactKinematicsStatus::kOk;
}

ContactKinematicsStatus AdvanceAlongScrew(const Surface& surface_f, const Surface& surface_o,
                                          const SurfaceGeometry& geometry_f, const SurfaceGeometry& geometry_o,
                                          const ContactCoordinates& eta, const Vec6& xi_Sf,
                                          const MontanaOptions& options, ContactCoordinates* advanced) {
  MontanaMap map;
  PrepareMontana(geometry_f, geometry_o, eta.psi, options, &map);
  return AdvanceAlongScrew(surface_f, surface_o, geometry_f, map, eta, xi_Sf, options, advanced);
}

ContactKinematicsStatus AdvanceAlongScrew(const Surface& surface_f, const Surface& surface_o,
                                          const ContactCoordinates& eta, const Vec6& xi_Sf,
                                          const MontanaOptions& options, ContactCoordinates* advanced) {
  *advanced = eta;
  SurfaceGeometry gf, go;
  const ContactKinematicsStatus status = GeometriesAt(surface_f, surface_o, eta, &gf, &go);
  if (status != ContactKinematicsStatus::kOk) return status;
  return AdvanceAlongScrew(surface_f, surface_o, gf, go, eta, xi_Sf, options, advanced);
}

}  // namespace biomorph
