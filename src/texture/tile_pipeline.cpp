#include "texture/tile_pipeline.h"

#include <cstdio>

#include "core/error.h"
#include "core/io/mesh_io.h"
#include "texture/tiling.h"

namespace fabkit::texture {

void TileOptions::validate() const {
  for (int n : cells)
    if (n < 1 || n > 50)
      throw InputError("--cells: expected whole numbers from 1 to 50, got " + std::to_string(cells[0]) + "x" +
                       std::to_string(cells[1]) + "x" + std::to_string(cells[2]));
  source.validate();
}

TileResult tile(const CellSource& source, const TileOptions& options, const ProgressCallback& progress) {
  options.validate();
  StageLog log(progress);
  TileResult result;
  result.cells = options.cells;
  result.cell = mesh_printable_cell(source, options.source, log).cell;
  const std::array<int, 3>& n = options.cells;
  {
    auto stage = log.stage("tile");
    result.block = tile_surface(result.cell, n[0], n[1], n[2]);
    result.check = check_surface(result.block);
  }
  const SurfaceCheck& check = result.check;
  if (!check.closed || !check.manifold)
    throw InternalError("tiled surface of " + source.path + " is not a closed manifold (" +
                        std::to_string(check.boundary_edges) + " boundary edges, " +
                        std::to_string(check.non_manifold_edges) + " non-manifold edges, " +
                        std::to_string(check.non_manifold_vertices) + " non-manifold vertices)");
  result.stages = log.times();
  return result;
}

Json TileResult::stats_json() const {
  const std::array<int, 3>& n = cells;
  const double s = cell.cell_size_mm;
  Json stats;
  stats["cells"] = n;
  stats["cell_size_mm"] = s;
  stats["block_size_mm"] = {n[0] * s, n[1] * s, n[2] * s};
  stats["resolution"] = cell.resolution;
  stats["cell"] = cell_json(cell);
  stats["surface"] = {{"vertices", block.num_vertices()},
                      {"faces", block.num_faces()},
                      {"closed", check.closed},
                      {"manifold", check.manifold},
                      {"volume_mm3", check.volume}};
  return stats;
}

std::string TileResult::summary() const {
  const std::array<int, 3>& n = cells;
  const double s = cell.cell_size_mm;
  char line[200];
  std::snprintf(line, sizeof line, "%dx%dx%d cells of %.4g mm (%.4g x %.4g x %.4g mm), volume fraction %.4f", n[0],
                n[1], n[2], s, n[0] * s, n[1] * s, n[2] * s, cell.volume_fraction);
  return std::string(line) + ", " + std::to_string(block.num_faces()) + " faces, closed manifold";
}

void write_tile_outputs(const TileResult& result, const OutputDir& dir, const ProgressCallback& progress) {
  StageLog log(progress);
  write_mesh(result.block, dir.file("tile.stl"));
  log.update(0.4);
  write_3mf(result.block, dir.file("tile.3mf"));
  log.update(0.7);
  GlbScene scene;
  scene.parts.push_back({result.block, {}, {}, {0.85f, 0.55f, 0.25f}, "tile"});
  write_glb(scene, dir.file("preview.glb"));
  log.update(0.8);
  write_msh(result.cell.tets, dir.file("cell.msh"));
}

}  // namespace fabkit::texture
