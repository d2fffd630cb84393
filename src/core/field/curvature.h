// Principal curvatures and directions of a triangle mesh from the normal-cycle shape tensor
// (Cohen-Steiner & Morvan, "Restricted Delaunay triangulations and normal cycle", SoCG 2003).
// Built from dihedral angles only, so it needs no vertex normals and no fitting, which keeps it
// stable on scanned and CAD meshes with sharp edges and uneven sampling.
#pragma once

#include <vector>

#include "core/mesh.h"

namespace fabkit {

struct CurvatureOptions {
  //! Extra one-ring averaging passes of the per-vertex tensors before they are evaluated.
  //! 0 uses each vertex's incident edges only; every pass widens the neighbourhood by one ring,
  //! trading resolution for robustness to scan noise. Default 1 (per face: about a 2-ring).
  int smoothing_passes = 1;
};

//! Principal curvatures of one element per entry. Signs follow the outward orientation
//! (faces counter-clockwise seen from outside): convex regions have positive curvature.
struct PrincipalCurvatures {
  std::vector<Vec3> max_direction;  //!< unit, tangent; direction of kappa_max
  std::vector<Vec3> min_direction;  //!< unit, tangent; normal × max_direction
  std::vector<double> kappa_max;    //!< 1/length unit of the mesh; kappa_max >= kappa_min
  std::vector<double> kappa_min;    //!< 1/length unit of the mesh
};

//! Unit normal of the plane each face's tangent directions live in (#F): the face normal, or for
//! a (near-)degenerate face the normalized sum of its neighbours' normals (any unit vector
//! orthogonal to its longest edge if that fails too). `topo` must be build_topology(mesh).
std::vector<Vec3> face_plane_normals(const Mesh& mesh, const Topology& topo);

//! Per face (#F entries): the shape tensor of the face's three vertex neighbourhoods, projected
//! onto the face plane. Boundary and non-manifold edges contribute no bending. `topo` must be
//! build_topology(mesh). Throws InputError for non-finite vertex coordinates or negative
//! smoothing_passes.
PrincipalCurvatures face_principal_curvatures(const Mesh& mesh, const Topology& topo,
                                              const CurvatureOptions& options = {});

//! Per vertex (#V entries), in the tangent plane of the area-weighted vertex normal. Vertices in
//! no face get zero curvature and zero directions. Same preconditions as the face version.
PrincipalCurvatures vertex_principal_curvatures(const Mesh& mesh, const Topology& topo,
                                                const CurvatureOptions& options = {});

}  // namespace fabkit
