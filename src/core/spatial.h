// Spatial queries against a triangle mesh: closest point, signed distance, ray casting, segment
// tests. A pimpl over a CGAL AABB tree (Epick kernel: exact predicates, inexact constructions);
// CGAL stays in spatial_cgal.cpp.
#pragma once

#include <memory>
#include <optional>

#include "core/mesh.h"

namespace fabkit {

struct ClosestPoint {
  Vec3 point = Vec3::Zero();  //!< nearest point on the surface
  int face = -1;              //!< face containing it (index into Mesh::faces)
  double distance = 0.0;      //!< |query − point| (mm)
};

struct RayHit {
  double t = 0.0;             //!< distance (mm) from the origin: point = origin + t·dir/|dir|
  int face = -1;              //!< face hit (index into Mesh::faces)
  Vec3 point = Vec3::Zero();
};

//! Immutable search structure over a mesh's triangles. Zero-area (collinear) faces are left out
//! of every query. Builds everything eagerly, so const queries may run concurrently.
class SpatialIndex {
 public:
  //! Copies the triangles; `mesh` may be destroyed afterwards. O(F log F).
  //! Throws InputError if the mesh has no face of non-zero area.
  explicit SpatialIndex(const Mesh& mesh);
  ~SpatialIndex();
  SpatialIndex(SpatialIndex&&) noexcept;
  SpatialIndex& operator=(SpatialIndex&&) noexcept;

  //! Nearest surface point to p.
  ClosestPoint closest_point(const Vec3& p) const;
  //! The same, starting the search from `hint` (a surface point with its face, e.g. the answer
  //! for a nearby point): no vertex search for a first bound, and a tight one when p moved
  //! little. Falls back to the plain query when hint.face is not an indexed face.
  ClosestPoint closest_point(const Vec3& p, const ClosestPoint& hint) const;

  //! Unsigned distance when the point is outside, negative inside (mm). The sign comes from
  //! CGAL::Side_of_triangle_mesh (parity of ray crossings, with exact predicates and re-shooting on
  //! degenerate hits), so it is only meaningful for a closed mesh; for an open or self-
  //! intersecting one it is the crossing parity along CGAL's ray and may flip arbitrarily.
  //! A point on the surface gives 0.
  double signed_distance(const Vec3& p) const;

  //! True iff p is strictly inside the volume bounded by a closed mesh (same test as the sign).
  bool contains(const Vec3& p) const;

  //! First surface point along the ray origin + s·dir, s ≥ 0 (a hit at the origin counts).
  //! dir need not be unit. nullopt if nothing is hit. Throws InputError if dir is zero.
  std::optional<RayHit> ray_cast(const Vec3& origin, const Vec3& dir) const;

  //! True iff the closed segment [a, b] touches the surface (exact predicate).
  bool intersects_segment(const Vec3& a, const Vec3& b) const;

  int num_faces() const;  //!< faces in the index (non-degenerate input faces)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fabkit
