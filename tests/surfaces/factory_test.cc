// MakeSurface and the parameter validation of every surface.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "plugin/surfaces/surfaces.h"

namespace biomorph {
namespace {

const double kInf = std::numeric_limits<double>::infinity();
const double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(MakeSurface, BuildsEveryKindWithItsParameters) {
  EXPECT_EQ(MakeSurface("plane", {})->Kind(), "plane");
  EXPECT_EQ(MakeSurface("plane", {1.0, 2.0})->Domain().upper, Vec2(1.0, 2.0));
  auto sphere = MakeSurface("sphere", {0.25});
  EXPECT_EQ(sphere->Kind(), "sphere");
  EXPECT_NEAR(sphere->Point(Vec2(0.3, 0.2)).norm(), 0.25, 1e-15);
  EXPECT_EQ(MakeSurface("cylinder", {0.1})->Domain().upper.y(), kInf);
  EXPECT_EQ(MakeSurface("cylinder", {0.1, 0.5})->Domain().upper.y(), 0.5);
  auto ellipsoid = MakeSurface("ellipsoid", {0.3, 0.6});
  EXPECT_EQ(ellipsoid->Kind(), "ellipsoid");
  EXPECT_NEAR(ellipsoid->Point(Vec2(0.0, 0.0)).x(), 0.3, 1e-15);
  auto saddle = MakeSurface("saddle", {0.02, 10.0, 0.04});
  EXPECT_EQ(saddle->Kind(), "saddle");
  EXPECT_NEAR(saddle->Point(Vec2(0.0, 0.02)).x(), 0.02 + 10.0 * 0.02 * 0.02, 1e-15);
  EXPECT_EQ(saddle->Domain().upper.y(), 0.02);
}

struct BadCase {
  std::string kind;
  std::vector<double> params;
  std::vector<std::string> must_mention;  // kind, parameter, value
};

TEST(MakeSurface, InvalidParametersThrowNamingKindParameterAndValue) {
  const std::vector<BadCase> cases = {
      {"sphere", {0.0}, {"sphere", "'radius'", "0"}},
      {"sphere", {-1.5}, {"sphere", "'radius'", "-1.5"}},
      {"sphere", {kNaN}, {"sphere", "'radius'", "nan"}},
      {"sphere", {kInf}, {"sphere", "'radius'", "inf"}},
      {"cylinder", {-0.2}, {"cylinder", "'radius'", "-0.2"}},
      {"cylinder", {0.2, 0.0}, {"cylinder", "'half_length'", "0"}},
      {"cylinder", {0.2, -3.0}, {"cylinder", "'half_length'", "-3"}},
      {"plane", {0.0, 1.0}, {"plane", "'half_u'", "0"}},
      {"plane", {1.0, -2.0}, {"plane", "'half_v'", "-2"}},
      {"ellipsoid", {0.0, 1.0}, {"ellipsoid", "'equatorial_radius'", "0"}},
      {"ellipsoid", {1.0, -2.0}, {"ellipsoid", "'polar_semi_axis'", "-2"}},
      {"saddle", {0.0, 1.0, 1.0}, {"saddle", "'r_c'", "0"}},
      {"saddle", {-0.1, 1.0, 1.0}, {"saddle", "'r_c'", "-0.1"}},
      {"saddle", {0.1, 1.0, 0.0}, {"saddle", "'length'", "0"}},
      {"saddle", {0.1, 1.0, -1.0}, {"saddle", "'length'", "-1"}},
      {"saddle", {1.0, -5.0, 1.0}, {"saddle", "'a'", "-5", "r_c + a (l/2)^2"}},  // r(l/2) < 0
      {"saddle", {1.0, -4.0, 1.0}, {"saddle", "'a'", "-4"}},                     // r(l/2) = 0
      {"saddle", {1.0, kNaN, 1.0}, {"saddle", "'a'", "nan"}},
      {"torus", {1.0, 0.5}, {"torus", "unknown"}},
      {"", {}, {"unknown"}},
      {"sphere", {}, {"sphere", "radius", "got 0"}},
      {"sphere", {1.0, 2.0}, {"sphere", "radius", "got 2"}},
      {"plane", {1.0}, {"plane", "half_u", "got 1"}},
      {"cylinder", {1.0, 2.0, 3.0}, {"cylinder", "half_length", "got 3"}},
      {"ellipsoid", {1.0}, {"ellipsoid", "polar_semi_axis", "got 1"}},
      {"saddle", {1.0, 2.0}, {"saddle", "r_c", "got 2"}},
  };
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.kind + " with " + std::to_string(c.params.size()) + " parameters");
    try {
      MakeSurface(c.kind, c.params);
      ADD_FAILURE() << "no exception";
    } catch (const SurfaceError& e) {
      const std::string message = e.what();
      for (const std::string& word : c.must_mention) {
        EXPECT_NE(message.find(word), std::string::npos) << "'" << word << "' not in: " << message;
      }
    }
  }
}

TEST(SurfaceConstructors, ValidateLikeTheFactory) {
  EXPECT_THROW(Sphere(-1.0), SurfaceError);
  EXPECT_THROW(Cylinder(1.0, kNaN), SurfaceError);
  EXPECT_THROW(Plane(kNaN, 1.0), SurfaceError);
  EXPECT_THROW(Ellipsoid(1.0, 0.0), SurfaceError);
  EXPECT_THROW(Saddle(0.1, -1.0, 1.0), SurfaceError);  // 0.1 - 0.25 < 0
  EXPECT_NO_THROW(Saddle(0.1, -0.3, 1.0));              // barrel, 0.1 - 0.075 > 0
  EXPECT_NO_THROW(Plane(kInf, kInf));
  // SurfaceError is an invalid_argument.
  EXPECT_THROW(Sphere(0.0), std::invalid_argument);
}

}  // namespace
}  // namespace biomorph
