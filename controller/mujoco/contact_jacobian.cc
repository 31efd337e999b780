#include "controller/mujoco/contact_jacobian.h"

#include "plugin/mujoco/state_layout.h"
#include "plugin/physics/virtual_spring.h"

namespace biomorph {

ContactJacobian::ContactJacobian(const mjModel* m, const PluginInstance& plugin)
    : plugin_(&plugin), nv_(m->nv) {
  for (const ContactInstance& contact : plugin.contacts) {
    const Vec6 mask = ConstraintMask(contact.config.spring);
    offset_.push_back(rows_);
    int count = 0;
    for (int k = 0; k < 6; ++k) {
      if (mask(k) != 0.0) {
        component_.push_back(k);
        ++count;
      }
    }
    count_.push_back(count);
    rows_ += count;
  }
  jacp_f_.resize(3, nv_);
  jacr_f_.resize(3, nv_);
  jacp_o_.resize(3, nv_);
  jacr_o_.resize(3, nv_);
}

void ContactJacobian::Compute(const mjModel* m, const mjData* d, Eigen::Ref<Eigen::MatrixXd> Jc) {
  for (size_t j = 0; j < plugin_->contacts.size(); ++j) {
    const ContactInstance& contact = plugin_->contacts[j];
    const mjtNum* state = d->userdata + layout::ContactOffset(static_cast<int>(j));
    const mjtNum* point = state + layout::kFrameOrigin;
    // Row-major rotation whose columns are C_f's axes.
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_W_C(
        state + layout::kFrameRotation);
    mj_jac(m, d, jacp_f_.data(), jacr_f_.data(), point, contact.config.side[0].body);
    mj_jac(m, d, jacp_o_.data(), jacr_o_.data(), point, contact.config.side[1].body);
    jacp_o_ -= jacp_f_;  // relative: O's point velocity minus F's
    jacr_o_ -= jacr_f_;
    for (int i = offset_[j]; i < offset_[j] + count_[j]; ++i) {
      const int k = component_[i];
      if (k < 3) {
        Jc.row(i).noalias() = R_W_C.col(k).transpose() * jacp_o_;
      } else {
        Jc.row(i).noalias() = R_W_C.col(k - 3).transpose() * jacr_o_;
      }
    }
  }
}

}  // namespace biomorph
