// Surface::Project: the nearest surface point, checked against a dense grid search.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "plugin/surfaces/surfaces.h"
#include "tests/surfaces/surface_test_util.h"

namespace biomorph {
namespace {

using testing_surfaces::AllCases;
using testing_surfaces::DomainGrid;


// Global minimum of |c(alpha) - p| over the domain: a 101 x 101 grid of surface points (sampled
// once per surface), then a 31 x 31 grid over the 5 x 5 cells around the best node.
class GridSearch {
 public:
  explicit GridSearch(const Surface& s) : s_(s), d_(s.Domain()) {
    points_.reserve(kN * kN);
    for (int i = 0; i < kN; ++i) {
      for (int j = 0; j < kN; ++j) points_.push_back(s.Point(At(Vec2(T(i), T(j)))));
    }
  }

  double Distance(const Vec3& p) const {
    double best = std::numeric_limits<double>::infinity();
    int best_index = 0;
    for (int k = 0; k < kN * kN; ++k) {
      const double dist = (points_[k] - p).squaredNorm();
      if (dist < best) best = dist, best_index = k;
    }
    best = std::sqrt(best);
    const Vec2 best_t(T(best_index / kN), T(best_index % kN));
    const double cell = 1.0 / (kN - 1);
    const int m = 31;
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < m; ++j) {
        Vec2 t = best_t + cell * Vec2(-2.5 + 5.0 * i / (m - 1), -2.5 + 5.0 * j / (m - 1));
        if (!d_.u_periodic) t.x() = std::clamp(t.x(), 0.0, 1.0);
        t.y() = std::clamp(t.y(), 0.0, 1.0);
        best = std::min(best, (s_.Point(At(t)) - p).norm());
      }
    }
    return best;
  }

 private:
  static constexpr int kN = 101;
  static double T(int i) { return double(i) / (kN - 1); }
  Vec2 At(const Vec2& t) const {
    return Vec2(d_.lower.x() + (d_.upper.x() - d_.lower.x()) * t.x(),
                d_.lower.y() + (d_.upper.y() - d_.lower.y()) * t.y());
  }
  const Surface& s_;
  ChartDomain d_;
  std::vector<Vec3> points_;
};

double GridSearchDistance(const Surface& s, const Vec3& p) { return GridSearch(s).Distance(p); }

// Largest |principal curvature| over the domain: the query offsets stay well inside the focal
// distance so that the foot point is the nearest point.
double MaxAbsCurvature(const Surface& s) {
  double k_max = 0.0;
  for (const Vec2& alpha : DomainGrid(s, 9, 21, 1.0)) {
    Eigen::SelfAdjointEigenSolver<Mat2> solver(s.Geometry(alpha).curvature);
    k_max = std::max(k_max, solver.eigenvalues().cwiseAbs().maxCoeff());
  }
  return k_max;
}

TEST(Project, ReturnsTheNearestPointAgreeingWithAGridSearch) {
  for (const auto& test_case : AllCases()) {
    SCOPED_TRACE(test_case.label);
    const Surface& s = *test_case.surface;
    const double offset = 0.3 / std::max(MaxAbsCurvature(s), 1.0);
    const GridSearch grid_search(s);
    for (const Vec2& alpha0 : DomainGrid(s, 3, 3, 0.7)) {
      for (double sign : {1.0, -1.0}) {
        const Vec3 p = s.Point(alpha0) + sign * offset * s.Normal(alpha0);
        const Vec2 guess = alpha0 + Vec2(0.2, 0.1 * (s.Domain().upper.y() - s.Domain().lower.y()));
        const Vec2 alpha = s.Project(p, guess);
        SCOPED_TRACE(::testing::Message() << "alpha0 = " << alpha0.transpose() << " p = "
                                          << p.transpose() << " -> " << alpha.transpose());
        EXPECT_TRUE(s.Domain().Contains(alpha));
        const double dist = (s.Point(alpha) - p).norm();
        const double grid = grid_search.Distance(p);
        EXPECT_LE(dist, grid + 1e-12);
        EXPECT_NEAR(dist, offset, 1e-10);
        EXPECT_LT((s.Point(alpha) - s.Point(alpha0)).norm(), 1e-7);
      }
    }
  }
}

TEST(Project, ClampsToTheDomainBoundary) {
  // Beyond the saddle's end, past the cylinder's cap, outside the plane's rectangle.
  const Saddle saddle(0.3, 2.0, 0.6);
  const Cylinder cylinder(0.4, 1.0);
  const Plane plane(2.0, 3.0);
  const Ellipsoid ellipsoid(0.5, 0.8);
  struct Query {
    const Surface* surface;
    Vec3 p;
    Vec2 guess;
  };
  const Query queries[] = {
      {&saddle, Vec3(0.5, 0.1, 0.6), Vec2(0.0, 0.2)},
      {&saddle, Vec3(-0.2, 0.4, -0.9), Vec2(2.0, -0.1)},
      {&cylinder, Vec3(0.3, 0.5, 1.7), Vec2(1.0, 0.9)},
      {&plane, Vec3(3.0, -4.0, 0.5), Vec2(0.0, 0.0)},
      {&ellipsoid, Vec3(0.0, 0.0, 2.0), Vec2(0.3, 1.0)},  // over the pole: clamped latitude
  };
  for (const Query& q : queries) {
    SCOPED_TRACE(q.surface->Kind());
    const Vec2 alpha = q.surface->Project(q.p, q.guess);
    EXPECT_TRUE(q.surface->Domain().Contains(alpha)) << alpha.transpose();
    const double dist = (q.surface->Point(alpha) - q.p).norm();
    EXPECT_LE(dist, GridSearchDistance(*q.surface, q.p) + 1e-9);
  }
  EXPECT_EQ(plane.Project(Vec3(3.0, -4.0, 0.5), Vec2::Zero()), Vec2(2.0, -3.0));
  EXPECT_NEAR(saddle.Project(Vec3(0.5, 0.1, 0.6), Vec2(0.0, 0.2)).y(), 0.3, 1e-15);
}

// The closed forms of plane, sphere and cylinder agree with the generic Newton search.
TEST(Project, ClosedFormsAgreeWithTheGenericSearch) {
  const Plane plane(2.0, 3.0);
  const Sphere sphere(0.7);
  const Cylinder cylinder(0.4, 1.0);
  const Surface* surfaces[] = {&plane, &sphere, &cylinder};
  for (const Surface* s : surfaces) {
    SCOPED_TRACE(s->Kind());
    for (const Vec2& alpha0 : DomainGrid(*s, 4, 4, 0.8)) {
      for (double offset : {0.15, -0.1}) {
        const Vec3 p = s->Point(alpha0) + offset * s->Normal(alpha0) + Vec3(0.01, -0.02, 0.03);
        const Vec2 guess = alpha0 + Vec2(0.1, 0.05);
        const Vec2 closed = s->Project(p, guess);
        const Vec2 generic = s->Surface::Project(p, guess);
        EXPECT_LT((s->Point(closed) - s->Point(generic)).norm(), 1e-9)
            << closed.transpose() << " vs " << generic.transpose();
        EXPECT_LE((s->Point(closed) - p).norm(), (s->Point(generic) - p).norm() + 1e-12);
      }
    }
  }
}

TEST(Project, DegenerateQueriesGiveFinitePointsInTheDomain) {
  const Sphere sphere(0.7);
  const Cylinder cylinder(0.4);
  const Ellipsoid ellipsoid(0.5, 0.6);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Centre of the sphere, the cylinder axis, the poles, a NaN guess.
  for (const Vec2& a : {sphere.Project(Vec3::Zero(), Vec2(0.3, 0.2)),
                        sphere.Project(Vec3(0, 0, 2), Vec2(0.3, 0.2)),
                        sphere.Project(Vec3(1, 2, 0), Vec2(nan, nan)),
                        cylinder.Project(Vec3(0, 0, 0.5), Vec2(1.0, 0.0)),
                        ellipsoid.Project(Vec3(0, 0, -2), Vec2(0.3, 0.2)),
                        ellipsoid.Project(Vec3(1, 2, 0), Vec2(nan, nan))}) {
    EXPECT_TRUE(a.allFinite()) << a.transpose();
    EXPECT_TRUE(sphere.Domain().Contains(a)) << a.transpose();
  }
  EXPECT_EQ(sphere.Project(Vec3::Zero(), Vec2(0.3, 0.2)), Vec2(0.3, 0.2));
  EXPECT_NEAR(cylinder.Project(Vec3(0, 0, 0.5), Vec2(1.0, 0.0)).x(), 1.0, 0.0);
  EXPECT_NEAR(sphere.Project(Vec3(0, 0, 2), Vec2(0.3, 0.2)).y(), 0.5 * kPi, 2e-6);
}

// On a nearly round spheroid every outside point has a single nearest point; Newton reaches it
// from guesses all around the surface (except the antipode, a maximum of the distance).
TEST(Project, ConvergesFromDistantGuessesOnARoundishSpheroid) {
  const Ellipsoid ellipsoid(0.5, 0.6);
  const Vec2 alpha0(0.7, 0.3);
  const Vec3 p = ellipsoid.Point(alpha0) + 0.2 * ellipsoid.Normal(alpha0);
  for (int i = 0; i < 8; ++i) {
    for (double v : {-1.2, -0.5, 0.0, 0.5, 1.2}) {
      const Vec2 guess(alpha0.x() + 2 * kPi * i / 8 - 0.3, v);
      const Vec2 alpha = ellipsoid.Project(p, guess);
      EXPECT_LT((ellipsoid.Point(alpha) - ellipsoid.Point(alpha0)).norm(), 1e-8)
          << "guess " << guess.transpose() << " -> " << alpha.transpose();
    }
  }
}

}  // namespace
}  // namespace biomorph
