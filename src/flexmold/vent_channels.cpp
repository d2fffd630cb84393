#include "flexmold/vent_channels.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/shapes.h"

namespace fabkit::flexmold {
namespace {

// The distance along `dir` from `apex` at which a channel of radius r is clear of the shell, or
// a negative value if another part of the object (or nothing within `reach`) is met first.
double channel_exit(const ObjectField& field, const Vec3& apex, const Vec3& dir, double r,
                    double thickness, double margin, double reach) {
  const Vec3 side1 = dir.unitOrthogonal(), side2 = dir.cross(side1);
  const double step = 0.25 * std::min(r, thickness);
  for (double s = step; s < reach; s += step) {
    const Vec3 q = apex + s * dir;
    bool clear = true;
    for (const Vec3& x : {q, Vec3(q + r * side1), Vec3(q - r * side1), Vec3(q + r * side2),
                          Vec3(q - r * side2)}) {
      const ClosestPoint c = field.closest(x);
      if (s > r && near_other_part(field, c, s, dir)) return -1;
      clear = clear && c.distance >= thickness + margin && field.outside(x, c);
    }
    if (clear) return s;
  }
  return -1;
}

VentChannel vent_channel(const ObjectField& field, const Vec3& apex, const Vec3& up,
                         double diameter, double thickness, double margin, double reach,
                         bool& blocked) {
  VentChannel ch;
  ch.diameter_mm = diameter;
  const double r = 0.5 * diameter;
  std::vector<Vec3> dirs{up};
  const Vec3 e1 = up.unitOrthogonal(), e2 = up.cross(e1);
  for (double tilt_deg : {15.0, 30.0, 45.0})
    for (int k = 0; k < 8; ++k) {
      const double tilt = tilt_deg * std::numbers::pi / 180, phi = k * std::numbers::pi / 4;
      dirs.push_back(std::cos(tilt) * up +
                     std::sin(tilt) * (std::cos(phi) * e1 + std::sin(phi) * e2));
    }
  Vec3 dir = up;
  double exit = -1;
  for (const Vec3& d : dirs) {
    exit = channel_exit(field, apex, d, r, thickness, margin, reach);
    if (exit > 0) {
      dir = d;
      break;
    }
  }
  blocked = exit < 0;
  if (blocked) exit = reach;  // straight up through whatever is above
  double depth = std::max(r, 0.5);
  while (depth > 0.02 && !field.index().contains(apex - depth * dir)) depth *= 0.5;
  ch.bottom = apex - depth * dir;
  ch.top = apex + (exit + std::max(r, 0.5 * thickness)) * dir;
  return ch;
}

}  // namespace

// One channel per vent kept by the plan; the highest kept maximum gets the pour hole.
std::vector<VentChannel> vent_channels(const Mesh& object, const ObjectField& field,
                                       const VentPlan& plan, const MoldOptions& options,
                                       double margin, int& blocked_count) {
  const double t = options.thickness_mm;
  const double reach = bounding_box(object).diagonal() + 4 * t;
  std::vector<VentChannel> channels;
  for (int m : plan.vents) {
    const bool pour = m == plan.pour;
    bool blocked = false;
    VentChannel ch = vent_channel(field, object.positions[plan.maxima[m].vertex], plan.up,
                                  pour ? options.pour_diameter_mm : options.vent_diameter_mm, t,
                                  margin, reach, blocked);
    blocked_count += blocked;
    ch.pour_hole = pour;
    ch.maximum = m;
    channels.push_back(ch);
  }
  return channels;
}

Mesh channel_mesh(const VentChannel& ch) {
  const double r = 0.5 * ch.diameter_mm;
  const Vec3 axis = ch.top - ch.bottom;
  const int around = std::clamp(static_cast<int>(std::ceil(2 * std::numbers::pi * r / 0.4)), 12, 48);
  Mesh m = shapes::cylinder(r, axis.norm(), around, 1, true);
  transform(m, rotation_to_z(axis).transpose(), ch.bottom);
  return m;
}

}  // namespace fabkit::flexmold
