#include "joinery/sheet_labels.h"

#include <cmath>
#include <numbers>
#include <optional>

#include "core/error.h"

namespace fabkit::joinery {

namespace {

double cross(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}


// Non-zero winding number of `p` in `polys` (holes are clockwise, so they count −1).
bool inside(const Polygons2& polys, const Vec2& p) {
  int winding = 0;
  for (const Polygon2& ring : polys)
    for (size_t e = 0; e < ring.size(); ++e) {
      const Vec2& a = ring[e];
      const Vec2& b = ring[(e + 1) % ring.size()];
      if (a.y() <= p.y()) {
        if (b.y() > p.y() && cross(a, b, p) > 0) ++winding;
      } else if (b.y() <= p.y() && cross(a, b, p) < 0) {
        --winding;
      }
    }
  return winding != 0;
}

// Lower-left corner (in the frame turned by −angle, where the text runs along +x) of the w × h
// box nearest to the centroid that lies inside `material`, if any.
std::optional<Vec2> label_spot(const Polygons2& material, double angle, double w, double h, double step) {
  const double c = std::cos(-angle), s = std::sin(-angle);
  Polygons2 turned = material;
  Vec2 lo = Vec2::Constant(INFINITY), hi = Vec2::Constant(-INFINITY);
  for (Polygon2& ring : turned)
    for (Vec2& p : ring) {
      p = rotated(p, c, s);
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  if (hi.x() - lo.x() < w || hi.y() - lo.y() < h) return std::nullopt;
  const Vec2 centre = area_centroid(turned);
  std::vector<Vec2> corners;  // candidate lower-left corners, nearest centre first
  for (double y = lo.y(); y + h <= hi.y(); y += step)
    for (double x = lo.x(); x + w <= hi.x(); x += step) corners.emplace_back(x, y);
  const auto dist = [&](const Vec2& p) { return (p + Vec2(0.5 * w, 0.5 * h) - centre).squaredNorm(); };
  std::stable_sort(corners.begin(), corners.end(),
                   [&](const Vec2& a, const Vec2& b) { return dist(a) < dist(b); });
  for (const Vec2& p : corners) {
    const Polygon2 box = {p, p + Vec2(w, 0), p + Vec2(w, h), p + Vec2(0, h)};
    // Cheap rejection first; the exact test is that nothing of the box lies outside the material.
    bool corners_in = inside(turned, p + Vec2(0.5 * w, 0.5 * h));
    for (const Vec2& q : box) corners_in = corners_in && inside(turned, q);
    if (!corners_in) continue;
    if (std::abs(signed_area(polygon_difference({box}, turned))) <= 1e-9 * w * h) return p;
  }
  return std::nullopt;
}

}  // namespace

bool add_label(Part& part, std::string_view text, const LabelOptions& options) {
  if (!std::isfinite(options.height_mm) || !std::isfinite(options.min_height_mm) ||
      options.min_height_mm <= 0 || options.min_height_mm > options.height_mm)
    throw InputError("add_label: need 0 < min_height_mm <= height_mm");
  if (!std::isfinite(options.clearance_mm) || options.clearance_mm < 0)
    throw InputError("add_label: clearance_mm must be >= 0");
  text_extent(text, options.height_mm);  // validates the characters
  if (text.empty() || signed_area(part.cut) <= 0.0) return false;
  std::vector<Vec2> points;
  for (const Polygon2& ring : part.cut) points.insert(points.end(), ring.begin(), ring.end());
  const std::vector<Vec2> hull = convex_hull(points);
  // Text directions in the part frame: along the long side of the minimum-area rectangle, across
  // it, then plain x when that differs.
  const double mar = min_area_rect_angle(hull);
  Vec2 lo = Vec2::Constant(INFINITY), hi = Vec2::Constant(-INFINITY);
  for (const Vec2& p : hull) {
    const Vec2 q = rotated(p, std::cos(mar), std::sin(mar));
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  const double along = (hi.x() - lo.x() >= hi.y() - lo.y()) ? -mar : -mar + std::numbers::pi / 2;
  std::vector<double> angles = {along, along + std::numbers::pi / 2};
  if (mar > 1e-9) angles.push_back(0.0);
  for (double& a : angles) a = std::remainder(a, 2 * std::numbers::pi);
  const double clear = options.clearance_mm;
  std::vector<double> heights;
  for (double h = options.height_mm; h > options.min_height_mm * (1 + 1e-9); h *= 0.8) heights.push_back(h);
  heights.push_back(options.min_height_mm);
  for (double h : heights) {
    const Vec2 e = text_extent(text, h);
    for (double angle : angles) {
      // Keep the text readable: a direction pointing left (or straight down) is turned round.
      if (std::cos(angle) < -1e-9 || (std::cos(angle) <= 1e-9 && std::sin(angle) < 0))
        angle = std::remainder(angle + std::numbers::pi, 2 * std::numbers::pi);
      const std::optional<Vec2> spot =
          label_spot(part.cut, angle, e.x() + 2 * clear, e.y() + 2 * clear, 0.5 * h);
      if (!spot) continue;
      const Vec2 origin = rotated(*spot + Vec2(clear, clear), std::cos(angle), std::sin(angle));
      for (Polyline2& line : stroke_text(text, h, origin, angle)) part.engrave.push_back(std::move(line));
      return true;
    }
  }
  return false;
}

}  // namespace fabkit::joinery
