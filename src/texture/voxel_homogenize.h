// Periodic homogenization on a regular voxel grid: the independent cross-check of the tetrahedral
// homogenizer, in the formulation of Andreassen & Andreasen 2014 ("How to determine
// composite material properties using numerical homogenization", Comput. Mater. Sci. 83) and of
// Dong, Tang & Zhao 2019 ("A 149 line homogenization code for three-dimensional cellular
// materials written in MATLAB", J. Eng. Mater. Technol. 141).
//
// Cell problems (thesis eq. 5.5): for each unit macroscopic strain ε⁰_i (Voigt order xx, yy, zz,
// yz, zx, xy, engineering shear; see elasticity.h) find the Y-periodic fluctuation χ_i with
//   ∫_Y ε(v)ᵀ C ε(χ_i) = ∫_Y ε(v)ᵀ C ε⁰_i   for every periodic v,
// so that the cell deforms as u = ε⁰_i·y − χ_i. Then (energy form, thesis eq. 5.12, equal to the
// average stress of eq. 5.7 at the discrete solution)
//   C^H_ij = (1/|Y|) Σ_e ∫_e (ε⁰_i − ε(χ_i))ᵀ C_e (ε⁰_j − ε(χ_j)).
//
// Discretization: one trilinear 8-node hexahedron per voxel, 2×2×2 Gauss quadrature (exact: the
// stiffness integrand is at most quadratic per coordinate), periodicity by identifying nodes on
// opposite faces (nx·ny·nz nodes, 3 dofs each). All 6 cell problems share one CHOLMOD
// factorization and are solved as one 6-column right-hand side.
//
// Void (thesis eq. 5.6, C = 0 outside the material): by default void voxels carry no stiffness and
// nodes that touch only void voxels are removed from the system, so the result is that of the
// solid alone (no ersatz material). VoxelHomogenizeOptions::void_stiffness_ratio > 0 instead gives
// void voxels ratio·C_base and keeps every node (the "soft material" approach).
//
// Null space: a periodic cell problem fixes χ only up to zero-strain modes. One node of each
// connected piece of material is pinned (χ = 0), which removes the rigid translations exactly
// (eq. 5.5d fixes the same modes by a zero-mean condition; C^H does not depend on the choice).
// Some structures keep further zero-strain modes: a bar that reaches its periodic images in only one
// direction can spin about it, a piece touching no image can rotate, voxels that meet only at an
// edge or corner hinge there. These are handled without knowing them in advance: the factored
// matrix is K + δ·diag(K) (δ = options.regularization) and iterative refinement
// x ← x + (K + δ·diag K)⁻¹ (f − K x) removes the bias (the error contracts by δ/(λ + δ) per step
// in every mode of positive stiffness λ; zero-strain modes do not enter C^H).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "texture/elasticity.h"

namespace fabkit::texture {

//! A periodic cell of nx×ny×nz equal box voxels. Voxel (i, j, k) spans
//! [i, i+1]·hx × [j, j+1]·hy × [k, k+1]·hz with h = cell_size_mm / (nx, ny, nz).
struct VoxelGrid {
  int nx = 0, ny = 0, nz = 0;
  //! solid[index(i, j, k)] != 0 ⇔ voxel (i, j, k) is material. Size nx·ny·nz, x fastest.
  std::vector<std::uint8_t> solid;
  //! Edge lengths of the cell (mm). Default: the unit cube.
  Eigen::Vector3d cell_size_mm = Eigen::Vector3d::Ones();

  int index(int i, int j, int k) const { return i + nx * (j + ny * k); }
  int num_voxels() const { return nx * ny * nz; }
  double solid_fraction() const;  //!< solid voxels / all voxels
};

struct VoxelHomogenizeOptions {
  //! Base material (isotropic). Defaults: E = 200 MPa, ν = 0.35 (thesis §5.2 "Base Material").
  double youngs_modulus = 200.0;
  double poisson_ratio = 0.35;
  //! Stiffness of void voxels as a fraction of the base stiffness, in [0, 1). Default 0: void voxels
  //! are empty and void-only nodes are eliminated (exact for eq. 5.6).
  double void_stiffness_ratio = 0.0;
  //! δ of the factored K + δ·diag(K), relative and > 0 (see the header comment). Default 1e-10:
  //! far above the rounding error of the factorization (so it stays positive definite whatever
  //! zero-strain modes the structure has), far below the stiffness of any mode that matters.
  double regularization = 1e-10;
  //! Iterative refinement stops when ‖f − Kχ‖_F ≤ refinement_tolerance·‖f‖_F (default 1e-12), when
  //! the residual stops decreasing, or after max_refinement_steps (default 50) extra solves.
  double refinement_tolerance = 1e-12;
  int max_refinement_steps = 50;
};

//! Homogenized tensor of a voxel cell and what it cost.
struct VoxelHomogenization {
  Matrix6d stiffness = Matrix6d::Zero();  //!< C^H (MPa), Voigt, engineering shear
  double volume_fraction = 0.0;           //!< solid voxels / all voxels
  int solid_voxels = 0;
  int nodes = 0;       //!< nodes in the system (after eliminating void-only nodes, incl. pinned)
  int dofs = 0;        //!< unknowns per cell problem (3 per node, pinned nodes excluded)
  int components = 0;  //!< connected pieces of material (one pinned node each)
  int refinement_steps = 0;
  double relative_residual = 0.0;  //!< ‖f − Kχ‖_F / ‖f‖_F at the end (0 if f = 0)
  struct Seconds {
    double assemble = 0.0, factor = 0.0, solve = 0.0, tensor = 0.0, total = 0.0;
  } seconds;
};

//! Solves the 6 periodic cell problems of a voxel grid and keeps their fluctuation fields.
//! All 6 right-hand sides are solved with one factorization inside the constructor and the factor is
//! then released: the fluctuation for any macroscopic strain is a combination of the 6 kept fields,
//! so holding the (hundreds of MB) Cholesky factor would buy nothing.
class VoxelHomogenizer {
 public:
  //! Assembles, factors and solves. Throws InputError for empty or inconsistent grids
  //! (solid.size() != nx·ny·nz, a non-positive cell size) or out-of-range options.
  //! A grid without solid voxels gives C^H = 0.
  explicit VoxelHomogenizer(const VoxelGrid& grid, const VoxelHomogenizeOptions& options = {});
  ~VoxelHomogenizer();
  VoxelHomogenizer(VoxelHomogenizer&&) noexcept;
  VoxelHomogenizer& operator=(VoxelHomogenizer&&) noexcept;

  const VoxelHomogenization& result() const;

  //! Periodic fluctuation χ (mm) at the nodes for a macroscopic strain (Voigt, engineering shear):
  //! #nodes×3 with node (i, j, k) at row grid.index(i, j, k) and position (i·hx, j·hy, k·hz); the
  //! cell deforms as u(y) = ε⁰·y − χ(y). Rows of eliminated (void-only) and pinned nodes are 0.
  Eigen::MatrixXd fluctuation(const Vector6d& macro_strain) const;

  //! Mean strain energy density (MPa = mJ/mm³) of every voxel for a macroscopic strain, #voxels,
  //! ½ (1/|e|) ∫_e (ε⁰ − ε(χ))ᵀ C_e (ε⁰ − ε(χ)); its cell average is ½ ε⁰ᵀ C^H ε⁰.
  Eigen::VectorXd voxel_energy_density(const Vector6d& macro_strain) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

//! One-shot: C^H and statistics of a voxel cell (see VoxelHomogenizer).
VoxelHomogenization homogenize_voxels(const VoxelGrid& grid, const VoxelHomogenizeOptions& options = {});

//! A line segment (mm) of a strut network, in cell coordinates.
using Segment = std::pair<Eigen::Vector3d, Eigen::Vector3d>;

//! Voxelizes a periodic strut lattice: voxel (i, j, k) is solid when its centre lies within
//! radius_mm (inclusive) of a segment or of any periodic copy of it (translates by multiples of the
//! cell edges), so segments may lie on cell faces/edges or stick out of the cell.
//! Throws InputError if a dimension is < 1, the cell size is not positive or radius_mm < 0.
VoxelGrid voxelize_struts(const std::vector<Segment>& segments, double radius_mm, const Eigen::Vector3i& dims,
                          const Eigen::Vector3d& cell_size_mm = Eigen::Vector3d::Ones());

}  // namespace fabkit::texture
