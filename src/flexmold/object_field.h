// The cast object as the mold's geometry sees it (thesis §4.3): distance to it, which side of it
// a point is on, and smooth normals. The side comes from the angle-weighted pseudonormal of the
// closest feature (vertex, edge or face), exact for a closed manifold mesh (Bærentzen and Aanæs
// 2005); near-tangent cases fall back to the ray-parity test of SpatialIndex::contains.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "core/mesh.h"
#include "core/pseudonormals.h"
#include "core/spatial.h"

namespace fabkit::flexmold {

class ObjectField {
 public:
  explicit ObjectField(const Mesh& object)
      : mesh_(object), index_(object), topology_(build_topology(object)), normals_(object, topology_) {}
  ObjectField(const ObjectField&) = delete;  // normals_ refers to topology_
  ObjectField& operator=(const ObjectField&) = delete;

  const SpatialIndex& index() const { return index_; }
  ClosestPoint closest(const Vec3& p) const { return index_.closest_point(p); }
  double distance(const Vec3& p) const { return index_.closest_point(p).distance; }

  //! True iff p (with closest point c) lies outside the object. Without `exact`, a near-tangent
  //! case (|cos| < 0.1 between p − c and the pseudonormal) is answered "outside" instead of by a
  //! ray-parity test.
  bool outside(const Vec3& p, const ClosestPoint& c, bool exact = true) const {
    if (c.distance <= 0) return false;
    const Vec3& n = normals_.at(c.face, c.point);
    const Vec3 d = p - c.point;
    const double s = d.dot(n) / (d.norm() * std::max(n.norm(), 1e-300));
    if (std::abs(s) < 0.1) return exact ? !index_.contains(p) : true;
    return s > 0;
  }

  //! Smooth unit normal at a surface point (vertex normals interpolated over its face).
  Vec3 normal_at(const ClosestPoint& c) const {
    const Tri& t = mesh_.faces[c.face];
    const auto lambda = barycentric(c.point, mesh_.positions[t[0]], mesh_.positions[t[1]], mesh_.positions[t[2]]);
    Vec3 n = Vec3::Zero();
    for (int k = 0; k < 3; ++k) n += std::clamp(lambda[k], 0.0, 1.0) * normals_.vertex()[t[k]];
    return n.norm() > 0 ? Vec3(n.normalized()) : normals_.face()[c.face];
  }

  const std::vector<Vec3>& vertex_normals() const { return normals_.vertex(); }

 private:
  const Mesh& mesh_;
  SpatialIndex index_;
  Topology topology_;
  Pseudonormals normals_;
};

// A point that has travelled s from the surface along `dir` has run into another part of the
// object (a pinched region where the shells of two parts merge, an overhang, the other face of a
// concave crease) when it is nearer to the object than s/2 and than 0.5 mm, at a surface that does
// not face along `dir` (the surface it started from, below a tilted channel, does): going on
// would cut that part's cavity wall.
inline bool near_other_part(const ObjectField& field, const ClosestPoint& c, double s, const Vec3& dir) {
  return c.distance < std::min(0.5 * s, 0.5) && field.normal_at(c).dot(dir) < 0.3;
}

}  // namespace fabkit::flexmold
