// Plane–mesh intersection as polylines (the cross-section of a slice).
//
// Orientation: every segment runs along n × N_f (n the plane normal, N_f the outward face normal).
// For an outward-oriented closed mesh this makes each loop run counter-clockwise around the
// material when seen from the +n side, i.e. material on the left; holes run clockwise. Open chains
// (meshes with boundary) follow the same rule, starting and ending on boundary edges.
//
// Degeneracies: symbolic perturbation. A vertex with signed distance exactly 0 is treated as lying
// on the + side, so every edge is crossed at most once and every triangle by at most one segment;
// no special cases, no crash. Crossings at an on-plane vertex are that vertex exactly, and
// consecutive repeats of a point (and the zero-length segments between them) are removed. Faces
// lying in the plane produce nothing (the plane is seen as slightly below them), so slicing
// exactly through a flat top face returns its boundary rim only if material lies below it.
#pragma once

#include <vector>

#include "core/mesh.h"

namespace fabkit {

struct Polyline3 {
  std::vector<Vec3> points;  //!< in order; for a closed loop the last point is not repeated
  std::vector<int> faces;    //!< face containing segment i (points[i] -> points[i+1], wrapping
                             //!< when closed): #points if closed, #points−1 if open
  bool closed = false;
};

//! Intersects the mesh with the plane through `plane_point` with normal `plane_normal` (need not
//! be unit). `topology` must be build_topology(mesh). Works on any mesh; on a non-manifold or
//! inconsistently oriented one every crossing segment still appears exactly once, but chains are
//! split where the orientation breaks. Loops that collapse to a single point are dropped.
//! Throws InputError if plane_normal is zero or not finite.
std::vector<Polyline3> slice_plane(const Mesh& mesh, const Topology& topology,
                                   const Vec3& plane_point, const Vec3& plane_normal);

//! Same, building the topology internally.
std::vector<Polyline3> slice_plane(const Mesh& mesh, const Vec3& plane_point,
                                   const Vec3& plane_normal);

//! Sum of segment lengths, including the closing segment of a closed loop (mm).
double polyline_length(const Polyline3& polyline);

}  // namespace fabkit
