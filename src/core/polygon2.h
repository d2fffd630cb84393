// Planar polygons in millimetres: booleans, offsets, cleaning, over Clipper 6.4.2 (ClipperLib,
// libpolyclipping), which works on 64-bit integers. Clipper stays in polygon2.cpp.
//
// Conventions (y up): a Polygon2 is a closed ring without the repeated first point. Outer
// boundaries run counter-clockwise (positive signed area), holes clockwise. Every function returns
// polygons in this convention; inputs to the non-zero rule and to offset_polygons must follow it.
//
// Coordinates are rounded to integers of kClipperUnitsPerMm per millimetre (1 nm), so results are
// exact on that grid and a round trip moves a point by at most 0.5 nm (plus double rounding).
// Inputs beyond ±kMaxCoordinateMm are rejected: that keeps every integer (including offsets and
// Clipper's internal products, done in 128 bits above 2^30 units) far inside Clipper's range of
// ±4.6e18 units, and every mm value exactly representable to better than 1 nm in a double.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace fabkit {

using Vec2 = Eigen::Vector2d;
using Polygon2 = std::vector<Vec2>;
using Polygons2 = std::vector<Polygon2>;

//! Integer units per millimetre used for Clipper (1e6: 1 nm resolution).
inline constexpr double kClipperUnitsPerMm = 1e6;
//! Largest |coordinate| (mm) accepted by every function here (1e9 mm = 1000 km).
inline constexpr double kMaxCoordinateMm = 1e9;

//! Which points are inside a set of possibly overlapping rings.
enum class FillRule {
  kNonZero,  //!< winding number ≠ 0 (holes must be clockwise to subtract)
  kEvenOdd,  //!< odd winding number (orientation ignored)
};

enum class JoinType {
  kRound,   //!< circular arcs at convex corners (flattened within arc_tolerance_mm)
  kMiter,   //!< sharp corners, squared off beyond miter_limit·|delta|
  kSquare,  //!< corners cut square at distance |delta| from the original vertex
};

struct OffsetOptions {
  JoinType join = JoinType::kRound;  //!< default round: the true Minkowski sum with a disc
  double miter_limit = 2.0;          //!< kMiter only, in multiples of |delta|, ≥ 1 (Clipper's default)
  //! kRound only: largest distance (mm) between a flattened arc and the true arc. Default 0.01 mm,
  //! below typical printer resolution; a quarter circle of radius 1 mm then has ~11 segments.
  double arc_tolerance_mm = 0.01;
};

//! Boolean operations of two polygon sets, both read with `fill`. Result: non-overlapping outer
//! rings (CCW) and holes (CW). Throws InputError for a non-finite coordinate or one beyond
//! ±kMaxCoordinateMm.
Polygons2 polygon_union(const Polygons2& a, const Polygons2& b, FillRule fill = FillRule::kNonZero);
Polygons2 polygon_intersection(const Polygons2& a, const Polygons2& b,
                               FillRule fill = FillRule::kNonZero);
Polygons2 polygon_difference(const Polygons2& a, const Polygons2& b,
                             FillRule fill = FillRule::kNonZero);  //!< a minus b
Polygons2 polygon_xor(const Polygons2& a, const Polygons2& b, FillRule fill = FillRule::kNonZero);

//! Grows (delta_mm > 0) or shrinks (delta_mm < 0) closed polygons by |delta_mm|. Inputs must be
//! oriented as above. Throws InputError for out-of-range coordinates or delta, a miter_limit < 1,
//! or a non-positive arc_tolerance_mm.
Polygons2 offset_polygons(const Polygons2& polys, double delta_mm, const OffsetOptions& options = {});

//! The band of points within |delta_mm| of a polyline: both sides of an open path with round ends
//! (`closed` false), or both sides of a closed ring (`closed` true: a ring-shaped band, unlike
//! offset_polygons, which grows the enclosed area). delta_mm must be > 0. Same errors as
//! offset_polygons.
Polygons2 offset_polyline(const Polygon2& path, bool closed, double delta_mm, const OffsetOptions& options = {});

//! Signed area (mm²) of one ring by the shoelace formula: positive when counter-clockwise.
double signed_area(const Polygon2& poly);

//! Convex hull (Andrew's monotone chain): counter-clockwise, no repeated end point, collinear
//! and repeated points dropped; fewer than 3 distinct points are returned sorted.
Polygon2 convex_hull(std::vector<Vec2> points);
//! p turned by the angle whose cosine and sine are c and s (counter-clockwise).
inline Vec2 rotated(const Vec2& p, double c, double s) { return Vec2(c * p.x() - s * p.y(), s * p.x() + c * p.y()); }
//! Rotation in [0, π/2) that makes the minimum-area bounding rectangle of a convex hull
//! (convex_hull's output) axis-aligned: that rectangle has a side on a hull edge (Freeman &
//! Shapira 1975), so trying each edge is exact.
double min_area_rect_angle(const Polygon2& hull);
//! Area centroid of a polygon set (holes count negatively); the mean of the ring vertices if the
//! signed area vanishes (|2A| ≤ 1e-12), (0, 0) for no vertex.
Vec2 area_centroid(const Polygons2& polys);
//! Sum of signed areas: the covered area of a well-formed set (holes count negatively).
double signed_area(const Polygons2& polys);

//! Resolves self-intersections and overlaps into well-formed rings under `fill` (Clipper
//! SimplifyPolygons). Same errors as the booleans.
Polygons2 simplify_polygons(const Polygons2& polys, FillRule fill = FillRule::kNonZero);

//! Removes vertices closer than tolerance_mm to an adjacent vertex or to the line through their
//! neighbours (Clipper CleanPolygons); rings left with < 3 vertices are dropped. Default 1e-4 mm.
Polygons2 clean_polygons(const Polygons2& polys, double tolerance_mm = 1e-4);

}  // namespace fabkit
