// Periodic homogenization of a tetrahedral cell mesh with quadratic (10-node) tetrahedra
// (thesis §5.4, eqs. 5.5 and 5.7): the six cell problems share one Cholesky factorization, or,
// for large cells, one two-level preconditioned conjugate-gradient solve.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "texture/elasticity.h"  // Matrix6d and the Voigt convention
#include "texture/tet_mesh.h"

namespace fabkit::texture {

//! How the six cell problems are solved.
enum class TetSolver {
  kAuto,       //!< kDirect up to TetHomogenizationOptions::direct_max_dofs, else kIterative
  kDirect,     //!< one sparse Cholesky factorization of the full P2 stiffness (exact, memory-hungry)
  kIterative,  //!< conjugate gradients with a two-level (P1 coarse space + block Jacobi) preconditioner
};

struct TetHomogenizationOptions {
  double youngs_modulus_mpa = 200.0;  //!< base material, thesis §5.2 "Base Material"
  double poisson_ratio = 0.35;
  //! Period cell; when min == max (default) the mesh's bounding box is the cell.
  Vec3 cell_min = Vec3::Zero();
  Vec3 cell_max = Vec3::Zero();
  //! Nodes closer than this fraction of the cell size are the same periodic node.
  double periodic_tolerance = 1e-6;
  TetSolver solver = TetSolver::kAuto;
  int direct_max_dofs = 30000;  //!< kAuto switches to kIterative above this many dofs
  //! kIterative stops a column when ‖F − K X‖ ≤ tolerance · ‖F‖. C^H is an energy, so its relative
  //! error is of the order of the square of this: at 1e-6 the 67k-tet cross lattice of bench_texture
  //! has C^H within 1e-9 · ‖C^H‖ of the 1e-10 solve (and 36 instead of 62 iterations), far below
  //! the mesh's own error (BENCHMARKS.md).
  double iterative_tolerance = 1e-6;
  int max_iterations = 2000;  //!< kIterative throws InternalError beyond this
};

struct TetHomogenizationResult {
  //! Homogenized stiffness, Voigt order xx, yy, zz, yz, zx, xy with engineering shear strains,
  //! so C(3,3) = C_yzyz (= G for an isotropic material). MPa.
  Matrix6d stiffness = Matrix6d::Zero();
  double volume_fraction = 0.0;
  int tets = 0;
  int nodes = 0;  //!< quadratic nodes after periodic identification
  int dofs = 0;
  bool iterative = false;  //!< which solver ran (see TetSolver)
  int iterations = 0;      //!< conjugate-gradient iterations of the slowest column (0 when direct)
  //! Octant fields (homogenize_cubic_cell, iterative): the ε_yy and ε_zz fluctuations were carried
  //! from the ε_xx one by the coordinate swaps instead of solved.
  bool fields_by_symmetry = false;
  double seconds_setup = 0.0;
  //! The full factorization, or the wait for the coarse one of the iterative solver (built on a
  //! second thread during the setup), so setup + factor + solve is the wall time.
  double seconds_factor = 0.0;
  double seconds_solve = 0.0;
};

//! Solves the six periodic cell problems: find periodic χ_kl with
//! ∫ ε(v)ᵀ C ε(χ_kl) = ∫ ε(v)ᵀ C ε⁰_kl for all periodic v (eq. 5.5), then
//! C^H = (1/|Y|) ∫ (ε⁰ − ε(χ))ᵀ C (ε⁰ − ε(χ)) (eq. 5.7), computed exactly (degree-2 quadrature is
//! exact for the quadratic integrands of straight-sided P2 tets).
//! Throws InputError if opposite cell faces do not carry matching nodes, if a tet is degenerate,
//! or if the material does not form one connected periodic solid (singular stiffness).
TetHomogenizationResult homogenize_tets(const TetMesh& mesh, const TetHomogenizationOptions& options = {});

//! The same C^H for a cell mesh that is exactly symmetric under the 48 elements of O_h about the
//! cell centre (every mesh of cell_mesh.h), at a fraction of the cost ("symmetry and periodic
//! reduction"). C^H of such a cell is cubic, so C11, C12 and C44 determine it; the
//! cell problems of the unit strains ε_xx and γ_yz have mirror-symmetric solutions, so each is
//! solved on the octant x, y, z ≥ centre alone with the mirror conditions on its six faces
//! (the mirror planes through the centre and, by periodicity, the cell faces):
//!   ε_xx: u_x = 0 on the x planes, u_y = 0 on the y planes, u_z = 0 on the z planes;
//!   γ_yz: u_x = 0 on every plane, u_z = 0 on the y planes, u_y = 0 on the z planes.
//! One eighth of the tets, one system per case: up to direct_max_dofs two direct factorizations
//! (run on two threads), above it (or with kIterative) the two-level conjugate gradients of
//! p2_block_solver.h, the mirror conditions as constrained components (measured: as fast at 144k
//! dofs, 1.6× faster at 206k, 5–8× less memory; BENCHMARKS.md). Throws InputError if the node set
//! is not O_h-symmetric, or as homogenize_tets.
//! The octant solutions of homogenize_cubic_cell, for the shape derivative (shape_derivative.h).
struct CubicCellFields {
  std::vector<Vec3> nodes;                   //!< quadratic nodes of the octant, mm
  std::vector<std::array<int, 10>> elements; //!< octant tets as P2 elements (p2_element.h order)
  std::vector<int> mesh_tets;                //!< per element: its tet in the input mesh
  Vec3 centre = Vec3::Zero();                //!< the cell centre; the octant is x, y, z ≥ centre
  Vec3 cell_max = Vec3::Zero();
  double octant_volume = 0.0;                //!< |Y| / 8
  //! Periodic fluctuations χ (K χ = F, so the total strain is e − ε(χ)), 3 rows per node, for the
  //! unit strains ε_xx, ε_yy, ε_zz (the normal-strain mirror case serves all three) and γ_yz.
  Eigen::MatrixXd chi;  //!< 3·nodes × 4
  Matrix6d base_stiffness = Matrix6d::Zero();
};

TetHomogenizationResult homogenize_cubic_cell(const TetMesh& mesh, const TetHomogenizationOptions& options = {},
                                              CubicCellFields* fields = nullptr);

}  // namespace fabkit::texture
