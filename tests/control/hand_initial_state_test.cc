// The default hand at its initial pose. Its preload (written into models/hand3.xml, and at full precision into
// models/hand3_preload.json, by python -m biomorph.make_hand) is the controller's first request at the initial
// pose, and with it the plant starts in static equilibrium: the manipulation checks then need no start-up transient.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <string>

#include <Eigen/SVD>
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <nlohmann/json.hpp>

#include "controller/mujoco/controller_settings.h"
#include "controller/mujoco/hand_controller.h"
#include "plugin/mujoco/model_loader.h"
#include "plugin/mujoco/plant.h"
#include "tests/control/hand_scenario.h"
#include "tests/tendon_path_util.h"

namespace biomorph {
namespace {

nlohmann::json ReadPreloadFile() {
  std::ifstream in(std::string(BIOMORPH_MODEL_DIR) + "/hand3_preload.json");
  EXPECT_TRUE(in.good()) << "models/hand3_preload.json is missing";
  return nlohmann::json::parse(in);
}

// Regenerate with:  .venv/bin/python -m biomorph.make_hand --out models/hand3.xml --preload-json models/hand3_preload.json
TEST(HandPreload, IsTheControllersFirstRequestAtTheInitialPose) {
  HandAtStart hand(HandModelPath());
  const mjModel* m = hand.m;
  mjData* d = hand.d;
  HandController& controller = hand.controller;
  const Plant& plant = controller.plant();
  controller.UpdateNow(m, d);
  ASSERT_TRUE(controller.report().ok) << controller.report().message;
  const nlohmann::json file = ReadPreloadFile();
  const ContactJacobian& jac = controller.update().contact_jacobian();
  const Eigen::VectorXd& fbar = controller.update().commanded();
  ASSERT_EQ(file["contacts"].size(), static_cast<size_t>(plant.num_contacts()));
  ASSERT_EQ(file["tendons"].size(), static_cast<size_t>(plant.num_tendons()));
  for (int j = 0; j < plant.num_contacts(); ++j) {
    const ContactConfig& c = plant.contact(d, j).constants->config;
    const auto& stored = file["contacts"].at(c.name);
    ASSERT_EQ(static_cast<int>(stored.size()), jac.row_count(static_cast<int>(j))) << c.name;
    for (int k = 0; k < jac.row_count(static_cast<int>(j)); ++k) {
      const double now = fbar(jac.row_offset(static_cast<int>(j)) + k);
      EXPECT_NEAR(stored[k].get<double>(), now, 1e-6 * (1.0 + std::abs(now))) << c.name << " component " << k;
      // The model carries the same numbers (9 significant digits) as the plugin's preload key.
      const int component = jac.component(jac.row_offset(static_cast<int>(j)) + k);
      EXPECT_NEAR(c.spring.preload(component), now, 1e-8 * (1.0 + std::abs(now))) << c.name << " component " << k;
    }
  }
  for (int h = 0; h < plant.num_tendons(); ++h) {
    const TendonModel& t = *plant.tendon(d, h).constants;
    const double now = fbar(jac.rows() + static_cast<int>(h));
    EXPECT_NEAR(file["tendons"].at(t.config.name).get<double>(), now, 1e-6 * (1.0 + now)) << t.config.name;
    EXPECT_NEAR(t.law.preload, now, 1e-8 * (1.0 + now)) << t.config.name;
  }
}

// What models/hand3_preload.json contains, checked without the controller that wrote it: its
// forces, applied to the bodies at the initial pose (each contact's wrench on O and its opposite on
// F at the contact point, in the contact frame the plugin reports, through MuJoCo's mj_applyFT;
// each tension pulling its tendon's sites, tests/tendon_path_util.h), balance gravity on every
// free body, and they keep every bound of the model with a margin. Measured: the largest
// unbalanced generalized force 7.0e-13 of the largest weight term (round-off of the distribution's
// solve: the file has 17 digits; `biomorph analyze --preload` on the same model prints the same
// numbers bit for bit; an older controller's file gave 3.6e-14; bound 2e-12, 3x); the smallest
// margins +1.1322 N (a fingertip's friction cone) and +1.0710 N (a dip extensor's t_min), the
// plant's own at the start of the manipulation (tests/control/hand_manipulation_test.cc);
// bounds 1.5x below them.
TEST(HandPreload, TheFilesForcesBalanceGravityInsideEveryBound) {
  ModelPtr model = LoadModel(HandModelPath());
  const mjModel* m = model.get();
  DataPtr data = MakeData(m);
  mjData* d = data.get();
  mj_forward(m, d);  // at rest at qpos0: qfrc_bias is gravity
  const Plant plant(m);
  const nlohmann::json file = ReadPreloadFile();
  std::vector<mjtNum> applied(m->nv, 0.0);
  double smallest_contact = std::numeric_limits<double>::infinity();
  double smallest_tendon = std::numeric_limits<double>::infinity();
  for (int j = 0; j < plant.num_contacts(); ++j) {
    const ContactView c = plant.contact(d, j);
    const ContactConfig& config = c.constants->config;
    // The preload key's order (plugin/README.md): rolling f_x,f_y,f_z,m_z; hinge
    // f_x,f_y,f_z,m_blocked,m_z, the blocked rotation being about the tangent axis that is not
    // the hinge's rolling axis.
    const std::vector<double> f = file["contacts"].at(config.name).get<std::vector<double>>();
    const bool hinge = config.spring.type == ContactType::kHinge;
    ASSERT_EQ(f.size(), hinge ? 5u : 4u) << config.name;
    Vec6 wrench = Vec6::Zero();
    wrench.head<3>() = Vec3(f[0], f[1], f[2]);
    if (hinge) wrench(config.spring.hinge_axis == 1 ? 3 : 4) = f[3];
    wrench(5) = f.back();
    const Vec3 force = c.rotation() * wrench.head<3>(), moment = c.rotation() * wrench.tail<3>();
    mjtNum point[3] = {c.origin()(0), c.origin()(1), c.origin()(2)};
    mjtNum on_o[3] = {force(0), force(1), force(2)}, moment_o[3] = {moment(0), moment(1), moment(2)};
    mjtNum on_f[3] = {-force(0), -force(1), -force(2)}, moment_f[3] = {-moment(0), -moment(1), -moment(2)};
    mj_applyFT(m, d, on_o, moment_o, point, config.side[1].body, applied.data());
    mj_applyFT(m, d, on_f, moment_f, point, config.side[0].body, applied.data());
    const double p_n = f[2], p_t = std::hypot(f[0], f[1]);
    smallest_contact = std::min({smallest_contact, p_n - config.fmin, config.spring.friction * p_n - p_t,
                                 config.fmax - std::sqrt(p_n * p_n + p_t * p_t)});
  }
  for (int h = 0; h < plant.num_tendons(); ++h) {
    const TendonConfig& config = plant.tendon(d, h).constants->config;
    const double t = file["tendons"].at(config.name).get<double>();
    test::AddSitePathForce(m, d, config.tendon, t, applied.data());
    smallest_tendon = std::min({smallest_tendon, t - config.tmin, config.tmax - t});
  }
  double largest_weight = 0.0, largest_unbalanced = 0.0;
  for (int i = 0; i < m->nv; ++i) {
    largest_weight = std::max(largest_weight, std::abs(d->qfrc_bias[i]));
    largest_unbalanced = std::max(largest_unbalanced, std::abs(applied[i] - d->qfrc_bias[i]));
  }
  std::printf("preload file: largest unbalanced generalized force %.3g (of %.3g); smallest margins %+.4f N (contacts), "
              "%+.4f N (tendons)\n",
              largest_unbalanced, largest_weight, smallest_contact, smallest_tendon);
  EXPECT_LT(largest_unbalanced, 2e-12 * largest_weight);
  EXPECT_GT(smallest_contact, 1.1322 / 1.5);
  EXPECT_GT(smallest_tendon, 1.0710 / 1.5);
}

// The plant alone (motors at q = 0, no controller) at the initial pose: with the preload every
// body's acceleration vanishes to the preload's rounding; without it gravity and nothing else acts
// (the springs are undeflected and the tendons at rest length).
TEST(HandPreload, ThePreloadedHandStartsInStaticEquilibrium) {
  auto largest_acceleration = [](const std::string& path) {
    ModelPtr model = LoadModel(path);
    const mjModel* m = model.get();
    DataPtr data = MakeData(m);
    mjData* d = data.get();
    mj_forward(m, d);
    double largest = 0.0;
    for (int i = 0; i < m->nv; ++i) largest = std::max(largest, std::abs(d->qacc[i]));
    return largest;
  };
  const double preloaded = largest_acceleration(HandModelPath());
  int stripped = 0;
  const std::string unloaded_path = EditedHandModel("unloaded", [&stripped](std::string xml) {
    // Drop every preload key (contacts and tendons: <config key="preload" value="..."/>): default 0.
    const std::string key = "<config key=\"preload\"";
    for (size_t at = xml.find(key); at != std::string::npos; at = xml.find(key, at)) {
      xml.erase(at, xml.find("/>", at) + 2 - at);
      ++stripped;
    }
    return xml;
  });
  const RemoveOnExit cleanup{unloaded_path};
  const double unloaded = largest_acceleration(unloaded_path);
  EXPECT_EQ(stripped, 12 + 24);
  EXPECT_GT(unloaded, 5.0) << "without the preload gravity accelerates the bodies (m/s^2)";
  // Measured 3.3e-4 (a rotational dof): mostly the preload's 9-digit rounding in the XML (with 17
  // digits it is 2.3e-5), ~1e-10 N m on a distal bone of I ~ 5e-7 kg m^2.
  EXPECT_LT(preloaded, 1e-4 * unloaded) << "largest |qacc| with the preload";
}

// Eq. 3.12 inverts the hand Jacobian A_h (the constrained contact components against the bones'
// coordinates). With planar fingers whose pad contact normal lies in the flexion plane it is
// singular: the spin constraint at the pad repeats what the abduction already fixes, and the
// finger keeps a free motion (the pad rolling over the object in the flexion plane), which no
// feedback on the object can hold. models/hand3.xml puts the pad contact 25 deg off that plane
// (lateral_tip): the smallest singular value is then ~2.6e-3 of the largest (units m and rad;
// exactly 0 at lateral_tip = 0, ~1e-3 after the hand settled under gravity).
TEST(HandJacobian, IsWellConditionedAtTheInitialPose) {
  HandAtStart hand(HandModelPath());
  const mjModel* m = hand.m;
  HandController& controller = hand.controller;
  controller.UpdateNow(m, hand.d);
  const ContactJacobian& jacobian = controller.update().contact_jacobian();
  const Eigen::MatrixXd& Jc = controller.update().Jc();
  Eigen::MatrixXd A_h(jacobian.rows(), jacobian.rows());
  int k = 0;
  for (int i = 0; i < m->nv; ++i) {
    if (i >= controller.update().object_dof() && i < controller.update().object_dof() + 6) continue;
    A_h.col(k++) = Jc.col(i);
  }
  ASSERT_EQ(k, jacobian.rows()) << "square hand Jacobian";
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A_h);
  const double ratio = svd.singularValues().minCoeff() / svd.singularValues().maxCoeff();
  std::printf("hand Jacobian: smallest / largest singular value = %.3g\n", ratio);
  EXPECT_GT(ratio, 1e-3);
}

// A_h splits into one square block per finger (its four contacts' 18 rows, its three bones' 18
// columns), which the controller factors separately: every entry outside the blocks is exactly zero
// in MuJoCo's Jacobians, and the blocked factorisation solves like a dense one.
TEST(HandJacobian, IsBlockDiagonalPerFinger) {
  HandAtStart hand(HandModelPath());
  const mjModel* m = hand.m;
  HandController& controller = hand.controller;
  controller.UpdateNow(m, hand.d);
  const BlockDiagonalLU& factor = controller.update().hand_jacobian_factor();
  ASSERT_EQ(factor.block_count(), 3);
  const ContactJacobian& jacobian = controller.update().contact_jacobian();
  const Eigen::MatrixXd& Jc = controller.update().Jc();
  Eigen::MatrixXd A_h(jacobian.rows(), jacobian.rows());
  const int object_dof = controller.update().object_dof();
  for (int i = 0, k = 0; i < m->nv; ++i) {
    if (i < object_dof || i >= object_dof + 6) A_h.col(k++) = Jc.col(i);
  }
  Eigen::MatrixXi in_block = Eigen::MatrixXi::Zero(A_h.rows(), A_h.cols());
  for (Eigen::Index b = 0; b < factor.block_count(); ++b) {
    EXPECT_EQ(factor.block_rows(b).size(), 18u);
    for (Eigen::Index i : factor.block_rows(b))
      for (Eigen::Index j : factor.block_cols(b)) in_block(i, j) = 1;
  }
  int nonzero_outside = 0;
  for (Eigen::Index j = 0; j < A_h.cols(); ++j)
    for (Eigen::Index i = 0; i < A_h.rows(); ++i) nonzero_outside += !in_block(i, j) && A_h(i, j) != 0.0;
  EXPECT_EQ(nonzero_outside, 0);
  BlockDiagonalLU blocked = factor;
  blocked.Compute(A_h);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(A_h.rows(), -1.0, 1.0);
  Eigen::VectorXd x(A_h.rows());
  blocked.Solve(b, x);
  const Eigen::VectorXd dense = A_h.partialPivLu().solve(b);
  EXPECT_LT((x - dense).norm(), 1e-9 * dense.norm());
}

#ifdef BIOMORPH_MAKE_HAND
// The same hand with the pad contact in the flexion plane (make_hand.py --set lateral_tip=0): A_h
// is singular there, and the controller says so instead of commanding anything.
TEST(HandJacobian, PlanarFingersAreASingularHandJacobianAndAClearFailure) {
  const std::string path = std::string(BIOMORPH_MODEL_DIR) + "/.hand3_planar_" + std::to_string(::getpid()) + ".xml";
  const RemoveOnExit cleanup{path};
  const std::string command = std::string(BIOMORPH_PYTHON3) + " " + BIOMORPH_MAKE_HAND +
                              " --set lateral_tip=0 --preload none --out " + path;
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  HandAtStart hand(path);
  const mjModel* m = hand.m;
  mjData* d = hand.d;
  HandController& controller = hand.controller;
  for (int a = 0; a < m->nu; ++a) d->ctrl[a] = 0.0;
  controller.UpdateNow(m, d);
  EXPECT_FALSE(controller.report().ok);
  EXPECT_NE(controller.report().message.find("hand Jacobian A_h is singular"), std::string::npos)
      << controller.report().message;
  for (int a = 0; a < m->nu; ++a) EXPECT_EQ(d->ctrl[a], 0.0) << "motors left unchanged";
}
#endif

}  // namespace
}  // namespace biomorph
