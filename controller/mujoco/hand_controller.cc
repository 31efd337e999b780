#include "controller/mujoco/hand_controller.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "plugin/mujoco/config.h"
#include "plugin/mujoco/passive.h"
#include "plugin/mujoco/state_layout.h"

namespace biomorph {
namespace {

std::string Fmt(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

const char* kElement = "biomorph:controller";
constexpr size_t kMessageCapacity = 256;
// Smallest |pivot| / largest |pivot| of the LU of A_h accepted as regular (the default hand: ~1e-3;
// planar fingers with a soft-finger pad: ~1e-17).
constexpr double kSingularHandJacobian = 1e-10;

// The simulation state of `from` into `to`: time, positions, velocities, mocap, activations,
// controls and the plugin's state in userdata (its contact coordinates, stamped at that time).
void CopyState(const mjModel* m, const mjData* from, mjData* to) {
  to->time = from->time;
  mju_copy(to->qpos, from->qpos, m->nq);
  mju_copy(to->qvel, from->qvel, m->nv);
  if (m->nmocap) {
    mju_copy(to->mocap_pos, from->mocap_pos, 3 * m->nmocap);
    mju_copy(to->mocap_quat, from->mocap_quat, 4 * m->nmocap);
  }
  if (m->na) mju_copy(to->act, from->act, m->na);
  mju_copy(to->ctrl, from->ctrl, m->nu);
  mju_copy(to->userdata, from->userdata, m->nuserdata);
}

// The independent blocks of the hand Jacobian A_h (columns: hand_dofs): a contact's rows move the
// dofs of its two bodies and their ancestors, so hand columns that a contact moves together are in
// one block, with that contact's rows. Empty when some contact moves no hand column or a block is
// not square (then A_h is factored whole, and a singular one is reported as such).
std::vector<BlockDiagonalLU::Block> HandJacobianBlocks(const mjModel* m, const PluginInstance& plugin,
                                                       const ContactJacobian& jacobian,
                                                       const std::vector<int>& hand_dofs) {
  const int n = static_cast<int>(hand_dofs.size());
  std::vector<int> column_of_dof(m->nv, -1), parent(n);
  for (int k = 0; k < n; ++k) column_of_dof[hand_dofs[k]] = k;
  for (int k = 0; k < n; ++k) parent[k] = k;
  auto find = [&](int k) {
    while (parent[k] != k) k = parent[k] = parent[parent[k]];
    return k;
  };
  std::vector<int> first_column(plugin.contacts.size(), -1);
  for (size_t j = 0; j < plugin.contacts.size(); ++j) {
    for (int side = 0; side < 2; ++side) {
      for (int b = plugin.contacts[j].config.side[side].body; b > 0; b = m->body_parentid[b]) {
        for (int dof = m->body_dofadr[b]; dof < m->body_dofadr[b] + m->body_dofnum[b]; ++dof) {
          const int k = column_of_dof[dof];
          if (k < 0) continue;
          if (first_column[j] < 0) first_column[j] = k;
          parent[find(k)] = find(first_column[j]);
        }
      }
    }
    if (first_column[j] < 0) return {};
  }
  std::vector<int> block_of_root(n, -1);
  std::vector<BlockDiagonalLU::Block> blocks;
  auto block_of = [&](int k) {
    const int root = find(k);
    if (block_of_root[root] < 0) {
      block_of_root[root] = static_cast<int>(blocks.size());
      blocks.emplace_back();
    }
    return block_of_root[root];
  };
  for (int k = 0; k < n; ++k) blocks[block_of(k)].cols.push_back(k);
  for (size_t j = 0; j < plugin.contacts.size(); ++j) {
    BlockDiagonalLU::Block& block = blocks[block_of(first_column[j])];
    const int offset = jacobian.row_offset(static_cast<int>(j));
    for (int i = offset; i < offset + jacobian.row_count(static_cast<int>(j)); ++i) block.rows.push_back(i);
  }
  for (const BlockDiagonalLU::Block& block : blocks) {
    if (block.rows.size() != block.cols.size()) return {};
  }
  return blocks;
}

// CopyState and the forward results a control update reads (Compute and the ContactJacobian):
// com positions and dof axes (mj_jac), the mass matrix, the bias forces and the tendons' lengths,
// velocities and Jacobians. A copy of a few kB instead of mj_fwdPosition +
// mj_fwdVelocity on the copy (the plugin's contact frames travel in userdata).
void CopyForwardResults(const mjModel* m, const mjData* from, mjData* to) {
  CopyState(m, from, to);
  mju_copy(to->subtree_com, from->subtree_com, 3 * m->nbody);
  mju_copy(to->cdof, from->cdof, 6 * m->nv);
  mju_copy(to->qM, from->qM, m->nM);
  mju_copy(to->qfrc_bias, from->qfrc_bias, m->nv);
  if (m->ntendon) {
    mju_copy(to->ten_length, from->ten_length, m->ntendon);
    mju_copy(to->ten_velocity, from->ten_velocity, m->ntendon);
    mju_copy(to->ten_J, from->ten_J, m->ntendon * m->nv);
    std::copy(from->ten_J_rownnz, from->ten_J_rownnz + m->ntendon, to->ten_J_rownnz);
    std::copy(from->ten_J_rowadr, from->ten_J_rowadr + m->ntendon, to->ten_J_rowadr);
    std::copy(from->ten_J_colind, from->ten_J_colind + m->ntendon * m->nv, to->ten_J_colind);
  }
}

}  // namespace

HandController::HandController(const mjModel* m, const PluginInstance& plugin,
                               const ControllerSettings& settings)
    : plugin_(&plugin),
      settings_(settings),
      nv_(m->nv),
      s_(0),
      r_(static_cast<int>(plugin.tendons.size())),
      q_(0),
      jacobian_(m, plugin),
      distribution_(m->nv, jacobian_.rows(), static_cast<Eigen::Index>(plugin.tendons.size()),
                    [&] {
                      int q = 0;
                      for (const TendonInstance& t : plugin.tendons) q += t.config.motor >= 0;
                      return q;
                    }()) {
  const std::string& path = plugin.model_path;
  s_ = jacobian_.rows();
  object_body_ = mj_name2id(m, mjOBJ_BODY, settings_.object.c_str());
  if (object_body_ < 0) {
    throw ConfigError(ConfigMessage(path, kElement, "object", settings_.object, "is not a body of the model"));
  }
  if (m->body_jntnum[object_body_] != 1 || m->jnt_type[m->body_jntadr[object_body_]] != mjJNT_FREE) {
    throw ConfigError(ConfigMessage(path, kElement, "object", settings_.object,
                                    "must be a free body (one <freejoint/>)"));
  }
  object_joint_ = m->body_jntadr[object_body_];
  object_dof_ = m->jnt_dofadr[object_joint_];
  object_qpos_ = m->jnt_qposadr[object_joint_];
  for (int i = 0; i < nv_; ++i) {
    if (i < object_dof_ || i >= object_dof_ + 6) hand_dofs_.push_back(i);
  }
  if (s_ != static_cast<int>(hand_dofs_.size())) {
    // Eq. 3.12 needs a square hand Jacobian (u = D for every finger).
    throw ConfigError(ConfigMessage(
        path, kElement, "object", settings_.object,
        "leaves a non-square hand Jacobian: the contacts constrain " + std::to_string(s_) +
            " components but the hand has " + std::to_string(hand_dofs_.size()) +
            " degrees of freedom (the reference by the rolling constraints, eqs. 3.12-3.16, needs them equal)"));
  }
  if (!(settings_.rate > 0.0)) {
    throw ConfigError(ConfigMessage(path, kElement, "rate", Fmt(settings_.rate), "must be positive"));
  }
  model_ = m;
  latency_ = settings_.delay == CommandDelay::kPeriod ? 1.0 / settings_.rate : 0.0;
  trajectory_ = std::make_unique<ObjectTrajectory>(RigidTransform::Identity(), settings_.trajectory);

  // Motors (eq. 2.30): one row of Gamma per motorised tendon.
  motor_.assign(r_, -1);
  motor_row_.assign(r_, -1);
  for (int h = 0; h < r_; ++h) {
    const TendonInstance& tendon = plugin.tendons[h];
    if (tendon.config.motor < 0) continue;
    if (!(tendon.law.stiffness > 0.0)) {
      throw ConfigError(ConfigMessage(path, tendon.config.element, "stiffness", Fmt(tendon.law.stiffness),
                                      "must be positive for a motorised tendon under the controller"));
    }
    motor_[h] = tendon.config.motor;
    motor_row_[h] = q_++;
  }

  // Constant stiffness matrices (eqs. 2.16, 2.28) and motor map.
  K_ = Eigen::MatrixXd::Zero(s_, s_);
  for (size_t j = 0; j < plugin.contacts.size(); ++j) {
    const VirtualSpringParameters& spring = plugin.contacts[j].config.spring;
    for (int i = jacobian_.row_offset(j); i < jacobian_.row_offset(j) + jacobian_.row_count(j); ++i) {
      K_(i, i) = jacobian_.component(i) < 3 ? spring.mu_t : spring.mu_r;
      if (!(K_(i, i) > 0.0)) {
        throw ConfigError(ConfigMessage(path, plugin.contacts[j].config.element, "stiffness", Fmt(K_(i, i)),
                                        "must be positive under the controller (Kbar must be invertible)"));
      }
    }
  }
  Kt_ = Eigen::MatrixXd::Zero(r_, r_);
  Gamma_ = Eigen::MatrixXd::Zero(q_, r_);
  for (int h = 0; h < r_; ++h) {
    Kt_(h, h) = plugin.tendons[h].law.stiffness;
    if (!(Kt_(h, h) > 0.0)) {
      throw ConfigError(ConfigMessage(path, plugin.tendons[h].config.element, "stiffness", Fmt(Kt_(h, h)),
                                      "must be positive under the controller (Kbar must be invertible)"));
    }
    if (motor_row_[h] >= 0) Gamma_(motor_row_[h], h) = 1.0;
  }

  // Workspace.
  M_.resize(nv_, nv_);
  Jc_.resize(s_, nv_);
  Jc2_.resize(s_, nv_);
  A_h_.resize(s_, s_);
  A_o_.resize(s_, 6);
  G_.resize(nv_, s_);
  T_.resize(nv_, r_);
  bias_.resize(nv_);
  qvel_.resize(nv_);
  Jdot_qdot_.resize(s_);
  qacc_.resize(nv_);
  qacc_o_.resize(6);
  rhs_.resize(s_);
  qacc_h_.resize(s_);
  qvel_ref_h_.resize(s_);
  qvel_ref_.setZero(nv_);
  FB_.resize(nv_);
  fbar_p_.resize(s_ + r_);
  fbar_.resize(s_ + r_);
  const std::vector<BlockDiagonalLU::Block> blocks = HandJacobianBlocks(m, plugin, jacobian_, hand_dofs_);
  lu_h_ = blocks.empty() ? BlockDiagonalLU::Dense(s_) : BlockDiagonalLU(s_, blocks);
  problem_.Resize(static_cast<int>(plugin.contacts.size()), r_, 0);
  y_.resize(0);
  scratch_ = mj_makeData(m);
  report_.message.reserve(kMessageCapacity);
  published_.message.reserve(kMessageCapacity);
  if (latency_ > 0.0) {
    snapshot_ = mj_makeData(m);
    // The snapshot carries the state, the plugin's contact frames and the forward results (Update).
    if (settings_.worker) worker_ = std::make_unique<BackgroundWorker>([this] { Compute(model_, snapshot_); });
  }
}

HandController::~HandController() {
  worker_.reset();  // waits for a running update, joins the thread
  if (snapshot_) mj_deleteData(snapshot_);
  if (scratch_) mj_deleteData(scratch_);
}

void HandController::Reset(const mjData* d) {
  RigidTransform X_WO = RigidTransform::Identity();
  const mjtNum* qpos = d->qpos + object_qpos_;
  X_WO.translation() = Vec3(qpos[0], qpos[1], qpos[2]);
  X_WO.linear() = Eigen::Quaterniond(qpos[3], qpos[4], qpos[5], qpos[6]).normalized().toRotationMatrix();
  if (worker_) worker_->Wait();
  pending_ = false;
  trajectory_ = std::make_unique<ObjectTrajectory>(X_WO, settings_.trajectory);
  next_update_ = d->time;
  y_.setZero();
  report_ = ControlReport{};
  report_.message.reserve(kMessageCapacity);
  published_ = ControlReport{};
  published_.message.reserve(kMessageCapacity);
}

bool HandController::Update(const mjModel* m, mjData* d) {
  if (d->time + 1e-9 < next_update_) return false;
  if (latency_ > 0.0) {
    CollectPending(d);  // the command of the state one period ago takes effect now
    CopyForwardResults(m, d, snapshot_);  // the next update works on this instant's state
    pending_ = true;
    if (worker_) {
      worker_->Start();
    } else {
      Compute(m, snapshot_);
    }
  } else {
    Compute(m, d);
  }
  const double period = 1.0 / settings_.rate;
  while (next_update_ <= d->time + 1e-9) next_update_ += period;
  return true;
}

void HandController::CollectPending(mjData* d) {
  if (!pending_) return;
  if (worker_) worker_->Wait();
  pending_ = false;
  // Compute wrote the motors' commands into the snapshot (or left them, on a failed update, at the
  // values d had when the snapshot was taken: unchanged).
  for (int h = 0; h < r_; ++h) {
    if (motor_[h] >= 0) d->ctrl[motor_[h]] = snapshot_->ctrl[motor_[h]];
  }
  published_ = report_;  // copy-assignment keeps published_'s reserved message capacity
}

void HandController::UpdateNow(const mjModel* m, mjData* d) {
  if (worker_) worker_->Wait();
  pending_ = false;  // a pending update is dropped
  Compute(m, d);
  if (latency_ > 0.0) published_ = report_;
}

void HandController::ComputeJdotQdot(const mjModel* m, const mjData* d) {
  // Advance the bodies and the contact coordinates together along the current motion by h and
  // difference J_c q' (the contact frames roll with eta, so both parts of J_c' matter).
  const double h = settings_.jdot_step;
  mjData* s = scratch_;
  CopyState(m, d, s);
  mj_integratePos(m, s->qpos, d->qvel, h);
  for (size_t j = 0; j < plugin_->contacts.size(); ++j) {
    mjtNum* state = s->userdata + layout::ContactOffset(static_cast<int>(j));
    for (int k = 0; k < 5; ++k) state[layout::kEta + k] += h * state[layout::kEtaDot + k];
  }
  // J_c needs the body poses, MuJoCo's com-based dof axes (mj_jac) and the plugin's contact frames:
  // kinematics, com positions and the plugin's evaluation at the stamped time (it only recomputes;
  // its forces on the scratch data are not used). Cheaper than mj_fwdPosition + mj_fwdVelocity.
  mj_kinematics(m, s);
  mj_comPos(m, s);
  mju_zero(s->qfrc_passive, m->nv);
  ComputePassive(*plugin_, m, s);
  jacobian_.Compute(m, s, Jc2_);
  Jdot_qdot_.noalias() = Jc2_ * qvel_;
  Jdot_qdot_.noalias() -= Jc_ * qvel_;
  Jdot_qdot_ /= h;
}

bool HandController::ComputeReferenceAccelerations(const mjModel* m, const mjData* d) {
  (void)m;
  // The object's pose error (position in the world, rotation vector of R_r^T R in the body frame,
  // as MuJoCo's mj_differentiatePos does).
  auto pose_error = [](const Vec3& p, const mjtNum quat[4], const ObjectReference& ref, Vec3& e_p, Vec3& e_w) {
    const Eigen::Quaterniond quat_r(ref.X_WO.linear());
    mjtNum q_r[4] = {quat_r.w(), quat_r.x(), quat_r.y(), quat_r.z()}, q_r_inv[4], dq[4], e_r[3];
    mju_negQuat(q_r_inv, q_r);
    mju_mulQuat(dq, q_r_inv, quat);
    mju_quat2Vel(e_r, dq, 1.0);
    e_p = p - ref.X_WO.translation();
    e_w = Vec3(e_r[0], e_r[1], e_r[2]);
  };
  report_.reference = trajectory_->Evaluate(d->time);
  const mjtNum* qpos = d->qpos + object_qpos_;
  const Vec3 v(d->qvel[object_dof_], d->qvel[object_dof_ + 1], d->qvel[object_dof_ + 2]);
  const Vec3 w(d->qvel[object_dof_ + 3], d->qvel[object_dof_ + 4], d->qvel[object_dof_ + 5]);
  Vec3 e_p, e_w;
  pose_error(Vec3(qpos[0], qpos[1], qpos[2]), qpos + 3, report_.reference, e_p, e_w);
  report_.position_error = e_p.norm();  // measured, at d->time
  report_.orientation_error = e_w.norm();
  ObjectReference ref = report_.reference;
  if (latency_ > 0.0) {
    // The command takes effect at t + tau: predict the pose there (constant velocity) and aim at
    // the reference of that time.
    const double tau = latency_;
    ref = trajectory_->Evaluate(d->time + tau);
    mjtNum quat[4] = {qpos[3], qpos[4], qpos[5], qpos[6]};
    const mjtNum w_B[3] = {w(0), w(1), w(2)};
    mju_quatIntegrate(quat, w_B, tau);
    pose_error(Vec3(qpos[0], qpos[1], qpos[2]) + tau * v, quat, ref, e_p, e_w);
  }
  // Eq. 3.17 on the object's coordinates.
  qacc_o_.head<3>() = ref.a_W - settings_.kv * (v - ref.v_W) - settings_.kp * e_p;
  qacc_o_.tail<3>() = ref.dw_B - settings_.kv * (w - ref.w_B) - settings_.kp * e_w;
  // The hand's accelerations from the rolling constraints: A_h q_h'' = -(A_o q_o'' + J_c' q').
  for (int k = 0; k < s_; ++k) A_h_.col(k) = Jc_.col(hand_dofs_[k]);
  A_o_ = Jc_.middleCols(object_dof_, 6);
  rhs_.noalias() = A_o_ * qacc_o_;
  rhs_ += Jdot_qdot_;
  lu_h_.Compute(A_h_);
  // A singular A_h (a finger motion that no constrained component sees, e.g. planar fingers whose
  // pad normal lies in the flexion plane) has no reference: say so instead of dividing by ~0.
  if (!(lu_h_.pivot_ratio() > kSingularHandJacobian)) return false;
  lu_h_.Solve(rhs_, qacc_h_);
  if (latency_ > 0.0) {
    // The reference velocities at t + tau (hand by the rolling constraints, eq. 3.12): the tendon
    // lengths move along them while the command holds.
    qvel_ref_.segment<3>(object_dof_) = ref.v_W;
    qvel_ref_.segment<3>(object_dof_ + 3) = ref.w_B;
    rhs_.noalias() = A_o_ * qvel_ref_.segment<6>(object_dof_);
    lu_h_.Solve(rhs_, qvel_ref_h_);
    for (int k = 0; k < s_; ++k) qvel_ref_(hand_dofs_[k]) = -qvel_ref_h_(k);
  }
  for (int k = 0; k < s_; ++k) qacc_(hand_dofs_[k]) = -qacc_h_(k);
  qacc_.segment<6>(object_dof_) = qacc_o_;
  return true;
}

void HandController::FillBarrierProblem() {
  const auto E = distribution_.ActiveInternalBasis();
  for (size_t j = 0; j < plugin_->contacts.size(); ++j) {
    const int o = jacobian_.row_offset(j);
    const int spin = o + jacobian_.row_count(j) - 1;  // component 5 is always the last row
    problem_.SetContact(static_cast<int>(j), fbar_p_.segment<3>(o), E.middleRows(o, 3), fbar_p_(spin),
                        E.row(spin));
  }
  for (int h = 0; h < r_; ++h) problem_.SetTendon(h, fbar_p_(s_ + h), E.row(s_ + h));
}

void HandController::CommandMotors(const mjModel* m, mjData* d) {
  report_.clamped_motors = 0;
  for (int h = 0; h < r_; ++h) {
    const int a = motor_[h];
    if (a < 0) continue;
    const TendonInstance& tendon = plugin_->tendons[h];
    const int id = tendon.config.tendon;
    const double t_star = fbar_(s_ + h);
    // Eq. 2.31 solved for the motor displacement: t = k_t (L - L0 - q) + d_t L' + t^.
    // With delay = period the command holds from t + tau: the tendon length predicted to then
    // along the reference velocities, L + tau J_t q'_r (J_t = -T^T; the measured L' would feed
    // the fingers' vibration back one period late, which destabilises the loop).
    const double length = latency_ > 0.0 ? d->ten_length[id] - latency_ * T_.col(h).dot(qvel_ref_) : d->ten_length[id];
    double q = length - tendon.law.rest_length -
               (t_star - tendon.law.preload - tendon.law.damping * d->ten_velocity[id]) / tendon.law.stiffness;
    if (m->actuator_ctrllimited[a]) {
      const double lo = m->actuator_ctrlrange[2 * a], hi = m->actuator_ctrlrange[2 * a + 1];
      if (q < lo || q > hi) {
        ++report_.clamped_motors;
        q = std::clamp(q, lo, hi);
      }
    }
    if (std::isfinite(q)) d->ctrl[a] = q;
  }
}

void HandController::Compute(const mjModel* m, mjData* d) {
  report_.time = d->time;
  report_.ok = true;
  report_.message.clear();
  jacobian_.Compute(m, d, Jc_);
  mj_fullM(m, M_.data(), d->qM);  // symmetric: MuJoCo's row-major layout reads the same
  bias_ = Eigen::Map<const Eigen::VectorXd>(d->qfrc_bias, nv_);
  qvel_ = Eigen::Map<const Eigen::VectorXd>(d->qvel, nv_);
  ComputeJdotQdot(m, d);
  if (!ComputeReferenceAccelerations(m, d)) {
    report_.ok = false;
    char text[kMessageCapacity];
    std::snprintf(text, sizeof(text),
                  "the hand Jacobian A_h is singular (pivot ratio %.2g): a finger can move without moving any "
                  "constrained contact component, so eq. 3.12 gives no reference; motors left unchanged",
                  lu_h_.pivot_ratio());
    report_.message.assign(text);
    return;
  }
  FB_.noalias() = M_ * qacc_;  // eq. 3.17
  FB_ += bias_;

  // Gbar = [G T] with G = J_c^T and T = -ten_J^T (eq. 2.32).
  G_ = Jc_.transpose();
  T_.setZero();
  for (int h = 0; h < r_; ++h) {
    const int id = plugin_->tendons[h].config.tendon;
    if (mj_isSparse(m)) {
      const int adr = d->ten_J_rowadr[id];
      for (int k = 0; k < d->ten_J_rownnz[id]; ++k) T_(d->ten_J_colind[adr + k], h) = -d->ten_J[adr + k];
    } else {
      for (int i = 0; i < nv_; ++i) T_(i, h) = -d->ten_J[id * nv_ + i];
    }
  }
  const DistributionStatus& status = distribution_.Update(G_, T_, K_, Kt_, Gamma_);
  if (!status.ok()) {
    report_.ok = false;
    report_.message = "force distribution failed";
    return;
  }
  if (!distribution_.ParticularSolution(FB_, fbar_p_).ok()) {  // eq. 2.36
    report_.ok = false;
    report_.message = "particular solution failed; motors left unchanged";
    return;
  }

  const int e = static_cast<int>(distribution_.active_dimension());
  if (e != problem_.num_internal()) {  // only when the rank changes (first update)
    problem_.Resize(static_cast<int>(plugin_->contacts.size()), r_, e);
    for (size_t j = 0; j < plugin_->contacts.size(); ++j) {
      const ContactConfig& c = plugin_->contacts[j].config;
      ContactLimits limits;
      limits.f_min = c.fmin;
      limits.f_max = c.fmax;
      limits.mu = c.spring.friction;
      limits.beta = settings_.beta;
      problem_.SetContactLimits(static_cast<int>(j), limits);
    }
    for (int h = 0; h < r_; ++h) {
      TendonLimits limits;
      limits.t_min = plugin_->tendons[h].config.tmin;
      limits.t_max = plugin_->tendons[h].config.tmax;
      problem_.SetTendonLimits(h, limits);
    }
    problem_.set_kappa(settings_.kappa);
    optimizer_.Resize(static_cast<int>(plugin_->contacts.size()), r_, e);
    y_ = Eigen::VectorXd::Zero(e);
  }
  report_.internal_dimension = e;
  FillBarrierProblem();
  if (settings_.internal == InternalForceMode::kOptimize) {
    if (!settings_.warm_start) y_.setZero();
    const BarrierResult& result = optimizer_.Solve(problem_, y_);
    y_ = result.y;
    report_.iterations = result.iterations;
    report_.optimizer_status = result.status;
    report_.commanded_margin = result.smallest_margin;
    report_.worst = result.worst;
  } else {
    y_.setZero();
    const BarrierMargin margin = optimizer_.Margin(problem_, y_);
    report_.iterations = 0;
    report_.commanded_margin = margin.value;
    report_.worst = margin.worst;
  }
  distribution_.Compose(fbar_p_, y_, fbar_);  // eq. 2.48
  if (!fbar_.allFinite()) {
    report_.ok = false;
    report_.message = "non-finite force request; motors left unchanged";
    return;
  }
  if (report_.commanded_margin < 0.0 && report_.worst.kind != BarrierConstraintKind::kNone) {
    const bool contact = report_.worst.kind == BarrierConstraintKind::kContactMaxForce ||
                         report_.worst.kind == BarrierConstraintKind::kContactMinNormal ||
                         report_.worst.kind == BarrierConstraintKind::kContactFriction;
    const std::string& name = contact ? plugin_->contacts[report_.worst.index].config.name
                                      : plugin_->tendons[report_.worst.index].config.name;
    // Formatted into the capacity reserved at Reset: no allocation in the control update.
    char text[kMessageCapacity];
    std::snprintf(text, sizeof(text), "infeasible force request: best effort violates %s of %s by %g N",
                  ToString(report_.worst.kind), name.c_str(), -report_.commanded_margin);
    report_.message.assign(text);
  }
  CommandMotors(m, d);
  ++report_.updates;
}

}  // namespace biomorph
