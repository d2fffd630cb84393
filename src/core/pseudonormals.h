// Angle-weighted pseudonormals of a closed triangle mesh (Bærentzen and Aanæs 2005, "Signed
// distance computation using the angle weighted pseudonormal"): at the surface point c closest to
// a query p, the sign of n·(p − c), with n the pseudonormal of the feature (vertex, edge or face)
// c lies on, tells inside from outside exactly for a closed, manifold, outward mesh. The one
// implementation of this test in fabkit (the FlexMold's cast object and mold geometry use it).
#pragma once

#include <array>
#include <vector>

#include "core/mesh.h"

namespace fabkit {

//! Barycentric coordinates of q (projected onto the triangle's plane) in (a, b, c); (1, 0, 0)
//! for a degenerate triangle.
std::array<double, 3> barycentric(const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c);

class Pseudonormals {
 public:
  //! `topology` = build_topology(mesh). Face normals are unit (zero for degenerate faces); vertex
  //! normals are the sums of the incident face normals weighted by the face's angle at the vertex
  //! (acos of the unit edges' dot product), edge normals the sums of the two face normals, both
  //! normalized. The vertex normals double as smooth normals (interpolated over faces).
  Pseudonormals(const Mesh& mesh, const Topology& topology);
  Pseudonormals(const Pseudonormals&) = delete;  // keeps references to the mesh and topology
  Pseudonormals& operator=(const Pseudonormals&) = delete;

  const std::vector<Vec3>& face() const { return face_; }
  const std::vector<Vec3>& edge() const { return edge_; }
  const std::vector<Vec3>& vertex() const { return vertex_; }

  //! The pseudonormal at point c of face f: the vertex's when two barycentric coordinates of c are
  //! below `tol`, the edge's when one is, else the face's.
  const Vec3& at(int f, const Vec3& c, double tol = 1e-7) const;

 private:
  const Mesh& mesh_;
  const Topology& topology_;
  std::vector<Vec3> face_, edge_, vertex_;
};

}  // namespace fabkit
