#include "controller/mujoco/control_update.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "plugin/mujoco/config.h"
#include "plugin/mujoco/contact_plugin.h"

namespace biomorph {
namespace {

std::string Fmt(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

// Smallest |pivot| / largest |pivot| of the LU of A_h accepted as regular (the default hand: ~1e-3;
// planar fingers with a soft-finger pad: ~1e-17).
constexpr double kSingularHandJacobian = 1e-10;

std::vector<BlockDiagonalLU::Block> HandJacobianBlocks(const mjModel* m, const std::vector<const ContactModel*>& contacts,
                                                       const ContactJacobian& jacobian,
                                                       const std::vector<int>& hand_dofs) {
  const int n = static_cast<int>(hand_dofs.size());
  std::vector<int> column_of_dof(m->nv, -1);
  for (int k = 0; k < n; ++k) column_of_dof[hand_dofs[k]] = k;
  internal::DisjointSets sets(n);
  std::vector<int> first_column(contacts.size(), -1);
  for (size_t j = 0; j < contacts.size(); ++j) {
    for (int side = 0; side < 2; ++side) {
      for (int b = contacts[j]->config.side[side].body; b > 0; b = m->body_parentid[b]) {
        for (int dof = m->body_dofadr[b]; dof < m->body_dofadr[b] + m->body_dofnum[b]; ++dof) {
          const int k = column_of_dof[dof];
          if (k < 0) continue;
          if (first_column[j] < 0) first_column[j] = k;
          sets.Join(k, first_column[j]);
        }
      }
    }
    if (first_column[j] < 0) return {};
  }
  std::vector<int> block_of_root(n, -1);
  std::vector<BlockDiagonalLU::Block> blocks;
  auto block_of = [&](int k) {
    const int root = sets.Find(k);
    if (block_of_root[root] < 0) {
      block_of_root[root] = static_cast<int>(blocks.size());
      blocks.emplace_back();
    }
    return block_of_root[root];
  };
  for (int k = 0; k < n; ++k) blocks[block_of(k)].cols.push_back(k);
  for (size_t j = 0; j < contacts.size(); ++j) {
    BlockDiagonalLU::Block& block = blocks[block_of(first_column[j])];
    const int offset = jacobian.row_offset(static_cast<int>(j));
    for (int i = offset; i < offset + jacobian.row_count(static_cast<int>(j)); ++i) block.rows.push_back(i);
  }
  for (const BlockDiagonalLU::Block& block : blocks) {
    if (block.rows.size() != block.cols.size()) return {};
  }
  return blocks;
}

// The object body the settings name, which must be a free body (ConfigError otherwise).
int ObjectBody(const mjModel* m, const ControllerSettings& settings, const std::string& path) {
  const int body = mj_name2id(m, mjOBJ_BODY, settings.object.c_str());
  if (body < 0) {
    throw ConfigError(ConfigMessage(path, kControllerElement, "object", settings.object, "is not a body of the model"));
  }
  if (m->body_jntnum[body] != 1 || m->jnt_type[m->body_jntadr[body]] != mjJNT_FREE) {
    throw ConfigError(ConfigMessage(path, kControllerElement, "object", settings.object,
                                    "must be a free body (one <freejoint/>)"));
  }
  return body;
}

// The column of `dof` among `columns` (ascending).
int ColumnOf(const std::vector<int>& columns, int dof) {
  return static_cast<int>(std::lower_bound(columns.begin(), columns.end(), dof) - columns.begin());
}

// The force distribution's options: the object's six coordinates (their columns) as the hub of
// the normal equations (the fingers couple to each other only through it; force_distribution.h),
// and the internal-force basis the settings ask for.
ForceDistributionOptions DistributionOptions(const mjModel* m, int object_body, const std::vector<int>& columns,
                                             InternalBasis basis) {
  ForceDistributionOptions options;
  options.basis = basis == InternalBasis::kBanded ? ForceDistributionBasis::kBanded : ForceDistributionBasis::kOrthonormal;
  const int column = ColumnOf(columns, m->jnt_dofadr[m->body_jntadr[object_body]]);
  for (int k = 0; k < 6; ++k) options.hub_coordinates.push_back(column + k);
  return options;
}

std::vector<const ContactModel*> ContactModels(const Plant& plant, const mjData* d) {
  std::vector<const ContactModel*> out;
  for (int j = 0; j < plant.num_contacts(); ++j) out.push_back(plant.contact(d, j).constants);
  return out;
}

std::vector<const TendonModel*> TendonModels(const Plant& plant, const mjData* d) {
  std::vector<const TendonModel*> out;
  for (int h = 0; h < plant.num_tendons(); ++h) out.push_back(plant.tendon(d, h).constants);
  return out;
}

// The object's pose error at position p, orientation quat against the reference: position in the
// world, rotation vector of R_r^T R in the body frame (as MuJoCo's mj_differentiatePos does).
void PoseError(const Vec3& p, const mjtNum quat[4], const ObjectReference& ref, Vec3* e_p, Vec3* e_w) {
  const Eigen::Quaterniond quat_r(ref.X_WO.linear());
  mjtNum q_r[4] = {quat_r.w(), quat_r.x(), quat_r.y(), quat_r.z()}, q_r_inv[4], dq[4], e_r[3];
  mju_negQuat(q_r_inv, q_r);
  mju_mulQuat(dq, q_r_inv, quat);
  mju_quat2Vel(e_r, dq, 1.0);
  *e_p = p - ref.X_WO.translation();
  *e_w = Vec3(e_r[0], e_r[1], e_r[2]);
}

}  // namespace

ControlUpdate::ControlUpdate(const mjModel* m, const ControllerSettings& settings, const std::string& model_path)
    : m_(m),
      scratch_(MakeData(m)),
      object_body_(ObjectBody(m, settings, model_path)),
      hand_(SelectHand(m, scratch_.get(), Plant(m), object_body_, model_path)),
      plant_(Plant(m).Subset(hand_.contacts, hand_.tendons)),
      contacts_(ContactModels(plant_, scratch_.get())),
      tendons_(TendonModels(plant_, scratch_.get())),
      settings_(settings),
      n_(static_cast<int>(hand_.dofs.size())),
      s_(0),
      r_(plant_.num_tendons()),
      q_(0),
      jacobian_(m, contacts_, hand_.dofs),
      distribution_(n_, jacobian_.rows(), plant_.num_tendons(), [&] {
        int q = 0;
        for (const TendonModel* t : tendons_) q += t->config.motor >= 0;
        return q;
      }(), DistributionOptions(m, object_body_, hand_.dofs, settings.basis)) {
  const std::string& path = model_path;
  s_ = jacobian_.rows();
  object_joint_ = m->body_jntadr[object_body_];
  object_dof_ = m->jnt_dofadr[object_joint_];
  object_qpos_ = m->jnt_qposadr[object_joint_];
  object_column_ = ColumnOf(hand_.dofs, object_dof_);
  for (int k = 0; k < n_; ++k) {
    const int dof = hand_.dofs[k];
    if (dof >= object_dof_ && dof < object_dof_ + 6) continue;
    hand_dofs_.push_back(dof);
    hand_columns_.push_back(k);
  }
  if (s_ != static_cast<int>(hand_dofs_.size())) {
    // Eq. 3.12 needs a square hand Jacobian (u = D for every finger). A point contact (3 rows
    // instead of a rolling contact's 4) is the likely cause and is named.
    for (const ContactModel* contact : contacts_) {
      if (contact->config.spring.type != ContactType::kPoint) continue;
      throw ConfigError(ConfigMessage(
          path, contact->config.element, "type", "point",
          "leaves a non-square hand Jacobian: a point contact constrains 3 components (no spin), and the "
          "contacts together constrain " + std::to_string(s_) + " but the hand has " +
              std::to_string(hand_dofs_.size()) +
              " degrees of freedom (the reference by the rolling constraints, eqs. 3.12-3.16, needs them "
              "equal): use type=rolling there"));
    }
    throw ConfigError(ConfigMessage(
        path, kControllerElement, "object", settings_.object,
        "leaves a non-square hand Jacobian: the contacts constrain " + std::to_string(s_) +
            " components but the hand holding it (the moving bodies biomorph contacts join to it) has " +
            std::to_string(hand_dofs_.size()) +
            " degrees of freedom (the reference by the rolling constraints, eqs. 3.12-3.16, needs them equal)"));
  }
  if (!(settings_.rate > 0.0)) {
    throw ConfigError(ConfigMessage(path, kControllerElement, "rate", Fmt(settings_.rate), "must be positive"));
  }
  if (settings_.warm_start_order < 0 || settings_.warm_start_order > InternalForceHistory::kMaxOrder) {
    throw ConfigError(ConfigMessage(path, kControllerElement, "warm_start_order",
                                    std::to_string(settings_.warm_start_order), "must be 0, 1 or 2"));
  }
  latency_ = settings_.delay == CommandDelay::kPeriod ? 1.0 / settings_.rate : 0.0;
  try {
    trajectory_ = MakeObjectTrajectory(settings_, RigidTransform::Identity());  // validates the choice
  } catch (const std::invalid_argument& error) {
    throw ConfigError(ConfigLocation(path, kControllerElement, "") + ": " + error.what());
  }

  // Motors (eq. 2.30): one row of Gamma per motorised tendon.
  motor_.assign(r_, -1);
  std::vector<int> motor_row(r_, -1);
  for (int h = 0; h < r_; ++h) {
    const TendonModel& tendon = *tendons_[h];
    if (tendon.config.motor < 0) continue;
    if (!(tendon.law.stiffness > 0.0)) {
      throw ConfigError(ConfigMessage(path, tendon.config.element, "stiffness", Fmt(tendon.law.stiffness),
                                      "must be positive for a motorised tendon under the controller"));
    }
    motor_[h] = tendon.config.motor;
    motor_row[h] = q_++;
  }

  // Constant stiffness matrices (eqs. 2.16, 2.28) and motor map.
  K_ = Eigen::MatrixXd::Zero(s_, s_);
  for (size_t j = 0; j < contacts_.size(); ++j) {
    const VirtualSpringParameters& spring = contacts_[j]->config.spring;
    for (int i = jacobian_.row_offset(j); i < jacobian_.row_offset(j) + jacobian_.row_count(j); ++i) {
      K_(i, i) = jacobian_.component(i) < 3 ? spring.mu_t : spring.mu_r;
      if (!(K_(i, i) > 0.0)) {
        throw ConfigError(ConfigMessage(path, contacts_[j]->config.element, "stiffness", Fmt(K_(i, i)),
                                        "must be positive under the controller (Kbar must be invertible)"));
      }
    }
  }
  Kt_ = Eigen::MatrixXd::Zero(r_, r_);
  Gamma_ = Eigen::MatrixXd::Zero(q_, r_);
  for (int h = 0; h < r_; ++h) {
    Kt_(h, h) = tendons_[h]->law.stiffness;
    if (!(Kt_(h, h) > 0.0)) {
      throw ConfigError(ConfigMessage(path, tendons_[h]->config.element, "stiffness", Fmt(Kt_(h, h)),
                                      "must be positive under the controller (Kbar must be invertible)"));
    }
    if (motor_row[h] >= 0) Gamma_(motor_row[h], h) = 1.0;
  }

  // Workspace.
  Jc_.resize(s_, n_);
  qacc_.setZero(m->nv);  // zero off the hand's dofs: M q'' then has no other bodies' terms
  Mqacc_.resize(m->nv);
  qacc_o_.resize(6);
  rhs_.resize(s_);
  qacc_h_.resize(s_);
  qvel_ref_h_.resize(s_);
  fbar_p_.resize(s_ + r_);
  fbar_.resize(s_ + r_);
  internal_.setZero(s_ + r_);
  internal_history_ = InternalForceHistory(s_ + r_);
  cacc_bias_.setZero(6 * m->nbody);  // the static bodies' stay zero
  const std::vector<BlockDiagonalLU::Block> blocks = HandJacobianBlocks(m, contacts_, jacobian_, hand_dofs_);
  lu_h_ = blocks.empty() ? BlockDiagonalLU::Dense(s_) : BlockDiagonalLU(s_, blocks);
  problem_.Resize(static_cast<int>(contacts_.size()), r_, 0);
  y_.resize(0);
  report_.message.reserve(kReportMessageCapacity);
  result_ = MakeReferenceResult();
}

void ControlUpdate::Reset(const Eigen::VectorXd& qpos) {
  RigidTransform X_WO = RigidTransform::Identity();
  const double* q = qpos.data() + object_qpos_;
  X_WO.translation() = Vec3(q[0], q[1], q[2]);
  X_WO.linear() = Eigen::Quaterniond(q[3], q[4], q[5], q[6]).normalized().toRotationMatrix();
  trajectory_ = MakeObjectTrajectory(settings_, X_WO);
  y_.setZero();
  internal_history_.Clear();
  report_ = ControlReport{};
  report_.message.reserve(kReportMessageCapacity);
  report_.reference.X_WO = X_WO;  // until the first update: the start pose, at rest
  last_reference_ = &result_;
}

bool ControlUpdate::ComputeJdotQdot(const ControlInputs& in, ReferenceResult* out) {
  // In closed form (ContactJacobian::VelocityRate): the bodies' velocities (MuJoCo's cvel) and their
  // velocity-product accelerations from MuJoCo's com-based quantities at the inputs' state (the
  // ones J_c was formed from), the contact frames' motion as the plugin reported it; over the
  // hand's trees only.
  VelocityProductAccelerations(m_, in.cdof_dot.data(), in.qvel.data(), in.trees, cacc_bias_.data());
  jacobian_.VelocityRate(in.cvel.data(), in.subtree_com.data(), cacc_bias_.data(), in.contacts, out->Jdot_qdot);
  // Where Montana's map failed (ContactView::status) the plugin holds the anchors, and the frame
  // moves with the bodies alone, as the plugin integrates it; a non-finite state gives no reference.
  return out->Jdot_qdot.allFinite();
}

bool ControlUpdate::ComputeReferenceAccelerations(const ControlInputs& in, ReferenceResult* out) {
  const Vec3 v = in.qvel.segment<3>(object_dof_);
  const Vec3 w = in.qvel.segment<3>(object_dof_ + 3);
  const ObjectReference& ref = out->target;
  const Vec3& e_p = out->e_p;
  const Vec3& e_w = out->e_w;
  // Eq. 3.17 on the object's coordinates.
  qacc_o_.head<3>() = ref.a_W - settings_.kv * (v - ref.v_W) - settings_.kp * e_p;
  qacc_o_.tail<3>() = ref.dw_B - settings_.kv * (w - ref.w_B) - settings_.kp * e_w;
  // The hand's accelerations from the rolling constraints: A_h q_h'' = -(A_o q_o'' + J_c' q').
  // A_h and A_o from G = J_c^T: A_h's column k is G's row of hand dof k (read from G by the
  // factorisation, not formed), A_o = G's object rows^T.
  const Eigen::MatrixXd& G = out->G;
  const auto A_o = G.middleRows(object_column_, 6).transpose();
  rhs_.noalias() = A_o * qacc_o_;
  rhs_ += out->Jdot_qdot;
  lu_h_.ComputeFrom([&](Eigen::Index i, Eigen::Index k) { return G(hand_columns_[k], i); });
  // A singular A_h (a finger motion that no constrained component sees, e.g. planar fingers whose
  // pad normal lies in the flexion plane) has no reference: say so instead of dividing by ~0.
  if (!(lu_h_.pivot_ratio() > kSingularHandJacobian)) return false;
  lu_h_.Solve(rhs_, qacc_h_);
  if (latency_ > 0.0) {
    // The reference velocities at t + tau (hand by the rolling constraints, eq. 3.12): the tendon
    // lengths move along them while the command holds.
    Eigen::VectorXd& qvel_ref = out->qvel_ref;
    qvel_ref.segment<3>(object_column_) = ref.v_W;
    qvel_ref.segment<3>(object_column_ + 3) = ref.w_B;
    rhs_.noalias() = A_o * qvel_ref.segment<6>(object_column_);
    lu_h_.Solve(rhs_, qvel_ref_h_);
    for (int k = 0; k < s_; ++k) qvel_ref(hand_columns_[k]) = -qvel_ref_h_(k);
  }
  for (int k = 0; k < s_; ++k) qacc_(hand_dofs_[k]) = -qacc_h_(k);
  qacc_.segment<6>(object_dof_) = qacc_o_;
  return true;
}

void ControlUpdate::FillBarrierProblem() {
  const auto E = distribution_.ActiveInternalBasis();
  // Widens [begin, end) (empty when begin == end) to the columns row i of E is nonzero in (all of
  // them for the orthonormal basis).
  auto widen = [this](int i, int* begin, int* end) {
    const int b = static_cast<int>(distribution_.internal_column_begin(i));
    const int e = static_cast<int>(distribution_.internal_column_end(i));
    if (e <= b) return;
    *begin = *end > *begin ? std::min(*begin, b) : b;
    *end = std::max(*end, e);
  };
  for (size_t j = 0; j < contacts_.size(); ++j) {
    const int o = jacobian_.row_offset(j);
    const int spin = jacobian_.spin_row(static_cast<int>(j));
    int begin = 0, end = 0;
    for (int k = 0; k < 3; ++k) widen(o + k, &begin, &end);
    if (spin >= 0) {
      widen(spin, &begin, &end);
      problem_.SetContact(static_cast<int>(j), fbar_p_.segment<3>(o), E.middleRows(o, 3), fbar_p_(spin),
                          E.row(spin));
    } else {  // a point contact transmits no spin moment: m = 0 in sigma_3 (eq. 3.22)
      problem_.SetContact(static_cast<int>(j), fbar_p_.segment<3>(o), E.middleRows(o, 3), 0.0,
                          Eigen::RowVectorXd::Zero(E.cols()));
    }
    problem_.SetContactColumns(static_cast<int>(j), begin, end);
  }
  for (int h = 0; h < r_; ++h) {
    problem_.SetTendon(h, fbar_p_(s_ + h), E.row(s_ + h));
    problem_.SetTendonColumns(h, static_cast<int>(distribution_.internal_column_begin(s_ + h)),
                              static_cast<int>(distribution_.internal_column_end(s_ + h)));
  }
  // The metric of y: the banded basis's Gram matrix (the optimizer's steps and its margin phase's
  // ball then do not depend on the basis); none for the orthonormal one.
  if (distribution_.banded_basis()) {
    problem_.SetInternalMetric(distribution_.InternalGram());
  } else if (problem_.has_internal_metric()) {
    problem_.ClearInternalMetric();
  }
}

void ControlUpdate::CommandMotors(const ControlInputs& in, const Eigen::VectorXd& qvel_ref, ControlCommand* command) {
  report_.clamped_motors = 0;
  for (int h = 0; h < r_; ++h) {
    const int a = motor_[h];
    if (a < 0) continue;
    const ElasticTendonParameters& law = tendons_[h]->law;
    const double t_star = fbar_(s_ + h);
    // Eq. 2.31 solved for the motor displacement: t = k_t (L - L0 - q) + d_t L' + t^.
    // With a latency the command holds from t + tau: the tendon length predicted to then along
    // the reference velocities, L + tau J_t q'_r (J_t = -T^T; the measured L' would feed the
    // fingers' vibration back one period late, which destabilises the loop).
    const double length =
        latency_ > 0.0 ? in.tendon_length(h) - latency_ * in.T.col(h).dot(qvel_ref) : in.tendon_length(h);
    double q = length - law.rest_length - (t_star - law.preload - law.damping * in.tendon_velocity(h)) / law.stiffness;
    if (m_->actuator_ctrllimited[a]) {
      const double lo = m_->actuator_ctrlrange[2 * a], hi = m_->actuator_ctrlrange[2 * a + 1];
      if (q < lo || q > hi) {
        ++report_.clamped_motors;
        q = std::clamp(q, lo, hi);
      }
    }
    if (std::isfinite(q)) command->motor(h) = q;
  }
}

const char* ToString(ControlIssue issue) {
  switch (issue) {
    case ControlIssue::kNone: return "none";
    case ControlIssue::kInfeasible: return "infeasible";
    case ControlIssue::kSingularHand: return "singular_hand";
    case ControlIssue::kDistribution: return "distribution";
    case ControlIssue::kNonFinite: return "non_finite";
  }
  return "?";
}

void ControlUpdate::Fail(ControlIssue issue, const char* message, ControlCommand* command) {
  report_.ok = false;
  report_.issue = issue;
  report_.message.assign(message);
  command->motor.setConstant(std::numeric_limits<double>::quiet_NaN());
  internal_history_.Interrupt();  // this update chose no forces: the next extrapolates from the last that did
}

const Eigen::MatrixXd& ControlUpdate::Jc() const {
  Jc_ = last_reference_->G.transpose();
  return Jc_;
}

ReferenceResult ControlUpdate::MakeReferenceResult() const {
  ReferenceResult out;
  out.G.setZero(n_, s_);
  out.Jdot_qdot.setZero(s_);
  out.FB.setZero(n_);
  out.qvel_ref.setZero(n_);
  out.report.message.reserve(kReportMessageCapacity);
  return out;
}

void ControlUpdate::Compute(const ControlInputs& in, ControlCommand* command) {
  Reference(in, &result_);
  Distribute(in, &result_, command);
}

void ControlUpdate::Reference(const ControlInputs& in, ReferenceResult* out) {
  BeginReference(in, out);
  ReferenceKinematics(in, out);
}

void ControlUpdate::Distribute(const ControlInputs& in, ReferenceResult* ref, ControlCommand* command) {
  ReferenceDynamics(in, ref);
  Factor(in, *ref);
  Finish(in, *ref, command);
}

void ControlUpdate::EndReference(const ControlInputs& in, ReferenceResult* out) {
  ReferenceKinematics(in, out);
  ReferenceDynamics(in, out);
}

void ControlUpdate::BeginReference(const ControlInputs& in, ReferenceResult* out) {
  ControlReport& report = out->report;
  report.time = in.time;
  report.ok = true;
  report.issue = ControlIssue::kNone;
  report.message.clear();
  // The reference at in.time and the measured pose error there.
  report.reference = trajectory_->Evaluate(in.time);
  const double* qpos = in.qpos.data() + object_qpos_;
  PoseError(Vec3(qpos[0], qpos[1], qpos[2]), qpos + 3, report.reference, &out->e_p, &out->e_w);
  report.position_error = out->e_p.norm();
  report.orientation_error = out->e_w.norm();
  out->target = report.reference;
  if (latency_ > 0.0) {
    // The command takes effect at t + tau: predict the pose there (constant velocity) and aim at
    // the reference of that time.
    const double tau = latency_;
    const Vec3 v = in.qvel.segment<3>(object_dof_);
    const mjtNum w_B[3] = {in.qvel(object_dof_ + 3), in.qvel(object_dof_ + 4), in.qvel(object_dof_ + 5)};
    out->target = trajectory_->Evaluate(in.time + tau);
    mjtNum quat[4] = {qpos[3], qpos[4], qpos[5], qpos[6]};
    mju_quatIntegrate(quat, w_B, tau);
    PoseError(Vec3(qpos[0], qpos[1], qpos[2]) + tau * v, quat, out->target, &out->e_p, &out->e_w);
  }
  // Gbar = [G T] with G = J_c^T (eq. 2.32) and T = -ten_J^T, at the inputs' state: out->G's entries
  // off J_c's pattern are zero since MakeReferenceResult, so only the pattern is written.
  jacobian_.UpdateTransposed(in.cdof.data(), in.subtree_com.data(), in.contacts, out->G);
}

void ControlUpdate::Factor(const ControlInputs& in, const ReferenceResult& ref) {
  // K_, Kt_ and Gamma_ are the update's constants: once the distribution has accepted them, only
  // the geometry changes.
  factor_status_ = distribution_.constants_accepted() ? distribution_.UpdateGeometry(ref.G, in.T)
                                                       : distribution_.Update(ref.G, in.T, K_, Kt_, Gamma_);
}

void ControlUpdate::ReferenceKinematics(const ControlInputs& in, ReferenceResult* out) {
  if (!ComputeJdotQdot(in, out)) {
    ControlReport& report = out->report;
    report.ok = false;
    report.issue = ControlIssue::kNonFinite;
    report.message.assign("non-finite J_c' q' (the state's velocities); motors left unchanged");
  }
}

void ControlUpdate::ReferenceDynamics(const ControlInputs& in, ReferenceResult* out) {
  ControlReport& report = out->report;
  if (!report.ok) return;  // the kinematics failed: no J_c' q'
  if (!ComputeReferenceAccelerations(in, out)) {
    char text[kReportMessageCapacity];
    std::snprintf(text, sizeof(text),
                  "the hand Jacobian A_h is singular (pivot ratio %.2g): a finger can move without moving any "
                  "constrained contact component, so eq. 3.12 gives no reference; motors left unchanged",
                  lu_h_.pivot_ratio());
    report.ok = false;
    report.issue = ControlIssue::kSingularHand;
    report.message.assign(text);
    return;
  }
  // Eq. 3.17: FB = M q'' + bias, M q'' on the inputs' M in MuJoCo's sparse layout (no n x n matrix
  // is formed), over the hand's rows.
  internal::MultiplyMassRows(m_, in.M.data(), hand_.dofs, qacc_.data(), Mqacc_.data());
  for (int k = 0; k < n_; ++k) out->FB(k) = Mqacc_(hand_.dofs[k]) + in.bias(hand_.dofs[k]);
}

void ControlUpdate::Finish(const ControlInputs& in, const ReferenceResult& ref, ControlCommand* command) {
  last_reference_ = &ref;
  report_.time = ref.report.time;
  ++report_.attempts;
  report_.ok = ref.report.ok;
  report_.issue = ref.report.issue;
  report_.message.assign(ref.report.message);
  report_.reference = ref.report.reference;
  report_.position_error = ref.report.position_error;
  report_.orientation_error = ref.report.orientation_error;
  command->motor.setConstant(std::numeric_limits<double>::quiet_NaN());
  if (!report_.ok) return;  // the reference failed: its message stands, the motors are left alone
  const DistributionStatus& status = factor_status_;
  if (!status.ok()) {
    Fail(status.code == DistributionCode::kGbarRankDeficient ? ControlIssue::kSingularHand : ControlIssue::kDistribution,
         status.code == DistributionCode::kGbarRankDeficient
             ? "Gbar = [G T] is rank deficient: some motion is resisted by no contact and no tendon; motors left unchanged"
             : "force distribution failed; motors left unchanged",
         command);
    return;
  }
  if (!distribution_.ParticularSolution(ref.FB, fbar_p_).ok()) {  // eq. 2.36
    Fail(ControlIssue::kDistribution, "particular solution failed; motors left unchanged", command);
    return;
  }

  const int e = static_cast<int>(distribution_.active_dimension());
  if (e != problem_.num_internal()) {  // only when the rank changes (first update)
    problem_.Resize(static_cast<int>(contacts_.size()), r_, e);
    for (size_t j = 0; j < contacts_.size(); ++j) {
      const ContactConfig& c = contacts_[j]->config;
      ContactLimits limits;
      limits.f_min = c.fmin;
      limits.f_max = c.fmax;
      limits.mu = c.spring.friction;
      limits.beta = settings_.beta;
      problem_.SetContactLimits(static_cast<int>(j), limits);
    }
    for (int h = 0; h < r_; ++h) {
      TendonLimits limits;
      limits.t_min = tendons_[h]->config.tmin;
      limits.t_max = tendons_[h]->config.tmax;
      problem_.SetTendonLimits(h, limits);
    }
    problem_.set_kappa(settings_.kappa);
    optimizer_.Resize(static_cast<int>(contacts_.size()), r_, e);
    y_ = Eigen::VectorXd::Zero(e);
  }
  report_.internal_dimension = e;
  FillBarrierProblem();
  // The optimizer's certificate that no force set satisfies every bound (NaN: none).
  double max_min_margin = std::numeric_limits<double>::quiet_NaN();
  if (settings_.internal == InternalForceMode::kOptimize) {
    // The warm start: the last updates' internal forces E y extrapolated to this update
    // (warm_start_order, controller/optimizer/warm_start.h) and taken into this update's basis (the
    // Kbar^-1-orthogonal projection onto range(E)), so that a basis that turned between the updates
    // still starts the optimizer where the forces are heading. The barrier cost is finite and
    // convex everywhere (barrier_function.h), so a start that overshoots, even past a bound, costs
    // Newton steps and never the minimiser.
    if (settings_.warm_start) {
      internal_history_.Predict(settings_.warm_start_order, internal_);
      distribution_.InternalCoordinates(internal_, y_);
    } else {
      y_.setZero();
    }
    const BarrierResult& result = optimizer_.Solve(problem_, y_);
    y_ = result.y;
    report_.iterations = result.iterations;
    report_.optimizer_status = result.status;
    report_.commanded_margin = result.smallest_margin;
    report_.worst = result.worst;
    max_min_margin = result.max_min_margin;
  } else {
    y_.setZero();
    const BarrierMargin margin = optimizer_.Margin(problem_, y_);
    report_.iterations = 0;
    report_.commanded_margin = margin.value;
    report_.worst = margin.worst;
  }
  distribution_.Compose(fbar_p_, y_, fbar_);  // eq. 2.48
  if (!fbar_.allFinite()) {
    Fail(ControlIssue::kNonFinite, "non-finite force request; motors left unchanged", command);
    return;
  }
  internal_ = fbar_ - fbar_p_;
  internal_history_.Push(internal_);
  if (report_.commanded_margin < 0.0 && report_.worst.kind != BarrierConstraintKind::kNone) {
    const bool contact = report_.worst.kind == BarrierConstraintKind::kContactMaxForce ||
                         report_.worst.kind == BarrierConstraintKind::kContactMinNormal ||
                         report_.worst.kind == BarrierConstraintKind::kContactFriction;
    const std::string& name = contact ? contacts_[report_.worst.index]->config.name
                                      : tendons_[report_.worst.index]->config.name;
    // Formatted into the capacity reserved at Reset: no allocation in the control update, and the
    // name capped so that the message is always whole.
    char text[kReportMessageCapacity];
    if (std::isfinite(max_min_margin)) {
      std::snprintf(text, sizeof(text),
                    "infeasible force request (no force set holds every bound: max-min margin %g N): best effort "
                    "violates %s of %.60s by %g N",
                    max_min_margin, ToString(report_.worst.kind), name.c_str(), -report_.commanded_margin);
    } else {
      std::snprintf(text, sizeof(text), "infeasible force request: best effort violates %s of %.100s by %g N",
                    ToString(report_.worst.kind), name.c_str(), -report_.commanded_margin);
    }
    report_.message.assign(text);
    report_.issue = ControlIssue::kInfeasible;
  }
  CommandMotors(in, ref.qvel_ref, command);
  ++report_.updates;
}

}  // namespace biomorph
