// One control update of the default hand (control_update.h) against computations that share no
// code with it.
//
// The reference motion (eqs. 3.12-3.16), checked with:
//   v_c, the constrained components of the velocity of O relative to F at every contact point in
//   the contact frame the plugin reports, from MuJoCo's body velocities (mj_objectVelocity);
//   its rate along a motion of constant q', central differences over +-dt, the contact frames
//   rolled there by the plugin's own integration of Montana's equations (an mj_forward at a later
//   time advances them), which at constant q' is J_c' q' (to O(dt^2): two steps show the order).
// At a state moving with the rolling constraints (v_c = 0), the update's J_c' q' must equal that
// rate, and its accelerations q'' = M^-1 (FB - bias) must keep the constraints at second order:
// J_c q'' + J_c' q' = 0 (the derivative of J_c q' = 0).
//
// The object's acceleration: the computed-torque law (eq. 3.17) on the pose predicted to t + tau
// (tau = 1/rate with delay=period, 0 with delay=none).
//
// The motor commands: eq. 2.31 solved for the displacement, q = L - L0 - (t* - t^ - d_t L') / k_t,
// from MuJoCo's tendon lengths and rates and the commanded tensions t*, clipped to the actuator's
// ctrlrange when it is limited.
#include <random>

#include "tests/control/hand_scenario.h"
#include "tests/motion_util.h"

namespace biomorph {
namespace {

// v_c at d's state (after mj_forward), rows in the order of the update's J_c.
Eigen::VectorXd ConstrainedRelativeVelocity(const mjModel* m, const mjData* d, const ControlUpdate& update) {
  const Plant& plant = update.plant();
  const ContactJacobian& layout = update.contact_jacobian();
  Eigen::VectorXd v(layout.rows());
  for (int j = 0; j < plant.num_contacts(); ++j) {
    const ContactView c = plant.contact(d, j);
    const Vec3 p = c.origin();
    Vec3 linear[2], angular[2];
    for (int side = 0; side < 2; ++side) {
      const int body = c.constants->config.side[side].body;
      mjtNum velocity[6];  // [angular; linear of the body frame's origin], world axes
      mj_objectVelocity(m, d, mjOBJ_XBODY, body, velocity, 0);
      angular[side] = Vec3(velocity[0], velocity[1], velocity[2]);
      linear[side] = Vec3(velocity[3], velocity[4], velocity[5]) + angular[side].cross(p - Vec3(d->xpos + 3 * body));
    }
    const Vec3 dv = c.rotation().transpose() * (linear[1] - linear[0]);
    const Vec3 dw = c.rotation().transpose() * (angular[1] - angular[0]);
    for (int i = layout.row_offset(j); i < layout.row_offset(j) + layout.row_count(j); ++i) {
      const int k = layout.component(i);
      v(i) = k < 3 ? dv(k) : dw(k - 3);
    }
  }
  return v;
}

// The default hand at its initial pose, moving: the object with a twist of a few cm/s and ~1 rad/s,
// the bones with the velocities that keep every constrained component at zero,
// q_h' = -A_h^-1 A_o q_o' (eq. 3.12); one update done there (UpdateNow).
struct MovingHand {
  explicit MovingHand(CommandDelay delay = CommandDelay::kPeriod)
      : model(LoadModel(HandModelPath())),
        m(model.get()),
        controller(m, SettingsWith(m, delay), HandModelPath()),
        data(MakeData(m)),
        d(data.get()) {
    mj_forward(m, d);
    controller.Reset(d);
    controller.UpdateNow(m, d);  // J_c at the initial pose
    const ControlUpdate& u = controller.update();
    const Eigen::MatrixXd& Jc = u.Jc();
    const int o = u.object_dof();
    Eigen::VectorXd q_o(6);
    q_o << 0.03, -0.02, 0.04, 0.6, -0.4, 0.9;  // m/s (world), rad/s (body frame)
    Eigen::MatrixXd A_h(Jc.rows(), Jc.rows());
    std::vector<int> hand_dofs;
    for (int i = 0; i < m->nv; ++i) {
      if (i < o || i >= o + 6) hand_dofs.push_back(i);
    }
    for (size_t k = 0; k < hand_dofs.size(); ++k) A_h.col(k) = Jc.col(hand_dofs[k]);
    const Eigen::VectorXd q_h = -A_h.partialPivLu().solve(Jc.middleCols(o, 6) * q_o);
    for (size_t k = 0; k < hand_dofs.size(); ++k) d->qvel[hand_dofs[k]] = q_h(k);
    for (int k = 0; k < 6; ++k) d->qvel[o + k] = q_o(k);
    mj_forward(m, d);  // the plugin's contact rates eta' at this velocity (same time: no integration)
    controller.UpdateNow(m, d);
  }
  static ControllerSettings SettingsWith(const mjModel* m, CommandDelay delay) {
    ControllerSettings settings = ReadControllerSettings(m, HandModelPath());
    settings.delay = delay;
    return settings;
  }

  ModelPtr model;
  mjModel* m;
  HandController controller;
  DataPtr data;
  mjData* d;
};

TEST(ReferenceAcceleration, TheRollingVelocityLeavesEveryConstrainedComponentAtRest) {
  MovingHand moving;
  const ControlUpdate& u = moving.controller.update();
  ASSERT_TRUE(moving.controller.report().ok) << moving.controller.report().message;
  const Eigen::VectorXd v_c = ConstrainedRelativeVelocity(moving.m, moving.d, u);
  const Eigen::Map<const Eigen::VectorXd> qvel(moving.d->qvel, moving.m->nv);
  // MuJoCo's body velocities agree with J_c q' = 0: the contact Jacobian describes the plant's
  // contact frames (round-off of a 54 x 54 solve with pivot ratio ~1e-3).
  EXPECT_LT(v_c.norm(), 1e-12 * qvel.norm()) << "|v_c| with |q'| = " << qvel.norm();
}

// |J_c' q' - (v_c(+dt) - v_c(-dt)) / 2 dt| at d's state: the central difference's error, O(dt^2)
// when J_c' q' is the exact rate (an error of J_c' q' itself would not shrink with dt).
double RateMismatch(const mjModel* m, const mjData* d, const ControlUpdate& u, double dt, double* rate_norm) {
  const DataPtr ahead = test::MovedAlongTheMotion(m, d, dt, +1.0);
  const DataPtr behind = test::MovedAlongTheMotion(m, d, dt, -1.0);
  const Eigen::VectorXd rate =
      (ConstrainedRelativeVelocity(m, ahead.get(), u) - ConstrainedRelativeVelocity(m, behind.get(), u)) / (2 * dt);
  EXPECT_EQ(u.Jdot_qdot().size(), rate.size());
  *rate_norm = rate.norm();
  return (u.Jdot_qdot() - rate).norm();
}

// The closed form (ContactJacobian::VelocityRate, with the plugin's frame motion) against central
// differences at two steps: the mismatch is the difference's own error, falling 4x as dt halves.
void ExpectTheRateOfTheConstrainedVelocity(const mjModel* m, const mjData* d, const ControlUpdate& u) {
  double rate = 0.0, rate_half = 0.0;
  const double coarse = RateMismatch(m, d, u, 4e-5, &rate);
  const double fine = RateMismatch(m, d, u, 2e-5, &rate_half);
  std::printf("|J_c' q'| = %.4g, |rate of v_c| = %.4g, mismatch %.3g (dt = 4e-5 s), %.3g (2e-5 s)\n",
              u.Jdot_qdot().norm(), rate, coarse, fine);
  // Centripetal-size terms |q'|^2 R ~ 1e-2 m/s^2 or more (so zero would not pass).
  EXPECT_GT(rate, 1e-3);
  EXPECT_LT(fine, 1e-8 * rate);
  EXPECT_GT(coarse / fine, 3.0) << "second order: the closed form is the rate itself";
  EXPECT_LT(coarse / fine, 5.0);
}

TEST(ReferenceAcceleration, JcDotQdotIsTheRateOfTheConstrainedVelocityAlongTheMotion) {
  MovingHand moving;
  ASSERT_TRUE(moving.controller.report().ok) << moving.controller.report().message;
  ExpectTheRateOfTheConstrainedVelocity(moving.m, moving.d, moving.controller.update());
}

// Off the rolling constraints (an arbitrary velocity: every component of v_c nonzero) the frames'
// turning w_WC x u counts too.
TEST(ReferenceAcceleration, JcDotQdotAtAnArbitraryVelocityIncludesTheContactFramesTurning) {
  MovingHand moving;
  const mjModel* m = moving.m;
  mjData* d = moving.d;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uniform(-0.5, 0.5);
  for (int i = 0; i < m->nv; ++i) d->qvel[i] = uniform(rng);
  mj_forward(m, d);  // the plugin's rates and frame motion at this velocity (same time: no integration)
  moving.controller.UpdateNow(m, d);
  const ControlUpdate& u = moving.controller.update();
  EXPECT_GT(ConstrainedRelativeVelocity(m, d, u).norm(), 1e-2) << "the contacts slide and spin";
  ExpectTheRateOfTheConstrainedVelocity(m, d, u);
}

// ContactJacobian::Velocity (the contacts' relative velocities from MuJoCo's com-based body
// velocities, used for J_c' q') against J_c q' from the mj_jac-based J_c, at the initial pose with
// a velocity of every coordinate (no rolling constraint holds, so every component is nonzero).
TEST(ReferenceAcceleration, TheContactVelocityFromBodyVelocitiesIsJcTimesQdot) {
  MovingHand moving;
  const mjModel* m = moving.m;
  mjData* d = moving.d;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int i = 0; i < m->nv; ++i) d->qvel[i] = uniform(rng);
  mj_forward(m, d);
  const ControlUpdate& u = moving.controller.update();
  ControlInputs inputs;
  inputs.Resize(m, u.plant(), u.columns());
  inputs.Capture(m, d, u.plant());
  ContactJacobian layout = u.contact_jacobian();
  Eigen::MatrixXd Jc(layout.rows(), m->nv);
  layout.Compute(d, inputs.contacts, Jc);
  Eigen::VectorXd v_c(layout.rows());
  layout.Velocity(d, inputs.contacts, v_c);
  const Eigen::Map<const Eigen::VectorXd> qvel(d->qvel, m->nv);
  const Eigen::VectorXd expected = Jc * qvel;
  EXPECT_GT(expected.norm(), 1e-2 * qvel.norm()) << "the contacts move";
  EXPECT_LT((v_c - expected).norm(), 1e-12 * Jc.norm() * qvel.norm());
}

// G = J_c^T formed from the captured arrays (what the update uses) holds the entries of J_c formed
// on d's own kinematics, transposed, and every entry of it outside each contact's dofs is zero.
TEST(ReferenceAcceleration, TheTransposedJacobianFromTheCapturedArraysIsJcTransposed) {
  MovingHand moving;
  const mjModel* m = moving.m;
  mjData* d = moving.d;
  const ControlUpdate& u = moving.controller.update();
  ControlInputs inputs;
  inputs.Resize(m, u.plant(), u.columns());
  inputs.Capture(m, d, u.plant());
  const ContactJacobian& layout = u.contact_jacobian();
  Eigen::MatrixXd Jc(layout.rows(), m->nv), G = Eigen::MatrixXd::Constant(m->nv, layout.rows(), 7.0);
  layout.Compute(d, inputs.contacts, Jc);
  layout.ComputeTransposed(inputs.cdof.data(), inputs.subtree_com.data(), inputs.contacts, G);
  EXPECT_GT(Jc.norm(), 1.0);
  EXPECT_EQ((G - Jc.transpose()).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((u.Jc() - Jc).cwiseAbs().maxCoeff(), 0.0) << "the update's J_c at the same state";
}

// The captures write T and the reference writes G on their patterns only (the other entries stay
// zero from Resize and MakeReferenceResult): inputs captured again at a later state, and a G
// written over the earlier state's, equal a fresh capture's T (= -ten_J^T, from MuJoCo's own
// sparse-to-dense conversion) and a fresh ComputeTransposed bitwise.
TEST(ReferenceAcceleration, InputsCapturedAgainAtALaterStateEqualAFreshCapture) {
  MovingHand moving;
  const mjModel* m = moving.m;
  mjData* d = moving.d;
  const ControlUpdate& u = moving.controller.update();
  const ContactJacobian& layout = u.contact_jacobian();
  ControlInputs reused;
  reused.Resize(m, u.plant(), u.columns());
  reused.Capture(m, d, u.plant());
  Eigen::MatrixXd G_reused(m->nv, layout.rows());
  layout.ComputeTransposed(reused.cdof.data(), reused.subtree_com.data(), reused.contacts, G_reused);
  const Eigen::MatrixXd G_before = G_reused;
  for (int i = 0; i < 50; ++i) mj_step(m, d);  // the bones move along the motion
  reused.Capture(m, d, u.plant());
  layout.UpdateTransposed(reused.cdof.data(), reused.subtree_com.data(), reused.contacts, G_reused);
  ControlInputs fresh;
  fresh.Resize(m, u.plant(), u.columns());
  fresh.Capture(m, d, u.plant());
  Eigen::MatrixXd G_fresh = Eigen::MatrixXd::Constant(m->nv, layout.rows(), 7.0);
  layout.ComputeTransposed(fresh.cdof.data(), fresh.subtree_com.data(), fresh.contacts, G_fresh);
  EXPECT_GT((G_fresh - G_before).cwiseAbs().maxCoeff(), 1e-6) << "the state moved";
  EXPECT_TRUE(G_reused == G_fresh);
  Eigen::Matrix<mjtNum, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> ten_J(m->ntendon, m->nv);
  mju_sparse2dense(ten_J.data(), d->ten_J, m->ntendon, m->nv, m->ten_J_rownnz, m->ten_J_rowadr, m->ten_J_colind);
  ASSERT_EQ(fresh.T.cols(), u.plant().num_tendons());
  for (int h = 0; h < u.plant().num_tendons(); ++h) {
    const int id = u.plant().tendon(d, h).constants->config.tendon;
    EXPECT_TRUE(fresh.T.col(h) == -ten_J.row(id).transpose()) << "tendon " << h;
  }
  EXPECT_GT(fresh.T.cwiseAbs().maxCoeff(), 0.1);
  EXPECT_TRUE(reused.T == fresh.T);
}

TEST(ReferenceAcceleration, TheCommandedAccelerationsKeepTheRollingConstraintsAtSecondOrder) {
  MovingHand moving;
  const mjModel* m = moving.m;
  const mjData* d = moving.d;
  const ControlUpdate& u = moving.controller.update();
  ASSERT_TRUE(moving.controller.report().ok) << moving.controller.report().message;
  const double dt = 1e-5;
  const DataPtr ahead = test::MovedAlongTheMotion(m, d, dt, +1.0);
  const DataPtr behind = test::MovedAlongTheMotion(m, d, dt, -1.0);
  const Eigen::VectorXd rate =
      (ConstrainedRelativeVelocity(m, ahead.get(), u) - ConstrainedRelativeVelocity(m, behind.get(), u)) / (2 * dt);
  // The accelerations the computed torque asks for: FB = M q'' + bias (eq. 3.17).
  Eigen::MatrixXd M(m->nv, m->nv);
  mj_fullM(m, d, M.data());
  const Eigen::Map<const Eigen::VectorXd> bias(d->qfrc_bias, m->nv);
  const Eigen::VectorXd qacc = M.ldlt().solve(u.generalized_force() - bias);
  const Eigen::VectorXd constraint_acceleration = u.Jc() * qacc + rate;
  std::printf("|J_c q''| = %.4g, |J_c q'' + J_c' q'| = %.3g\n", (u.Jc() * qacc).norm(),
              constraint_acceleration.norm());
  EXPECT_LT(constraint_acceleration.norm(), 1e-5 * rate.norm());
}

// At the initial pose before the reference moves (it starts at 0.5 s), the predicted pose error
// is tau q_o' (p + tau v - p_r, and the rotation vector of R_r^T R exp(tau w) with R = R_r), so
// the law gives q_o'' = -(kv + kp tau) q_o' exactly; q'' from FB = M q'' + bias.
TEST(ReferenceAcceleration, TheObjectFollowsTheComputedTorqueLawOnThePredictedPose) {
  for (const CommandDelay delay : {CommandDelay::kPeriod, CommandDelay::kNone}) {
    MovingHand moving(delay);
    const mjModel* m = moving.m;
    const mjData* d = moving.d;
    const ControlUpdate& u = moving.controller.update();
    SCOPED_TRACE(delay == CommandDelay::kPeriod ? "delay=period" : "delay=none");
    ASSERT_TRUE(moving.controller.report().ok) << moving.controller.report().message;
    const ControllerSettings& s = u.settings();
    const double tau = delay == CommandDelay::kPeriod ? 1.0 / s.rate : 0.0;
    EXPECT_DOUBLE_EQ(u.latency(), tau);
    Eigen::MatrixXd M(m->nv, m->nv);
    mj_fullM(m, d, M.data());
    const Eigen::Map<const Eigen::VectorXd> bias(d->qfrc_bias, m->nv);
    const Eigen::VectorXd qacc = M.ldlt().solve(u.generalized_force() - bias);
    const Eigen::Map<const Eigen::VectorXd> qvel(d->qvel, m->nv);
    const Eigen::VectorXd expected = -(s.kv + s.kp * tau) * qvel.segment(u.object_dof(), 6);
    EXPECT_LT((qacc.segment(u.object_dof(), 6) - expected).norm(), 1e-9 * expected.norm())
        << "q_o'' = " << qacc.segment(u.object_dof(), 6).transpose() << ", expected " << expected.transpose();
  }
}

// q = L - L0 - (t* - t^ - d_t L') / k_t for tendon h at d's state, with the update's t* (eq. 2.31).
double UnclippedMotorCommand(const mjData* d, const ControlUpdate& u, int h) {
  const ElasticTendonParameters& law = u.tendon(h).law;
  const int id = u.tendon(h).config.tendon;
  const double t_star = u.commanded()(u.contact_jacobian().rows() + h);
  return d->ten_length[id] - law.rest_length -
         (t_star - law.preload - law.damping * d->ten_velocity[id]) / law.stiffness;
}

// With delay=none the command is for the present lengths and rates (no prediction). The hand is
// moving (tendon rates of a few cm/s), so the rate term d_t L' / k_t counts (~1e-4 m).
TEST(MotorCommand, IsTheTendonLawSolvedForTheDisplacement) {
  MovingHand moving(CommandDelay::kNone);
  const ControlUpdate& u = moving.controller.update();
  ASSERT_TRUE(moving.controller.report().ok) << moving.controller.report().message;
  double largest_rate_term = 0.0;
  for (int h = 0; h < u.plant().num_tendons(); ++h) {
    const int a = u.motor_of(h);
    ASSERT_GE(a, 0);
    const double expected = UnclippedMotorCommand(moving.d, u, h);
    EXPECT_NEAR(moving.d->ctrl[a], expected, 1e-12) << u.tendon(h).config.name;
    const ElasticTendonParameters& law = u.tendon(h).law;
    largest_rate_term = std::max(largest_rate_term,
                                 std::abs(law.damping * moving.d->ten_velocity[u.tendon(h).config.tendon] / law.stiffness));
  }
  EXPECT_GT(largest_rate_term, 1e-5) << "m: the rates should matter here";
  EXPECT_EQ(moving.controller.report().clamped_motors, 0);
}

// Ranges put below, above and around each command (and a narrow range that is not limited): the
// command is the nearest end of a limited range, and the report counts the clipped motors.
TEST(MotorCommand, IsClippedToTheActuatorsCtrlrange) {
  MovingHand moving(CommandDelay::kNone);
  mjModel* m = moving.m;
  const ControlUpdate& u = moving.controller.update();
  const int r = u.plant().num_tendons();
  std::vector<int> kind(r);  // 0: range above the command, 1: below, 2: around, 3: not limited
  for (int h = 0; h < r; ++h) {
    const int a = u.motor_of(h);
    const double q = UnclippedMotorCommand(moving.d, u, h);
    mjtNum* range = m->actuator_ctrlrange + 2 * a;
    kind[h] = h % 4;
    m->actuator_ctrllimited[a] = kind[h] == 3 ? 0 : 1;
    const double offset[4][2] = {{1e-3, 2e-3}, {-2e-3, -1e-3}, {-1e-3, 1e-3}, {1e-3, 2e-3}};
    range[0] = q + offset[kind[h]][0];
    range[1] = q + offset[kind[h]][1];
  }
  moving.controller.UpdateNow(m, moving.d);  // the same state: commands within 1e-9 of the last ones
  ASSERT_TRUE(moving.controller.report().ok) << moving.controller.report().message;
  int clipped = 0;
  for (int h = 0; h < r; ++h) {
    const int a = u.motor_of(h);
    const double q = UnclippedMotorCommand(moving.d, u, h);
    const double expected = kind[h] == 0 ? m->actuator_ctrlrange[2 * a] : kind[h] == 1 ? m->actuator_ctrlrange[2 * a + 1] : q;
    clipped += kind[h] < 2;
    EXPECT_NEAR(moving.d->ctrl[a], expected, 1e-12) << u.tendon(h).config.name << " case " << kind[h];
  }
  EXPECT_EQ(moving.controller.report().clamped_motors, clipped);
}

}  // namespace
}  // namespace biomorph

namespace biomorph {
namespace {

// The controller's force distribution eliminates the fingers into the object (block-arrow
// Cholesky, the object's six coordinates as the hub). On the hand's own matrices at a loaded grasp
// it must give what the same normal equations give eliminated as one dense block, and what the
// column-pivoted QR path gives: the same particular solution, the same internal-force basis E
// (the dense elimination chooses the same motor columns, so the bases agree column by column, not
// just as subspaces) and the same null space N.
TEST(ForceDistributionOnTheHand, TheBlockArrowEliminationMatchesTheDenseOneAndTheQRPath) {
  HandAtStart hand(HandModelPath());
  for (int i = 0; i < 200; ++i) mj_step(hand.m, hand.d);  // a loaded grasp (plant alone)
  mj_forward(hand.m, hand.d);
  hand.controller.UpdateNow(hand.m, hand.d);
  ASSERT_TRUE(hand.controller.report().ok) << hand.controller.report().message;
  const ControlUpdate& u = hand.controller.update();
  const ForceDistribution& arrow = u.distribution();
  ASSERT_EQ(arrow.options().hub_coordinates.size(), 6u);
  ASSERT_TRUE(arrow.used_normal_equations());
  const Eigen::Index nv = arrow.nv(), s = arrow.s(), r = arrow.r(), q = arrow.q();
  const Eigen::MatrixXd G = arrow.Gbar().leftCols(s), T = arrow.Gbar().rightCols(r);
  const Eigen::MatrixXd K = arrow.Kbar().topLeftCorner(s, s), Kt = arrow.Kbar().bottomRightCorner(r, r);
  Eigen::MatrixXd Gamma = Eigen::MatrixXd::Zero(q, r);
  for (Eigen::Index h = 0, row = 0; h < r; ++h) {
    if (u.motor_of(static_cast<int>(h)) >= 0) Gamma(row++, h) = 1.0;
  }
  ForceDistribution dense(nv, s, r, q);  // no hub: the fingers and the object form one block
  ForceDistributionOptions qr_options;
  qr_options.method = ForceDistributionMethod::kQR;
  ForceDistribution qr(nv, s, r, q, qr_options);
  ASSERT_TRUE(dense.Update(G, T, K, Kt, Gamma).ok());
  ASSERT_TRUE(qr.Update(G, T, K, Kt, Gamma).ok());
  ASSERT_TRUE(dense.used_normal_equations());

  ForceDistribution again(nv, s, r, q, arrow.options());  // the controller's, on the same inputs
  ASSERT_TRUE(again.Update(G, T, K, Kt, Gamma).ok());
  const Eigen::VectorXd& FB = u.generalized_force();
  Eigen::VectorXd fa(s + r), fd(s + r), fq(s + r);
  ASSERT_TRUE(again.ParticularSolution(FB, fa).ok());
  ASSERT_TRUE(dense.ParticularSolution(FB, fd).ok());
  ASSERT_TRUE(qr.ParticularSolution(FB, fq).ok());
  EXPECT_LT((fa - fd).norm(), 1e-10 * fd.norm());
  EXPECT_LT((fa - fq).norm(), 1e-9 * fq.norm());
  EXPECT_LT((fa - u.particular()).norm(), 1e-12 * fa.norm()) << "the controller's own update";

  ASSERT_EQ(again.active_dimension(), dense.active_dimension());
  ASSERT_EQ(again.active_dimension(), qr.active_dimension());
  EXPECT_EQ(again.active_dimension(), s + r - nv) << "every internal force controllable";
  const Eigen::MatrixXd Ea = again.ActiveInternalBasis(), Ed = dense.ActiveInternalBasis(), Eq = qr.ActiveInternalBasis();
  EXPECT_LT((Ea - Ed).norm(), 1e-9) << "the same pivot columns in the same order";
  EXPECT_LT((Ea * Ea.transpose() - Eq * Eq.transpose()).norm(), 1e-8) << "the QR path's internal-force subspace";
  EXPECT_LT((again.NullSpace() - qr.NullSpace()).norm(), 1e-9 * qr.NullSpace().norm());
  EXPECT_LT((again.NullSpace() - dense.NullSpace()).norm(), 1e-10 * dense.NullSpace().norm());
}

}  // namespace
}  // namespace biomorph
