// Surface::Geometry remembered for the last two points asked of it.
//
// Geometry is a pure function of the chart and its coordinates, so a remembered entry whose
// surface and alpha match bitwise is what a new call would return. The contact plugin keeps one
// per side: a step's advance starts at the coordinates the last commit ended at, whose geometry
// that evaluation computed, so the first stage finds it here (and an evaluation that does not
// move, a repeated mj_forward, finds both of its points). Two entries, so that an evaluation's
// start and end points both stay while RK4's stages alternate between them.
#pragma once

#include <cstring>

#include "plugin/surfaces/surface.h"

namespace biomorph {

class GeometryMemo {
 public:
  // surface.Geometry(alpha), from memory when it was the last or the one before. Throws what
  // Geometry throws (SurfaceError at a singular point); nothing is remembered then.
  SurfaceGeometry Get(const Surface& surface, const Vec2& alpha) {
    for (const Entry& entry : entries_) {
      if (entry.surface == &surface && std::memcmp(entry.alpha, alpha.data(), sizeof(entry.alpha)) == 0) {
        return entry.geometry;
      }
    }
    Entry& entry = entries_[next_];
    entry.geometry = surface.Geometry(alpha);
    entry.surface = &surface;
    std::memcpy(entry.alpha, alpha.data(), sizeof(entry.alpha));
    next_ = 1 - next_;
    return entry.geometry;
  }
 private:
  struct Entry {
    const Surface* surface = nullptr;
    double alpha[2] = {0.0, 0.0};
    SurfaceGeometry geometry;
  };
  Entry entries_[2];
  int next_ = 0;
};

}  // namespace biomorph
