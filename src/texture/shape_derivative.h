// Shape derivatives of the homogenized tensors (thesis §5.5, eqs. 5.12–5.14): from the cell
// problems' solutions w^ij and a boundary velocity v·n,
//   dC^H_ijkl[v] = (1/|Y|) ∫_∂ω (e^ij + ε(w^ij)) : C^base : (e^kl + ε(w^kl)) (v·n) dA   (5.13)
//   dS^H[v] = −S^H dC^H[v] S^H                                                        (5.14)
// where ∂ω is the material boundary inside the tiling (the cuts by the cell faces are not
// boundary). The integrand's strain factors are linear on each P2 tet (§5.5 "Numerical
// computation"); the quadrature is a degree-5 triangle rule, exact for them times a linear v·n,
// with v·n evaluated at the quadrature points. Measured against remeshed differences this
// boundary form is 12–37 % off on cells with bar junctions (the P2 strains at their re-entrant
// creases), so the default is the volume form below, the exact derivative of the discrete C^H
// (BENCHMARKS.md, "2026-12-20 03:00").
#pragma once

#include <vector>

#include "texture/elasticity.h"
#include "texture/shape_velocity.h"
#include "texture/tet_homogenize.h"

namespace fabkit::texture {

struct BoundaryStats {
  int faces = 0;          //!< material boundary triangles of the octant
  double area_mm2 = 0.0;  //!< their area (the octant's share, × 8 for the cell)
};

//! How dC^H is computed.
enum class ShapeDerivativeForm {
  //! Eq. 5.13 on the boundary faces, as the thesis (§5.5 "Numerical computation").
  kBoundary,
  //! The exact derivative of the discrete C^H (eq. 5.12 summed over the P2 tets, the cell
  //! problems' solutions held fixed: C^H is stationary in them) when the mesh's surface nodes
  //! move with the level set (ShapeVelocity::velocity_vectors) and the others stay. On the
  //! volume, per tet: d∫ ε_ij:C:ε_kl = ∫ [ε_ij:C:ε_kl div V + dε_ij:C:ε_kl + ε_ij:C:dε_kl] with
  //! ε = e − ε(χ) at fixed nodal χ, so dε = sym(∇χ ∇V) (∇V constant per straight-sided tet); the
  //! integrand is quadratic, so the 4-point rule is exact.
  kVolume,
};

//! dC^H/dp_α for every parameter of `velocity` (MPa per unit of the parameter), Voigt as C^H,
//! from the octant fields of an O_h-symmetric cell (homogenize_cubic_cell). The parameters keep
//! the cell O_h-symmetric, so every dC^H is cubic: dC11, dC12 and dC44 are integrated on the
//! octant (the energy densities and the velocity are invariant under its mirrors), each averaged
//! over the three axes.
std::vector<Matrix6d> cubic_shape_derivative(const CubicCellFields& fields, const ShapeVelocity& velocity,
                                             ShapeDerivativeForm form = ShapeDerivativeForm::kVolume,
                                             BoundaryStats* stats = nullptr);

//! The volume form for any motion of the octant's nodes: per node (of `fields`) its velocity per
//! parameter, 3 × P, or an empty matrix for a node that stays. The motion must be the restriction
//! of an O_h-symmetric one (nodes on the mirror planes and cell faces move within them). Nothing
//! but the cell need be a pattern's: this is the derivative of homogenize_cubic_cell's C^H.
std::vector<Matrix6d> cubic_shape_derivative(const CubicCellFields& fields,
                                             const std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>>& node_velocity);

//! The node velocities the volume form moves the mesh by: per node of `fields`, 3 × P (zero off
//! the material surface). Surface nodes on a mirror plane or cell face move within it.
std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> surface_node_velocities(const CubicCellFields& fields,
                                                                            const ShapeVelocity& velocity);

//! Eq. 5.14 in Voigt form (S = C⁻¹ as 6×6 matrices, so dS = −S dC S exactly).
Matrix6d compliance_derivative(const Matrix6d& compliance, const Matrix6d& stiffness_derivative);

}  // namespace fabkit::texture
