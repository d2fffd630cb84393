// Inflation of a wire network into the solid of one period cell and its periodic tetrahedral
// mesh (thesis §5.4 "FEM implementation").
//
// Geometry. Every bar is the convex hull of the two spheres at its ends (a "round cone"), with
// radius thickness/2 at each end; nodes are the union of the bars meeting there. This is the
// solid STRUT (§5.4, [Har08]) builds from polygons, with round instead of polygonal sections and
// sphere unions instead of the per-node convex hulls: closed, and its boundary is defined for
// any overlapping arrangement without boolean operations, which is why it is used here.
//
// Mesh. The material is meshed only in the base tetrahedron T = {1 ≥ x ≥ y ≥ z ≥ 0} (the
// fundamental domain of O_h, symmetry.h) and the result is mirrored by the 48 elements of O_h:
// - background: the 24-tet split of a cubic grid (resolution intervals across the cell), which
//   is O_h-invariant and contains T as a union of its tets;
// - surface: isosurface stuffing of the signed distance to the bars (vertices closer than
//   `snap_fraction` of an edge to the surface are moved onto it, the remaining crossing tets
//   are cut, prisms and pyramids split by the smallest-vertex-id rule); vertices on a mirror
//   plane of T only move within it;
// - the 48 mirror images are exact (signed coordinate permutations), and a mirror fixes its
//   plane pointwise, so the images conform, the mesh is exactly O_h-symmetric, and opposite cell
//   faces carry identical triangulations (x = −1 is the mirror image of x = 1).
// Requires an O_h-symmetric network (every pattern of pattern.h is one).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "texture/pattern.h"
#include "texture/strut_field.h"
#include "texture/tet_mesh.h"

namespace fabkit::texture {
struct CellMeshOptions {
  //! Grid intervals across the cell (even; the cell is 2 cell units wide). 0 = automatic: the
  //! smallest even number with spacing ≤ (thinnest radius) / cells_per_radius, at least 8.
  int resolution = 0;
  double cells_per_radius = 2.0;
  //! Isosurface stuffing: a vertex within this fraction of an edge's length from the surface
  //! snaps onto it (Labelle & Shewchuk 2007 use 0.2–0.4 for their lattice).
  double snap_fraction = 0.3;
  //! A snap is refused if it would leave an incident tet with less than this fraction of its
  //! background volume (keeps the quality bound; the crossing tets are then cut instead).
  double min_volume_ratio = 0.1;
  //! Offset the surface so that the mesh's volume equals the Richardson estimate of the curved
  //! solid's (from this grid and one twice as fine): removes the O(h²) volume deficit of the
  //! inscribed surface, the leading discretization error of C^H for bar lattices.
  bool volume_correction = true;
  //! Cell size of the output in mm; 0 = the network's cell_size_mm. Geometry (thicknesses
  //! included) scales with it.
  double cell_size_mm = 0.0;
  //! Enclosed empty pieces narrower than this (the widest ball they hold, in mm across) are
  //! pockets, not voids: where several bars meet at a node or pass close by, their round cones can
  //! leave a gap of a few µm between them, far below what a printer resolves or resin could fill
  //! (and below the mesh spacing, which closes it). 0.1 mm is a third of the thesis's d_min.
  double min_void_mm = 0.1;
  std::function<void(double)> progress;  //!< fraction done, optional
};

struct CellMesh {
  TetMesh tets;  //!< mm, cell [0, s]³, positively oriented, exactly O_h-symmetric about the centre
  Mesh surface;  //!< mm: the boundary of `tets` (material surface plus its cuts by the cell faces)
  double cell_size_mm = 0.0;
  int resolution = 0;
  double volume_mm3 = 0.0;
  double volume_fraction = 0.0;
  //! Richardson estimate of the curved solid's volume fraction (volume_correction; else 0).
  double volume_estimate_fraction = 0.0;
  double offset_mm = 0.0;         //!< outward offset of the surface applied by volume_correction
  double min_dihedral_deg = 0.0;  //!< over all tets
  double max_dihedral_deg = 0.0;
  int snapped_vertices = 0;  //!< in the base tetrahedron
  int background_tets = 0;   //!< of the grid inside the base tetrahedron
  int dropped_tets = 0;      //!< cut pieces of zero volume left out (0 in practice)
  //! Snaps undone because the surface pinched there (non-manifold edge or vertex after the cut).
  int unsnapped_vertices = 0;
  //! Bounded pieces of the tiling's empty space at least CellMeshOptions::min_void_mm across
  //! (they do not percolate, so powder or resin could not leave them; §5.3 printability criterion
  //! 1), found on a grid of the bars' distance at most min_void_mm / 2 and half the mesh spacing
  //! fine; voids thinner than a grid spacing are not seen.
  int enclosed_voids = 0;
  //! Enclosed pieces narrower than CellMeshOptions::min_void_mm (not counted in enclosed_voids).
  int enclosed_pockets = 0;
};

//! The resolution mesh_cell picks when options.resolution is 0 (see CellMeshOptions).
int automatic_resolution(const WireNetwork& wire, const CellMeshOptions& options = {});

//! Inflates and meshes a wire network. Throws InputError if the network is not O_h-symmetric,
//! lacks thicknesses, or yields no material.
CellMesh mesh_cell(const WireNetwork& wire, const CellMeshOptions& options = {});

}  // namespace fabkit::texture
