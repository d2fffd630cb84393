// The cast object as the mold's geometry sees it (thesis §4.3): distance to it, which side of it
// a point is on, and smooth normals. The side comes from the angle-weighted pseudonormal of the
// closest feature (vertex, edge or face), exact for a closed manifold mesh (Bærentzen and Aanæs
// 2005); near-tangent cases fall back to the ray-parity test of SpatialIndex::contains.
#pragma once

#include <array>
#include <vector>

#include "core/mesh.h"
#include "core/spatial.h"

namespace fabkit::flexmold {

//! Barycentric coordinates of q in the triangle (a, b, c); a third each for a degenerate one.
std::array<double, 3> barycentric(const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c);

class ObjectField {
 public:
  explicit ObjectField(const Mesh& object)
      : mesh_(object), index_(object), topology_(build_topology(object)) {
    const int nf = object.num_faces();
    face_normal_.resize(nf);
    vertex_normal_.assign(object.num_vertices(), Vec3::Zero());
    for (int f = 0; f < nf; ++f) {
      const Tri& t = object.faces[f];
      face_normal_[f] = face_normal(object, f);
      for (int k = 0; k < 3; ++k) {
        const Vec3 e1 = (object.positions[t[(k + 1) % 3]] - object.positions[t[k]]).normalized();
        const Vec3 e2 = (object.positions[t[(k + 2) % 3]] - object.positions[t[k]]).normalized();
        const double angle = std::acos(std::clamp(e1.dot(e2), -1.0, 1.0));
        vertex_normal_[t[k]] += angle * face_normal_[f];
      }
    }
    for (Vec3& n : vertex_normal_)
      if (n.norm() > 0) n.normalize();
  }

  const SpatialIndex& index() const { return index_; }
  ClosestPoint closest(const Vec3& p) const { return index_.closest_point(p); }
  double distance(const Vec3& p) const { return index_.closest_point(p).distance; }

  //! True iff p (with closest point c) lies outside the object. Without `exact`, a near-tangent
  //! case is answered "outside" instead of by a ray-parity test.
  bool outside(const Vec3& p, const ClosestPoint& c, bool exact = true) const {
    if (c.distance <= 0) return false;
    const Tri& t = mesh_.faces[c.face];
    const auto lambda = barycentric(c.point, mesh_.positions[t[0]], mesh_.positions[t[1]],
                                    mesh_.positions[t[2]]);
    constexpr double kTol = 1e-7;
    int zeros = 0, zero_at = -1, one_at = 0;
    for (int k = 0; k < 3; ++k) {
      if (lambda[k] <= kTol) ++zeros, zero_at = k;
      if (lambda[k] > lambda[one_at]) one_at = k;
    }
    Vec3 n = face_normal_[c.face];
    if (zeros >= 2) {
      n = vertex_normal_[t[one_at]];
    } else if (zeros == 1) {
      const int k = (zero_at + 1) % 3;  // edge t[k] -> t[k+1] is opposite vertex zero_at
      const int g = topology_.neighbor(c.face, k);
      if (g >= 0) n = face_normal_[c.face] + face_normal_[g];
    }
    const Vec3 d = p - c.point;
    const double s = d.dot(n) / (d.norm() * std::max(n.norm(), 1e-300));
    if (std::abs(s) < 0.1) return exact ? !index_.contains(p) : true;
    return s > 0;
  }

  //! Smooth unit normal at a surface point (vertex normals interpolated over its face).
  Vec3 normal_at(const ClosestPoint& c) const {
    const Tri& t = mesh_.faces[c.face];
    const auto lambda = barycentric(c.point, mesh_.positions[t[0]], mesh_.positions[t[1]],
                                    mesh_.positions[t[2]]);
    Vec3 n = Vec3::Zero();
    for (int k = 0; k < 3; ++k) n += std::clamp(lambda[k], 0.0, 1.0) * vertex_normal_[t[k]];
    return n.norm() > 0 ? Vec3(n.normalized()) : face_normal_[c.face];
  }

  const std::vector<Vec3>& vertex_normals() const { return vertex_normal_; }

 private:
  const Mesh& mesh_;
  SpatialIndex index_;
  Topology topology_;
  std::vector<Vec3> face_normal_, vertex_normal_;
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
