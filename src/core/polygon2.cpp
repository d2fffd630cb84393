#include "core/polygon2.h"

#include <algorithm>

#include <polyclipping/clipper.hpp>

#include <cmath>
#include <numbers>
#include <string>

#include "core/error.h"

namespace fabkit {
namespace {

namespace cl = ClipperLib;

static_assert(kMaxCoordinateMm * kClipperUnitsPerMm * 4 < double(cl::hiRange),
              "safe range must stay well inside Clipper's coordinate range");

void check_mm(double x, const char* what) {
  if (!std::isfinite(x) || std::abs(x) > kMaxCoordinateMm)
    throw InputError(std::string("polygon2: ") + what + " " + std::to_string(x) +
                     " mm is not finite or beyond the supported ±" +
                     std::to_string(kMaxCoordinateMm) + " mm");
}

cl::cInt to_units(double mm) { return static_cast<cl::cInt>(std::llround(mm * kClipperUnitsPerMm)); }

cl::Paths to_clipper(const Polygons2& polys) {
  cl::Paths paths;
  paths.reserve(polys.size());
  for (const Polygon2& poly : polys) {
    cl::Path path;
    path.reserve(poly.size());
    for (const Vec2& p : poly) {
      check_mm(p.x(), "coordinate");
      check_mm(p.y(), "coordinate");
      path.emplace_back(to_units(p.x()), to_units(p.y()));
    }
    paths.push_back(std::move(path));
  }
  return paths;
}

Polygons2 from_clipper(const cl::Paths& paths) {
  Polygons2 polys;
  polys.reserve(paths.size());
  for (const cl::Path& path : paths) {
    if (path.size() < 3) continue;
    Polygon2 poly;
    poly.reserve(path.size());
    for (const cl::IntPoint& p : path)
      poly.emplace_back(double(p.X) / kClipperUnitsPerMm, double(p.Y) / kClipperUnitsPerMm);
    polys.push_back(std::move(poly));
  }
  return polys;
}

cl::PolyFillType to_clipper(FillRule fill) {
  return fill == FillRule::kEvenOdd ? cl::pftEvenOdd : cl::pftNonZero;
}

Polygons2 boolean(const Polygons2& a, const Polygons2& b, cl::ClipType op, FillRule fill) {
  cl::Clipper clipper;
  clipper.AddPaths(to_clipper(a), cl::ptSubject, true);
  clipper.AddPaths(to_clipper(b), cl::ptClip, true);
  cl::Paths out;
  if (!clipper.Execute(op, out, to_clipper(fill), to_clipper(fill)))
    throw InternalError("polygon2: Clipper boolean operation failed");
  return from_clipper(out);
}

}  // namespace

Polygons2 polygon_union(const Polygons2& a, const Polygons2& b, FillRule fill) {
  return boolean(a, b, cl::ctUnion, fill);
}
Polygons2 polygon_intersection(const Polygons2& a, const Polygons2& b, FillRule fill) {
  return boolean(a, b, cl::ctIntersection, fill);
}
Polygons2 polygon_difference(const Polygons2& a, const Polygons2& b, FillRule fill) {
  return boolean(a, b, cl::ctDifference, fill);
}
Polygons2 polygon_xor(const Polygons2& a, const Polygons2& b, FillRule fill) {
  return boolean(a, b, cl::ctXor, fill);
}

namespace {

// Clipper offset of `paths` (closed polygons, closed lines or open paths per `end`), after the
// option checks both public offsets share.
Polygons2 run_offset(const Polygons2& paths, double delta_mm, const OffsetOptions& options, cl::EndType end) {
  check_mm(delta_mm, "offset");
  if (!(options.miter_limit >= 1.0) || !std::isfinite(options.miter_limit))
    throw InputError("polygon2: miter_limit must be a finite number >= 1");
  if (!(options.arc_tolerance_mm > 0.0) || !std::isfinite(options.arc_tolerance_mm))
    throw InputError("polygon2: arc_tolerance_mm must be a positive length");
  const cl::JoinType join = options.join == JoinType::kRound   ? cl::jtRound
                            : options.join == JoinType::kMiter ? cl::jtMiter
                                                               : cl::jtSquare;
  cl::ClipperOffset offset(options.miter_limit, options.arc_tolerance_mm * kClipperUnitsPerMm);
  offset.AddPaths(to_clipper(paths), join, end);
  cl::Paths out;
  offset.Execute(out, delta_mm * kClipperUnitsPerMm);
  return from_clipper(out);
}

}  // namespace

Polygons2 offset_polyline(const Polygon2& path, bool closed, double delta_mm, const OffsetOptions& options) {
  if (!(delta_mm > 0)) throw InputError("polygon2: a polyline band needs a positive width");
  return run_offset(Polygons2{path}, delta_mm, options, closed ? cl::etClosedLine : cl::etOpenRound);
}

Polygons2 offset_polygons(const Polygons2& polys, double delta_mm, const OffsetOptions& options) {
  return run_offset(polys, delta_mm, options, cl::etClosedPolygon);
}

double signed_area(const Polygon2& poly) {
  if (poly.size() < 3) return 0.0;
  // Relative to the first vertex, so that far-from-origin rings keep their digits.
  const Vec2 o = poly[0];
  double twice = 0.0;
  for (std::size_t i = 1; i + 1 < poly.size(); ++i) {
    const Vec2 a = poly[i] - o, b = poly[i + 1] - o;
    twice += a.x() * b.y() - a.y() * b.x();
  }
  return 0.5 * twice;
}

double signed_area(const Polygons2& polys) {
  double area = 0.0;
  for (const Polygon2& p : polys) area += signed_area(p);
  return area;
}

Polygons2 simplify_polygons(const Polygons2& polys, FillRule fill) {
  cl::Paths out;
  cl::SimplifyPolygons(to_clipper(polys), out, to_clipper(fill));
  return from_clipper(out);
}

Polygons2 clean_polygons(const Polygons2& polys, double tolerance_mm) {
  if (!(tolerance_mm >= 0.0) || !std::isfinite(tolerance_mm))
    throw InputError("polygon2: clean tolerance must be a non-negative length");
  cl::Paths paths = to_clipper(polys);
  cl::CleanPolygons(paths, tolerance_mm * kClipperUnitsPerMm);
  return from_clipper(paths);
}

Polygon2 convex_hull(std::vector<Vec2> pts) {
  const auto cross = [](const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); };
  std::sort(pts.begin(), pts.end(),
            [](const Vec2& a, const Vec2& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  Polygon2 h(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(h[k - 1] - h[k - 2], pts[i] - h[k - 2]) <= 0) --k;
    h[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(h[k - 1] - h[k - 2], pts[i] - h[k - 2]) <= 0) --k;
    h[k++] = pts[i];
  }
  h.resize(k - 1);
  return h;
}

Vec2 area_centroid(const Polygons2& polys) {
  Vec2 sum = Vec2::Zero(), mean = Vec2::Zero();
  double area2 = 0.0;
  size_t n = 0;
  for (const Polygon2& ring : polys)
    for (size_t e = 0; e < ring.size(); ++e) {
      const Vec2& a = ring[e];
      const Vec2& b = ring[(e + 1) % ring.size()];
      const double w = a.x() * b.y() - b.x() * a.y();
      area2 += w;
      sum += w * (a + b);
      mean += a;
      ++n;
    }
  if (std::abs(area2) > 1e-12) return sum / (3.0 * area2);
  return n ? Vec2(mean / double(n)) : Vec2::Zero();
}

double min_area_rect_angle(const Polygon2& hull) {
  double best_area = INFINITY, best_angle = 0.0;
  for (size_t e = 0; e < hull.size(); ++e) {
    const Vec2 d = hull[(e + 1) % hull.size()] - hull[e];
    if (d.squaredNorm() == 0.0) continue;
    const double angle = -std::atan2(d.y(), d.x());
    const double c = std::cos(angle), s = std::sin(angle);
    Vec2 lo = Vec2::Constant(INFINITY), hi = Vec2::Constant(-INFINITY);
    for (const Vec2& p : hull) {
      const Vec2 q = rotated(p, c, s);
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
    const double area = (hi - lo).prod();
    if (area < best_area * (1 - 1e-12)) {
      best_area = area;
      best_angle = angle;
    }
  }
  double a = std::fmod(best_angle, std::numbers::pi / 2);
  if (a < 0) a += std::numbers::pi / 2;
  if (std::numbers::pi / 2 - a < 1e-9) a = 0.0;
  return a;
}

}  // namespace fabkit
