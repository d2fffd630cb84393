// Small builders shared by the joinery tests: axis-aligned rectangles and slice planes.
#pragma once

#include "joinery/slices.h"

namespace fabkit::joinery::testing {

//! The rectangle [x0, x1] × [y0, y1], counter-clockwise.
inline Polygon2 rect(double x0, double y0, double x1, double y1) {
  return {Vec2(x0, y0), Vec2(x1, y0), Vec2(x1, y1), Vec2(x0, y1)};
}

//! The plane through `origin` with in-plane axes u, v (normalized here).
inline SlicePlane plane(const Vec3& origin, const Vec3& u, const Vec3& v) {
  SlicePlane p;
  p.origin = origin;
  p.u = u.normalized();
  p.v = v.normalized();
  return p;
}

}  // namespace fabkit::joinery::testing
