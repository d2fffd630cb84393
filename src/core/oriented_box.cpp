#include "core/oriented_box.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace fabkit {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();


OrientedBox box_of(const Mesh& mesh, const Eigen::Matrix3d& axes) {
  Vec3 lo = Vec3::Constant(kInf), hi = Vec3::Constant(-kInf);
  for (const Vec3& p : mesh.positions) {
    const Vec3 l = axes.transpose() * p;
    lo = lo.cwiseMin(l);
    hi = hi.cwiseMax(l);
  }
  OrientedBox box;
  box.axes = axes;
  box.center = axes * (0.5 * (lo + hi));
  box.half_extents = 0.5 * (hi - lo);
  return box;
}

}  // namespace

bool OrientedBox::contains(const Vec3& p) const {
  const Vec3 l = axes.transpose() * (p - center);
  return (l.cwiseAbs() - half_extents).maxCoeff() <= 0.0;
}

// Separating-axis test of a triangle against a box (Akenine-Möller 2001, "Fast 3D triangle-box
// overlap testing"): 3 box axes, the triangle normal, 9 edge × axis cross products.
bool OrientedBox::intersects_triangle(const Vec3& a, const Vec3& b, const Vec3& c) const {
  const Vec3 v[3] = {axes.transpose() * (a - center), axes.transpose() * (b - center),
                     axes.transpose() * (c - center)};
  const Vec3& e = half_extents;
  for (int k = 0; k < 3; ++k) {
    if (std::min({v[0][k], v[1][k], v[2][k]}) > e[k]) return false;
    if (std::max({v[0][k], v[1][k], v[2][k]}) < -e[k]) return false;
  }
  const Vec3 n = (v[1] - v[0]).cross(v[2] - v[0]);
  if (std::abs(n.dot(v[0])) > e.dot(n.cwiseAbs())) return false;
  for (int j = 0; j < 3; ++j) {
    const Vec3 f = v[(j + 1) % 3] - v[j];
    for (int k = 0; k < 3; ++k) {
      const Vec3 axis = Vec3::Unit(k).cross(f);
      const double p0 = axis.dot(v[0]), p1 = axis.dot(v[1]), p2 = axis.dot(v[2]);
      const double r = e.dot(axis.cwiseAbs());
      if (std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r) return false;
    }
  }
  return true;
}

// Principal-axes box: eigenvectors of the vertex covariance (as in Gottschalk, Lin, Manocha 1996,
// "OBBTree", there over the hull triangles).
OrientedBox oriented_bounding_box(const Mesh& mesh) {
  if (mesh.positions.empty()) throw InputError("oriented_bounding_box: mesh has no vertices");
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : mesh.positions) mean += p;
  mean /= mesh.num_vertices();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Vec3& p : mesh.positions) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Matrix3d axes = eig.eigenvectors();
  if (axes.determinant() < 0.0) axes.col(2) *= -1.0;
  const OrientedBox pca = box_of(mesh, axes);
  const OrientedBox aabb = box_of(mesh, Eigen::Matrix3d::Identity());
  return pca.volume() < aabb.volume() * (1.0 - 1e-9) ? pca : aabb;
}

}  // namespace fabkit
