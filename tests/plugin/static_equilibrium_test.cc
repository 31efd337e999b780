// An ellipsoid rocking on a plane and a saddle joint held by four tendons settle under gravity;
// at rest the contact wrench and the tendon tensions match the static equilibrium computed
// independently from MuJoCo's data (within 1%): the tensions from ten_length, and the contact
// wrench that balances gravity (qfrc_bias), MuJoCo's own passive forces and the tendons'
// generalized forces (the tensions pulling their sites, tests/tendon_path_util.h) on the free
// body, through the contact point's Jacobian (mj_jac).
// MuJoCo's own passive forces are those of the same state on the scene without its <extension>.
#include <cmath>
#include <cstdio>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "tests/plugin/plugin_test_util.h"
#include "tests/tendon_path_util.h"

namespace biomorph {
namespace {

struct Equilibrium {
  Vec6 contact_wrench;          // independent: on O, contact-frame components
  std::vector<double> tensions;  // independent: from ten_length
};

// Runs until the largest |qvel| stays below `still` (or t_max); returns the final time.
double Settle(const mjModel* m, mjData* d, double still, double t_max) {
  while (d->time < t_max) {
    for (int i = 0; i < 1000; ++i) mj_step(m, d);
    double v = 0.0;
    for (int i = 0; i < m->nv; ++i) v = std::max(v, std::abs(d->qvel[i]));
    if (v < still) break;
  }
  mj_forward(m, d);
  return d->time;
}

Equilibrium Independent(const mjModel* plain, const mjModel* m, mjData* d, const Plant& p) {
  Equilibrium e;
  // Tendon tensions from MuJoCo's lengths; rest lengths from a fresh mjData at qpos0.
  DataPtr rest = MakeData(m);
  mj_forward(m, rest.get());
  std::vector<double> generalized(m->nv, 0.0);
  for (int j = 0; j < p.num_tendons(); ++j) {
    const TendonConfig& t = p.tendon(d, j).constants->config;
    const int id = t.tendon;
    const double L0 = t.rest_length_auto ? rest->ten_length[id] : t.rest_length;
    const double tension = std::max(0.0, t.stiffness * (d->ten_length[id] - L0) + t.preload);
    e.tensions.push_back(tension);
    test::AddSitePathForce(m, d, id, tension, generalized.data());
  }
  // MuJoCo's own passive forces (joint damping): the same state on the scene without the plugin.
  const std::vector<double> own = test::MuJoCoPassive(plain, m, d);

  // Balance on O's dofs: J^T w = qfrc_bias - own passive - tendons (qacc = 0 at rest).
  const ContactView c = p.contact(d, 0);
  const int body = c.constants->config.side[1].body;
  const int dof = m->jnt_dofadr[m->body_jntadr[body]];
  std::vector<mjtNum> jacp(3 * m->nv), jacr(3 * m->nv);
  mjtNum point[3] = {c.origin()(0), c.origin()(1), c.origin()(2)};
  mj_jac(m, d, jacp.data(), jacr.data(), point, body);
  Eigen::Matrix<double, 6, 6> JT;  // JT(i, k): dof i, wrench component k (F world, M world)
  Vec6 b;
  for (int i = 0; i < 6; ++i) {
    for (int k = 0; k < 3; ++k) {
      JT(i, k) = jacp[k * m->nv + dof + i];
      JT(i, 3 + k) = jacr[k * m->nv + dof + i];
    }
    b(i) = d->qfrc_bias[dof + i] - own[dof + i] - generalized[dof + i];
  }
  const Vec6 w = JT.fullPivLu().solve(b);
  const Mat3 R = c.rotation();
  e.contact_wrench.head<3>() = R.transpose() * w.head<3>();
  e.contact_wrench.tail<3>() = R.transpose() * w.tail<3>();
  return e;
}

void ExpectMatches(const Vec6& reported, const Vec6& independent, double length) {
  const double force_scale = reported.head<3>().norm();
  std::printf("  component    reported   independent\n");
  const char* names[6] = {"f_tx", "f_ty", "p_n", "m_x", "m_y", "m_spin"};
  for (int i = 0; i < 6; ++i) {
    std::printf("  %-8s %12.6g %12.6g\n", names[i], reported(i), independent(i));
  }
  EXPECT_GT(reported(2), 0.0);
  EXPECT_NEAR(independent(2), reported(2), 0.01 * reported(2));  // normal force, 1%
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(independent(i), reported(i), 0.01 * force_scale) << i;
  for (int i = 3; i < 6; ++i) {
    EXPECT_NEAR(independent(i), reported(i), 0.01 * force_scale * length) << i;
  }
}

TEST(StaticEquilibrium, EllipsoidSettlesOnThePlane) {
  ModelPtr model = LoadModel(test::ModelPath("ellipsoid_plane.xml"));
  ModelPtr plain = test::LoadPlain(test::ModelPath("ellipsoid_plane.xml"), false);
  const mjModel* m = model.get();
  const Plant p(m);
  DataPtr d = MakeData(m);
  const double t = Settle(m, d.get(), 1e-5, 6.0);
  std::printf("ellipsoid settled at t = %.2f s\n", t);
  const ContactView c = p.contact(d.get(), 0);
  // It rolled: the contact point moved from the meridian (v = -0.476) to the equator.
  EXPECT_LT(std::abs(c.eta()(3)), 1e-3);
  EXPECT_NEAR(c.constants->eta0.alpha_o(1), -0.476, 1e-3);
  const Equilibrium e = Independent(plain.get(), m, d.get(), p);
  ExpectMatches(c.force(), e.contact_wrench, 0.015);
  // And the closed form: p_n = m g.
  const double mg = m->body_subtreemass[m->geom_bodyid[c.constants->config.side[1].geom]] * 9.81;
  EXPECT_NEAR(c.force()(2), mg, 1e-3 * mg);
}

TEST(StaticEquilibrium, SaddleJointHeldByFourTendons) {
  ModelPtr model = LoadModel(test::ModelPath("saddle_joint.xml"));
  ModelPtr plain = test::LoadPlain(test::ModelPath("saddle_joint.xml"), false);
  const mjModel* m = model.get();
  const Plant p(m);
  DataPtr d = MakeData(m);
  const double t = Settle(m, d.get(), 1e-5, 6.0);
  std::printf("saddle joint settled at t = %.2f s, tilt %.4f rad\n", t,
              2.0 * std::acos(std::min(1.0, std::abs(d->qpos[3]))));
  const Equilibrium e = Independent(plain.get(), m, d.get(), p);
  const ContactView c = p.contact(d.get(), 0);
  ExpectMatches(c.force(), e.contact_wrench, 0.02);
  ASSERT_EQ(e.tensions.size(), 4u);
  for (int j = 0; j < 4; ++j) {
    const double reported = p.tendon(d.get(), j).tension();
    std::printf("  tendon %-5s reported %.6f independent %.6f\n", p.tendon(d.get(), j).name().c_str(), reported,
                e.tensions[j]);
    EXPECT_GT(reported, 0.0);
    EXPECT_NEAR(reported, e.tensions[j], 0.01 * e.tensions[j]);
  }
  // The unequal preloads tilt the bone: a tangential contact force is part of the balance.
  EXPECT_GT(c.force().head<2>().norm(), 1e-3);
  EXPECT_EQ(c.status(), ContactStatus::kOk);
}

}  // namespace
}  // namespace biomorph
