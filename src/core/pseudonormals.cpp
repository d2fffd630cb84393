#include "core/pseudonormals.h"

#include <algorithm>
#include <cmath>

namespace fabkit {

std::array<double, 3> barycentric(const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) {
  // Ericson, Real-Time Collision Detection §3.4.
  const Vec3 v0 = b - a, v1 = c - a, v2 = q - a;
  const double d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1);
  const double d20 = v2.dot(v0), d21 = v2.dot(v1);
  const double denom = d00 * d11 - d01 * d01;
  if (!(denom > 0)) return {1.0, 0.0, 0.0};
  const double beta = (d11 * d20 - d01 * d21) / denom;
  const double gamma = (d00 * d21 - d01 * d20) / denom;
  return {1 - beta - gamma, beta, gamma};
}

Pseudonormals::Pseudonormals(const Mesh& mesh, const Topology& topology) : mesh_(mesh), topology_(topology) {
  face_.resize(mesh.num_faces());
  edge_.assign(topology.num_edges(), Vec3::Zero());
  vertex_.assign(mesh.num_vertices(), Vec3::Zero());
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Vec3 n = face_normal(mesh, f);
    face_[f] = n;
    for (int k = 0; k < 3; ++k) {
      edge_[topology.face_edges[f][k]] += n;
      const Vec3& p = mesh.positions[mesh.faces[f][k]];
      const Vec3 e1 = (mesh.positions[mesh.faces[f][(k + 1) % 3]] - p).normalized();
      const Vec3 e2 = (mesh.positions[mesh.faces[f][(k + 2) % 3]] - p).normalized();
      vertex_[mesh.faces[f][k]] += std::acos(std::clamp(e1.dot(e2), -1.0, 1.0)) * n;
    }
  }
  for (Vec3& n : edge_) n.normalize();
  for (Vec3& n : vertex_) n.normalize();
}

const Vec3& Pseudonormals::at(int f, const Vec3& c, double tol) const {
  const Tri& t = mesh_.faces[f];
  const auto b = barycentric(c, mesh_.positions[t[0]], mesh_.positions[t[1]], mesh_.positions[t[2]]);
  int zeros = 0, zero = -1, nonzero = -1;
  for (int k = 0; k < 3; ++k) {
    if (b[k] < tol) {
      ++zeros;
      zero = k;
    } else {
      nonzero = k;
    }
  }
  if (zeros == 2) return vertex_[t[nonzero]];
  if (zeros == 1) return edge_[topology_.face_edges[f][(zero + 1) % 3]];
  return face_[f];  // inside the face, or a face too small to tell

}
}  // namespace fabkit
