// Oriented boxes: the bounding box a FlexMold piece must leave to count as extracted (thesis
// §4.2.1), with the separating-axis test against triangles.
#pragma once

#include <Eigen/Core>

#include "core/mesh.h"

namespace fabkit {

//! A box center + axes·[−half_extents, half_extents] (mm).
struct OrientedBox {
  Vec3 center = Vec3::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  //!< columns: orthonormal, right-handed
  Vec3 half_extents = Vec3::Zero();

  double volume() const { return 8.0 * half_extents.prod(); }
  bool contains(const Vec3& p) const;  //!< closed box
  //! True iff the closed triangle meets the closed box (separating-axis test, touching counts).
  bool intersects_triangle(const Vec3& a, const Vec3& b, const Vec3& c) const;
};

//! Oriented bounding box of the vertices: the smaller (by volume) of the principal-axes (PCA) box
//! and the axis-aligned one; the latter also wins ties, which keeps the box of a symmetric shape
//! (cube, sphere: isotropic covariance, arbitrary principal axes) deterministic.
//! Throws InputError for a mesh without vertices.
OrientedBox oriented_bounding_box(const Mesh& mesh);

}  // namespace fabkit
