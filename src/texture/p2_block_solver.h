// Symmetric systems of P2 (10-node tetrahedron) elasticity with 3×3 node blocks and up to six
// right-hand sides at once: block-lower storage with a two-threaded product, a two-level
// preconditioner (exact solve on the P1 space of the same tets plus 3×3 block Jacobi) and
// conjugate gradients over the six columns. Used by the periodic solver (tet_homogenize.cpp) and
// by the octant solver of symmetric cells (cubic_homogenize.cpp), whose mirror conditions fix
// single components of nodes.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "core/sparse.h"
#include "texture/tet_mesh.h"

namespace fabkit::texture {

//! Six right-hand sides side by side, one row per dof: a node's 3×6 slab is contiguous, which is
//! what the 3×3-block products stream through.
using Block6 = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>;

//! Isotropic 3×3 block of the stiffness between two nodes whose gradient outer products, weighted
//! and summed over the quadrature points, are s = Σ w ∇φ_p ∇φ_qᵀ:
//! a(φ_q e_j, φ_p e_i) = λ s_ij + μ s_ji + μ δ_ij tr s.
Eigen::Matrix3d isotropic_block(const Eigen::Matrix3d& s, double lambda, double mu);

//! Lower triangle of a symmetric matrix with 3×3 node blocks, block columns in CSC order with the
//! diagonal block first. With `pin_first`, node 0 is pinned and has no row/column (node k ≥ 1 is
//! block k − 1); otherwise node k is block k. One index per block instead of one per scalar keeps
//! the pattern at ~1/9 of scalar CSC, and the assembly looks up blocks, not entries.
class BlockLower {
 public:
  //! Pattern from elements of N node ids (N = 4 or 10), `n_nodes` node ids in all.
  template <std::size_t N>
  BlockLower(const std::vector<std::array<int, N>>& elems, int n_nodes, bool pin_first);

  int blocks() const { return n_; }
  int offset() const { return offset_; }  //!< node = block + offset()

  //! K(node r, node c) += k (3×3, rows of r); only r ≥ c is stored, a pinned node is dropped.
  void add(int r, int c, const Eigen::Matrix3d& k);
  //! Diagonal block of block b.
  Eigen::Map<const Eigen::Matrix3d> diagonal(int b) const;
  //! Homogeneous conditions: bit k of fixed[node] set → the row and column of that node's
  //! component k become those of the identity (so K x = f keeps x = 0 there when f is 0 there).
  void constrain(const std::vector<std::uint8_t>& fixed);
  //! Scalar lower-triangle CSC for SparseCholesky (3 dofs per block).
  SparseMatrix to_sparse() const;
  //! y = K x for `columns` (1 to 6) right-hand sides in the row-major layout of Block6, on
  //! `threads` (1 or 2) threads.
  void multiply(const double* x, double* y, int columns, int threads = 2) const;

 private:
  int n_;
  int offset_;
  std::vector<int> col_ptr_, row_;
  std::vector<double> val_;
  mutable std::vector<double> spare_;  // the second thread's product buffer
};

//! The P1 space of the same tets, factored: coarse nodes are the corner nodes, and each edge node
//! hangs on its two ends.
struct CoarseSpace {
  std::vector<int> coarse_of;            //!< per fine node: coarse node, or −1 for an edge node
  std::vector<std::array<int, 2>> ends;  //!< per fine edge node: its two corner nodes (fine ids)
  std::vector<std::uint8_t> fixed;       //!< per coarse block: components held at zero
  int blocks = 0;                        //!< coarse blocks (coarse nodes less the pinned one)
  int offset = 0;                        //!< coarse block = coarse node − offset
  SparseCholesky factor;                 //!< of the P1 stiffness
};

//! Assembles and factors the isotropic (λ, μ) P1 stiffness of the elements `elem` (P2 node ids,
//! n_nodes in all), element t lying on mesh.tets[tet_of[t]] (tet_of empty: on mesh.tets[t]). With
//! pin_first, node 0 (a corner) is pinned; `fixed` (empty or one mask per node) as in
//! BlockLower::constrain. Throws InputError if the stiffness is singular.
CoarseSpace build_coarse_space(const TetMesh& mesh, const std::vector<int>& tet_of,
                               const std::vector<std::array<int, 10>>& elem, int n_nodes, double lambda, double mu,
                               bool pin_first, const std::vector<std::uint8_t>& fixed);

//! Two-level preconditioner z = (D⁻¹ + P K_c⁻¹ Pᵀ) r for the P2 stiffness: 3×3 block Jacobi on the
//! fine level plus the exact P1 solve. P1 ⊂ P2 exactly (an edge node's value is the mean of its
//! ends), so the Galerkin coarse matrix Pᵀ K P is the P1 stiffness, and the complement (edge
//! bubbles) is well conditioned independently of h: the iteration count stays flat as the cell
//! refines.
class TwoLevel {
 public:
  TwoLevel(const BlockLower& k, CoarseSpace&& coarse);
  //! z = M r on the columns marked active (the coarse solve takes only those; the others of z
  //! are left as they are).
  //! r, z: `columns` right-hand sides in the row-major layout of Block6; active: one per column.
  void apply(const double* r, double* z, int columns, const bool* active) const;

 private:
  struct Prolong {
    int c0, c1;  // coarse blocks (−1: none or pinned)
    double w;
  };
  int nc_;
  std::vector<Eigen::Matrix3d> d_inv_;
  std::vector<Prolong> prolong_;
  std::vector<std::uint8_t> coarse_fixed_;
  SparseCholesky coarse_;
};

//! Independent preconditioned CG recurrences, one per nonzero column of f, sharing each product
//! K·P; a column freezes once ‖r‖ ≤ tol ‖f‖ (zero columns are not carried, and come back zero). Returns the iterations of the slowest column; throws
//! InternalError beyond max_iterations.
//! `threads`: of the products (1 where the caller runs two solves side by side).
int solve_cg(const BlockLower& k, const TwoLevel& m, const Block6& f, Block6& x, double tol, int max_iterations,
             int threads = 2);

}  // namespace fabkit::texture
