// The map of Montana's equations (PrepareMontana / ApplyMontana, contact_kinematics.h; MontanaRates
// is the two in turn, checked against closed forms in montana_test.cc) and its memo
// (kinematics/montana_memo.h): the rates are linear in the twist at a prepared state; a remembered
// state returns bitwise the prepared map without preparing it again; one ulp of any coordinate or
// psi, another surface or other options miss; and a rolling run whose advances take their first
// stage from the memo (as the contact plugin does) is bitwise the uncached run.
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "plugin/kinematics/contact_kinematics.h"
#include "plugin/kinematics/montana_memo.h"
#include "plugin/surfaces/surfaces.h"

namespace biomorph {
namespace {

bool BitwiseEqual(const ContactCoordinateRates& a, const ContactCoordinateRates& b) {
  return std::memcmp(a.alpha_f_dot.data(), b.alpha_f_dot.data(), 2 * sizeof(double)) == 0 &&
         std::memcmp(a.alpha_o_dot.data(), b.alpha_o_dot.data(), 2 * sizeof(double)) == 0 &&
         std::memcmp(&a.psi_dot, &b.psi_dot, sizeof(double)) == 0;
}

bool BitwiseEqual(const ContactCoordinates& a, const ContactCoordinates& b) {
  return std::memcmp(a.alpha_f.data(), b.alpha_f.data(), 2 * sizeof(double)) == 0 &&
         std::memcmp(a.alpha_o.data(), b.alpha_o.data(), 2 * sizeof(double)) == 0 &&
         std::memcmp(&a.psi, &b.psi, sizeof(double)) == 0;
}

// The map's rates for a few twists, bitwise against MontanaRates (so a stale map shows).
void ExpectMapIsThePreparedOne(const MontanaMap& map, const SurfaceGeometry& gf, const SurfaceGeometry& go,
                               double psi, const MontanaOptions& options) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int i = 0; i < 4; ++i) {
    Vec6 twist;
    for (int k = 0; k < 6; ++k) twist(k) = uni(rng);
    ContactCoordinateRates expected, got;
    EXPECT_EQ(ApplyMontana(map, twist, &got), MontanaRates(gf, go, psi, twist, options, &expected));
    EXPECT_TRUE(BitwiseEqual(got, expected));
  }
}

// eta' stacked (alpha_f', alpha_o', psi').
Eigen::Matrix<double, 5, 1> Stacked(const ContactCoordinateRates& r) {
  Eigen::Matrix<double, 5, 1> x;
  x << r.alpha_f_dot, r.alpha_o_dot, r.psi_dot;
  return x;
}

// The split rests on eta' being linear in the twist at a fixed state (eqs. 1.45, 1.46): what
// PrepareMontana keeps must not depend on the twist, and ApplyMontana must add nothing of its own.
// The statuses belong to the state (the map) or to the twist (ApplyMontana).
TEST(MontanaMap, TheRatesAreLinearInTheTwistAndTheStatusesAreTheStatesOrTheTwists) {
  const Ellipsoid f(0.011, 0.017);
  const Sphere sphere(0.02);
  const Cylinder cylinder(0.015, 0.05);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  const ContactMotion motions[] = {ContactMotion::kSliding, ContactMotion::kRolling, ContactMotion::kRollingSpin,
                                   ContactMotion::kRolling1Dof};
  int ok = 0;
  for (const ContactMotion motion : motions) {
    MontanaOptions options;
    options.motion = motion;
    const Surface& o = motion == ContactMotion::kRolling1Dof ? static_cast<const Surface&>(cylinder) : sphere;
    for (int i = 0; i < 300; ++i) {
      const Vec2 alpha_f(3.0 * uni(rng), 1.3 * uni(rng)), alpha_o(3.0 * uni(rng), 0.04 * uni(rng));
      const double psi = 3.0 * uni(rng), a = 2.0 * uni(rng), b = 2.0 * uni(rng);
      Vec6 t1, t2;
      for (int k = 0; k < 6; ++k) {
        t1(k) = uni(rng);
        t2(k) = uni(rng);
      }
      MontanaMap map;
      PrepareMontana(f.Geometry(alpha_f), o.Geometry(alpha_o), psi, options, &map);
      ContactCoordinateRates r1, r2, r12;
      const ContactKinematicsStatus status = ApplyMontana(map, t1, &r1);
      EXPECT_EQ(ApplyMontana(map, t2, &r2), status);
      EXPECT_EQ(ApplyMontana(map, a * t1 + b * t2, &r12), status);
      EXPECT_EQ(status, map.status) << "a finite twist: the state's status";
      if (status != ContactKinematicsStatus::kOk) continue;
      const auto x1 = Stacked(r1), x2 = Stacked(r2);
      EXPECT_LE((Stacked(r12) - (a * x1 + b * x2)).norm(), 1e-12 * (std::abs(a) * x1.norm() + std::abs(b) * x2.norm()));
      ++ok;
    }
  }
  EXPECT_GT(ok, 1000);
  // A non-finite twist is the twist's status, whatever the state; a non-finite psi and an
  // interpenetrating pair (o's curvature made concave and tighter than f's) are the state's.
  const SurfaceGeometry gf = f.Geometry(Vec2(0.2, 0.1)), go = sphere.Geometry(Vec2(-0.3, 0.2));
  const MontanaOptions options;
  Vec6 twist = Vec6::Ones();
  MontanaMap map;
  PrepareMontana(gf, go, 0.4, options, &map);
  ContactCoordinateRates got;
  twist(4) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ApplyMontana(map, twist, &got), ContactKinematicsStatus::kNonFiniteInput);
  EXPECT_TRUE(BitwiseEqual(got, ContactCoordinateRates()));
  PrepareMontana(gf, go, std::numeric_limits<double>::quiet_NaN(), options, &map);
  EXPECT_EQ(ApplyMontana(map, Vec6::Ones(), &got), ContactKinematicsStatus::kNonFiniteInput);
  SurfaceGeometry concave = go;
  concave.curvature = -10.0 * go.curvature;
  PrepareMontana(gf, concave, 0.4, options, &map);
  EXPECT_EQ(map.status, ContactKinematicsStatus::kIndefiniteRelativeCurvature);
  EXPECT_EQ(ApplyMontana(map, Vec6::Ones(), &got), ContactKinematicsStatus::kIndefiniteRelativeCurvature);
  EXPECT_TRUE(BitwiseEqual(got, ContactCoordinateRates()));
}

TEST(MontanaMemo, ARememberedStateIsBitwiseThePreparedMapWithoutPreparingIt) {
  const Ellipsoid f(0.011, 0.017);
  const Sphere o(0.02);
  const MontanaOptions options;
  MontanaMemo memo;
  const Vec2 a_f(0.2, 0.1), a_o(-0.3, 0.2), b_f(0.25, 0.05), b_o(-0.2, 0.3);
  const double psi_a = 0.4, psi_b = -1.2;
  const SurfaceGeometry ga_f = f.Geometry(a_f), ga_o = o.Geometry(a_o), gb_f = f.Geometry(b_f), gb_o = o.Geometry(b_o);
  ExpectMapIsThePreparedOne(memo.Get(f, a_f, ga_f, o, a_o, ga_o, psi_a, options), ga_f, ga_o, psi_a, options);
  EXPECT_EQ(memo.evaluations(), 1);
  ExpectMapIsThePreparedOne(memo.Get(f, a_f, ga_f, o, a_o, ga_o, psi_a, options), ga_f, ga_o, psi_a, options);
  EXPECT_EQ(memo.evaluations(), 1);
  // Two states alternating both stay; a third replaces the older.
  memo.Get(f, b_f, gb_f, o, b_o, gb_o, psi_b, options);
  EXPECT_EQ(memo.evaluations(), 2);
  for (int i = 0; i < 4; ++i) {
    if (i % 2) {
      ExpectMapIsThePreparedOne(memo.Get(f, a_f, ga_f, o, a_o, ga_o, psi_a, options), ga_f, ga_o, psi_a, options);
    } else {
      ExpectMapIsThePreparedOne(memo.Get(f, b_f, gb_f, o, b_o, gb_o, psi_b, options), gb_f, gb_o, psi_b, options);
    }
  }
  EXPECT_EQ(memo.evaluations(), 2);
  memo.Get(f, b_f, gb_f, o, b_o, gb_o, 0.0, options);  // replaces the older, a
  memo.Get(f, a_f, ga_f, o, a_o, ga_o, psi_a, options);
  EXPECT_EQ(memo.evaluations(), 4);
}

TEST(MontanaMemo, AnyChangedInputMisses) {
  const Ellipsoid f(0.011, 0.017), f2(0.011, 0.017);
  const Sphere o(0.02);
  const MontanaOptions options;
  const Vec2 a_f(0.2, 0.1), a_o(-0.3, 0.2);
  const double psi = 0.4;
  const SurfaceGeometry gf = f.Geometry(a_f), go = o.Geometry(a_o);
  auto ulp = [](double x) { return std::nextafter(x, 1e300); };
  struct Case {
    const Surface* f;
    Vec2 alpha_f, alpha_o;
    double psi;
    MontanaOptions options;
  };
  MontanaOptions spin = options, tolerance = options, hinge = options;
  spin.motion = ContactMotion::kRollingSpin;
  tolerance.curvature_tolerance = ulp(options.curvature_tolerance);
  hinge.hinge_relative_tolerance = 0.5;
  const Case cases[] = {
      {&f2, a_f, a_o, psi, options},                            // another surface (equal in shape)
      {&f, Vec2(ulp(a_f(0)), a_f(1)), a_o, psi, options},       // one ulp in each coordinate
      {&f, Vec2(a_f(0), ulp(a_f(1))), a_o, psi, options},
      {&f, a_f, Vec2(ulp(a_o(0)), a_o(1)), psi, options},
      {&f, a_f, Vec2(a_o(0), ulp(a_o(1))), psi, options},
      {&f, a_f, a_o, ulp(psi), options},                        // one ulp in psi
      {&f, a_f, a_o, psi, spin},                                // other options
      {&f, a_f, a_o, psi, tolerance},
      {&f, a_f, a_o, psi, hinge},
  };
  for (const Case& c : cases) {
    MontanaMemo memo;
    memo.Get(f, a_f, gf, o, a_o, go, psi, options);
    const SurfaceGeometry cf = c.f->Geometry(c.alpha_f), co = o.Geometry(c.alpha_o);
    ExpectMapIsThePreparedOne(memo.Get(*c.f, c.alpha_f, cf, o, c.alpha_o, co, c.psi, c.options), cf, co, c.psi,
                              c.options);
    EXPECT_EQ(memo.evaluations(), 2);
  }
  // -0 has other bits than +0.
  MontanaMemo memo;
  memo.Get(f, a_f, gf, o, a_o, go, 0.0, options);
  memo.Get(f, a_f, gf, o, a_o, go, -0.0, options);
  EXPECT_EQ(memo.evaluations(), 2);
}

// A ball rolling over an ellipsoid along a screw, as the contact plugin steps it: each step's
// advance takes its first stage from the memo, and eta' reported at the step's end prepares the
// map the next step starts with. Bitwise the uncached run, one map prepared per step.
TEST(MontanaMemo, ARollingRunThroughTheMemoIsBitwiseTheUncachedRun) {
  const Ellipsoid f(0.011, 0.017);
  const Sphere o(0.02);
  MontanaOptions options;
  options.motion = ContactMotion::kRollingSpin;
  ContactCoordinates cached, uncached;
  cached.alpha_f = uncached.alpha_f = Vec2(0.1, 0.2);
  cached.alpha_o = uncached.alpha_o = Vec2(-0.4, 0.1);
  cached.psi = uncached.psi = 0.3;
  MontanaMemo memo;
  const int steps = 2000;
  for (int i = 0; i < steps; ++i) {
    Vec6 xi = Vec6::Zero();
    xi.tail<3>() = 1e-3 * Vec3(std::cos(1e-3 * i), std::sin(2e-3 * i), 0.3);
    ContactCoordinates next_cached, next_uncached;
    {
      const SurfaceGeometry gf = f.Geometry(uncached.alpha_f), go = o.Geometry(uncached.alpha_o);
      ASSERT_EQ(AdvanceAlongScrew(f, o, gf, go, uncached, xi, options, &next_uncached), ContactKinematicsStatus::kOk);
    }
    {
      const SurfaceGeometry gf = f.Geometry(cached.alpha_f), go = o.Geometry(cached.alpha_o);
      ASSERT_EQ(AdvanceAlongScrew(f, o, gf, memo.Get(f, cached.alpha_f, gf, o, cached.alpha_o, go, cached.psi, options),
                                  cached, xi, options, &next_cached),
                ContactKinematicsStatus::kOk);
    }
    ASSERT_TRUE(BitwiseEqual(next_cached, next_uncached)) << "step " << i;
    cached = next_cached;
    uncached = next_uncached;
    // eta' reported at the new state, for the bodies' velocities (another twist than the screw's).
    const SurfaceGeometry gf = f.Geometry(cached.alpha_f), go = o.Geometry(cached.alpha_o);
    const Vec6 twist = (Vec6() << 0.1, -0.2, 0.0, 2.0, -1.0, 0.5).finished();
    ContactCoordinateRates reported, direct;
    ASSERT_EQ(ApplyMontana(memo.Get(f, cached.alpha_f, gf, o, cached.alpha_o, go, cached.psi, options), twist, &reported),
              MontanaRates(gf, go, cached.psi, twist, options, &direct));
    ASSERT_TRUE(BitwiseEqual(reported, direct));
  }
  EXPECT_GT((cached.alpha_f - Vec2(0.1, 0.2)).norm(), 0.1);  // it rolled
  EXPECT_EQ(memo.evaluations(), steps + 1);  // the first step's start, then one per step's end
}

}  // namespace
}  // namespace biomorph
