// The block-sparse implicit system (plugin/physics/implicit_step.h) against a dense solve of the
// same equation (I.1), and its elimination order on hand-shaped patterns (no fill).
#include "plugin/physics/implicit_step.h"

#include <algorithm>
#include <limits>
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

// v_n and dv_exp uniform in [-1, 1] per dof, then RandomFill at h = 1e-3 with them.
void FillWithRandomVelocities(const Problem& p, ImplicitSystem* system, std::mt19937* rng, Eigen::VectorXd* v_n,
                              Eigen::VectorXd* dv_exp, Eigen::MatrixXd* A, Eigen::VectorXd* rhs) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = system->dofs();
  v_n->resize(n);
  dv_exp->resize(n);
  for (int i = 0; i < n; ++i) {
    (*v_n)(i) = u(*rng);
    (*dv_exp)(i) = u(*rng);
  }
  RandomFill(p, system, rng, 1e-3, *v_n, *dv_exp, A, rhs);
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
  const int n = system.dofs();
  Eigen::VectorXd v_n, dv_exp;
  Eigen::MatrixXd A;
  Eigen::VectorXd rhs;
  FillWithRandomVelocities(p, &system, &rng, &v_n, &dv_exp, &A, &rhs);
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

// Blocks of mixed sizes (hinges, a ball, free bodies) and a cycle of elements (fill): the runtime-size
// kernels and the transposed storage of the off-diagonal blocks, every slot's orientation, against
// the dense matrix and its Cholesky solve.
TEST(ImplicitSystemSolve, MixedBlockSizesWithFillAgreeWithADenseCholesky) {
  Problem p;
  p.sizes = {1, 6, 3, 2, 6, 1};
  // The cycles 0-1-2-3 and 1-2-3-4-5 (no chords): fill.
  p.patterns = {ImplicitElementPattern{6, {0, 1}}, ImplicitElementPattern{3, {1, 2}}, ImplicitElementPattern{2, {2, 3}},
                ImplicitElementPattern{1, {3, 0}}, ImplicitElementPattern{6, {4, 3}}, ImplicitElementPattern{1, {4, 5, 1}},
                ImplicitElementPattern{6, {1, 4}}, ImplicitElementPattern{1, {5}}};
  ImplicitSystem system(p.sizes, p.patterns);
  EXPECT_GT(system.fill_blocks(), 0);
  std::mt19937 rng(11);
  const int n = system.dofs();
  Eigen::VectorXd v_n, dv_exp;
  Eigen::MatrixXd A;
  Eigen::VectorXd rhs;
  FillWithRandomVelocities(p, &system, &rng, &v_n, &dv_exp, &A, &rhs);
  Eigen::MatrixXd dense(n, n);
  system.DenseMatrix(dense.data());  // row-major; A is symmetric
  EXPECT_LT((dense - A).norm(), 1e-12 * A.norm());
  ASSERT_TRUE(system.Factor());
  Eigen::VectorXd dv(n);
  system.Solve(dv_exp.data(), dv.data());
  const Eigen::VectorXd expected = A.llt().solve(rhs);
  EXPECT_LT((dv - expected).norm(), 1e-9 * expected.norm());
  EXPECT_LT((A * dv - rhs).norm(), 1e-9 * rhs.norm());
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

// A random rotation, row-major (a normalized random quaternion).
void RandomRotation(std::mt19937* rng, double* R) {
  std::normal_distribution<double> g;
  const Eigen::Quaterniond q = Eigen::Quaterniond(g(*rng), g(*rng), g(*rng), g(*rng)).normalized();
  Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> map(R);
  map = q.toRotationMatrix();
}

// Block x of a free-pair contact's J, from ImplicitFreeContact's equation:
// J_x = s_x [[R_C^T, -R_C^T [r_x]_x R_x], [0, R_C^T R_x]].
Eigen::Matrix<double, 6, 6> FreeBlockJacobian(const double* R_C, const ImplicitFreeBody& body) {
  using Mat3 = Eigen::Matrix3d;
  const Mat3 C = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(R_C);
  const Mat3 R = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(body.R);
  Mat3 skew;
  skew << 0.0, -body.r[2], body.r[1], body.r[2], 0.0, -body.r[0], -body.r[1], body.r[0], 0.0;
  Eigen::Matrix<double, 6, 6> J = Eigen::Matrix<double, 6, 6>::Zero();
  J.block<3, 3>(0, 0) = C.transpose();
  J.block<3, 3>(0, 3) = -C.transpose() * skew * R;
  J.block<3, 3>(3, 3) = C.transpose() * R;
  return body.sign * J;
}

// The rows a contact leaves free (W = 0): none, the rolling rows (3, 4), a slipping contact's
// tangential rows too (0, 1), or each row at random.
void RandomMask(std::mt19937* rng, int kind, bool* free_row) {
  std::bernoulli_distribution coin(0.4);
  for (int r = 0; r < 6; ++r) {
    switch (kind % 4) {
      case 0: free_row[r] = false; break;
      case 1: free_row[r] = r == 3 || r == 4; break;
      case 2: free_row[r] = r == 0 || r == 1 || r == 3 || r == 4; break;
      default: free_row[r] = coin(*rng); break;
    }
  }
}

// The same random linearizations (contacts between free bodies: their J from the factored form,
// masked rows; tendons: random rows) into two systems: the contacts' J to `generic`, their
// factored form to `factored`.
void FillFreeContacts(const Problem& p, std::mt19937* rng, double h, const Eigen::VectorXd& v_n,
                      ImplicitSystem* factored, ImplicitSystem* generic) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), positive(0.0, 1.0);
  factored->Begin();
  generic->Begin();
  for (int b = 0; b < factored->blocks(); ++b) {
    const int s = factored->block_size(b);
    Eigen::MatrixXd G(s, s);
    for (int i = 0; i < s * s; ++i) G.data()[i] = u(*rng);
    const Eigen::MatrixXd Mb = G * G.transpose() + 0.1 * Eigen::MatrixXd::Identity(s, s);
    for (int i = 0; i < s * s; ++i) factored->MassBlock(b)[i] = generic->MassBlock(b)[i] = Mb.data()[i];
  }
  for (size_t e = 0; e < p.patterns.size(); ++e) {
    ImplicitElementLinearization lin = factored->MakeLinearization(static_cast<int>(e));
    lin.active = true;
    const int rows = p.patterns[e].rows;
    const int columns = static_cast<int>(lin.J.size()) / rows;
    bool free_row[6] = {};
    if (rows == 6) {
      RandomMask(rng, static_cast<int>(e), free_row);
      lin.free.set = true;
      RandomRotation(rng, lin.free.R_C);
      for (size_t x = 0; x < p.patterns[e].blocks.size(); ++x) {
        ImplicitFreeBody& body = lin.free.body[x];
        body.sign = x == 0 ? -1.0 : 1.0;
        RandomRotation(rng, body.R);
        for (double& c : body.r) c = 0.05 * u(*rng);
        const Eigen::Matrix<double, 6, 6> Jx = FreeBlockJacobian(lin.free.R_C, body);
        for (int r = 0; r < 6; ++r) {
          for (int c = 0; c < 6; ++c) lin.J[r * columns + 6 * x + c] = Jx(r, c);
        }
      }
    } else {
      for (double& x : lin.J) x = u(*rng);
    }
    for (int r = 0; r < rows; ++r) {
      lin.stiffness[r] = free_row[r] ? 0.0 : 1e4 * positive(*rng);
      lin.damping[r] = free_row[r] ? 0.0 : 10.0 * positive(*rng);
    }
    const bool free = lin.free.set;
    lin.free.set = false;
    generic->AddElement(static_cast<int>(e), lin, h, v_n.data());
    if (free) {  // the factored form replaces J: a J of NaNs must not be read
      lin.free.set = true;
      std::fill(lin.J.begin(), lin.J.end(), std::numeric_limits<double>::quiet_NaN());
    }
    factored->AddElement(static_cast<int>(e), lin, h, v_n.data());
  }
}

TEST(ImplicitSystemFreeContact, TheFactoredFormAssemblesTheSameSystemAsTheJacobian) {
  // The default hand's pattern (contacts on one and on two blocks, tendons), several hands so that
  // every mask meets both kinds of contact.
  const Problem p = HandPattern(3, 3, 4);
  ImplicitSystem factored(p.sizes, p.patterns), generic(p.sizes, p.patterns);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = factored.dofs();
  const double h = 1e-3;
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd v_n(n), dv_exp(n);
    for (int i = 0; i < n; ++i) {
      v_n(i) = u(rng);
      dv_exp(i) = u(rng);
    }
    FillFreeContacts(p, &rng, h, v_n, &factored, &generic);
    Eigen::MatrixXd A_factored(n, n), A_generic(n, n);  // row-major data = transposed: both symmetric
    factored.DenseMatrix(A_factored.data());
    generic.DenseMatrix(A_generic.data());
    // The same sums in another order: round-off (measured ~1e-16 relative).
    EXPECT_LT((A_factored - A_generic).lpNorm<Eigen::Infinity>(), 1e-12 * A_generic.lpNorm<Eigen::Infinity>())
        << "trial " << trial;
    // The backward-Euler constant h^2 J^T K J v_n, likewise.
    const Eigen::Map<const Eigen::VectorXd> c_factored(factored.constant(), n), c_generic(generic.constant(), n);
    EXPECT_LT((c_factored - c_generic).lpNorm<Eigen::Infinity>(), 1e-12 * c_generic.lpNorm<Eigen::Infinity>())
        << "trial " << trial;
    ASSERT_TRUE(factored.Factor());
    ASSERT_TRUE(generic.Factor());
    Eigen::VectorXd dv_factored(n), dv_generic(n);
    factored.Solve(dv_exp.data(), dv_factored.data());
    generic.Solve(dv_exp.data(), dv_generic.data());
    // A's condition is ~1e4: its round-off difference moves the solve by at most ~1e-12.
    EXPECT_LT((dv_factored - dv_generic).norm(), 1e-10 * dv_generic.norm()) << "trial " << trial;
  }
}

TEST(ImplicitSystemFreeContact, AnElementThatIsNotAFreeContactIgnoresTheFactoredForm) {
  // A 6-row element on a block of 4 dofs: the factored form does not apply; J is used.
  ImplicitSystem system({4}, {ImplicitElementPattern{6, {0}}});
  ImplicitElementLinearization lin = system.MakeLinearization(0);
  lin.active = true;
  lin.free.set = true;  // nonsense factors (zero rotations) that must not be read
  for (size_t i = 0; i < lin.J.size(); ++i) lin.J[i] = (i % 4 == i / 4) ? 1.0 : 0.0;  // J = [I_4; 0]
  for (int r = 0; r < 6; ++r) lin.stiffness[r] = 1.0;
  system.Begin();
  for (int i = 0; i < 16; ++i) system.MassBlock(0)[i] = i % 5 == 0 ? 1.0 : 0.0;
  system.AddElement(0, lin, 1.0, nullptr);
  std::vector<double> A(16);
  system.DenseMatrix(A.data());
  for (int i = 0; i < 16; ++i) EXPECT_EQ(A[i], i % 5 == 0 ? 2.0 : 0.0) << i;
}


// backward Euler's constant with an element's own deflection rate (rate_set): h^2 J^T K rate in
// place of h^2 J^T K J v_n, from J and from the factored form alike; AddElementConstant adds
// h^2 J^T K rate to it.
TEST(ImplicitSystemConstant, TakesTheElementsOwnRateWhenGiven) {
  // Two free bodies: a contact between them (6 rows, factored form or J) and a tendon (1 row).
  const std::vector<ImplicitElementPattern> patterns = {ImplicitElementPattern{6, {0, 1}},
                                                        ImplicitElementPattern{1, {0, 1}}};
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0), positive(0.1, 1.0);
  const double h = 2e-3;
  for (int form = 0; form < 2; ++form) {  // 0: the contact's J, 1: its factored form
    ImplicitSystem system({6, 6}, patterns);
    Eigen::VectorXd v_n(12), expected = Eigen::VectorXd::Zero(12), extra = Eigen::VectorXd::Zero(12);
    for (int i = 0; i < 12; ++i) v_n(i) = u(rng);
    system.Begin();
    for (int b = 0; b < 2; ++b) {
      for (int i = 0; i < 36; ++i) system.MassBlock(b)[i] = i % 7 == 0 ? 1.0 : 0.0;
    }
    std::vector<ImplicitElementLinearization> lins;
    for (int e = 0; e < 2; ++e) {
      ImplicitElementLinearization lin = system.MakeLinearization(e);
      lin.active = true;
      const int rows = patterns[e].rows;
      if (e == 0) {
        RandomRotation(&rng, lin.free.R_C);
        for (int x = 0; x < 2; ++x) {
          ImplicitFreeBody& body = lin.free.body[x];
          body.sign = x == 0 ? -1.0 : 1.0;
          RandomRotation(&rng, body.R);
          for (double& c : body.r) c = 0.05 * u(rng);
          const Eigen::Matrix<double, 6, 6> Jx = FreeBlockJacobian(lin.free.R_C, body);
          for (int r = 0; r < 6; ++r) {
            for (int c = 0; c < 6; ++c) lin.J[r * 12 + 6 * x + c] = Jx(r, c);
          }
        }
        lin.free.set = form == 1;
      } else {
        for (double& x : lin.J) x = u(rng);
      }
      lin.rate_set = true;
      Eigen::VectorXd rate(rows), krate(rows), added(rows);
      for (int r = 0; r < rows; ++r) {
        lin.stiffness[r] = (e == 0 && (r == 3 || r == 4)) ? 0.0 : 1e4 * positive(rng);  // rolling rows free
        lin.damping[r] = lin.stiffness[r] > 0.0 ? 10.0 * positive(rng) : 0.0;
        lin.rate[r] = rate(r) = u(rng);
        added(r) = u(rng);
        krate(r) = h * h * lin.stiffness[r];
      }
      const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(lin.J.data(), rows, 12);
      expected += J.transpose() * krate.cwiseProduct(rate);
      extra += J.transpose() * krate.cwiseProduct(added);
      system.AddElement(e, lin, h, v_n.data());
      lins.push_back(lin);
      // v_n is not read for a rate: J v_n differs from it by O(1) here.
      EXPECT_GT((J * v_n - rate).norm(), 0.1);
      lins.back().rate[0] = added(0);
      for (int r = 0; r < rows; ++r) lins.back().rate[r] = added(r);
    }
    const Eigen::Map<const Eigen::VectorXd> constant(system.constant(), 12);
    EXPECT_LT((constant - expected).lpNorm<Eigen::Infinity>(), 1e-12 * expected.lpNorm<Eigen::Infinity>()) << form;
    for (int e = 0; e < 2; ++e) system.AddElementConstant(e, lins[e], h, lins[e].rate);
    EXPECT_LT((constant - expected - extra).lpNorm<Eigen::Infinity>(), 1e-12 * (expected + extra).lpNorm<Eigen::Infinity>())
        << form;
  }
}

}  // namespace
}  // namespace biomorph
