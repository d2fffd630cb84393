// Smooth curvature-aligned 4-RoSy cross fields on the faces of a triangle mesh, their
// singularities, and a plain text file format for them.
//
// Each face's cross is stored as the power vector u_f = e^{i4θ} in a local face frame
// (Knöppel et al., "Globally optimal direction fields", SIGGRAPH 2013), which makes the 4-fold
// symmetry linear; transport across an edge is the discrete Levi-Civita connection raised to the
// 4th power (Bommes et al., "Mixed-integer quadrangulation", SIGGRAPH 2009, angle-jump form).
#pragma once

#include <string>
#include <vector>

#include "core/field/curvature.h"
#include "core/mesh.h"

namespace fabkit {

//! A face whose cross is fixed: one of its four directions is `direction` projected onto the
//! face plane.
struct FieldConstraint {
  int face = -1;
  Vec3 direction = Vec3::Zero();
};

struct CrossFieldOptions {
  //! λ in E = Σ_edges |u_f − r_fg u_g|² + λ Σ_f a_f |u_f − c_f|², where c_f is the max curvature
  //! direction as a power vector and a_f ∈ [0,1] the face's normalized anisotropy. Both sums are
  //! per element (MIQ convention), so the field relaxes from curvature over about 1/sqrt(λ)
  //! faces. Default 0.1: follows features, averages scan noise over ~3 faces. Must be >= 0.
  double alignment_weight = 0.1;
  //! Faces whose cross is fixed exactly (Dirichlet). Each face at most once.
  std::vector<FieldConstraint> constraints;
  CurvatureOptions curvature;
};

//! Index of the cross field around an interior vertex, in quarter turns (+1 = index 1/4).
struct Singularity {
  int vertex = -1;
  int index_quarters = 0;
};

struct CrossField {
  std::vector<Vec3> directions;            //!< #F unit, in the face plane: one of the 4 arms
  std::vector<Singularity> singularities;  //!< as from cross_field_singularities
};

//! Minimizes the energy of CrossFieldOptions::alignment_weight as one real 2F×2F SPD solve
//! (CHOLMOD). Regions with neither anisotropy nor constraints get the smoothest field of their
//! connected component (smallest eigenvector as in Knöppel et al. 2013, by inverse power
//! iteration). Edges that are boundary, non-manifold or join inconsistently oriented faces do not
//! couple their faces. `topo` must be build_topology(mesh). Constrained faces return their
//! constraint direction exactly (projected and normalized). Throws InputError for a negative
//! alignment weight, a constraint face out of range or given twice, or a constraint direction that
//! is zero, not finite or normal to its face; and for non-finite vertex coordinates or negative
//! curvature.smoothing_passes.
CrossField compute_cross_field(const Mesh& mesh, const Topology& topo,
                               const CrossFieldOptions& options = {});
CrossField compute_cross_field(const Mesh& mesh, const CrossFieldOptions& options = {});

//! All vertices with a nonzero index of the cross field `directions` (#F, tangent, any of the
//! four arms per face). Only interior vertices whose faces form one consistently oriented closed
//! fan are considered. The index is Σ (period-jump-matched transported angle differences around
//! the one-ring) plus the angle defect, over 2π, so that on a closed manifold surface the indices
//! sum to the Euler characteristic exactly (discrete Gauss–Bonnet).
std::vector<Singularity> cross_field_singularities(const Mesh& mesh, const Topology& topo,
                                                   const std::vector<Vec3>& directions);

//! Writes a field: first line the face count, then "x y z" per face, full double precision.
//! Throws InputError if the file cannot be written.
void write_field(const std::string& path, const std::vector<Vec3>& directions);

//! Reads a field file of `expected_face_count` directions, each normalized. Throws
//! InputError("PATH: line N: what") for a missing file, a bad or mismatched face count, a line
//! that is not three numbers, NaN/inf, a zero vector, or content after the last direction.
std::vector<Vec3> read_field(const std::string& path, int expected_face_count);

//! As above with the mesh's face count; each direction is also projected onto its face plane
//! (face_plane_normals) before normalizing, and one normal to its face is an error.
std::vector<Vec3> read_field(const std::string& path, const Mesh& mesh);

}  // namespace fabkit
