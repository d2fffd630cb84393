// Printability checks of a periodic cell and its tilings (thesis §5.3 "Printability"): a closed,
// manifold surface, one connected solid in the infinite tiling, and no empty space enclosed by
// material (resin or powder could not leave it).
#pragma once

#include <string>
#include <vector>

#include "core/mesh.h"
#include "texture/cell_mesh.h"

namespace fabkit::texture {

//! Closedness of a triangle surface (each edge in exactly two faces, opposite directions) and
//! manifoldness at vertices (one fan per vertex).
struct SurfaceCheck {
  bool closed = false;
  bool manifold = false;
  int boundary_edges = 0;
  int non_manifold_edges = 0;
  int non_manifold_vertices = 0;
  double volume = 0.0;  //!< by the divergence theorem (meaningful when closed)
};
SurfaceCheck check_surface(const Mesh& surface);

//! Connectivity of the material of the infinite tiling. The cell's material is a set of pieces
//! on the torus (opposite-face nodes are one node); a piece connects to its own translates by
//! the period vectors met along its cycles. The tiling is one connected solid iff there is one
//! piece and its period vectors generate the whole lattice Z³ (rank 3, index 1): rank < 3 means
//! floating blobs, rods or layers that do not touch in some direction; index k > 1 means k
//! interpenetrating networks that never touch.
struct TilingConnectivity {
  int pieces = 0;  //!< pieces on the torus
  int rank = 0;    //!< rank of the period lattice of the first piece
  int index = 0;   //!< its index in Z³ when rank = 3 (1 = every translate is reached)
  bool connected() const { return pieces == 1 && rank == 3 && index == 1; }
  std::string describe() const;  //!< "", or what is wrong, for messages
};
TilingConnectivity material_connectivity(const CellMesh& cell);

//! Edges not shared by exactly one face in each direction, and vertices whose faces do not form a
//! single fan: fills `check` and/or appends the vertices of every defect to `bad` (either may be
//! null).
void surface_defects(const Mesh& surface, SurfaceCheck* check, std::vector<int>* bad);

//! Bounded connected pieces of {phi ≥ 0} on the periodic n³ corner grid (6-neighbours): voids
//! that do not percolate through the tiling. A piece whose largest phi (for a distance field,
//! the radius of the widest ball it holds, up to the grid spacing) is below `min_depth` is a
//! pocket, counted apart.
struct VoidCount {
  int voids = 0;
  int pockets = 0;
};
VoidCount count_enclosed_voids(const std::vector<double>& phi, int n, double min_depth = 0.0);

}  // namespace fabkit::texture
