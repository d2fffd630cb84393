// Insertion sweeps (beyond thesis §3.6; §6.1 notes that obstruction of a straight insertion was
// not checked): the pieces are assembled one by one; each slides from far away along its
// insertion direction to its final place while the earlier pieces stand at theirs. A sweep
// reports every earlier piece whose plate the moving plate passes through.
//
// Plates are exact prisms: a piece's material (with its slits cut) extruded ±τ/2 along its
// normal. For two non-parallel plates the test is done in the moving piece's mid-plane: the set of
// its points whose normal segment (the plate's thickness) meets the standing plate — the standing
// plate's footprint, a band along the planes' intersection line where the standing piece has
// material — is swept along the insertion direction and intersected with the moving material (see
// insertion.cpp for the derivation). The footprint across an infinite plate crossing at angle α
// is τ·(1 + |cos α|)/sin α = τ·cot(α/2) wide (plate_crossing_width): wider than eq. 3.1's
// λ = (1 + |cot α|)·τ (slit_width) for every α < 90°, so eq. 3.1 slits collide at oblique joints.
#pragma once

#include <vector>

#include "joinery/slices.h"

namespace fabkit::joinery {

struct MovingPiece {
  SlicePlane plane;
  Polygons2 material;  //!< final outline with its slits cut, plane coordinates, mm (outer CCW, holes CW)
  //! Insertion direction, in the plane (normalised here; a component along the normal above 1e-6
  //! of its length is an InputError). Zero: the piece is placed, checked statically in place.
  Vec3 direction = Vec3::Zero();
  //! Length of the final straight slide (mm): the piece starts that far back along −direction
  //! (where its slits begin to engage; it is brought there freely). 0: from infinitely far.
  double travel_mm = 0.0;
};

struct Collision {
  int step = 0;              //!< index in `order` of the moving piece
  int piece = 0;             //!< the moving piece (index into `pieces`)
  int other = 0;             //!< the standing piece it passes through
  //! Area of the moving piece's (shrunk) material whose thickness meets the other's (shrunk)
  //! plate at some moment of the motion, in the moving piece's mid-plane.
  double overlap_mm2 = 0.0;
};

//! Width, in one plate's mid-plane, of the region crossed by another (infinite) plate of the same
//! thickness τ meeting it at angle α ∈ (0, π/2]: τ·(1 + |cos α|)/sin α. The slit width a plate needs
//! for the other to pass along their line without touching; τ at α = 90°, √3·τ at 60° (eq. 3.1:
//! 1.577τ), 2.414τ at 45° (eq. 3.1: 2τ).
double plate_crossing_width(double angle_rad, double thickness_mm);

//! For k = 0.., piece order[k] slides along +direction from infinitely far to its place while
//! order[0..k−1] stand. Returns every (piece, earlier piece) pair whose plates (thickness τ)
//! overlap during the motion (steps in order, then by position of `other` in `order`). Overlaps
//! shallower than `tolerance_mm` are contact, not collision: both materials are shrunk by the
//! tolerance, and an overlap must exceed max(tolerance², 1e-6) mm². Parallel plates (angle below
//! 1e-6 rad) collide only if their mid-planes are closer than τ − tolerance. `order` need not list
//! every piece; an index out of range or repeated, a non-positive thickness, a negative tolerance
//! or a direction off the plane throws InputError.
std::vector<Collision> insertion_collisions(const std::vector<MovingPiece>& pieces, const std::vector<int>& order,
                                            double thickness_mm, double tolerance_mm = 0.05);

struct StepCollision {
  int other = 0;             //!< index into `standing`
  double overlap_mm2 = 0.0;
};

//! One step of insertion_collisions: `moving` slides along its direction into the `standing`
//! pieces (their directions are ignored). Same geometry, tolerance and errors.
std::vector<StepCollision> sweep_collisions(const MovingPiece& moving, const std::vector<MovingPiece>& standing,
                                            double thickness_mm, double tolerance_mm = 0.05);

//! The region of `moving`'s mid-plane (its plane coordinates) that `standing`'s plate passes
//! through while `moving` slides in: cutting it out of `moving` clears the insertion of that
//! piece. Empty if their plates never meet.
Polygons2 swept_footprint(const MovingPiece& moving, const MovingPiece& standing, double thickness_mm,
                          double tolerance_mm = 0.05);

}  // namespace fabkit::joinery
