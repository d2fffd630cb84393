#include "joinery/insertion.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"

// Geometry. The moving piece p and a standing piece q are prisms: material × [−τ/2, τ/2] along
// their normals. The plates intersect iff some point y of p's mid-plane, inside p's material, has
// a normal segment y + s·n_p (|s| ≤ τ/2) meeting q's plate; the set of such y is q's footprint F.
//
// Non-parallel planes. Let L be their intersection line, l its unit direction, e_q = n_q × l (in
// q's plane, across L) and e_p = n_p × l. A point of q's plate is X = P0 + t·l + δ·e_q + r·n_q with
// (t, δ) in q's material (coordinates along and across L in q's plane) and |r| ≤ τ/2. It is inside
// p's slab iff |A·δ + B·r| ≤ τ/2, with A = n_p·e_q (|A| = sin α) and B = n_p·n_q (|B| = cos α); its
// projection into p's mid-plane is (t, x) with x = C·δ + D·r, C = e_p·e_q, D = e_p·n_q. In the
// cross-section across L this is the parallelogram p-slab ∩ q-slab, with vertices at
// δ = ±W and ±W', W = (τ/2)(1 + |B|)/|A|, W' = (τ/2)(1 − |B|)/|A|; its extent across L in p's
// plane is also ±W. So an infinite q covers the band |x| ≤ W of p's plane: the full width
// 2W = τ(1 + cos α)/sin α = τ·cot(α/2) is (τ/sin α) — q's own cut through p's mid-plane — plus
// τ·cot α, the drift of that cut across p's thickness. Eq. 3.1 has τ in place of τ/sin α, so it
// equals 2W only at α = 90° and is narrower below (60°: 1.577τ against 1.732τ).
//
// Exact footprint of a finite q. For a fixed δ the admissible r form an interval [r_lo(δ),
// r_hi(δ)]; between consecutive breakpoints −W, −W', W', W the active bounds do not change, so
// r_lo and r_hi are linear there. Clip q's material, in (t, δ), to each of these slabs and cut the
// result into trapezoids with sides parallel to δ (convex pieces K). Over K the set
// {(t, δ, r) : (t, δ) ∈ K, r_lo(δ) ≤ r ≤ r_hi(δ)} is a convex polytope whose vertices are the
// vertices of K lifted to r_lo and r_hi; its image (t, C·δ + D·r) is therefore the convex hull of
// those 2·|K| points. F is the union of these hulls.
//
// Motion. p moves along +d from −∞·d to its place; relative to p, q sits at its final position
// plus s·d for s from +∞ down to 0, so the region of p's plane swept by q's footprint is F ⊕ {s·d :
// s ≥ 0} (F's pieces extended towards +d: p's leading side, where its slits open). For a convex
// hull K this is conv(K ∪ (K + S·d)) for S larger than both plates' extent. The collision area is
// that region ∩ p's material. Contact is not collision: both materials are first shrunk by the
// tolerance (a wall flush with the other plate, or a slit end touching the other's slit end, then
// leaves a gap), and the area must exceed max(tol², 1e-6) mm².
//
// Parallel planes (sin α < 1e-6): the plates overlap iff their mid-planes are closer than τ and
// the materials overlap in projection; q's material is mapped into p's plane (trapezoids again, as
// convex pieces for the sweep) and swept the same way.

namespace fabkit::joinery {

namespace {

constexpr double kParallelSin = 1e-6;


// Cuts a well-formed region into trapezoids with two sides parallel to y, between consecutive
// vertex abscissae: each is {a0, b0, b1, a1}: lower edge a0 (x0) → b0 (x1), upper edge a1 → b1.
std::vector<std::array<Vec2, 4>> trapezoids(const Polygons2& region) {
  struct Edge {
    Vec2 a, b;  // a.x < b.x
    int winding;
    double y(double x) const {
      const double t = std::clamp((x - a.x()) / (b.x() - a.x()), 0.0, 1.0);
      return a.y() + t * (b.y() - a.y());
    }
  };
  constexpr double kEps = 1e-9;
  std::vector<Edge> edges;
  std::vector<double> xs;
  for (const Polygon2& ring : region)
    for (size_t i = 0; i < ring.size(); ++i) {
      const Vec2& p0 = ring[i];
      const Vec2& p1 = ring[(i + 1) % ring.size()];
      xs.push_back(p0.x());
      if (std::abs(p1.x() - p0.x()) < kEps) continue;
      // Going +x is a lower boundary of a counter-clockwise ring: crossing it upwards enters.
      if (p0.x() < p1.x())
        edges.push_back({p0, p1, +1});
      else
        edges.push_back({p1, p0, -1});
    }
  std::sort(xs.begin(), xs.end());
  std::vector<double> cuts;
  for (double x : xs)
    if (cuts.empty() || x - cuts.back() > kEps) cuts.push_back(x);
  std::sort(edges.begin(), edges.end(), [](const Edge& e, const Edge& f) { return e.a.x() < f.a.x(); });
  std::vector<std::array<Vec2, 4>> out;
  std::vector<const Edge*> active;
  struct Crossing {
    double ym, y0, y1;
    int winding;
  };
  std::vector<Crossing> crossings;
  size_t next = 0;
  for (size_t i = 0; i + 1 < cuts.size(); ++i) {
    const double x0 = cuts[i], x1 = cuts[i + 1], xm = 0.5 * (x0 + x1);
    while (next < edges.size() && edges[next].a.x() <= x0 + kEps) active.push_back(&edges[next++]);
    active.erase(std::remove_if(active.begin(), active.end(), [&](const Edge* e) { return e->b.x() <= x0 + kEps; }),
                 active.end());
    crossings.clear();
    for (const Edge* e : active)
      if (e->b.x() >= x1 - kEps) crossings.push_back({e->y(xm), e->y(x0), e->y(x1), e->winding});
    std::sort(crossings.begin(), crossings.end(), [](const Crossing& a, const Crossing& b) { return a.ym < b.ym; });
    int winding = 0;
    const Crossing* low = nullptr;
    for (const Crossing& c : crossings) {
      const int before = winding;
      winding += c.winding;
      if (before == 0 && winding != 0) low = &c;
      if (before != 0 && winding == 0 && low)
        out.push_back({Vec2(x0, low->y0), Vec2(x1, low->y1), Vec2(x1, c.y1), Vec2(x0, c.y0)});
    }
  }
  return out;
}

struct Box {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = Vec3::Constant(-std::numeric_limits<double>::infinity());
};

struct Prepared {
  Vec3 n;
  Vec3 d = Vec3::Zero();  // unit or zero
  Polygons2 shrunk;       // material shrunk by the tolerance
  Box box;                // of the plate (material ± τ/2 along n)
};

// Whether p's box, moved along −d from its place (s ≥ 0; s = 0 only if d is zero), meets q's box:
// the ray from p's centre against q's box grown by p's half extent.
bool swept_box_meets(const Box& p, const Vec3& d, const Box& q) {
  const Vec3 c = 0.5 * (p.lo + p.hi), h = 0.5 * (p.hi - p.lo);
  const Vec3 lo = q.lo - h, hi = q.hi + h;
  double s0 = 0.0, s1 = d.isZero() ? 0.0 : std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-15) {
      if (c[i] < lo[i] - 1e-9 || c[i] > hi[i] + 1e-9) return false;
      continue;
    }
    // c_i − s·d_i ∈ [lo_i, hi_i].
    double a = (c[i] - hi[i]) / d[i], b = (c[i] - lo[i]) / d[i];
    if (a > b) std::swap(a, b);
    s0 = std::max(s0, a - 1e-9);
    s1 = std::min(s1, b + 1e-9);
    if (s0 > s1) return false;
  }
  return true;
}

// Convex pieces of the (swept) footprint, in p's plane coordinates: each piece's points, plus
// their translate by `sweep` (zero: static), hulled.
void add_hull(std::vector<Vec2>& pts, const Vec2& sweep, Polygons2& out) {
  if (!sweep.isZero()) {
    const size_t n = pts.size();
    for (size_t i = 0; i < n; ++i) pts.push_back(pts[i] + sweep);
  }
  Polygon2 h = convex_hull(std::move(pts));
  if (h.size() >= 3 && signed_area(h) > 1e-12) out.push_back(std::move(h));
}

Polygons2 crossing_footprint(const MovingPiece& p, const Prepared& pp, const MovingPiece& q, const Prepared& pq,
                             double thickness_mm, const Vec2& sweep) {
  const Vec3 np = pp.n, nq = pq.n;
  Vec3 l = np.cross(nq);
  const double s = l.norm();
  // A point on both planes (as in slice_joints), moved along L next to q's plate.
  const double hp = np.dot(p.plane.origin), hq = nq.dot(q.plane.origin);
  const Vec3 on_both = (hp * nq.cross(l) + hq * l.cross(np)) / (s * s);
  l /= s;
  const Vec3 centre = 0.5 * (pq.box.lo + pq.box.hi);
  const Vec3 p0 = on_both + (centre - on_both).dot(l) * l;
  const Vec3 eq = nq.cross(l), ep = np.cross(l);
  const double A = np.dot(eq), B = np.dot(nq), C = ep.dot(eq), D = ep.dot(nq);
  const double half = 0.5 * thickness_mm;
  const double w = half * (1 + std::abs(B)) / std::abs(A), w1 = half * (1 - std::abs(B)) / std::abs(A);
  // q's plate lies within half its box diagonal of the centre: nothing of it within W of L (this
  // also keeps coordinates small for nearly parallel planes, whose line can be very far).
  if ((centre - p0).norm() > w + 0.5 * (pq.box.hi - pq.box.lo).norm() + 1.0) return {};

  // q's shrunk material in (t, δ) = (along L, across L along e_q): a rotation of q's frame.
  const Vec2 l2(l.dot(q.plane.u), l.dot(q.plane.v)), m2(-l2.y(), l2.x());
  const Vec2 o2 = q.plane.to_2d(p0);
  Polygons2 td;
  double tmin = std::numeric_limits<double>::infinity(), tmax = -tmin;
  for (const Polygon2& ring : pq.shrunk) {
    Polygon2 r;
    r.reserve(ring.size());
    for (const Vec2& a : ring) {
      r.emplace_back((a - o2).dot(l2), (a - o2).dot(m2));
      tmin = std::min(tmin, r.back().x());
      tmax = std::max(tmax, r.back().x());
    }
    td.push_back(std::move(r));
  }
  Polygons2 out;
  if (td.empty()) return out;

  // (t, x) → p's plane coordinates.
  const Vec2 base = p.plane.to_2d(p0);
  const Vec2 lp(l.dot(p.plane.u), l.dot(p.plane.v)), epp(ep.dot(p.plane.u), ep.dot(p.plane.v));
  const auto r_range = [&](double delta) {
    double lo = -half, hi = half;
    if (std::abs(B) > 1e-12) {
      double r0 = (-half - A * delta) / B, r1 = (half - A * delta) / B;
      if (r0 > r1) std::swap(r0, r1);
      lo = std::max(lo, r0);
      hi = std::min(hi, r1);
    }
    if (lo > hi) lo = hi = 0.5 * (lo + hi);  // |δ| = W up to rounding: the parallelogram's tip
    return std::array<double, 2>{lo, hi};
  };

  std::vector<double> breaks = {-w, -w1, w1, w};
  breaks.erase(std::unique(breaks.begin(), breaks.end(), [](double a, double b) { return b - a < 1e-12; }),
               breaks.end());
  for (size_t k = 0; k + 1 < breaks.size(); ++k) {
    const Polygons2 slab = {{Vec2(tmin - 1, breaks[k]), Vec2(tmax + 1, breaks[k]), Vec2(tmax + 1, breaks[k + 1]),
                             Vec2(tmin - 1, breaks[k + 1])}};
    const Polygons2 clipped = polygon_intersection(td, slab);
    for (const auto& trap : trapezoids(clipped)) {
      std::vector<Vec2> pts;
      pts.reserve(16);
      for (const Vec2& v : trap) {
        const auto r = r_range(v.y());
        for (double rr : r) pts.push_back(base + v.x() * lp + (C * v.y() + D * rr) * epp);
      }
      add_hull(pts, sweep, out);
    }
  }
  return out;
}

Polygons2 parallel_footprint(const MovingPiece& p, const MovingPiece& q, const Prepared& pq, const Vec2& sweep) {
  Polygons2 out;
  for (const auto& trap : trapezoids(pq.shrunk)) {
    std::vector<Vec2> pts;
    pts.reserve(8);
    for (const Vec2& v : trap) pts.push_back(p.plane.to_2d(q.plane.to_3d(v)));
    add_hull(pts, sweep, out);
  }
  return out;
}

}  // namespace

double plate_crossing_width(double angle_rad, double thickness_mm) {
  return thickness_mm * (1 + std::abs(std::cos(angle_rad))) / std::abs(std::sin(angle_rad));
}

namespace {

void check_options(double thickness_mm, double tolerance_mm) {
  if (!(thickness_mm > 0) || !std::isfinite(thickness_mm))
    throw InputError("insertion: the thickness must be positive");
  if (!(tolerance_mm >= 0) || !std::isfinite(tolerance_mm))
    throw InputError("insertion: the tolerance must be non-negative");
}

Prepared prepare(const MovingPiece& piece, int i, double thickness_mm, double tolerance_mm) {
  const double half = 0.5 * thickness_mm;
  Prepared pr;
  pr.n = piece.plane.normal().normalized();
  if (!piece.direction.isZero()) {
    const double len = piece.direction.norm();
    if (!std::isfinite(len) || std::abs(piece.direction.dot(pr.n)) > 1e-6 * len)
      throw InputError("insertion: the direction of piece " + std::to_string(i) + " is not in its plane");
    pr.d = piece.direction / len;
  }
  pr.shrunk = tolerance_mm > 0 ? offset_polygons(piece.material, -tolerance_mm) : piece.material;
  for (const Polygon2& ring : piece.material)
    for (const Vec2& a : ring) {
      const Vec3 x = piece.plane.to_3d(a);
      for (double side : {-half, half}) {
        pr.box.lo = pr.box.lo.cwiseMin(x + side * pr.n);
        pr.box.hi = pr.box.hi.cwiseMax(x + side * pr.n);
      }
    }
  return pr;
}

// The region of p's mid-plane that q's plate passes through while p slides in (empty if none).
Polygons2 pair_footprint(const MovingPiece& p, const Prepared& pp, const MovingPiece& q, const Prepared& pq,
                         double thickness_mm, double tolerance_mm) {
  if (pp.shrunk.empty() || pq.shrunk.empty() || !swept_box_meets(pp.box, pp.d, pq.box)) return {};
  const Vec2 d2(pp.d.dot(p.plane.u), pp.d.dot(p.plane.v));
  const double far = p.travel_mm > 0 ? p.travel_mm
                                     : (pp.box.hi.cwiseMax(pq.box.hi) - pp.box.lo.cwiseMin(pq.box.lo)).norm() + 1.0;
  const Vec2 sweep = far * d2;
  if (pp.n.cross(pq.n).norm() < kParallelSin) {
    if (std::abs(pp.n.dot(q.plane.origin - p.plane.origin)) >= thickness_mm - tolerance_mm) return {};
    return parallel_footprint(p, q, pq, sweep);
  }
  return crossing_footprint(p, pp, q, pq, thickness_mm, sweep);
}

// Overlap area of moving p swept into standing q (0: none).
double pair_overlap(const MovingPiece& p, const Prepared& pp, const MovingPiece& q, const Prepared& pq,
                    double thickness_mm, double tolerance_mm) {
  if (pp.shrunk.empty() || pq.shrunk.empty() || !swept_box_meets(pp.box, pp.d, pq.box)) return 0.0;
  const Vec2 d2(pp.d.dot(p.plane.u), pp.d.dot(p.plane.v));
  // Far enough for the swept footprint to leave p's material: past both plates' boxes.
  const double far = p.travel_mm > 0 ? p.travel_mm
                                     : (pp.box.hi.cwiseMax(pq.box.hi) - pp.box.lo.cwiseMin(pq.box.lo)).norm() + 1.0;
  const Vec2 sweep = far * d2;
  Polygons2 footprint;
  if (pp.n.cross(pq.n).norm() < kParallelSin) {
    if (std::abs(pp.n.dot(q.plane.origin - p.plane.origin)) >= thickness_mm - tolerance_mm) return 0.0;
    footprint = parallel_footprint(p, q, pq, sweep);
  } else {
    footprint = crossing_footprint(p, pp, q, pq, thickness_mm, sweep);
  }
  if (footprint.empty()) return 0.0;
  // The footprint is a set of overlapping convex hulls: a collision is any hull meeting the
  // material by more than the threshold. With many hulls, testing them one by one (bounding box
  // first) avoids a union of many overlapping hulls, which dominated the cost; the area reported
  // is then the largest single-hull overlap (a lower bound of the total).
  const double min_area = std::max(tolerance_mm * tolerance_mm, 1e-6);
  if (footprint.size() <= 16) {  // few hulls: the exact overlap area
    const double area = signed_area(polygon_intersection(pp.shrunk, footprint));
    return area > min_area ? area : 0.0;
  }
  Vec2 lo = Vec2::Constant(1e300), hi = Vec2::Constant(-1e300);
  for (const Polygon2& ring : pp.shrunk)
    for (const Vec2& v : ring) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
  double best = 0.0;
  for (const Polygon2& hull : footprint) {
    Vec2 hlo = Vec2::Constant(1e300), hhi = Vec2::Constant(-1e300);
    for (const Vec2& v : hull) {
      hlo = hlo.cwiseMin(v);
      hhi = hhi.cwiseMax(v);
    }
    if ((hhi.array() < lo.array()).any() || (hlo.array() > hi.array()).any()) continue;
    best = std::max(best, signed_area(polygon_intersection(pp.shrunk, {hull})));
  }
  return best > min_area ? best : 0.0;
}

}  // namespace

std::vector<Collision> insertion_collisions(const std::vector<MovingPiece>& pieces, const std::vector<int>& order,
                                            double thickness_mm, double tolerance_mm) {
  check_options(thickness_mm, tolerance_mm);
  const int n = static_cast<int>(pieces.size());
  std::vector<char> seen(n, 0);
  for (int i : order) {
    if (i < 0 || i >= n) throw InputError("insertion: order names piece " + std::to_string(i) + " of " + std::to_string(n));
    if (seen[i]) throw InputError("insertion: piece " + std::to_string(i) + " appears twice in the order");
    seen[i] = 1;
  }
  std::vector<Prepared> prep(n);
  for (int i : order) prep[i] = prepare(pieces[i], i, thickness_mm, tolerance_mm);
  std::vector<Collision> out;
  for (int k = 1; k < static_cast<int>(order.size()); ++k)
    for (int j = 0; j < k; ++j) {
      const double area = pair_overlap(pieces[order[k]], prep[order[k]], pieces[order[j]], prep[order[j]],
                                       thickness_mm, tolerance_mm);
      if (area > 0) out.push_back({k, order[k], order[j], area});
    }
  return out;
}

std::vector<StepCollision> sweep_collisions(const MovingPiece& moving, const std::vector<MovingPiece>& standing,
                                            double thickness_mm, double tolerance_mm) {
  check_options(thickness_mm, tolerance_mm);
  const Prepared pp = prepare(moving, 0, thickness_mm, tolerance_mm);
  std::vector<StepCollision> out;
  for (int j = 0; j < static_cast<int>(standing.size()); ++j) {
    const double area =
        pair_overlap(moving, pp, standing[j], prepare(standing[j], j + 1, thickness_mm, tolerance_mm), thickness_mm, tolerance_mm);
    if (area > 0) out.push_back({j, area});
  }
  return out;
}

Polygons2 swept_footprint(const MovingPiece& moving, const MovingPiece& standing, double thickness_mm,
                          double tolerance_mm) {
  check_options(thickness_mm, tolerance_mm);
  return pair_footprint(moving, prepare(moving, 0, thickness_mm, tolerance_mm), standing,
                        prepare(standing, 1, thickness_mm, tolerance_mm), thickness_mm, tolerance_mm);
}

}  // namespace fabkit::joinery
