#include "joinery/mate_labels.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "joinery/stroke_font.h"

namespace fabkit::joinery {

int add_mate_labels(Part& part, const Structure& structure, int s, const std::vector<int>& step_of,
                    double thickness, bool* has_joint) {
  int labelled = 0;
  bool joined = false;
  const Slice& slice = structure.slices[s];
  for (const Joint& j : structure.joints) {
    if (j.a != s && j.b != s) continue;
    joined = true;
    const Vec2 m = slice.plane.to_2d(j.middle());
    const double sign = j.a == s ? 1.0 : -1.0;
    const Vec2 dir = sign * Vec2(j.direction.dot(slice.plane.u), j.direction.dot(slice.plane.v)).normalized();
    const Vec2 side(-dir.y(), dir.x());
    const std::string text = std::to_string(step_of[j.a == s ? j.b : j.a]);
    bool placed = false;
    const double w = 0.5 * slit_width(j.angle_rad, thickness) + 1.0;
    for (double h = std::min(4.0, std::max(2.0, 0.3 * j.length())); h >= 1.5 && !placed; h *= 0.75) {
      const Vec2 extent = text_extent(text, h);
      const Vec2 candidates[] = {m + w * side, m - (w + extent.y()) * side, m - extent.x() * dir + w * side,
                                 m - extent.x() * dir - (w + extent.y()) * side,
                                 m - (extent.x() + 1.0) * dir - 0.5 * extent.y() * side};
      for (const Vec2& origin : candidates) {
        Polygons2 box = {{origin, origin + extent.x() * dir, origin + extent.x() * dir + extent.y() * side,
                          origin + extent.y() * side}};
        if (signed_area(box) < 0) std::reverse(box[0].begin(), box[0].end());
        if (std::abs(signed_area(polygon_difference(box, part.cut))) > 1e-6) continue;
        for (auto& stroke : stroke_text(text, h, origin, std::atan2(dir.y(), dir.x())))
          part.engrave.push_back(std::move(stroke));
        placed = true;
        break;
      }
    }
    labelled += placed;
  }
  if (has_joint) *has_joint = joined;
  return labelled;
}

}  // namespace fabkit::joinery
