#include "core/operators.h"

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

namespace fabkit {
namespace {

using Triplet = Eigen::Triplet<double>;

// Twice the area and the unit normal of face f; false for a zero-area (or non-finite) face, which
// every operator skips so that one sliver cannot poison a whole matrix with inf/NaN.
bool face_frame(const Mesh& mesh, int f, double& double_area, Vec3& unit_normal) {
  const Tri& t = mesh.faces[f];
  const Vec3 n = (mesh.positions[t[1]] - mesh.positions[t[0]])
                     .cross(mesh.positions[t[2]] - mesh.positions[t[0]]);
  double_area = n.norm();
  if (!(double_area > 0.0) || !std::isfinite(double_area)) return false;
  unit_normal = n / double_area;
  return true;
}

}  // namespace

SparseMatrix cotan_laplacian(const Mesh& mesh) {
  const int nv = mesh.num_vertices();
  std::vector<Triplet> triplets;
  triplets.reserve(12 * mesh.faces.size());
  for (int f = 0; f < mesh.num_faces(); ++f) {
    double double_area;
    Vec3 normal;
    if (!face_frame(mesh, f, double_area, normal)) continue;
    const Tri& t = mesh.faces[f];
    for (int k = 0; k < 3; ++k) {
      const int i = t[k], j = t[(k + 1) % 3], o = t[(k + 2) % 3];
      // cot of the angle at o, opposite edge (i, j): dot / |cross|, both ∝ scale², so the ratio
      // is scale-invariant and never forms a tiny or huge intermediate.
      const Vec3 a = mesh.positions[i] - mesh.positions[o];
      const Vec3 b = mesh.positions[j] - mesh.positions[o];
      const double w = 0.5 * a.dot(b) / double_area;
      triplets.emplace_back(i, j, -w);
      triplets.emplace_back(j, i, -w);
      // Diagonal accumulated from the same w, so each row sums to exactly-cancelling pairs.
      triplets.emplace_back(i, i, w);
      triplets.emplace_back(j, j, w);
    }
  }
  SparseMatrix l(nv, nv);
  l.setFromTriplets(triplets.begin(), triplets.end());
  return l;
}

SparseMatrix lumped_mass_matrix(const Mesh& mesh) {
  const int nv = mesh.num_vertices();
  Eigen::VectorXd mass = Eigen::VectorXd::Zero(nv);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    double double_area;
    Vec3 normal;
    if (!face_frame(mesh, f, double_area, normal)) continue;
    for (int v : mesh.faces[f]) mass[v] += double_area / 6.0;
  }
  SparseMatrix m(nv, nv);
  m.reserve(Eigen::VectorXi::Constant(nv, 1));
  for (int v = 0; v < nv; ++v) m.insert(v, v) = mass[v];
  m.makeCompressed();
  return m;
}

SparseMatrix face_gradient(const Mesh& mesh) {
  std::vector<Triplet> triplets;
  triplets.reserve(9 * mesh.faces.size());
  for (int f = 0; f < mesh.num_faces(); ++f) {
    double double_area;
    Vec3 normal;
    if (!face_frame(mesh, f, double_area, normal)) continue;
    const Tri& t = mesh.faces[f];
    for (int k = 0; k < 3; ++k) {
      // ∇φ_i = N × e_i / (2A), e_i the opposite edge in counter-clockwise order.
      const Vec3 e = mesh.positions[t[(k + 2) % 3]] - mesh.positions[t[(k + 1) % 3]];
      const Vec3 g = normal.cross(e) / double_area;
      for (int c = 0; c < 3; ++c) triplets.emplace_back(3 * f + c, t[k], g[c]);
    }
  }
  SparseMatrix g(3 * mesh.num_faces(), mesh.num_vertices());
  g.setFromTriplets(triplets.begin(), triplets.end());
  return g;
}

SparseMatrix face_divergence(const Mesh& mesh) {
  const SparseMatrix g = face_gradient(mesh);
  Eigen::VectorXd area3(3 * mesh.num_faces());
  for (int f = 0; f < mesh.num_faces(); ++f) {
    double double_area;
    Vec3 normal;
    const double a = face_frame(mesh, f, double_area, normal) ? 0.5 * double_area : 0.0;
    area3.segment<3>(3 * f).setConstant(a);
  }
  SparseMatrix d = -(g.transpose() * area3.asDiagonal());
  return d;
}

}  // namespace fabkit
