// Mesh diagnostics for `fabkit info` and for the checks every pipeline runs before it starts.
#pragma once

#include <optional>

#include "core/mesh.h"
#include "core/report.h"

namespace fabkit {

struct MeshInfo {
  int vertices = 0;
  int faces = 0;
  int edges = 0;
  int components = 0;               //!< edge-connected face components
  int boundary_loops = 0;
  int boundary_edges = 0;
  int non_manifold_edges = 0;       //!< edges with more than two faces
  int non_manifold_vertices = 0;    //!< vertices whose faces form more than one fan
  int degenerate_faces = 0;         //!< repeated vertex index or (exactly) collinear corners
  int inconsistent_edges = 0;       //!< two faces traverse the edge in the same direction
  int isolated_vertices = 0;        //!< referenced by no face
  int self_intersections = 0;       //!< pairs of faces that intersect (CGAL, exact predicates)
  std::optional<int> genus;         //!< Σ over components of (2 − χ − b)/2; empty if non-manifold
  int euler_characteristic = 0;     //!< V − E + F over referenced vertices
  bool watertight = false;          //!< closed, manifold, consistently oriented
  std::optional<double> volume;     //!< signed volume when watertight (negative: inside out)
  double area = 0.0;
  BBox bbox;

  //! True if the mesh is closed, manifold, non-degenerate and free of self-intersections.
  bool clean() const {
    return watertight && degenerate_faces == 0 && self_intersections == 0;
  }
};

struct InfoOptions {
  bool self_intersections = true;  //!< the most expensive check (AABB box intersection)
};

MeshInfo mesh_info(const Mesh& mesh, const InfoOptions& options = {});

//! For algorithms that need a solid: throws InputError "WHAT: not a closed, manifold, consistently
//! oriented surface (N boundary edges, ...); repair it first" unless the mesh is closed, manifold and consistently oriented
//! (MeshInfo::watertight) and, with `self_intersections`, free of self-intersections.
void require_watertight(const Mesh& mesh, const std::string& what, bool self_intersections = false);

//! The JSON object of `fabkit info --json` (keys listed in README).
Json to_json(const MeshInfo& info);

//! Pairs of faces (f < g) whose triangles intersect, ignoring the shared vertex/edge of adjacent
//! faces; exact predicates (CGAL Epick). Degenerate faces are skipped.
std::vector<std::pair<int, int>> self_intersecting_pairs(const Mesh& mesh);

}  // namespace fabkit
