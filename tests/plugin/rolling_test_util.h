// Helpers shared by the rolling-accuracy tests (rolling_order_test.cc, atlas_test.cc): how far a
// contact's anchors are from a reference contact, in terms that do not depend on the atlas chart
// the plugin's coordinates are in.
#pragma once

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "plugin/geometry/se3.h"

#include "plugin/kinematics/contact_kinematics.h"
#include "plugin/mujoco/plant.h"

namespace biomorph::test {

struct AnchorError {
  double drift = 0.0;  // m: the larger of the two anchors' distances from the reference points
  double twist = 0.0;  // rad: psi against the reference contact's frame angle
};

// The anchors of `c` (eta in its charts) against an ideal reference contact at the points p_Sf
// (on f, surface frame S_f) and p_So (on o), with the surface frames at R_W_Sf, R_W_So. The
// reference psi is the angle of the reference contact's own frames in the plugin's charts,
// PsiFromRotation(R_Cf^T R_Co) at the reference points (independent of the plugin's conversions).
inline AnchorError AnchorErrorOf(const ContactView& c, const Mat3& R_W_Sf, const Mat3& R_W_So, const Vec3& p_Sf,
                                 const Vec3& p_So) {
  const Surface& chart_f = *c.constants->charts[0][c.chart(0)];
  const Surface& chart_o = *c.constants->charts[1][c.chart(1)];
  const ContactCoordinates eta = c.coordinates();
  AnchorError e;
  e.drift = std::max((chart_f.Point(eta.alpha_f) - p_Sf).norm(), (chart_o.Point(eta.alpha_o) - p_So).norm());
  const Mat3 R_W_Cf = R_W_Sf * chart_f.Geometry(chart_f.Project(p_Sf, eta.alpha_f)).gauss_frame;
  const Mat3 R_W_Co = R_W_So * chart_o.Geometry(chart_o.Project(p_So, eta.alpha_o)).gauss_frame;
  const double psi_ref = PsiFromRotation(R_W_Cf.transpose() * R_W_Co);
  e.twist = std::abs(std::remainder(eta.psi - psi_ref, 2.0 * 3.141592653589793238462643383279502884));
  return e;
}

// A scene of one biomorph.contact between geom f (surface f_kind, params f on the free body F,
// whose frame is S_f: 1e6 kg, spherical inertia, so that the soft springs (10 N/m, 0.01 N m/rad)
// move it by less than 1e-12 m) and geom o (surface o_kind on the world, its frame S_o at X_W_So),
// no gravity. F starts at X_W_Sf0; eta0, when given, is configured (alpha1, alpha2, psi), else
// searched. Surface frames are the geom frames (quat1 = quat2 = identity).
inline std::string DrivenContactXml(const std::string& f_kind, const std::vector<double>& f_params,
                                    const std::string& o_kind, const std::vector<double>& o_params,
                                    const RigidTransform& X_W_So, const RigidTransform& X_W_Sf0,
                                    const ContactCoordinates* eta0) {
  auto list = [](const std::vector<double>& values, char separator) {
    std::ostringstream s;
    s.precision(17);
    for (size_t i = 0; i < values.size(); ++i) {
      if (i) s << separator;
      if (std::isinf(values[i])) {
        s << "inf";
      } else {
        s << values[i];
      }
    }
    return s.str();
  };
  auto pose = [&list](const RigidTransform& X) {
    const Eigen::Quaterniond q(X.linear());
    return "pos=\"" + list({X.translation().x(), X.translation().y(), X.translation().z()}, ' ') + "\" quat=\"" +
           list({q.w(), q.x(), q.y(), q.z()}, ' ') + "\"";
  };
  std::ostringstream xml;
  xml << "<mujoco model=\"driven_contact\"><option gravity=\"0 0 0\" timestep=\"0.01\"/>"
      << "<extension><plugin plugin=\"biomorph.contact\"><instance name=\"c\">"
      << "<config key=\"geom1\" value=\"f\"/><config key=\"geom2\" value=\"o\"/>"
      << "<config key=\"surface1\" value=\"" << f_kind << "\"/><config key=\"params1\" value=\""
      << list(f_params, ',') << "\"/><config key=\"surface2\" value=\"" << o_kind
      << "\"/><config key=\"params2\" value=\"" << list(o_params, ',') << "\"/>"
      << "<config key=\"quat1\" value=\"1,0,0,0\"/><config key=\"quat2\" value=\"1,0,0,0\"/>";
  if (eta0) {
    xml << "<config key=\"alpha1\" value=\"" << list({eta0->alpha_f.x(), eta0->alpha_f.y()}, ',') << "\"/>"
        << "<config key=\"alpha2\" value=\"" << list({eta0->alpha_o.x(), eta0->alpha_o.y()}, ',') << "\"/>"
        << "<config key=\"psi\" value=\"" << list({eta0->psi}, ',') << "\"/>";
  }
  xml << "<config key=\"stiffness\" value=\"10,0.01\"/>"
      << "</instance></plugin></extension><worldbody>"
      << "<geom name=\"o\" type=\"sphere\" size=\"0.01\" contype=\"0\" conaffinity=\"0\" " << pose(X_W_So) << "/>"
      << "<body name=\"F\" " << pose(X_W_Sf0) << "><freejoint/>"
      << "<inertial pos=\"0 0 0\" mass=\"1e6\" diaginertia=\"1e3 1e3 1e3\"/>"
      << "<geom name=\"f\" type=\"sphere\" size=\"0.01\" contype=\"0\" conaffinity=\"0\"/>"
      << "</body></worldbody></mujoco>";
  return xml.str();
}

// Sets qvel of the scene's one free joint to what carries it from its present qpos to the pose
// X_W_next in one step of m->opt.timestep (MuJoCo's free joint: world linear velocity, body-frame
// angular velocity, integrated as pos += h v, quat = quat * exp(h w)).
inline void DriveTo(const mjModel* m, mjData* d, const RigidTransform& X_W_next) {
  const Vec3 p(d->qpos[0], d->qpos[1], d->qpos[2]);
  const Mat3 R = Eigen::Quaterniond(d->qpos[3], d->qpos[4], d->qpos[5], d->qpos[6]).normalized().toRotationMatrix();
  const Vec3 v = (X_W_next.translation() - p) / m->opt.timestep;
  const Vec3 w = LogSO3(R.transpose() * X_W_next.linear()) / m->opt.timestep;
  for (int k = 0; k < 3; ++k) {
    d->qvel[k] = v(k);
    d->qvel[3 + k] = w(k);
  }
}

}  // namespace biomorph::test
