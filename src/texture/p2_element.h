// The quadratic (10-node) tetrahedron of linear elasticity, shared by the homogenizers
// (thesis §5.4 "FEM implementation": quadratic elements, exact quadrature).
// Local nodes: 0..3 the corners, 4..9 the midpoints of the edges kP2Edge[k − 4].
#pragma once

#include <Eigen/Core>
#include <array>

#include <utility>

#include "core/error.h"
#include "core/mesh.h"
#include "texture/elasticity.h"
#include "texture/tet_homogenize.h"

namespace fabkit::texture {

//! Checks the mesh and base material of a homogenization and returns its period cell (lo, hi):
//! the options' cell, or the mesh's bounding box when they leave it empty. InputError otherwise.
inline std::pair<Vec3, Vec3> homogenization_cell(const TetMesh& mesh, const TetHomogenizationOptions& opt) {
  if (mesh.tets.empty()) throw InputError("tet mesh has no tetrahedra");
  if (!(opt.youngs_modulus_mpa > 0) || !(opt.poisson_ratio > -1 && opt.poisson_ratio < 0.5))
    throw InputError("base material out of range: need E > 0 and -1 < nu < 0.5");
  Vec3 lo = opt.cell_min, hi = opt.cell_max;
  if (lo == hi) {
    lo = hi = mesh.nodes[mesh.tets[0][0]];
    for (const auto& t : mesh.tets)
      for (int v : t) {
        lo = lo.cwiseMin(mesh.nodes[v]);
        hi = hi.cwiseMax(mesh.nodes[v]);
      }
  }
  if (!((hi - lo).minCoeff() > 0)) throw InputError("tet mesh cell has zero extent");
  return {lo, hi};
}

inline constexpr int kP2Edge[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};

struct P2Element {
  Eigen::Matrix<double, 30, 30> stiffness;  //!< ∫ Bᵀ C B, dofs (node, component) node-major
  //! ∫ Bᵀ C: column k is the load of the unit strain k (Voigt, engineering shear), eq. 5.5.
  Eigen::Matrix<double, 30, 6> strain_load;
  double volume = 0.0;  //!< unsigned
};

//! Gradients of the barycentric coordinates λ0..λ3 of a straight-sided tet (rows) and its
//! signed volume.
inline Eigen::Matrix<double, 4, 3> barycentric_gradients(const std::array<Vec3, 4>& p, double* volume = nullptr) {
  Eigen::Matrix3d jac;
  for (int q = 0; q < 3; ++q) jac.col(q) = p[q + 1] - p[0];
  if (volume) *volume = jac.determinant() / 6.0;
  const Eigen::Matrix3d inv = jac.inverse();  // rows: gradients of barycentric coordinates 1..3
  Eigen::Matrix<double, 4, 3> grad_lambda;
  grad_lambda.row(1) = inv.row(0);
  grad_lambda.row(2) = inv.row(1);
  grad_lambda.row(3) = inv.row(2);
  grad_lambda.row(0) = -(inv.row(0) + inv.row(1) + inv.row(2));
  return grad_lambda;
}

//! Gradients of the ten P2 shape functions (rows) at barycentric coordinates `lam`.
inline Eigen::Matrix<double, 10, 3> p2_shape_gradients(const Eigen::Matrix<double, 4, 3>& grad_lambda,
                                                       const double lam[4]) {
  Eigen::Matrix<double, 10, 3> g;
  for (int n = 0; n < 4; ++n) g.row(n) = (4.0 * lam[n] - 1.0) * grad_lambda.row(n);
  for (int n = 4; n < 10; ++n) {
    const int i = kP2Edge[n - 4][0], j = kP2Edge[n - 4][1];
    g.row(n) = 4.0 * (lam[i] * grad_lambda.row(j) + lam[j] * grad_lambda.row(i));
  }
  return g;
}

//! The strain matrix B (6 × 30, Voigt with engineering shear, dofs node-major) for shape
//! function gradients `g`: ε(u) = B u for the element's 30 nodal displacements.
inline Eigen::Matrix<double, 6, 30> p2_strain_matrix(const Eigen::Matrix<double, 10, 3>& g) {
  Eigen::Matrix<double, 6, 30> b = Eigen::Matrix<double, 6, 30>::Zero();
  for (int n = 0; n < 10; ++n) {
    const int col = 3 * n;
    b(0, col) = g(n, 0);
    b(1, col + 1) = g(n, 1);
    b(2, col + 2) = g(n, 2);
    b(3, col + 1) = g(n, 2);
    b(3, col + 2) = g(n, 1);
    b(4, col) = g(n, 2);
    b(4, col + 2) = g(n, 0);
    b(5, col) = g(n, 1);
    b(5, col + 1) = g(n, 0);
  }
  return b;
}

//! The 4-point degree-2 rule on a tet: barycentric coordinates of point q (weights ¼ each).
inline void tet_rule_degree2(int q, double lam[4]) {
  const double qa = 0.5854101966249685, qb = 0.1381966011250105;
  for (int k = 0; k < 4; ++k) lam[k] = k == q ? qa : qb;
}

//! Element matrices with the 4-point degree-2 rule, exact for straight-sided P2 tets (the
//! integrands are quadratic). `c` is the 6×6 Voigt stiffness of the material.
inline void p2_element(const std::array<Vec3, 4>& p, const Matrix6d& c, P2Element& out) {
  double signed_volume = 0.0;
  const Eigen::Matrix<double, 4, 3> grad_lambda = barycentric_gradients(p, &signed_volume);
  out.volume = std::abs(signed_volume);
  const double w = out.volume / 4.0;
  out.stiffness.setZero();
  out.strain_load.setZero();
  for (int q = 0; q < 4; ++q) {
    double lam[4];
    tet_rule_degree2(q, lam);
    const Eigen::Matrix<double, 6, 30> b = p2_strain_matrix(p2_shape_gradients(grad_lambda, lam));
    const Eigen::Matrix<double, 30, 6> bt_c = w * b.transpose() * c;
    out.stiffness.noalias() += bt_c * b;
    out.strain_load += bt_c;
  }
}

}  // namespace fabkit::texture
