#include "joinery/slices.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.h"
#include "core/slicing.h"
#include "joinery/insertion.h"

namespace fabkit::joinery {

namespace {

bool point_in_ring(const Polygon2& ring, const Vec2& p) {
  bool inside = false;
  for (size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
    const Vec2& a = ring[i];
    const Vec2& b = ring[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

}  // namespace

SlicePlane SlicePlane::through(const Vec3& point, const Vec3& n) {
  const Vec3 normal = n.normalized();
  int axis = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(normal[k]) < std::abs(normal[axis])) axis = k;
  const Vec3 e = Vec3::Unit(axis);
  SlicePlane p;
  p.origin = point;
  p.u = (e - e.dot(normal) * normal).normalized();
  p.v = normal.cross(p.u);
  return p;
}

Polygons2 cross_section(const Mesh& mesh, const Topology& topology, const SlicePlane& plane) {
  Polygons2 rings;
  for (const Polyline3& loop : slice_plane(mesh, topology, plane.origin, plane.normal())) {
    if (!loop.closed || loop.points.size() < 3) continue;
    Polygon2 ring;
    ring.reserve(loop.points.size());
    for (const Vec3& p : loop.points) ring.push_back(plane.to_2d(p));
    rings.push_back(std::move(ring));
  }
  if (rings.empty()) return {};
  return polygon_union(rings, {}, FillRule::kNonZero);
}

std::vector<Polygons2> region_pieces(const Polygons2& region) {
  std::vector<int> outer;
  for (int i = 0; i < static_cast<int>(region.size()); ++i)
    if (signed_area(region[i]) > 0) outer.push_back(i);
  std::vector<Polygons2> pieces(outer.size());
  for (size_t k = 0; k < outer.size(); ++k) pieces[k].push_back(region[outer[k]]);
  for (const Polygon2& ring : region) {
    if (signed_area(ring) > 0 || ring.empty()) continue;
    // The hole belongs to the smallest outer ring containing it.
    int best = -1;
    double best_area = 0.0;
    for (size_t k = 0; k < outer.size(); ++k) {
      const double area = signed_area(region[outer[k]]);
      if (point_in_ring(region[outer[k]], ring[0]) && (best < 0 || area < best_area)) {
        best = static_cast<int>(k);
        best_area = area;
      }
    }
    if (best >= 0) pieces[best].push_back(ring);
  }
  return pieces;
}

std::vector<std::array<double, 2>> line_intervals(const Polygons2& region, const Vec2& p, const Vec2& d) {
  // Crossings with the winding change seen when sweeping t upwards: an edge going from the left
  // of the line to its right (cross(d, q − p) from > 0 to < 0) enters a counter-clockwise ring.
  std::vector<std::pair<double, int>> crossings;
  const double dd = d.squaredNorm();
  for (const Polygon2& ring : region)
    for (size_t i = 0; i < ring.size(); ++i) {
      const Vec2& q0 = ring[i];
      const Vec2& q1 = ring[(i + 1) % ring.size()];
      const double s0 = cross2(d, q0 - p), s1 = cross2(d, q1 - p);
      const bool c0 = s0 < 0, c1 = s1 < 0;
      if (c0 == c1) continue;
      const Vec2 x = q0 + (s0 / (s0 - s1)) * (q1 - q0);
      crossings.push_back({(x - p).dot(d) / dd, c1 ? +1 : -1});
    }
  std::sort(crossings.begin(), crossings.end());
  std::vector<std::array<double, 2>> out;
  int winding = 0;
  double start = 0.0;
  for (const auto& [t, dw] : crossings) {
    const int before = winding;
    winding += dw;
    if (before == 0 && winding != 0) start = t;
    if (before != 0 && winding == 0 && t > start) out.push_back({start, t});
  }
  return out;
}

namespace {

// Sorted union of intervals.
std::vector<std::array<double, 2>> merge_intervals(std::vector<std::array<double, 2>> v) {
  std::sort(v.begin(), v.end());
  std::vector<std::array<double, 2>> out;
  for (const auto& iv : v)
    if (!out.empty() && iv[0] <= out.back()[1]) out.back()[1] = std::max(out.back()[1], iv[1]);
    else out.push_back(iv);
  return out;
}

}  // namespace

std::vector<Joint> slice_joints(const Slice& a, const Slice& b, double min_length_mm, const Vec3& up,
                                double thickness_mm) {
  const Vec3 na = a.plane.normal(), nb = b.plane.normal();
  Vec3 d = na.cross(nb);
  const double dn = d.norm();
  if (dn < 1e-9) return {};
  // A point on both planes: x = (h_a (n_b × d) + h_b (d × n_a)) / |d|², h = n · origin.
  const double ha = na.dot(a.plane.origin), hb = nb.dot(b.plane.origin);
  const Vec3 p = (ha * nb.cross(d) + hb * d.cross(na)) / (dn * dn);
  d /= dn;
  if (d.dot(up) < 0) d = -d;
  const double angle = std::acos(std::clamp(std::abs(na.dot(nb)), 0.0, 1.0));
  // With a thickness: where the slice has material anywhere across the band the other plate
  // crosses (lines at offsets up to half the crossing width), so plates that touch only off the
  // mid-line (a ribbon curving back near the other) still count as meeting there.
  const double half = thickness_mm > 0 ? 0.5 * plate_crossing_width(angle, thickness_mm) : 0.0;
  const auto intervals = [&](const Slice& s) {
    const Vec2 d2(d.dot(s.plane.u), d.dot(s.plane.v));
    const Vec2 side = Vec2(-d2.y(), d2.x()).normalized();
    if (half <= 0) return line_intervals(s.region, s.plane.to_2d(p), d2);
    std::vector<std::array<double, 2>> all;
    for (double f : {-1.0, -0.5, 0.0, 0.5, 1.0})
      for (const auto& iv : line_intervals(s.region, s.plane.to_2d(p) + f * half * side, d2)) all.push_back(iv);
    return merge_intervals(all);
  };
  const auto ia = intervals(a), ib = intervals(b);
  std::vector<Joint> out;
  for (const auto& x : ia)
    for (const auto& y : ib) {
      const double t0 = std::max(x[0], y[0]), t1 = std::min(x[1], y[1]);
      if (t1 - t0 < min_length_mm) continue;
      Joint j;
      j.a = a.id;
      j.b = b.id;
      j.start = p + t0 * d;
      j.end = p + t1 * d;
      j.direction = d;
      j.angle_rad = angle;
      out.push_back(j);
    }
  return out;
}

double slit_width(double angle_rad, double thickness_mm) {
  return (std::abs(std::tan(std::numbers::pi / 2 - angle_rad)) + 1.0) * thickness_mm;
}

Polygon2 slit_rectangle(const Slice& slice, const Joint& joint, double thickness_mm, double overshoot_mm) {
  if (slice.id != joint.a && slice.id != joint.b) throw InternalError("slit_rectangle: slice is not in the joint");
  const double sign = slice.id == joint.a ? 1.0 : -1.0;
  const Vec2 m = slice.plane.to_2d(joint.middle());
  const Vec2 dir = sign * Vec2(joint.direction.dot(slice.plane.u), joint.direction.dot(slice.plane.v)).normalized();
  // Eq. 3.1's λ is narrower than the band the other plate actually crosses at oblique joints
  // (τ(1 + cos α)/sin α, see plate_crossing_width), so a rigid sheet would jam: cut the wider.
  // Plus two Clipper units a side: the booleans round every corner to 1/kClipperUnitsPerMm, which
  // would leave the cut slit up to ~2e-6 mm narrower than required (measured on hand).
  const double half = 0.5 * std::max(slit_width(joint.angle_rad, thickness_mm),
                                     plate_crossing_width(joint.angle_rad, thickness_mm)) +
                      2.0 / kClipperUnitsPerMm;
  const Vec2 side(-dir.y(), dir.x());
  // Out through the boundary across the slit's whole width (an edge oblique to the slit leaves a
  // corner otherwise): the farthest exit, along the centre line and both sides, of the material
  // interval that starts behind the middle.
  // The sides are capped at 5 half-widths past the centre line's exit (edges up to ~79° oblique),
  // so a side running along material does not carry the slit through the rest of the piece.
  const auto exit = [&](double w) {
    double t = 0.0;
    for (const auto& iv : line_intervals(slice.region, m + w * side, dir))
      if (iv[0] <= 1e-9 && iv[1] >= 0) t = std::max(t, iv[1]);
    return t;
  };
  const double centre = std::max(0.5 * joint.length(), exit(0.0));
  const double t_end = std::max(centre, std::min(std::max(exit(-half), exit(half)), centre + 5.0 * half));
  Polygon2 r = {m - half * side, m - half * side + (t_end + overshoot_mm) * dir,
                m + half * side + (t_end + overshoot_mm) * dir, m + half * side};
  if (slice.id == joint.a && !slice.insertion.isZero()) {
    Vec2 ins(slice.insertion.dot(slice.plane.u), slice.insertion.dot(slice.plane.v));
    if (ins.norm() > 1e-9 && std::abs(cross2(ins.normalized(), dir)) > 1e-9) {
      ins.normalize();  // at 90° or more the sweep runs sideways: the slit cuts the piece apart
      // Sweep of b's plate relative to a (thesis Fig. 3.6) over a's slide, or far enough to
      // leave a's region.
      Vec2 lo = m, hi = m;
      for (const Polygon2& ring : slice.region)
        for (const Vec2& q : ring) {
          lo = lo.cwiseMin(q);
          hi = hi.cwiseMax(q);
        }
      const double far = slice.travel_mm > 0 ? slice.travel_mm + overshoot_mm : (hi - lo).norm() + t_end + overshoot_mm;
      std::vector<Vec2> pts = r;
      for (const Vec2& q : r) pts.push_back(q + far * ins);
      r = convex_hull(pts);
    }
  }
  if (signed_area(r) < 0) std::reverse(r.begin(), r.end());
  return r;
}

bool region_contains(const Polygons2& region, const Vec2& p) {
  for (const auto& iv : line_intervals(region, p, Vec2(1, 0)))
    if (iv[0] <= 0 && iv[1] >= 0) return true;
  return false;
}

Structure explode_pieces(const Structure& structure, double min_area_mm2) {
  Structure out;
  std::vector<std::vector<int>> pieces_of(structure.slices.size());
  std::vector<int> index_of;
  for (size_t i = 0; i < structure.slices.size(); ++i) {
    const Slice& s = structure.slices[i];
    if (s.id >= static_cast<int>(index_of.size())) index_of.resize(s.id + 1, -1);
    index_of[s.id] = static_cast<int>(i);
    for (Polygons2& piece : region_pieces(s.region)) {
      if (std::abs(signed_area(piece)) < min_area_mm2) continue;
      Slice p = s;
      p.id = static_cast<int>(out.slices.size());
      p.source = s.source >= 0 ? s.source : s.id;
      p.region = std::move(piece);
      pieces_of[i].push_back(p.id);
      out.slices.push_back(std::move(p));
    }
  }
  const auto holder = [&](int id, const Vec3& x) {
    if (id < 0 || id >= static_cast<int>(index_of.size()) || index_of[id] < 0) return -1;
    for (int p : pieces_of[index_of[id]])
      if (region_contains(out.slices[p].region, out.slices[p].plane.to_2d(x))) return p;
    return -1;
  };
  for (const Joint& j : structure.joints) {
    const int a = holder(j.a, j.middle()), b = holder(j.b, j.middle());
    if (a < 0 || b < 0) continue;
    Joint k = j;
    k.a = a;
    k.b = b;
    out.joints.push_back(k);
  }
  return out;
}

Polygons2 ribbon_region(const Polygons2& section, const Polygon2& trace, bool closed, double depth_mm) {
  if (!(depth_mm > 0)) throw InputError("ribbon: the depth must be positive");
  if (trace.size() < 2 || section.empty()) return {};
  return polygon_intersection(section, offset_polyline(trace, closed, depth_mm));
}

Structure waffle_structure(const Mesh& mesh, const WaffleOptions& options) {
  if (!(options.spacing_mm > 0) || !(options.thickness_mm > 0))
    throw InputError("waffle: spacing and thickness must be positive");
  const Topology topology = build_topology(mesh);
  Vec3 lo = mesh.positions[0], hi = mesh.positions[0];
  for (const Vec3& p : mesh.positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Vec3 centre = 0.5 * (lo + hi), extent = hi - lo;
  Structure s;
  // Planes x = const: frame (y, z); planes y = const: frame (−x, z), so v is up in both.
  for (int axis = 0; axis < 2; ++axis) {
    const int count = std::max(1, static_cast<int>(std::floor(extent[axis] / options.spacing_mm)));
    for (int k = 0; k < count; ++k) {
      Slice slice;
      slice.id = static_cast<int>(s.slices.size());
      slice.plane.origin = centre;
      slice.plane.origin[axis] = centre[axis] + (k - 0.5 * (count - 1)) * options.spacing_mm;
      slice.plane.u = axis == 0 ? Vec3::UnitY() : Vec3(-Vec3::UnitX());
      slice.plane.v = Vec3::UnitZ();
      slice.region = cross_section(mesh, topology, slice.plane);
      if (!slice.region.empty()) s.slices.push_back(std::move(slice));
    }
  }
  for (const Slice& a : s.slices)
    for (const Slice& b : s.slices) {
      if (std::abs(a.plane.normal().x()) < 0.5 || std::abs(b.plane.normal().y()) < 0.5) continue;
      for (Joint j : slice_joints(a, b, options.min_joint_mm)) {
        // The y slice (b) is lowered onto the x slice (a): in the shared convention the plugged
        // slice is `a` and moves along +direction, so swap and point the direction down.
        std::swap(j.a, j.b);
        std::swap(j.start, j.end);
        j.direction = -j.direction;
        s.joints.push_back(j);
      }
    }
  return s;
}

std::vector<Polygons2> slit_regions(const Structure& structure, double thickness_mm) {
  std::vector<Polygons2> slits(structure.slices.size());
  std::vector<int> index_of;
  for (size_t i = 0; i < structure.slices.size(); ++i) {
    const int id = structure.slices[i].id;
    if (id >= static_cast<int>(index_of.size())) index_of.resize(id + 1, -1);
    index_of[id] = static_cast<int>(i);
  }
  for (const Joint& j : structure.joints)
    for (int id : {j.a, j.b}) {
      const int i = index_of.at(id);
      slits[i].push_back(slit_rectangle(structure.slices[i], j, thickness_mm));
    }
  std::vector<Polygons2> out(structure.slices.size());
  for (size_t i = 0; i < structure.slices.size(); ++i)
    out[i] = slits[i].empty() ? structure.slices[i].region : polygon_difference(structure.slices[i].region, slits[i]);
  return out;
}

}  // namespace fabkit::joinery
