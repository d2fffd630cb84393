// Tetrahedral meshes of a periodic cell: readers for meshes made by other tools (Gmsh .msh 2.2
// ascii/binary, Medit .mesh) and a structured conforming tet mesh of a voxel set.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/mesh.h"

namespace fabkit::texture {

struct TetMesh {
  std::vector<Vec3> nodes;                 //!< mm
  std::vector<std::array<int, 4>> tets;    //!< corner node ids; positive orientation not required
};

//! Reads linear tetrahedra from .msh (Gmsh 2.2, ascii or binary; element types 4 and 11, of which
//! only the 4 corners are kept) or .mesh (Medit ascii, "Tetrahedra" section). Other element types
//! are ignored. Throws InputError("PATH: line N: what" / "PATH: byte N: what").
TetMesh read_tet_mesh(const std::string& path);

//! Writes Gmsh 2.2 ascii (for tests and for users who want to look at a cell in Gmsh).
void write_msh(const TetMesh& mesh, const std::string& path);

enum class VoxelSplit {
  kSymmetric24,  //!< 24 tets per voxel around its centre and face centres: keeps the cube's symmetry
  kKuhn6,        //!< 6 tets around the 000-111 diagonal: fewer tets, but breaks reflections
};

//! Conforming tet mesh of the solid voxels of an nx×ny×nz grid filling [0, size]³. Neighbouring
//! voxels and opposite cell faces share identical triangulations. `solid` is indexed x fastest.
TetMesh voxel_tet_mesh(const std::vector<std::uint8_t>& solid, int nx, int ny, int nz, double size,
                       VoxelSplit split = VoxelSplit::kSymmetric24);

double tet_volume(const TetMesh& mesh, int t);  //!< signed

}  // namespace fabkit::texture
