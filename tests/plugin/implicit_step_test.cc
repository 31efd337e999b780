// The block-sparse implicit system (plugin/physics/implicit_step.h) against a dense solve of the
// same equation (I.1), and its elimination order on hand-shaped patterns (no fill).
#include "plugin/physics/implicit_step.h"

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

namespace biomorph {
namespace {

struct Problem {
  std::vector<int> sizes;
  std::vector<ImplicitElementPattern> patterns;
};

// `hands` hands of `fingers` fingers of `bones` bones, one object per hand: each bone joined to the
// next (a contact), the first to nothing movable, the last to the object (a contact), and a tendon
// over every bone of the finger.
Problem HandPattern(int hands, int fingers, int bones) {
  Problem p;
  for (int hand = 0; hand < hands; ++hand) {
    const int object = static_cast<int>(p.sizes.size()) + fingers * bones;
    for (int f = 0; f < fingers; ++f) {
      const int first = static_cast<int>(p.sizes.size());
      for (int b = 0; b < bones; ++b) p.sizes.push_back(6);
      p.patterns.push_back(ImplicitElementPattern{6, {first}});
      for (int b = 1; b < bones; ++b) p.patterns.push_back(ImplicitElementPattern{6, {first + b - 1, first + b}});
      p.patterns.push_back(ImplicitElementPattern{6, {first + bones - 1, object}});
      ImplicitElementPattern tendon{1, {}};
      for (int b = 0; b < bones; ++b) tendon.blocks.push_back(first + b);
      p.patterns.push_back(tendon);
    }
    p.sizes.push_back(6);  // the object
  }
  return p;
}

// Fills the system with random SPD mass blocks and random elements; returns the dense A and the
// dense right-hand side of (I.1) for the given dv_exp, v_n.
void RandomFill(const Problem& p, ImplicitSystem* system, std::mt19937* rng, double h, const Eigen::VectorXd& v_n,
                const Eigen::VectorXd& dv_exp, Eigen::MatrixXd* A, Eigen::VectorXd* rhs) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), positive(0.0, 1.0);
  const int n = system->dofs();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n), K = M, D = M;
  system->Begin();
  for (int b = 0; b < system->blocks(); ++b) {
    const int s = system->block_size(b), o = system->block_offset(b);
    Eigen::MatrixXd G(s, s);
    for (int i = 0; i < s * s; ++i) G.data()[i] = u(*rng);
    const Eigen::MatrixXd Mb = G * G.transpose() + 0.1 * Eigen::MatrixXd::Identity(s, s);
    M.block(o, o, s, s) = Mb;
    double* out = system->MassBlock(b);
    for (int i = 0; i < s; ++i)
      for (int j = 0; j < s; ++j) out[i * s + j] = Mb(i, j);
  }
  for (size_t e = 0; e < p.patterns.size(); ++e) {
    ImplicitElementLinearization lin = system->MakeLinearization(static_cast<int>(e));
    lin.active = true;
    const int rows = p.patterns[e].rows;
    const int columns = static_cast<int>(lin.J.size()) / rows;
    for (double& x : lin.J) x = u(*rng);
    Eigen::MatrixXd Jg = Eigen::MatrixXd::Zero(rows, n);
    int c = 0;
    for (int b : p.patterns[e].blocks) {
      for (int k = 0; k < system->block_size(b); ++k, ++c) {
        for (int r = 0; r < rows; ++r) Jg(r, system->block_offset(b) + k) = lin.J[r * columns + c];
      }
    }
    Eigen::VectorXd k(rows), d(rows);
    for (int r = 0; r < rows; ++r) {
      lin.stiffness[r] = k(r) = 1e4 * positive(*rng);
      lin.damping[r] = d(r) = 10.0 * positive(*rng);
    }
    K += Jg.transpose() * k.asDiagonal() * Jg;
    D += Jg.transpose() * d.asDiagonal() * Jg;
    system->AddElement(static_cast<int>(e), lin, h, v_n.data());
  }
  *A = M + h * D + h * h * K;
  *rhs = M * dv_exp - h * h * K * v_n;
}

struct SolveCase {
  const char* name;
  int hands, fingers, bones;
};

// gtest prints a parameter in test listings (and so in ctest's names): the case's name, not bytes.
void PrintTo(const SolveCase& c, std::ostream* os) { *os << c.name; }

class ImplicitSystemSolve : public ::testing::TestWithParam<SolveCase> {};

TEST_P(ImplicitSystemSolve, AgreesWithADenseCholeskyOfTheSameMatrix) {
  const SolveCase c = GetParam();
  const Problem p = HandPattern(c.hands, c.fingers, c.bones);
  ImplicitSystem system(p.sizes, p.patterns);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = system.dofs();
  Eigen::VectorXd v_n(n), dv_exp(n);
  for (int i = 0; i < n; ++i) {
    v_n(i) = u(rng);
    dv_exp(i) = u(rng);
  }
  Eigen::MatrixXd A;
  Eigen::VectorXd rhs;
  RandomFill(p, &system, &rng, 1e-3, v_n, dv_exp, &A, &rhs);
  ASSERT_TRUE(system.Factor());
  Eigen::VectorXd dv(n);
  system.Solve(dv_exp.data(), dv.data());
  const Eigen::VectorXd expected = A.llt().solve(rhs);
  // Both are backward-stable Cholesky solves of a matrix of condition ~1e4: agreement to 1e-9
  // relative (measured ~1e-14).
  EXPECT_LT((dv - expected).norm(), 1e-9 * expected.norm()) << c.name;
  // The residual of (I.1) itself.
  EXPECT_LT((A * dv - rhs).norm(), 1e-9 * rhs.norm()) << c.name;
}

INSTANTIATE_TEST_SUITE_P(Patterns, ImplicitSystemSolve,
                         ::testing::Values(SolveCase{"one finger of one bone", 1, 1, 1},
                                           SolveCase{"the default hand: three fingers of four bones", 1, 3, 4},
                                           SolveCase{"five fingers", 1, 5, 4},
                                           SolveCase{"eight hands of five fingers", 8, 5, 4}),
                         [](const auto& info) { return std::to_string(info.index); });

TEST(ImplicitSystemOrder, LIsLinearInHandsAndFingersWithoutFill) {
  for (int fingers : {2, 3, 5}) {
    const int one_hand = ImplicitSystem(HandPattern(1, fingers, 4).sizes, HandPattern(1, fingers, 4).patterns).factor_blocks();
    for (int hands : {1, 2, 8}) {
      const Problem p = HandPattern(hands, fingers, 4);
      const ImplicitSystem system(p.sizes, p.patterns);
      // Hands share nothing: L of several hands is the hands' L side by side.
      EXPECT_EQ(system.factor_blocks(), hands * one_hand) << hands << " hands, " << fingers << " fingers";
      // Minimum fill takes a finger's bones before its object (the tendon makes the bones a
      // clique: no fill; the object early would join its fingers' tips); L has A's
      // pattern, per finger the 6 pairs of its 4 bones and the tip's object block.
      EXPECT_EQ(system.fill_blocks(), 0) << hands << " hands, " << fingers << " fingers";
      EXPECT_EQ(system.factor_blocks(), hands * fingers * 7) << hands << " hands, " << fingers << " fingers";
    }
  }
}

TEST(ImplicitSystemSolve, EquilibriumStaysExact) {
  // v_n = 0 and dv_exp = 0 (no net force): the correction is exactly zero.
  const Problem p = HandPattern(1, 3, 4);
  ImplicitSystem system(p.sizes, p.patterns);
  std::mt19937 rng(3);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(system.dofs());
  Eigen::MatrixXd A;
  Eigen::VectorXd rhs;
  RandomFill(p, &system, &rng, 1e-3, zero, zero, &A, &rhs);
  ASSERT_TRUE(system.Factor());
  Eigen::VectorXd dv(system.dofs());
  system.Solve(zero.data(), dv.data());
  EXPECT_EQ(dv.lpNorm<Eigen::Infinity>(), 0.0);
}

TEST(ImplicitSystemSolve, RefusesAMatrixThatIsNotPositiveDefinite) {
  ImplicitSystem system({2}, {ImplicitElementPattern{1, {0}}});
  system.Begin();
  double* M = system.MassBlock(0);
  M[0] = 1.0, M[1] = 2.0, M[2] = 2.0, M[3] = 1.0;  // eigenvalues 3, -1
  EXPECT_FALSE(system.Factor());
}

}  // namespace
}  // namespace biomorph
