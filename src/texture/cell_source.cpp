#include "texture/cell_source.h"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "core/io/mesh_io.h"
#include "texture/symmetry.h"
#include "texture/wire_io.h"

namespace fabkit::texture {

namespace {

std::string mm(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g mm", v);
  return text;
}

}  // namespace

void CellSourceOptions::validate() const {
  if (resolution < 0 || resolution % 2 != 0 || resolution > 400)
    throw InputError("--resolution: must be 0 (automatic) or an even number from 2 to 400, got " +
                     std::to_string(resolution));
  if (!(cell_size_mm >= 0) || !std::isfinite(cell_size_mm)) throw InputError("--cell-size: must be a positive length");
  if (!(thickness_mm >= 0) || !std::isfinite(thickness_mm)) throw InputError("--thickness: must be a positive length");
  if (!(d_min_mm > 0) || !std::isfinite(d_min_mm)) throw InputError("--d-min: must be a positive length");
}

bool is_cell_source(const std::string& path) {
  const std::string ext = file_extension(path);
  return ext == ".json" || ext == ".wire";
}

CellSource read_cell_source(const std::string& path, const CellSourceOptions& options) {
  options.validate();
  CellSource source;
  source.path = path;
  source.wire_file = file_extension(path) == ".wire";
  if (!source.wire_file && options.thickness_mm > 0)
    throw InputError("--thickness: only for .wire inputs (a pattern file has its own thicknesses)");
  const double d_min = options.d_min_mm;
  double cell_size = options.cell_size_mm;
  if (source.wire_file) {
    const double thickness = options.thickness_mm > 0 ? options.thickness_mm : 0.5;
    source.wire = read_wire(path);
    if (cell_size == 0.0) cell_size = 5.0;
    source.wire.cell_size_mm = cell_size;
    source.wire.thickness_on = ThicknessOn::kNodes;
    source.wire.thickness_mm.assign(source.wire.positions.size(), thickness);
    if (thickness < d_min)
      throw InfeasibleError(path + ": every node orbit: thickness " + mm(thickness) + " (--thickness) is below d_min " +
                            mm(d_min) + " (--d-min)");
    source.thickness_mm = thickness;
  } else {
    const Pattern pattern = read_pattern(path);
    if (cell_size == 0.0) cell_size = pattern.cell_size_mm;
    const double scale = cell_size / pattern.cell_size_mm;
    const std::vector<int> orbits = pattern.node_orbits();
    for (size_t k = 0; k < pattern.thickness_mm.size(); ++k) {
      const double t = pattern.thickness_mm[k] * scale;
      if (t < d_min * (1.0 - 1e-12)) {
        const std::string orbit = pattern.thickness_on == ThicknessOn::kNodes
                                      ? "node orbit " + base_nodes()[orbits[k]].name
                                      : "edge orbit " + base_edge_name(pattern.edges[k]);
        throw InfeasibleError(path + ": " + orbit + ": thickness " + mm(t) + " at the " + mm(cell_size) + " cell (" +
                              mm(pattern.thickness_mm[k]) + " at the pattern's " + mm(pattern.cell_size_mm) +
                              ") is below d_min " + mm(d_min) + " (--d-min)");
      }
    }
    source.wire = expand_pattern(pattern);
  }
  source.cell_size_mm = cell_size;
  return source;
}

MeshedCell mesh_printable_cell(const CellSource& source, const CellSourceOptions& options, StageLog& log) {
  CellMeshOptions mesh_options;
  mesh_options.resolution = options.resolution;
  mesh_options.cell_size_mm = source.cell_size_mm;
  MeshedCell out;
  TilingConnectivity connectivity;
  {
    auto stage = log.stage("mesh");
    mesh_options.progress = log.fraction_callback();
    const auto t0 = std::chrono::steady_clock::now();
    try {
      out.cell = mesh_cell(source.wire, mesh_options);
    } catch (const InputError& e) {
      throw InputError(source.path + ": " + e.what());
    }
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    connectivity = material_connectivity(out.cell);
  }
  if (!connectivity.connected())
    throw InfeasibleError(source.path + ": geometry is disconnected: " + connectivity.describe());
  if (out.cell.enclosed_voids > 0)
    throw InfeasibleError(source.path + ": encloses " + std::to_string(out.cell.enclosed_voids) +
                          " void(s) that resin/powder cannot leave (" +
                          mm(mesh_options.min_void_mm) + " across or wider)");
  return out;
}

CellStats CellStats::of(const CellMesh& cell) {
  CellStats s;
  s.tets = static_cast<int>(cell.tets.tets.size());
  s.volume_fraction = cell.volume_fraction;
  s.min_dihedral_deg = cell.min_dihedral_deg;
  s.max_dihedral_deg = cell.max_dihedral_deg;
  s.snapped_vertices = cell.snapped_vertices;
  s.unsnapped_vertices = cell.unsnapped_vertices;
  s.enclosed_pockets = cell.enclosed_pockets;
  s.resolution = cell.resolution;
  s.volume_estimate_fraction = cell.volume_estimate_fraction;
  s.offset_mm = cell.offset_mm;
  s.nodes = static_cast<int>(cell.tets.nodes.size());
  return s;
}

Json CellStats::to_json() const {
  return {{"tets", tets},
          {"volume_fraction", volume_fraction},
          {"min_dihedral_deg", min_dihedral_deg},
          {"max_dihedral_deg", max_dihedral_deg},
          {"snapped_vertices", snapped_vertices},
          {"unsnapped_vertices", unsnapped_vertices},
          {"enclosed_pockets", enclosed_pockets},
          {"resolution", resolution},
          {"volume_estimate_fraction", volume_estimate_fraction},
          {"offset_mm", offset_mm},
          {"nodes", nodes}};
}

}  // namespace fabkit::texture
