// `texture tile` as one library call: a pattern or wire cell (texture/cell_source.h) inflated,
// meshed, checked for printability and tiled into a printable block of nx × ny × nz cells
// (thesis §5.4), with its files: tile.stl, tile.3mf, preview.glb and cell.msh (the periodic
// cell's tets, Gmsh 2.2, for `texture homogenize` or other tools).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/output.h"
#include "core/progress.h"
#include "texture/cell_source.h"

namespace fabkit::texture {

struct TileOptions {
  std::array<int, 3> cells = {3, 3, 1};  //!< block size in cells, each in [1, 50]
  CellSourceOptions source;
  void validate() const;  //!< InputError naming the CLI's option
};

struct TileStats {
  std::array<int, 3> cells = {3, 3, 1};
  double cell_size_mm = 0;
  std::array<double, 3> block_size_mm = {0, 0, 0};
  int resolution = 0;
  CellStats cell;
  int surface_vertices = 0, surface_faces = 0;
  bool closed = false, manifold = false;
  double volume_mm3 = 0;
  //! report.json stats: cells, cell_size_mm, block_size_mm, resolution, cell {...},
  //! surface {vertices, faces, closed, manifold, volume_mm3}.
  Json to_json() const;
};

struct TileResult {
  CellMesh cell;      //!< the periodic cell (mm)
  Mesh block;         //!< the tiled surface (mm), closed and manifold
  TileStats stats;
  std::vector<StageTime> stages;  //!< mesh, tile

  std::string summary() const;
};

//! Meshes `source` (stage "mesh", printability checks of mesh_printable_cell) and tiles it
//! (stage "tile"). Throws InputError for bad options, InfeasibleError for an unprintable cell,
//! InternalError if the tiled surface is not a closed manifold.
TileResult tile(const CellSource& source, const TileOptions& options, const ProgressCallback& progress = {});

//! tile.stl (binary), tile.3mf, preview.glb, cell.msh into `dir` (progress as fractions of the
//! caller's current stage).
void write_tile_outputs(const TileResult& result, const OutputDir& dir, const ProgressCallback& progress = {});

inline constexpr const char* kTileOutputs = "tile.stl, tile.3mf, preview.glb, cell.msh";

}  // namespace fabkit::texture
