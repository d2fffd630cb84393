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
  result.cell = mesh_printable_cell(source, options.source, log).cell;
  const std::array<int, 3>& n = options.cells;
  SurfaceCheck check;
  {
    auto stage = log.stage("tile");
    result.block = tile_surface(result.cell, n[0], n[1], n[2]);
    check = check_surface(result.block);
  }
  if (!check.closed || !check.manifold)
    throw InternalError("tiled surface of " + source.path + " is not a closed manifold (" +
                        std::to_string(check.boundary_edges) + " boundary edges, " +
                        std::to_string(check.non_manifold_edges) + " non-manifold edges, " +
                        std::to_string(check.non_manifold_vertices) + " non-manifold vertices)");
  TileStats& st = result.stats;
  const double cs = result.cell.cell_size_mm;
  st.cells = n;
  st.cell_size_mm = cs;
  st.block_size_mm = {n[0] * cs, n[1] * cs, n[2] * cs};
  st.resolution = result.cell.resolution;
  st.cell = CellStats::of(result.cell);
  st.surface_vertices = result.block.num_vertices();
  st.surface_faces = result.block.num_faces();
  st.closed = check.closed;
  st.manifold = check.manifold;
  st.volume_mm3 = check.volume;
  result.stages = log.times();
  return result;
}

Json TileStats::to_json() const {
  Json stats;
  stats["cells"] = cells;
  stats["cell_size_mm"] = cell_size_mm;
  stats["block_size_mm"] = block_size_mm;
  stats["resolution"] = resolution;
  stats["cell"] = cell.to_json();
  stats["surface"] = {{"vertices", surface_vertices},
                      {"faces", surface_faces},
                      {"closed", closed},
                      {"manifold", manifold},
                      {"volume_mm3", volume_mm3}};
  return stats;
}

std::string TileResult::summary() const {
  const std::array<int, 3>& n = stats.cells;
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
