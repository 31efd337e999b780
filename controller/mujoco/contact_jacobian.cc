#include "controller/mujoco/contact_jacobian.h"

#include <utility>

#include "plugin/physics/virtual_spring.h"

namespace biomorph {

ContactJacobian::ContactJacobian(const mjModel* m, std::vector<const ContactModel*> contacts)
    : contacts_(std::move(contacts)), nv_(m->nv) {
  for (const ContactModel* contact : contacts_) {
    const Vec6 mask = ConstraintMask(contact->config.spring);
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

void ContactJacobian::Compute(const mjModel* m, const mjData* d, const std::vector<ContactInput>& frames,
                              Eigen::Ref<Eigen::MatrixXd> Jc) {
  for (size_t j = 0; j < contacts_.size(); ++j) {
    const ContactModel& contact = *contacts_[j];
    const Vec3& p = frames[j].X_W_C.translation();
    const mjtNum point[3] = {p(0), p(1), p(2)};
    const auto R_W_C = frames[j].X_W_C.linear();  // columns: C_f's axes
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
