// The contact's linearization between free bodies (plugin/mujoco/implicit_integration.cc,
// LinearizeContact) hands the implicit system J's factored form instead of J; the system assembles A
// from it (tests/plugin/implicit_step_test.cc checks that assembly against J). Here the form the
// adapter builds is checked against the J it replaces: on the default hand after 60 steps, each
// contact's element linearized with the form off (AddBodyJacobian's J) must equal
//   J_x = s_x [[R_C^T, -R_C^T [r_x]_x R_x], [0, R_C^T R_x]]
// rebuilt from the form, block by block, to round-off.
#include <cmath>

#include <gtest/gtest.h>

#include "plugin/mujoco/contact_plugin.h"
#include "plugin/mujoco/implicit_integration.h"
#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

// J (6 x columns, row-major) from the factored form, for the element's trees in order.
std::vector<double> JacobianOfForm(const ImplicitElement& element) {
  std::vector<double> J(static_cast<size_t>(6 * element.columns), 0.0);
  const ImplicitFreeContact& form = element.lin.free;
  const Mat3 R_C = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(form.R_C);
  for (size_t t = 0; t < element.trees.size(); ++t) {
    const ImplicitFreeBody& body = form.body[t];
    const Mat3 R = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(body.R);
    Mat3 skew;
    skew << 0.0, -body.r[2], body.r[1], body.r[2], 0.0, -body.r[0], -body.r[1], body.r[0], 0.0;
    const Mat3 linear_w = -R_C.transpose() * skew * R, angular_w = R_C.transpose() * R;
    const int c0 = element.column[t];
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        J[i * element.columns + c0 + j] = body.sign * R_C(j, i);
        J[i * element.columns + c0 + 3 + j] = body.sign * linear_w(i, j);
        J[(3 + i) * element.columns + c0 + 3 + j] = body.sign * angular_w(i, j);
      }
    }
  }
  return J;
}

TEST(FreeContactForm, TheHandsContactsHandTheImplicitSystemTheirJacobiansFactoredForm) {
  ModelPtr model = LoadModel(test::ModelPath("hand3.xml"));
  DataPtr data = MakeData(model.get());
  const mjModel* m = model.get();
  mjData* d = data.get();
  for (int i = 0; i < 60; ++i) mj_step(m, d);
  mj_forward(m, d);  // every instance's linearization at d's present state
  const Plant plant(m);
  int checked = 0;
  for (int k = 0; k < plant.num_contacts(); ++k) {
    const auto* contact = reinterpret_cast<const ContactPlugin*>(d->plugin_data[plant.contact_instance(k)]);
    const ImplicitElement& element = contact->implicit_element();
    SCOPED_TRACE("contact " + std::to_string(k));
    ASSERT_TRUE(element.free_form) << "the default hand's bones and object are free roots";
    ASSERT_TRUE(element.lin.active);
    ASSERT_TRUE(element.lin.free.set);
    ImplicitElement with_j = element;
    with_j.free_form = false;
    with_j.lin.free = ImplicitFreeContact{};
    LinearizeContact(m, d, contact->model(), contact->outputs(), /*separated=*/false, &with_j);
    ASSERT_TRUE(with_j.lin.active);
    const std::vector<double> J = JacobianOfForm(element);
    ASSERT_EQ(J.size(), with_j.lin.J.size());
    double largest = 0.0, error = 0.0;
    for (size_t i = 0; i < J.size(); ++i) {
      largest = std::max(largest, std::abs(with_j.lin.J[i]));
      error = std::max(error, std::abs(J[i] - with_j.lin.J[i]));
    }
    EXPECT_GT(largest, 0.5);  // R_C's entries: a unit axis in every row
    EXPECT_LE(error, 1e-15 * largest);
    for (int r = 0; r < 6; ++r) {
      EXPECT_EQ(with_j.lin.stiffness[r], element.lin.stiffness[r]);
      EXPECT_EQ(with_j.lin.damping[r], element.lin.damping[r]);
    }
    ++checked;
  }
  EXPECT_EQ(checked, 12);
}

}  // namespace
}  // namespace biomorph
