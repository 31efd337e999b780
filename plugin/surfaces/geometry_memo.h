// Surface::Geometry remembered for the last two points asked of it.
//
// Geometry is a pure function of the chart and its coordinates, so a remembered entry whose
// surface and alpha match bitwise is what a new call would return. The contact plugin keeps one
// per side: a step's advance starts at the coordinates the last commit ended at, whose geometry
// that evaluation computed, so the first stage finds it here (and an evaluation that does not
// move, a repeated mj_forward, finds both of its points). The two entries are a PairMemo's
// (geometry/pair_memo.h).
#pragma once

#include <cstring>

#include "plugin/geometry/pair_memo.h"
#include "plugin/surfaces/surface.h"

namespace biomorph {

class GeometryMemo {
 public:
  // surface.Geometry(alpha), from memory when it was the last or the one before. Throws what
  // Geometry throws (SurfaceError at a singular point); nothing is remembered then.
  SurfaceGeometry Get(const Surface& surface, const Vec2& alpha) {
    Key key;
    key.surface = &surface;
    std::memcpy(key.alpha, alpha.data(), sizeof(key.alpha));
    return memo_.Get(key, [&](SurfaceGeometry* g) { *g = surface.Geometry(alpha); });
  }

 private:
  struct Key {
    const Surface* surface = nullptr;
    double alpha[2] = {0.0, 0.0};
    bool operator==(const Key& other) const {
      return surface == other.surface && std::memcmp(alpha, other.alpha, sizeof(alpha)) == 0;
    }
  };
  PairMemo<Key, SurfaceGeometry> memo_;
};

}  // namespace biomorph
