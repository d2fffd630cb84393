// Geodesic distance by the heat method (Crane, Weischedel, Wardetzky 2013, "Geodesics in Heat"):
//   1. heat:    (M + t L) u = δ_sources            (one backward-Euler step of the heat flow)
//   2. field:   X = −∇u / |∇u| per face
//   3. Poisson: L φ = −D X = Gᵀ A X                 (φ whose gradient best fits X)
// with L, M, G, D from core/operators.h. Both matrices are factored once by SparseCholesky, so one
// solver answers many source sets at the cost of two pairs of triangular solves each.
//
// Boundary: Neumann (zero normal derivative) for both solves, i.e. the plain cotan Laplacian.
// The paper's Neumann/Dirichlet average is slightly more accurate near boundaries; not done here.
//
// Singular Poisson system: L has one constant null vector per connected component. Instead of a
// regularization (which biases the result and worsens conditioning), one vertex per component is
// pinned to 0 (its row and column replaced by the identity). The right-hand side sums to zero on
// every component, so the pinned row is redundant and the solve is exact up to a constant, which
// the final shift removes.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "core/mesh.h"

namespace fabkit {

struct HeatGeodesicOptions {
  //! Heat time t = time_factor · h², h = mean edge length (paper §3.2.4). Larger values smooth the
  //! distance (and round off its cusps); smaller ones approach exact geodesics on fine meshes but
  //! amplify mesh noise. Must be > 0. Default 1 (the paper's recommendation).
  double time_factor = 1.0;
};

//! Heat-method geodesic distance solver that keeps its two factorizations.
//! Not thread-safe, even for const queries: CHOLMOD solves share one workspace (cholmod_common).
//! Use one solver per thread.
class HeatGeodesicSolver {
 public:
  //! Builds the operators and factors (M + tL) and the pinned L. The mesh should be manifold
  //! with consistently oriented faces; zero-area faces are ignored.
  //! Throws InputError for an empty mesh, a mesh whose mean edge length is 0, or
  //! options.time_factor <= 0.
  explicit HeatGeodesicSolver(const Mesh& mesh, const HeatGeodesicOptions& options = {});
  ~HeatGeodesicSolver();
  HeatGeodesicSolver(HeatGeodesicSolver&&) noexcept;
  HeatGeodesicSolver& operator=(HeatGeodesicSolver&&) noexcept;

  //! Distance (mm) from one source vertex, #V. Throws InputError if source is out of range.
  Eigen::VectorXd distance(int source) const;

  //! Distance (mm) to the nearest of several source vertices, #V. Per connected component the
  //! result is shifted so that its smallest value over the sources is 0; vertices of components
  //! without a source (and unreferenced vertices) get +infinity.
  //! Throws InputError if sources is empty or holds an index out of range.
  Eigen::VectorXd distance(const std::vector<int>& sources) const;

  int num_vertices() const;
  double heat_time() const;  //!< t of the heat step (mm²)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

//! One-shot heat-method distance from `sources` (see HeatGeodesicSolver::distance).
Eigen::VectorXd heat_geodesic_distance(const Mesh& mesh, const std::vector<int>& sources,
                                       const HeatGeodesicOptions& options = {});

}  // namespace fabkit
