// Tiling a periodic cell into a printable block (thesis §5.4): the cells' surfaces side by side
// with the faces that neighbouring cells share removed.
#pragma once

#include "core/mesh.h"
#include "texture/cell_mesh.h"

namespace fabkit::texture {

//! The closed surface of an nx × ny × nz block of cells: the cells' surfaces side by side, with
//! the faces shared by neighbouring cells removed (possible because opposite faces of a cell have
//! identical triangulations). mm, block corner at the origin.
Mesh tile_surface(const CellMesh& cell, int nx, int ny, int nz);

}  // namespace fabkit::texture
