#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>

#include "core/error.h"
#include "flexmold/cut_prisms.h"

namespace fabkit::flexmold {
namespace {

using Epick = CGAL::Exact_predicates_inexact_constructions_kernel;
using EpickMesh = CGAL::Surface_mesh<Epick::Point_3>;

// The V's cross-section; `depth` below the surface (≤ CutGeometry::depth where the object is thin).
// `tan_half` is the tangent of the V's half-angle (0: a slab as wide as the gap).
std::array<Vec3, 4> cut_section(const Vec3& p, const Vec3& n, const Vec3& b, double depth, double h,
                                double tan_half, const CutGeometry& g) {
  const double w0 = std::max(0.0, 0.5 * g.gap - depth * tan_half);
  const double w1 = 0.5 * g.gap + h * tan_half;
  return {p - depth * n - w0 * b, p - depth * n + w0 * b, p + h * n + w1 * b, p + h * n - w1 * b};
}

// A point q of a cut prism, at height s above its cut point `on_line`, nicks the cavity wall when
// it is inside the object, or within 0.05 mm of it (the inner surface tolerance), at a surface
// point farther than two gaps from the cut: the wall would be opened beside the cut. This catches
// what near_other_part lets through, surfaces facing along the prism, e.g. the far wall of a
// crevice the cut runs along (measured on bunny00 at --resolution 30: the wall nicked 0.75 mm,
// 2.4 mm above the cut, facing the same way).
bool nicks_wall(const ObjectField& field, const ClosestPoint& c, const Vec3& q, double s,
                const Vec3& on_line, const CutGeometry& g) {
  if (s <= g.gap || (c.point - on_line).norm() <= 2 * g.gap) return false;
  return c.distance < 0.05 || !field.outside(q, c);
}

// Where a cut prism must stop: at another part of the object, or at the wall beside the cut.
bool cut_blocked(const ObjectField& field, const ClosestPoint& c, const Vec3& q, double s, const Vec3& dir,
                 const Vec3& on_line, const CutGeometry& g) {
  return near_other_part(field, c, s, dir) || nicks_wall(field, c, q, s, on_line, g);
}

// Height of the section above p: the smallest s ≥ thickness (in steps) at which the section's top
// edge is beyond the outer surface by `margin` (concave regions need more than the thickness).
// If the shell is pinched against another part of the object first, or the V would nick the
// cavity wall, the cut stops short of it (the cut is blind there) and `blind` is set.
double cut_height(const ObjectField& field, const Vec3& p, const Vec3& n, const Vec3& b,
                  double depth, double tan_half, const CutGeometry& g, bool& blind) {
  const double step = 0.125 * g.thickness;
  double last = step;
  for (double s = step; s <= 4 * g.thickness; s += step) {
    const auto sec = cut_section(p, n, b, depth, s, tan_half, g);
    bool beyond = s >= g.thickness + g.margin;
    for (const Vec3& q : {Vec3(sec[2]), Vec3(sec[3]), Vec3(p + s * n)}) {
      const ClosestPoint c = field.closest(q);
      if (cut_blocked(field, c, q, s, n, p, g)) {
        blind = true;
        return last;
      }
      beyond = beyond && c.distance >= g.thickness + g.margin && field.outside(q, c);
    }
    if (beyond) return s;
    last = s;
  }
  blind = true;
  return last;
}

// One cross-section of a cut prism: the cut point, its frame, depth below and height above the
// surface, and the V's half-angle tangent.
struct Section {
  Vec3 p, n, b;
  double depth, h, tan_half;
  bool blind;
};

std::array<Vec3, 4> corners(const Section& s, const CutGeometry& g) {
  return cut_section(s.p, s.n, s.b, s.depth, s.h, s.tan_half, g);
}

// The section at p: the full V if it gets through the shell; else, where the V would nick the
// wall or meet another part, a slab as wide as the gap if that gets through (a narrow crevice
// the V does not fit in); else the blind V.
Section make_section(const ObjectField& field, const Vec3& p, const Vec3& n, const Vec3& b,
                     double depth, const CutGeometry& g) {
  Section sec{p, n, b, depth, 0, g.tan_half, false};
  sec.h = cut_height(field, p, n, b, depth, g.tan_half, g, sec.blind);
  if (sec.blind && g.tan_half > 0) {
    bool slab_blind = false;
    const double h = cut_height(field, p, n, b, depth, 0.0, g, slab_blind);
    if (!slab_blind) sec = {p, n, b, depth, h, 0.0, false};
  }
  return sec;
}

// A cut polyline comes with its points on the surface but its chords through it (simulation-mesh
// spacing, a few mm). The prism of a chord is the hull of two sections oriented by the normals
// at its ends, so where the surface bends between them the hull opens the cavity wall far wider
// than the gap. Chords are halved — midpoint moved onto the surface — until their end normals
// differ by < 10° and the midpoint lies within gap/4 of the chord (or the chord is min_step).
std::vector<Vec3> refine_on_surface(const std::vector<Vec3>& pts, bool closed, const ObjectField& field,
                                    double gap, double min_step) {
  const double cos_max = std::cos(10.0 * std::numbers::pi / 180.0);
  auto normal = [&](const Vec3& p) { return field.normal_at(field.closest(p)); };
  std::vector<Vec3> out;
  const int n = static_cast<int>(pts.size());
  const int segments = closed ? n : n - 1;
  std::function<void(const Vec3&, const Vec3&, const Vec3&, const Vec3&, int)> split =
      [&](const Vec3& a, const Vec3& na, const Vec3& b, const Vec3& nb, int level) {
        // out already ends with a; appends the inner points and b.
        if (level < 8 && (b - a).norm() > 2 * min_step) {
          const Vec3 mid = 0.5 * (a + b);
          const ClosestPoint c = field.closest(mid);
          if (na.dot(nb) < cos_max || c.distance > 0.25 * gap) {
            const Vec3 nm = field.normal_at(c);
            split(a, na, c.point, nm, level + 1);
            split(c.point, nm, b, nb, level + 1);
            return;
          }
        }
        out.push_back(b);
      };
  if (n < 2) return pts;
  out.push_back(pts[0]);
  Vec3 na = normal(pts[0]);
  for (int i = 0; i < segments; ++i) {
    const Vec3& b = pts[(i + 1) % n];
    const Vec3 nb = normal(b);
    split(out.back(), na, b, nb, 0);
    na = nb;
  }
  if (closed) out.pop_back();  // the first point again
  return out;
}

// The cut layout's polylines meet at junctions (exactly shared end points: the same simulation
// vertex). Where only two meet nearly in line, the prisms of their end sections would cross each
// other at a shallow angle right at the cavity wall — the same configuration for any shift of the cutters,
// which breaks the rounded boolean (measured on a torus: 121 self-intersections in every retry) —
// so the two become one polyline, whose section there follows the averaged tangent. Where three or
// more meet, each is extended by 0.3 gap along its end tangent, so that its end face
// lies inside the grooves of the others (whose half-width there is ≥ gap/2) instead of on their
// walls. Ends that meet nothing (slit tips) or meet at a corner stay as they are.
std::vector<std::vector<Vec3>> join_at_junctions(const std::vector<std::vector<Vec3>>& cuts, double gap) {
  using Key = std::array<double, 3>;
  auto key = [](const Vec3& p) { return Key{p.x(), p.y(), p.z()}; };
  std::vector<std::vector<Vec3>> lines;
  for (const auto& c : cuts)
    if (c.size() >= 2) lines.push_back(c);
  std::map<Key, std::vector<int>> ends;  // point → 2·line + end (0 front, 1 back)
  for (int i = 0; i < static_cast<int>(lines.size()); ++i) {
    if (key(lines[i].front()) == key(lines[i].back())) continue;  // already closed
    ends[key(lines[i].front())].push_back(2 * i);
    ends[key(lines[i].back())].push_back(2 * i + 1);
  }
  // Chain through the degree-2 junctions.
  std::vector<char> used(lines.size(), 0);
  auto away = [&](int end) {  // unit direction from the end point into its line
    const std::vector<Vec3>& l = lines[end / 2];
    return Vec3(end % 2 ? Vec3(l[l.size() - 2] - l.back()) : Vec3(l[1] - l.front())).normalized();
  };
  // The other line end at this end's point, if exactly two meet and the lines go on nearly
  // straight (turn ≤ 30°): a sharp corner inside one polyline would get a section along the
  // bisector, wide open across the cut (measured on hand: the wall nicked 0.69 mm), so lines
  // meeting at a corner keep their own end sections.
  auto partner = [&](int end) {
    const Vec3& p = end % 2 ? lines[end / 2].back() : lines[end / 2].front();
    const auto it = ends.find(key(p));  // closed lines have no entry
    if (it == ends.end() || it->second.size() != 2) return -1;
    const std::vector<int>& at = it->second;
    const int other = at[0] == end ? at[1] : at[0];
    if (!(away(end).dot(away(other)) < -std::cos(30.0 * std::numbers::pi / 180.0))) return -1;
    return other;
  };
  std::vector<std::vector<Vec3>> out;
  for (int start = 0; start < static_cast<int>(lines.size()); ++start) {
    if (used[start]) continue;
    // Walk back from the front to the chain's first line (or around a loop back to start).
    int line = start, front_end = 2 * start;
    for (int guard = 0; guard < static_cast<int>(lines.size()); ++guard) {
      const int q = partner(front_end);
      if (q < 0 || q / 2 == start) break;
      line = q / 2;
      front_end = q % 2 ? 2 * line : 2 * line + 1;  // the far end of that line
    }
    std::vector<Vec3> chain;
    int cur = line;
    bool reversed = front_end % 2 == 1;
    while (cur >= 0 && !used[cur]) {
      used[cur] = 1;
      std::vector<Vec3> pts = lines[cur];
      if (reversed) std::reverse(pts.begin(), pts.end());
      chain.insert(chain.end(), chain.empty() ? pts.begin() : pts.begin() + 1, pts.end());
      const int back_end = reversed ? 2 * cur : 2 * cur + 1;
      const int q = partner(back_end);
      if (q < 0) break;
      cur = q / 2;
      reversed = q % 2 == 1;
      if (used[cur]) {  // a loop: close it
        if (key(chain.back()) != key(chain.front())) chain.push_back(chain.front());
        break;
      }
    }
    out.push_back(std::move(chain));
  }
  // Extend the ends at junctions of three or more.
  for (auto& pts : out) {
    if (key(pts.front()) == key(pts.back())) continue;
    for (int side = 0; side < 2; ++side) {
      const Vec3& p = side ? pts.back() : pts.front();
      const auto it = ends.find(key(p));
      if (it == ends.end() || it->second.size() < 3) continue;
      const Vec3& q = side ? pts[pts.size() - 2] : pts[1];
      const Vec3 d = p - q;
      if (!(d.norm() > 0.0)) continue;
      const Vec3 tip = p + 0.3 * gap * d.normalized();
      if (side)
        pts.push_back(tip);
      else
        pts.insert(pts.begin(), tip);
    }
  }
  return out;
}

// cut_height checks each cross-section on its own, but a prism piece is the convex hull of two,
// which can reach where neither section does: another part of the object bulging between them (a
// finger beside the cut, closer at mid-chord than at either end; measured on hand at --resolution
// 30: the wall nicked 0.41 mm, 3.2 mm from the nearest cut), or, where consecutive sections are
// turned far apart (a crease, a corner of the polyline), the hull's faces spanning from one
// section's top to the other's foot, low over the wall beside the cut (0.08 mm there). This
// samples the hull's faces every ~0.4 mm with the tests of cut_height, each sample measured from
// the nearest point of the chord a.p–c.p along the interpolated normal.
bool piece_hits_wall(const ObjectField& field, const Section& a, const Section& c,
                     const CutGeometry& g) {
  const auto sa = corners(a, g), sc = corners(c, g);
  std::vector<Epick::Point_3> points;
  for (const auto* sec : {&sa, &sc})
    for (const Vec3& q : *sec) points.emplace_back(q.x(), q.y(), q.z());
  EpickMesh hull;
  CGAL::convex_hull_3(points.begin(), points.end(), hull);
  if (hull.number_of_faces() == 0) return false;  // flat: cuts nothing
  const Vec3 chord = c.p - a.p;
  const double chord2 = chord.squaredNorm();
  // Balls known to hold no surface point within 0.5 mm (both tests need one nearer): samples in
  // them need no query (the distance is 1-Lipschitz). The last few are kept.
  std::array<std::pair<Vec3, double>, 8> clear;
  clear.fill({Vec3::Zero(), 0.0});
  int next_clear = 0;
  auto hits = [&](const Vec3& q) {
    const double u = chord2 > 0 ? std::clamp((q - a.p).dot(chord) / chord2, 0.0, 1.0) : 0.0;
    const Vec3 on_line = a.p + u * chord;
    const Vec3 dir = ((1 - u) * a.n + u * c.n).normalized();
    const double s = (q - on_line).dot(dir);
    if (s <= 0) return false;  // the foot of the prism, inside the object
    for (const auto& [centre, radius] : clear)
      if ((q - centre).squaredNorm() < radius * radius) return false;
    const ClosestPoint cp = field.closest(q);
    if (cut_blocked(field, cp, q, s, dir, on_line, g)) return true;
    if (cp.distance > 0.6 && field.outside(q, cp)) {
      clear[next_clear] = {q, cp.distance - 0.5};
      next_clear = (next_clear + 1) % static_cast<int>(clear.size());
    }
    return false;
  };
  const double spacing = 0.4;
  for (const auto f : hull.faces()) {
    std::array<Vec3, 3> v;
    int k = 0;
    for (const auto h : CGAL::halfedges_around_face(hull.halfedge(f), hull)) {
      const auto& p = hull.point(hull.target(h));
      v[k++] = Vec3(p.x(), p.y(), p.z());
      if (k == 3) break;
    }
    const double longest = std::max({(v[1] - v[0]).norm(), (v[2] - v[1]).norm(), (v[0] - v[2]).norm()});
    const int m = std::max(1, static_cast<int>(std::ceil(longest / spacing)));
    for (int i = 0; i <= m; ++i)
      for (int j = 0; i + j <= m; ++j) {
        const double bi = static_cast<double>(i) / m, bj = static_cast<double>(j) / m;
        if (hits((1 - bi - bj) * v[0] + bi * v[1] + bj * v[2])) return true;
      }
  }
  return false;
}

}  // namespace

std::vector<std::vector<Vec3>> cut_pieces(const std::vector<std::vector<Vec3>>& cuts,
                                          const ObjectField& field, const CutGeometry& g,
                                          int& blind_sections, int& slab_sections,
                                          std::vector<std::vector<Vec3>>& followed) {
  std::vector<std::vector<Vec3>> pieces;
  const double min_step = std::max(0.25 * g.gap, 1e-3);
  for (const auto& raw : join_at_junctions(cuts, g.gap)) {
    std::vector<Vec3> pts;
    for (const Vec3& q : raw) {
      if (!q.allFinite()) throw InputError("cut polyline: a point is not finite");
      if (pts.empty() || (q - pts.back()).norm() >= min_step) pts.push_back(q);
    }
    bool closed = false;
    if (pts.size() >= 4 && (pts.back() - pts.front()).norm() < min_step) {
      pts.pop_back();
      closed = true;
    }
    pts = refine_on_surface(pts, closed, field, g.gap, min_step);
    followed.push_back(pts);
    if (closed) followed.back().push_back(pts.front());
    const int n = static_cast<int>(pts.size());
    if (n < 2) continue;  // a cut shorter than the gap cuts nothing
    std::vector<Section> sections(n);
    for (int i = 0; i < n; ++i) {
      const int prev = closed ? (i + n - 1) % n : std::max(i - 1, 0);
      const int next = closed ? (i + 1) % n : std::min(i + 1, n - 1);
      const Vec3 t = (pts[next] - pts[prev]).normalized();
      const ClosestPoint c = field.closest(pts[i]);
      Vec3 normal = field.normal_at(c);
      normal -= normal.dot(t) * t;
      if (normal.norm() < 1e-6) normal = t.unitOrthogonal();
      normal.normalize();
      const Vec3 b = t.cross(normal);
      // Below the surface the prism stays within the inner half of a thin part, so it cannot
      // reach the cavity wall on the far side.
      double depth = g.depth;
      if (const auto hit = field.index().ray_cast(pts[i] - 1e-4 * normal, -normal))
        depth = std::min(depth, 0.45 * (hit->t + 1e-4));
      sections[i] = make_section(field, pts[i], normal, b, depth, g);
    }
    const int segments = closed ? n : n - 1;
    // A piece that runs into another part or nicks the wall between its sections: narrow both
    // ends to slabs, then lower them a step at a time, until none does (each change is rechecked
    // with the neighbours it shares a section with).
    const double step = 0.125 * g.thickness;
    for (bool changed = true; changed;) {
      changed = false;
      for (int i = 0; i < segments; ++i) {
        Section& a = sections[i];
        Section& c = sections[(i + 1) % n];
        if (std::max(a.h, c.h) <= step || !piece_hits_wall(field, a, c, g)) continue;
        for (Section* sec : {&a, &c}) {
          if (sec->tan_half > 0) {
            sec->tan_half = 0;
            sec->blind = false;
            sec->h = cut_height(field, sec->p, sec->n, sec->b, sec->depth, 0.0, g, sec->blind);
          } else {
            sec->h = std::max(step, sec->h - step);
            sec->blind = true;
          }
        }
        changed = true;
      }
    }
    for (const Section& sec : sections) {
      blind_sections += sec.blind;
      slab_sections += sec.tan_half == 0 && g.tan_half > 0;
    }
    for (int i = 0; i < segments; ++i) {
      std::vector<Vec3> hull;
      for (const Section* sec : {&sections[i], &sections[(i + 1) % n]}) {
        const auto c = corners(*sec, g);
        hull.insert(hull.end(), c.begin(), c.end());
      }
      pieces.push_back(std::move(hull));
    }
  }
  return pieces;
}

}  // namespace fabkit::flexmold
