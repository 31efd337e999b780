// The virtual-chain dynamics (thesis eqs. 2.49-2.61) mapped to MuJoCo's free-joint
// coordinates equals MuJoCo's own mass matrix (mj_fullM) and bias force (qfrc_bias: Coriolis,
// centrifugal and gravity) for several free bodies whose inertial frames are offset and rotated
// from their body frames (body_ipos, body_iquat), at random states away from the Euler XYZ
// singularity (|beta| <= 1.2, measured from each chain's reference pose).
#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <mujoco/mujoco.h>

#include "controller/dynamics/free_joint_dynamics.h"
#include "tests/dynamics/dynamics_test_util.h"

namespace biomorph {
namespace {

const char* kModel = R"(
<mujoco model="free bodies">
  <option gravity="0.4 -0.7 -9.81" timestep="0.001"/>
  <worldbody>
    <body name="a" pos="0 0 1">
      <freejoint/>
      <inertial pos="0.03 -0.02 0.05" quat="0.9 0.1 0.3 -0.2" mass="0.7" diaginertia="0.011 0.02 0.016"/>
      <geom type="sphere" size="0.05" contype="0" conaffinity="0"/>
    </body>
    <body name="b" pos="0.5 0 1" quat="0.8 0.2 0.1 0.5">
      <freejoint/>
      <inertial pos="-0.04 0.01 0.02" quat="0.2 -0.7 0.4 0.5" mass="1.3" diaginertia="0.004 0.005 0.007"/>
      <geom type="box" size="0.05 0.03 0.02" contype="0" conaffinity="0"/>
    </body>
    <body name="c" pos="-0.5 0.2 1">
      <freejoint/>
      <inertial pos="0 0 0" mass="0.25" diaginertia="0.001 0.0012 0.0015"/>
      <geom type="capsule" size="0.02 0.05" contype="0" conaffinity="0"/>
    </body>
  </worldbody>
</mujoco>
)";

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

std::unique_ptr<mjModel, ModelDeleter> LoadModel() {
  char error[1000] = "";
  mjSpec* spec = mj_parseXMLString(kModel, nullptr, error, sizeof(error));
  EXPECT_NE(spec, nullptr) << error;
  mjModel* m = spec ? mj_compile(spec, nullptr) : nullptr;
  EXPECT_NE(m, nullptr) << (spec ? mjs_getError(spec) : error);
  mj_deleteSpec(spec);
  return std::unique_ptr<mjModel, ModelDeleter>(m);
}

RigidBodyInertia InertiaOf(const mjModel* m, int body) {
  RigidBodyInertia inertia;
  inertia.mass = m->body_mass[body];
  inertia.com_B = Eigen::Map<const Eigen::Vector3d>(m->body_ipos + 3 * body);
  const mjtNum* q = m->body_iquat + 4 * body;
  inertia.R_BI = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  inertia.principal_moments = Eigen::Map<const Eigen::Vector3d>(m->body_inertia + 3 * body);
  return inertia;
}

TEST(MujocoFreeBodyTest, MappedChainDynamicsEqualsMujoco) {
  const auto model = LoadModel();
  ASSERT_NE(model, nullptr);
  mjModel* m = model.get();
  std::unique_ptr<mjData, DataDeleter> data(mj_makeData(m));
  mjData* d = data.get();
  ASSERT_EQ(m->nv, 18);
  const Vec3 gravity(m->opt.gravity[0], m->opt.gravity[1], m->opt.gravity[2]);

  std::mt19937 rng(17);
  double worst_M = 0.0, worst_bias = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    // Chain reference poses: identity for the first body (theta = position + Euler angles), random
    // for the others.
    std::vector<FreeJointDynamics> bodies;
    std::vector<Vec6> thetas, theta_dots;
    for (int b = 1; b < m->nbody; ++b) {
      const RigidTransform X0 = b == 1 ? RigidTransform::Identity() : testing::RandomPose(rng);
      bodies.emplace_back(InertiaOf(m, b), gravity, X0);
      const Vec6 theta = testing::RandomTheta(rng);
      const Vec6 theta_dot = testing::RandomVector6(rng, 2.0);
      const int jnt = m->body_jntadr[b];
      ASSERT_EQ(m->jnt_type[jnt], mjJNT_FREE);
      const FreeJointPosition qpos = bodies.back().PositionFromChain(theta);
      const Vec6 qvel = bodies.back().VelocityMap(theta) * theta_dot;
      for (int i = 0; i < 7; ++i) d->qpos[m->jnt_qposadr[jnt] + i] = qpos[i];
      for (int i = 0; i < 6; ++i) d->qvel[m->jnt_dofadr[jnt] + i] = qvel[i];
    }
    mj_forward(m, d);
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> M_mj(m->nv, m->nv);
    mj_fullM(m, d, M_mj.data());
    const Eigen::Map<const Eigen::VectorXd> bias_mj(d->qfrc_bias, m->nv);

    Eigen::MatrixXd M_chain = Eigen::MatrixXd::Zero(m->nv, m->nv);
    Eigen::VectorXd bias_chain(m->nv);
    for (int b = 1; b < m->nbody; ++b) {
      const int jnt = m->body_jntadr[b];
      const FreeJointPosition qpos = Eigen::Map<const FreeJointPosition>(d->qpos + m->jnt_qposadr[jnt]);
      const Vec6 qvel = Eigen::Map<const Vec6>(d->qvel + m->jnt_dofadr[jnt]);
      Mat6 M;
      Vec6 bias;
      ASSERT_EQ(bodies[b - 1].Evaluate(qpos, qvel, &M, &bias), FreeJointStatus::kOk);
      const int dof = m->jnt_dofadr[jnt];
      M_chain.block<6, 6>(dof, dof) = M;
      bias_chain.segment<6>(dof) = bias;
    }
    const double err_M = (M_chain - M_mj).norm() / M_mj.norm();
    const double err_bias = (bias_chain - bias_mj).norm() / bias_mj.norm();
    worst_M = std::max(worst_M, err_M);
    worst_bias = std::max(worst_bias, err_bias);
    EXPECT_LT(err_M, 1e-9) << "trial " << trial << "\nchain\n" << M_chain << "\nmujoco\n" << M_mj;
    EXPECT_LT(err_bias, 1e-9) << "trial " << trial << "\nchain " << bias_chain.transpose()
                              << "\nmujoco " << bias_mj.transpose();
    // Per entry as well (small entries relative to the body's own block scale).
    for (int b = 1; b < m->nbody; ++b) {
      const int dof = m->jnt_dofadr[m->body_jntadr[b]];
      const Mat6 Mb = M_mj.block<6, 6>(dof, dof);
      EXPECT_LT((M_chain.block<6, 6>(dof, dof) - Mb).cwiseAbs().maxCoeff(), 1e-9 * Mb.norm());
      const Vec6 bb = bias_mj.segment<6>(dof);
      EXPECT_LT((bias_chain.segment<6>(dof) - bb).cwiseAbs().maxCoeff(), 1e-9 * bb.norm());
    }
  }
  std::printf("worst relative error: M %.3g, qfrc_bias %.3g\n", worst_M, worst_bias);
}

}  // namespace
}  // namespace biomorph
