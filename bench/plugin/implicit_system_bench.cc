// The springs' implicit system alone (plugin/physics/implicit_step.h, MuJoCo-free), on the block
// pattern of the default hand: three fingers of three free bones and a free object (10 blocks of
// 6 dofs); per finger four rolling contacts (palm-p1 on p1 alone, p1-p2, p2-p3, p3-object; 6 rows
// each, the two rolling rows free) and eight tendons (one row; to bone b they span p1..pb).
// Random Jacobians (a contact's angular rows zero on the translational dofs, as for free joints) and
// SPD mass blocks from a fixed seed; h = 1 ms. Argument 0: every element by its J; argument 1: the
// contacts by their Jacobians' factored form (ImplicitFreeContact: random frames, rotations and
// levers, as the adapter hands it for free bodies), the tendons by J.
//   BM_ImplicitAssemble           Begin, the mass blocks, AddElement for every element
//   BM_ImplicitAssembleFactor     the same and Factor
//   BM_ImplicitAssembleFactorSolve  the same and Solve
// The differences are Factor's and Solve's shares.
//
//   build/bench/plugin/bench_implicit_system --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <vector>

#include "plugin/physics/implicit_step.h"

namespace biomorph {
namespace {

// A rotation (row-major) from a random unit quaternion.
void RandomRotation(std::mt19937& random, double* R) {
  std::normal_distribution<double> n;
  double q[4] = {n(random), n(random), n(random), n(random)};
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (double& v : q) v /= norm;
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double M[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
                       2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                       2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
  for (int i = 0; i < 9; ++i) R[i] = M[i];
}

struct HandSystem {
  ImplicitSystem system;
  std::vector<ImplicitElementLinearization> lin;
  std::vector<std::vector<double>> mass;
  std::vector<double> dv_exp, dv;

  explicit HandSystem(bool factored) {
    const int fingers = 3, object = 9;
    std::vector<ImplicitElementPattern> elements;
    std::vector<bool> contact;
    for (int f = 0; f < fingers; ++f) {
      const int p1 = 3 * f, p2 = p1 + 1, p3 = p1 + 2;
      for (const std::vector<int>& blocks : std::vector<std::vector<int>>{{p1}, {p1, p2}, {p2, p3}, {p3, object}}) {
        elements.push_back(ImplicitElementPattern{6, blocks});
        contact.push_back(true);
      }
      for (int t = 0; t < 8; ++t) {
        const int bone = t % 3;
        std::vector<int> blocks;
        for (int b = 0; b <= bone; ++b) blocks.push_back(p1 + b);
        elements.push_back(ImplicitElementPattern{1, blocks});
        contact.push_back(false);
      }
    }
    system = ImplicitSystem(std::vector<int>(10, 6), elements);
    std::mt19937 random(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (size_t e = 0; e < elements.size(); ++e) {
      ImplicitElementLinearization l = system.MakeLinearization(static_cast<int>(e));
      l.active = true;
      for (double& x : l.J) x = u(random);
      // A contact's angular rows do not reach a free body's translational dofs (each block's first
      // three columns), as MuJoCo's free joints give them.
      if (contact[e] && factored) {
        l.free.set = true;
        RandomRotation(random, l.free.R_C);
        for (size_t x = 0; x < elements[e].blocks.size(); ++x) {
          ImplicitFreeBody& body = l.free.body[x];
          body.sign = x + 1 == elements[e].blocks.size() ? 1.0 : -1.0;
          RandomRotation(random, body.R);
          for (double& v : body.r) v = 0.02 * u(random);
        }
      } else if (contact[e]) {
        const int columns = static_cast<int>(l.J.size()) / 6;
        for (int r = 3; r < 6; ++r) {
          for (int c = 0; c < columns; ++c) {
            if (c % 6 < 3) l.J[r * columns + c] = 0.0;
          }
        }
      }
      for (int r = 0; r < elements[e].rows; ++r) {
        const bool free_rolling = contact[e] && (r == 3 || r == 4);
        l.stiffness[r] = free_rolling ? 0.0 : (contact[e] ? 5e3 : 2e3);
        l.damping[r] = free_rolling ? 0.0 : 2.0;
      }
      lin.push_back(l);
    }
    for (int b = 0; b < 10; ++b) {
      std::vector<double> m(36, 0.0);
      for (int i = 0; i < 6; ++i) m[i * 6 + i] = i < 3 ? 5e-3 : 1e-7;
      mass.push_back(m);
    }
    dv_exp.resize(system.dofs());
    for (double& x : dv_exp) x = 1e-3 * u(random);
    dv.resize(system.dofs());
  }

  void Assemble() {
    system.Begin();
    for (int b = 0; b < 10; ++b) {
      double* M = system.MassBlock(b);
      for (int i = 0; i < 36; ++i) M[i] = mass[b][i];
    }
    for (size_t e = 0; e < lin.size(); ++e) system.AddElement(static_cast<int>(e), lin[e], 1e-3, nullptr);
  }
};

void BM_ImplicitAssemble(benchmark::State& state) {
  HandSystem s(state.range(0) == 1);
  for (auto _ : state) {
    s.Assemble();
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ImplicitAssemble)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_ImplicitAssembleFactor(benchmark::State& state) {
  HandSystem s(state.range(0) == 1);
  for (auto _ : state) {
    s.Assemble();
    if (!s.system.Factor()) std::abort();
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ImplicitAssembleFactor)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_ImplicitAssembleFactorSolve(benchmark::State& state) {
  HandSystem s(state.range(0) == 1);
  for (auto _ : state) {
    s.Assemble();
    if (!s.system.Factor()) std::abort();
    s.system.Solve(s.dv_exp.data(), s.dv.data());
    benchmark::DoNotOptimize(s.dv.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ImplicitAssembleFactorSolve)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace biomorph

BENCHMARK_MAIN();
