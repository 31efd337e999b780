// The map of Montana's equations (PrepareMontana, contact_kinematics.h) remembered for the last
// two states asked of it.
//
// The map is a pure function of the two geometries, psi and the options, and each geometry of its
// surface and coordinates, so a remembered entry whose surfaces, coordinates, psi and options
// match bitwise is what PrepareMontana would return. The contact plugin keeps one per contact: an
// evaluation reports eta' at the coordinates it ends at, and the next step's advance starts there
// (its first stage k1 = F(eta) takes the same map with the screw's twist instead of the bodies'
// velocities), so the map is prepared once for both. The two entries are a PairMemo's
// (geometry/pair_memo.h).
#pragma once

#include <cstring>

#include "plugin/geometry/pair_memo.h"
#include "plugin/kinematics/contact_kinematics.h"

namespace biomorph {

class MontanaMemo {
 public:
  // PrepareMontana(geometry_f, geometry_o, psi, options), from memory when it was the last or the
  // one before. geometry_f must be surface_f.Geometry(alpha_f), geometry_o likewise (the key holds
  // the surfaces and coordinates, not the geometries). The reference stays valid until the next
  // Get.
  const MontanaMap& Get(const Surface& surface_f, const Vec2& alpha_f, const SurfaceGeometry& geometry_f,
                        const Surface& surface_o, const Vec2& alpha_o, const SurfaceGeometry& geometry_o,
                        double psi, const MontanaOptions& options) {
    Key key;
    key.surface_f = &surface_f;
    key.surface_o = &surface_o;
    key.motion = options.motion;
    const double values[kValues] = {alpha_f(0), alpha_f(1), alpha_o(0), alpha_o(1), psi,
                                    options.curvature_tolerance, options.hinge_relative_tolerance};
    std::memcpy(key.values, values, sizeof(key.values));
    return memo_.Get(key, [&](MontanaMap* map) { PrepareMontana(geometry_f, geometry_o, psi, options, map); });
  }

  // How many maps Get has prepared (its misses).
  long evaluations() const { return memo_.evaluations(); }

 private:
  static constexpr int kValues = 7;
  struct Key {
    const Surface* surface_f = nullptr;
    const Surface* surface_o = nullptr;
    ContactMotion motion = ContactMotion::kRolling;
    double values[kValues] = {};  // alpha_f, alpha_o, psi, the options' tolerances (compared bitwise)
    bool operator==(const Key& other) const {
      return surface_f == other.surface_f && surface_o == other.surface_o && motion == other.motion &&
             std::memcmp(values, other.values, sizeof(values)) == 0;
    }
  };
  PairMemo<Key, MontanaMap> memo_;
};

}  // namespace biomorph
