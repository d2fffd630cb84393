// Planar slices of a solid and their intersections (thesis chapter 3, §3.3): the geometric core
// shared by the field-aligned method (§3.4) and the axis-aligned "waffle" baseline (Fig. 3.2a).
//
// A slice is a plane with a 2D frame and the solid's cross-section in it (one or several pieces).
// Two slices meet along the line where their planes cross; a joint is an interval of that line
// inside both cross-sections. Each joint becomes complementary slits (§3.3, Fig. 3.6): slice `a`
// is slit from the joint's middle towards +direction out through its boundary, slice `b` from the
// middle towards −direction: `a` is the slice plugged onto `b`, moving along +direction (its slit
// leads, b's slit opens towards it).
#pragma once

#include <vector>

#include "core/mesh.h"
#include "core/polygon2.h"

namespace fabkit::joinery {

//! A plane with an orthonormal frame: 3D point = origin + x·u + y·v; normal = u × v.
struct SlicePlane {
  Vec3 origin = Vec3::Zero();
  Vec3 u = Vec3::UnitX();
  Vec3 v = Vec3::UnitY();
  Vec3 normal() const { return u.cross(v); }
  Vec3 to_3d(const Vec2& p) const { return origin + p.x() * u + p.y() * v; }
  Vec2 to_2d(const Vec3& p) const { return {(p - origin).dot(u), (p - origin).dot(v)}; }
  //! The plane through `point` with unit normal `n`; u is the first of x, y, z least parallel to
  //! n projected into the plane, v = n × u.
  static SlicePlane through(const Vec3& point, const Vec3& n);
};

struct Slice {
  int id = 0;
  SlicePlane plane;
  Polygons2 region;  //!< cross-section in plane coordinates, mm: outer rings CCW, holes CW
  int source = -1;   //!< the slice (trace) this piece was cut from; −1: itself
  //! Unit direction (in the plane) along which this piece slides into place when it is plugged
  //! onto others; zero: it is placed, nothing moves through its slits. Its slits of joints that
  //! are not parallel to it are widened to let the other plate pass (thesis Fig. 3.6).
  Vec3 insertion = Vec3::Zero();
  //! Length (mm) of that final straight slide (insertion.h, MovingPiece::travel_mm): it starts that
  //! far back and is brought there freely. Its widened slits cover the other plates' sweep over
  //! this length; 0: over the whole piece.
  double travel_mm = 0.0;
};

struct Joint {
  int a = 0, b = 0;           //!< slice ids; a is slit towards +direction, b towards −direction
  Vec3 start, end;            //!< the interval inside both sections, start → end along direction
  Vec3 direction;             //!< unit, along the planes' intersection line
  double angle_rad = 0.0;     //!< angle between the two planes, in (0, π/2]
  double length() const { return (end - start).norm(); }
  Vec3 middle() const { return 0.5 * (start + end); }
};

//! The cross-section of a closed, outward-oriented mesh by a plane (slice_plane loops, projected
//! and resolved with the non-zero rule). Empty if the plane misses the solid.
Polygons2 cross_section(const Mesh& mesh, const Topology& topology, const SlicePlane& plane);

//! Splits a well-formed polygon set into pieces: each outer ring with the holes inside it.
std::vector<Polygons2> region_pieces(const Polygons2& region);

//! Parameter intervals [t0, t1] (ascending, disjoint) where the 2D line p + t·d lies inside the
//! region (non-zero rule), d need not be unit.
std::vector<std::array<double, 2>> line_intervals(const Polygons2& region, const Vec2& p, const Vec2& d);

//! The joints of slices a and b: every interval of their planes' intersection line inside both
//! sections and longer than min_length_mm. Parallel planes have none. `direction` is chosen with
//! a positive dot product with `up` (if that is 0, with the line direction n_a × n_b). With a
//! `thickness_mm`, a slice's interval is where it has material anywhere across the band the other
//! plate crosses (plate_crossing_width): thick plates that meet only off the mid-line are found.
std::vector<Joint> slice_joints(const Slice& a, const Slice& b, double min_length_mm, const Vec3& up = Vec3::UnitZ(),
                                double thickness_mm = 0.0);

//! Slit width for plates of thickness τ meeting at angle α (thesis eq. 3.1):
//! λ = (|tan(π/2 − α)| + 1)·τ, so the plate fits through the slit when inserted at that angle.
double slit_width(double angle_rad, double thickness_mm);

//! The slit of `joint` in `slice` (which must be joint.a or joint.b) in its plane coordinates: a
//! rectangle centred on the intersection line, as wide as the other plate's crossing band
//! (plate_crossing_width, insertion.h; ≥ eq. 3.1's slit_width, equal at right angles), from the joint's middle out
//! past the slice's boundary (towards +direction for a, −direction for b). `overshoot_mm` is how
//! far past the boundary it extends. For the plugged slice a with an insertion direction that is
//! not parallel to the joint (divergence, eq. 3.2), the slit is widened trapezoidally (thesis
//! §3.3.2, Fig. 3.6): it is the region swept by b's plate, relative to a, while a slides along
//! its insertion direction — the convex hull of the rectangle and its translate by the slide's
//! length (slice.travel_mm; 0: far enough to leave the piece) along the insertion direction
//! (narrow at the joint's middle, opening towards the edge). Sweeping farther than the slide
//! would cut material the other plate never passes through, and can cut a curved ribbon apart.
//! a's insertion must have a positive component along joint.direction.
Polygon2 slit_rectangle(const Slice& slice, const Joint& joint, double thickness_mm, double overshoot_mm = 1.0);


//! Whether a 2D point lies in a region (non-zero rule).
bool region_contains(const Polygons2& region, const Vec2& p);

//! A ribbon-shaped slice (thesis §3.3.4, §3.5): the part of a cross-section within depth_mm of a
//! trace lying on the section's boundary (2D, the slice's frame), i.e. a strip of that depth inside
//! the solid along the trace; where the section is thinner than twice the depth it is the whole
//! section locally (the ribbon degenerates into a solid section there, §3.3.4).
Polygons2 ribbon_region(const Polygons2& section, const Polygon2& trace, bool closed, double depth_mm);

struct WaffleOptions {
  double spacing_mm = 40.0;    //!< distance between parallel slices
  double thickness_mm = 3.0;   //!< sheet thickness τ
  double min_joint_mm = 6.0;   //!< shorter overlaps are not joined
};

//! The axis-aligned baseline (thesis Fig. 3.2a): slices x = const (ids first) and y = const,
//! centred on the bounding box, spacing apart; every x–y crossing inside both sections is a
//! joint: the y slice (a) is lowered onto the x slice (b), direction −z, so the y slice is slit
//! from the bottom and the x slice from the top.
struct Structure {
  std::vector<Slice> slices;
  std::vector<Joint> joints;
};
Structure waffle_structure(const Mesh& mesh, const WaffleOptions& options = {});

//! Splits every slice into its connected pieces (region_pieces): each piece becomes a slice of
//! its own (ids renumbered 0.., `source` = the original id unless already set) and each joint is
//! moved to the pieces of a and b that hold its middle; joints whose middle is in no piece are
//! dropped. Pieces smaller than `min_area_mm2` are dropped.
Structure explode_pieces(const Structure& structure, double min_area_mm2 = 1.0);

//! Every slice's region with all its slits cut out (index = slice id).
std::vector<Polygons2> slit_regions(const Structure& structure, double thickness_mm);

}  // namespace fabkit::joinery
