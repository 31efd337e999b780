#include "plugin/mujoco/implicit_integration.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "plugin/mujoco/contact_plugin.h"
#include "plugin/mujoco/mujoco_eigen.h"
#include "plugin/mujoco/tendon_plugin.h"
#include "plugin/physics/virtual_spring.h"

namespace biomorph {
namespace {

bool IsBiomorph(const mjModel* m, int instance, int contact_slot, int tendon_slot) {
  return m->plugin[instance] == contact_slot || m->plugin[instance] == tendon_slot;
}

void PluginSlots(int* contact_slot, int* tendon_slot) {
  *contact_slot = *tendon_slot = -2;
  int slot = -1;
  if (mjp_getPlugin(kContactPluginName, &slot)) *contact_slot = slot;
  slot = -1;
  if (mjp_getPlugin(kTendonPluginName, &slot)) *tendon_slot = slot;
}

std::string ElementName(const mjModel* m, int instance, int contact_slot) {
  const char* name = mj_id2name(m, mjOBJ_PLUGIN, instance);
  return std::string(m->plugin[instance] == contact_slot ? kContactPluginName : kTendonPluginName) + " \"" +
         (name ? name : "") + "\"";
}

// Adds the trees of `trees_to_add` not yet in element->trees.
void AddTree(const mjModel* m, int tree, ImplicitElement* element) {
  if (tree < 0) return;
  if (std::find(element->trees.begin(), element->trees.end(), tree) != element->trees.end()) return;
  element->trees.push_back(tree);
  element->column.push_back(element->columns);
  element->columns += m->tree_dofnum[tree];
}

int ColumnOf(const mjModel* m, const ImplicitElement& element, int dof) {
  const int tree = m->dof_treeid[dof];
  for (size_t t = 0; t < element.trees.size(); ++t) {
    if (element.trees[t] == tree) return element.column[t] + dof - m->tree_dofadr[tree];
  }
  return -1;
}

// Adds sign * R_Cf^T (linear velocity at p, angular velocity) Jacobian of `body` into J's rows.
void AddBodyJacobian(const mjModel* m, const mjData* d, const BodyAccess& access, const Mat3& R_Cf, const Vec3& p,
                     double sign, ImplicitElement* element) {
  if (!access.has_dofs) return;
  double* J = element->lin.J.data();
  const int columns = element->columns;
  if (access.free_root) {
    // Free joint: qvel = (v of the joint anchor, world; w, body axes): v_p = v + (R w) x (p - x)
    // = v - [p - x]_x R w.
    const int c0 = ColumnOf(m, *element, access.free_dof);
    const Mat3 R = ToMat3(d->xmat + 9 * access.body);
    const Vec3 r = p - ToVec3(d->xanchor + 3 * access.free_joint);
    Mat3 skew;
    skew << 0.0, -r(2), r(1), r(2), 0.0, -r(0), -r(1), r(0), 0.0;
    const Mat3 linear_w = R_Cf.transpose() * (-skew * R);
    const Mat3 angular_w = R_Cf.transpose() * R;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        J[i * columns + c0 + j] += sign * R_Cf(j, i);
        J[i * columns + c0 + 3 + j] += sign * linear_w(i, j);
        J[(3 + i) * columns + c0 + 3 + j] += sign * angular_w(i, j);
      }
    }
    return;
  }
  const int nv = static_cast<int>(m->nv);
  mjtNum* jacp = element->jac.data();
  mjtNum* jacr = jacp + 3 * nv;
  const mjtNum point[3] = {p(0), p(1), p(2)};
  mj_jac(m, d, jacp, jacr, point, access.body);
  const int tree = m->body_treeid[access.body];
  const int adr = m->tree_dofadr[tree], num = m->tree_dofnum[tree];
  const int c0 = ColumnOf(m, *element, adr);
  for (int k = 0; k < num; ++k) {
    const Vec3 lin(jacp[adr + k], jacp[nv + adr + k], jacp[2 * nv + adr + k]);
    const Vec3 ang(jacr[adr + k], jacr[nv + adr + k], jacr[2 * nv + adr + k]);
    const Vec3 lin_C = R_Cf.transpose() * lin, ang_C = R_Cf.transpose() * ang;
    for (int i = 0; i < 3; ++i) {
      J[i * columns + c0 + k] += sign * lin_C(i);
      J[(3 + i) * columns + c0 + k] += sign * ang_C(i);
    }
  }
}

// J's factored form (ImplicitFreeContact) for a contact between free roots: per tree, the sign
// of AddBodyJacobian (O: +1, F: -1), the body's rotation and the point's offset from the anchor.
void SetFreeForm(const mjData* d, const ContactModel& model, const Mat3& R_Cf, const Vec3& p,
                 ImplicitElement* element) {
  ImplicitFreeContact& free = element->lin.free;
  free.set = true;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) free.R_C[i * 3 + j] = R_Cf(i, j);
  }
  for (size_t t = 0; t < element->trees.size(); ++t) {
    const BodyAccess& access = model.access[element->free_access[t]];
    ImplicitFreeBody& body = free.body[t];
    body.sign = element->free_access[t] == 1 ? 1.0 : -1.0;
    for (int i = 0; i < 9; ++i) body.R[i] = d->xmat[9 * access.body + i];
    for (int i = 0; i < 3; ++i) body.r[i] = p(i) - d->xanchor[3 * access.free_joint + i];
  }
}

}  // namespace

Integration ReadIntegration(const mjModel* m, int instance) {
  int contact_slot, tendon_slot;
  PluginSlots(&contact_slot, &tendon_slot);
  auto value_of = [&](int i) {
    const char* v = mj_getPluginConfig(m, i, "integration");
    return std::string(v ? v : "");
  };
  const std::string own = value_of(instance);
  auto known = [](const std::string& v) { return v == "implicit" || v == "backward_euler" || v == "explicit"; };
  if (!own.empty() && !known(own)) {
    throw ConfigError(ConfigMessage("", ElementName(m, instance, contact_slot), "integration", own,
                                    "must be implicit, backward_euler or explicit"));
  }
  std::string governing = own;
  for (int j = 0; j < m->nplugin; ++j) {
    if (j == instance || !IsBiomorph(m, j, contact_slot, tendon_slot)) continue;
    const std::string other = value_of(j);
    if (other.empty() || !known(other)) continue;
    if (!own.empty() && other != own && j < instance) {
      throw ConfigError(ConfigMessage("", ElementName(m, instance, contact_slot), "integration", own,
                                      "conflicts with " + ElementName(m, j, contact_slot) + "'s \"" + other +
                                          "\" (one integration governs the model's biomorph instances)"));
    }
    if (governing.empty()) governing = other;
  }
  if (governing == "explicit") return Integration::kExplicit;
  return governing == "backward_euler" ? Integration::kBackwardEuler : Integration::kImplicit;
}

ImplicitElement MakeContactElement(const mjModel* m, const ContactModel& model) {
  ImplicitElement element;
  for (const BodyAccess& access : model.access) {
    if (access.has_dofs) AddTree(m, m->body_treeid[access.body], &element);
  }
  if (element.trees.empty()) return element;
  element.rows = 6;
  element.lin.J.assign(static_cast<size_t>(element.rows * element.columns), 0.0);
  element.free_form = true;
  for (size_t t = 0; t < element.trees.size(); ++t) {
    for (int a = 0; a < 2; ++a) {
      const BodyAccess& access = model.access[a];
      if (access.has_dofs && m->body_treeid[access.body] == element.trees[t]) {
        // Two bodies in one tree sum into the same columns: not the factored form.
        element.free_form = element.free_form && element.free_access[t] < 0 && access.free_root &&
                            m->tree_dofnum[element.trees[t]] == 6;
        element.free_access[t] = a;
      }
    }
  }
  if (!model.access[0].free_root || !model.access[1].free_root) element.jac.assign(6 * static_cast<size_t>(m->nv), 0.0);
  return element;
}

ImplicitElement MakeTendonElement(const mjModel* m, const TendonModel& model) {
  ImplicitElement element;
  const int id = model.config.tendon;
  const int adr = m->ten_J_rowadr[id];
  for (int k = 0; k < m->ten_J_rownnz[id]; ++k) AddTree(m, m->dof_treeid[m->ten_J_colind[adr + k]], &element);
  if (element.trees.empty()) return element;
  element.rows = 1;
  element.lin.J.assign(static_cast<size_t>(element.columns), 0.0);
  for (int k = 0; k < m->ten_J_rownnz[id]; ++k) {
    element.nonzero_column.push_back(ColumnOf(m, element, m->ten_J_colind[adr + k]));
  }
  if (model.config.motor >= 0) element.motor = &model.config;
  return element;
}

void LinearizeContact(const mjModel* m, const mjData* d, const ContactModel& model, const ContactOutputs& out,
                      bool separated, ImplicitElement* element) {
  if (element->rows == 0) return;
  ImplicitElementLinearization& lin = element->lin;
  lin.active = !separated && out.status != ContactStatus::kSingularChart && out.force.allFinite() &&
               out.p_WC.allFinite() && out.R_WC.allFinite();
  if (!lin.active) return;
  lin.rate_set = element->wants_rate && out.deflection_rate_set;
  for (int r = 0; r < 6; ++r) lin.rate[r] = lin.rate_set ? out.deflection_rate(r) : 0.0;
  // f = S (-K dx - D dv) + f^ on O (virtual_spring.h) with dx' = dv = J v to first order: the
  // rows' stiffness and damping are S K S and S D S; a slipping contact's tangential force sits on
  // its cone (no tangential stiffness or damping this step).
  const VirtualSpringParameters& p = model.config.spring;
  const Vec6 mask = ConstraintMask(p);
  for (int r = 0; r < 6; ++r) {
    const bool tangential = r < 2 && out.slipping;
    lin.stiffness[r] = tangential ? 0.0 : mask(r) * (r < 3 ? p.mu_t : p.mu_r);
    lin.damping[r] = tangential ? 0.0 : mask(r) * (r < 3 ? p.d_t : p.d_r);
  }
  // J: the velocity of O relative to F at the application point and their relative angular
  // velocity, in C_f (the spring's dv); between free roots its factored form, which the implicit
  // system reads instead of J.
  if (element->free_form) {
    SetFreeForm(d, model, out.R_WC, out.p_WC, element);
    return;
  }
  std::fill(lin.J.begin(), lin.J.end(), 0.0);
  AddBodyJacobian(m, d, model.access[1], out.R_WC, out.p_WC, 1.0, element);
  AddBodyJacobian(m, d, model.access[0], out.R_WC, out.p_WC, -1.0, element);
}

void LinearizeTendon(const mjModel* m, const mjData* d, const TendonModel& model, const TendonOutputs& out,
                     ImplicitElement* element) {
  if (element->rows == 0) return;
  ImplicitElementLinearization& lin = element->lin;
  // t = k_t s + d_t L' + t^ while taut (eq. 2.31): dt = k_t J_t dq + d_t J_t dv; slack: nothing.
  lin.active = out.tension > 0.0 && std::isfinite(out.tension);
  lin.stiffness[0] = model.law.stiffness;
  lin.damping[0] = model.law.damping;
  std::fill(lin.J.begin(), lin.J.end(), 0.0);
  const int adr = m->ten_J_rowadr[model.config.tendon];
  for (size_t k = 0; k < element->nonzero_column.size(); ++k) lin.J[element->nonzero_column[k]] += d->ten_J[adr + k];
  if (element->motor) element->motor_displacement = MotorDisplacement(m, d, *element->motor);
}

ImplicitIntegrator::ImplicitIntegrator(const mjModel* m, std::vector<const ImplicitElement*> elements,
                                       Integration form)
    : backward_euler_(form == Integration::kBackwardEuler) {
  std::vector<int> tree_block(m->ntree, -1);
  std::vector<int> sizes;
  std::vector<ImplicitElementPattern> patterns;
  for (const ImplicitElement* e : elements) {
    if (e->rows == 0) continue;
    ImplicitElementPattern pattern;
    pattern.rows = e->rows;
    for (int tree : e->trees) {
      if (tree_block[tree] < 0) {
        tree_block[tree] = static_cast<int>(block_tree_.size());
        block_tree_.push_back(tree);
        sizes.push_back(m->tree_dofnum[tree]);
      }
      pattern.blocks.push_back(tree_block[tree]);
    }
    patterns.push_back(pattern);
    elements_.push_back(e);
  }
  system_ = ImplicitSystem(sizes, patterns);
  if (backward_euler_) {
    for (size_t e = 0; e < elements_.size(); ++e) {
      if (!elements_[e]->motor) continue;
      motor_elements_.push_back(static_cast<int>(e));
      motor_lin_.push_back(system_.MakeLinearization(static_cast<int>(e)));
      motor_latched_.push_back(0.0);
    }
  }
  v_n_.assign(system_.dofs(), 0.0);
  dv_.assign(system_.dofs(), 0.0);
  qvel_delta_.assign(m->nv, 0.0);
}

void ImplicitIntegrator::Latch(const mjModel* m, const mjData* d) {
  // RK4 keeps the springs explicit: its velocity change is not h M^-1 f_n (the stages evaluate the
  // springs along the step), which (I.1) needs.
  if (m->opt.integrator == mjINT_RK4) {
    latched_ = false;
    pending_ = false;
    return;
  }
  h_ = m->opt.timestep;
  for (int b = 0; b < system_.blocks(); ++b) {
    const int tree = block_tree_[b];
    const int adr = m->tree_dofadr[tree], s = system_.block_size(b), o = system_.block_offset(b);
    for (int i = 0; i < s; ++i) v_n_[o + i] = d->qvel[adr + i];
    // M's block from MuJoCo's sparse lower triangle (row i: its ancestors' columns, the diagonal
    // last; all in the same tree).
    double* M = system_.MassBlock(b);
    for (int i = 0; i < s * s; ++i) M[i] = 0.0;
    for (int i = 0; i < s; ++i) {
      const int row = adr + i;
      for (int k = m->M_rowadr[row]; k < m->M_rowadr[row] + m->M_rownnz[row]; ++k) {
        const int j = m->M_colind[k] - adr;
        M[i * s + j] = d->M[k];
        M[j * s + i] = d->M[k];
      }
    }
  }
  for (size_t k = 0; k < motor_elements_.size(); ++k) {
    const ImplicitElement& element = *elements_[motor_elements_[k]];
    ImplicitElementLinearization& lin = motor_lin_[k];
    lin.active = element.lin.active;
    for (int r = 0; r < 6; ++r) {
      lin.stiffness[r] = element.lin.stiffness[r];
      lin.damping[r] = element.lin.damping[r];
    }
    std::copy(element.lin.J.begin(), element.lin.J.end(), lin.J.begin());
    motor_latched_[k] = element.motor_displacement;
  }
  latched_ = true;
  pending_ = true;
  latch_time_ = d->time;
}

void ImplicitIntegrator::Prepare() {
  if (!pending_) return;
  Assemble(elements_);
}

void ImplicitIntegrator::Assemble(const std::vector<const ImplicitElement*>& elements) {
  system_.Begin();
  for (size_t e = 0; e < elements.size(); ++e) {
    system_.AddElement(static_cast<int>(e), elements[e]->lin, h_, backward_euler_ ? v_n_.data() : nullptr);
  }
  factored_ = system_.Factor();
  pending_ = false;
}

void ImplicitIntegrator::Advance(const mjModel* m, mjData* d) {
  if (!latched_) return;
  Prepare();
  latched_ = false;
  if (!factored_) return;
  const double h = h_;
  for (int b = 0; b < system_.blocks(); ++b) {
    const int adr = m->tree_dofadr[block_tree_[b]], s = system_.block_size(b), o = system_.block_offset(b);
    for (int i = 0; i < s; ++i) dv_[o + i] = d->qvel[adr + i] - v_n_[o + i];
  }
  // backward_euler: a motor that moved over the step (the controller's command, written between
  // mj_step1 and mj_step2): the stretch's rate is L' - (q_end - q) / h, not L' = J v_n alone.
  for (size_t k = 0; k < motor_elements_.size(); ++k) {
    if (!motor_lin_[k].active) continue;
    const double moved = MotorDisplacement(m, d, *elements_[motor_elements_[k]]->motor) - motor_latched_[k];
    if (moved == 0.0 || !std::isfinite(moved)) continue;
    const double rate = -moved / h;
    system_.AddElementConstant(motor_elements_[k], motor_lin_[k], h, &rate);
  }
  system_.Solve(dv_.data(), dv_.data());
  for (double x : dv_) {
    if (!std::isfinite(x)) return;  // keep MuJoCo's step
  }
  for (int b = 0; b < system_.blocks(); ++b) {
    const int adr = m->tree_dofadr[block_tree_[b]], s = system_.block_size(b), o = system_.block_offset(b);
    for (int i = 0; i < s; ++i) {
      const double v = v_n_[o + i] + dv_[o + i];
      qvel_delta_[adr + i] = v - d->qvel[adr + i];
      d->qvel[adr + i] = v;
    }
  }
  // qpos was integrated with v_exp: move it by h (v - v_exp).
  mj_integratePos(m, d->qpos, qvel_delta_.data(), h);
}

void ImplicitIntegrator::CopyStateFrom(const ImplicitIntegrator& other) {
  system_ = other.system_;
  v_n_ = other.v_n_;
  motor_lin_ = other.motor_lin_;
  motor_latched_ = other.motor_latched_;
  latched_ = other.latched_;
  factored_ = other.factored_;
  latch_time_ = other.latch_time_;
  h_ = other.h_;
  // A latch not yet assembled is assembled here from the source's elements (this mjData's own
  // instances hold their own last evaluations, not the source's).
  pending_ = other.pending_;
  if (pending_) Assemble(other.elements_);
}

std::unique_ptr<ImplicitIntegrator> MakeImplicitIntegrator(const mjModel* m, const mjData* d, int owner,
                                                           const ImplicitElement* owner_element) {
  int contact_slot, tendon_slot;
  PluginSlots(&contact_slot, &tendon_slot);
  for (int j = owner + 1; j < m->nplugin; ++j) {
    if (IsBiomorph(m, j, contact_slot, tendon_slot)) return nullptr;  // not the last
  }
  const Integration form = ReadIntegration(m, owner);
  if (form == Integration::kExplicit) return nullptr;
  std::vector<const ImplicitElement*> elements;
  for (int j = 0; j < owner; ++j) {
    if (!d->plugin_data[j]) continue;
    if (m->plugin[j] == contact_slot) {
      elements.push_back(&reinterpret_cast<const ContactPlugin*>(d->plugin_data[j])->implicit_element());
    } else if (m->plugin[j] == tendon_slot) {
      elements.push_back(&reinterpret_cast<const TendonPlugin*>(d->plugin_data[j])->implicit_element());
    }
  }
  elements.push_back(owner_element);
  return std::make_unique<ImplicitIntegrator>(m, elements, form);
}

const ImplicitIntegrator* FindImplicitIntegrator(const mjModel* m, const mjData* d) {
  int contact_slot, tendon_slot;
  PluginSlots(&contact_slot, &tendon_slot);
  for (int j = static_cast<int>(m->nplugin) - 1; j >= 0; --j) {
    if (!IsBiomorph(m, j, contact_slot, tendon_slot) || !d->plugin_data[j]) continue;
    if (m->plugin[j] == contact_slot) return reinterpret_cast<const ContactPlugin*>(d->plugin_data[j])->integrator();
    return reinterpret_cast<const TendonPlugin*>(d->plugin_data[j])->integrator();
  }
  return nullptr;
}

ImplicitIntegrator* FindImplicitIntegrator(const mjModel* m, mjData* d) {
  return const_cast<ImplicitIntegrator*>(FindImplicitIntegrator(m, static_cast<const mjData*>(d)));
}

void PrepareImplicitStep(const mjModel* m, mjData* d) {
  if (ImplicitIntegrator* integrator = FindImplicitIntegrator(m, d)) integrator->Prepare();
}

}  // namespace biomorph
