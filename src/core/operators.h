// Discrete differential operators on triangle meshes (piecewise-linear FEM), as Eigen sparse
// matrices. Conventions follow the heat-method paper (Crane, Weischedel, Wardetzky 2013) with the
// sign of the Laplacian flipped so that it is positive semi-definite:
//   L = G^T A G = -D G,   D = -G^T A   (A = diag of face areas, each repeated 3 times).
// All operators ignore zero-area faces (their rows/contributions are zero) and leave vertices that
// no face references as zero rows and columns.
#pragma once

#include <Eigen/Core>

#include "core/mesh.h"
#include "core/sparse.h"

namespace fabkit {

//! Cotangent Laplacian, #V×#V, symmetric positive semi-definite:
//! (L u)_i = ½ Σ_j (cot α_ij + cot β_ij)(u_i − u_j), so uᵀ L u = ∫|∇u|² ≥ 0 and L·1 = 0.
//! Dimensionless (invariant under uniform scaling of the mesh). Weights may be negative for
//! obtuse triangles; nothing is clamped. Boundary edges carry their single cotangent.
SparseMatrix cotan_laplacian(const Mesh& mesh);

//! Lumped (barycentric) mass matrix, #V×#V diagonal: M_ii = ⅓ Σ area of faces incident to i (mm²).
SparseMatrix lumped_mass_matrix(const Mesh& mesh);

//! Per-face gradient of piecewise-linear vertex functions, (3·#F)×#V. Rows 3f, 3f+1, 3f+2 are the
//! x, y, z components of ∇u on face f (constant per face, tangent to it; units 1/mm).
SparseMatrix face_gradient(const Mesh& mesh);

//! Integrated divergence of a per-face vector field, #V×(3·#F), same row layout as face_gradient:
//! (D X)_i = −Σ_f area_f ⟨X_f, ∇φ_i⟩ (mm), the weak divergence against hat function φ_i. Natural
//! (Neumann) boundary: no boundary flux term. Satisfies L = −D·G and 1ᵀ D = 0.
SparseMatrix face_divergence(const Mesh& mesh);

}  // namespace fabkit
