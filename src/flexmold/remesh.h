// The simulation mesh of FlexMolds (thesis §4.2.1): a uniform remesh of the cast
// object's surface, so the extraction simulation sees near-equilateral triangles of one size
// whatever the input tessellation (the projective-dynamics stretch is per triangle; slivers and
// tiny faces make it noisy and slow). Patches are then laid out on this mesh, so their borders
// are edges of it by construction.
#pragma once

#include "core/mesh.h"

namespace fabkit::flexmold {

//! Isotropic remesh (CGAL Polygon_mesh_processing::isotropic_remeshing: split / collapse / flip /
//! tangential relaxation, vertices projected back onto the input) to edges of about
//! `target_edge_mm`, `iterations` rounds. Sharp edges (dihedral angle above `feature_angle_deg`)
//! are kept as constrained polylines, except polylines shorter than twice the target (noise at
//! this scale, which left slivers). The input must be closed and manifold; the result is too.
//! Throws InputError for a non-positive target or an empty mesh.
Mesh remesh_uniform(const Mesh& mesh, double target_edge_mm, int iterations = 3, double feature_angle_deg = 60.0);

}  // namespace fabkit::flexmold
