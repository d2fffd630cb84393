// A periodic cell to inflate and mesh, from a pattern file (.json, texture/pattern.h) or a wire
// network (.wire, texture/wire_io.h), and the printability checks every texture command makes on
// it: every bar at least d_min thick at the chosen cell size (before meshing), one connected
// solid in the tiling, and no empty space enclosed by material (resin or powder could not leave
// it; after meshing). Shared by `texture tile`, `texture homogenize` and the Python bindings.
#pragma once

#include <string>

#include "core/progress.h"
#include "core/report.h"
#include "texture/cell_checks.h"
#include "texture/cell_mesh.h"
#include "texture/pattern.h"

namespace fabkit::texture {

struct CellSourceOptions {
  double cell_size_mm = 0;  //!< > 0; 0: the pattern's cell_size_mm (5 mm for a .wire)
  double thickness_mm = 0;  //!< .wire only: every bar's thickness; 0: 0.5 mm
  double d_min_mm = 0.3;    //!< the thinnest printable bar
  int resolution = 0;       //!< mesher grid intervals across the cell: 0 (automatic) or even in [2, 400]
  //! Throws InputError (naming the CLI's option) for a value out of range.
  void validate() const;
};

//! Whether `path` names a pattern or wire file (by its extension, .json or .wire).
bool is_cell_source(const std::string& path);

struct CellSource {
  std::string path;
  bool wire_file = false;
  WireNetwork wire;          //!< the full-cell network, thicknesses set, cell_size_mm as chosen
  double cell_size_mm = 0;
  double thickness_mm = 0;   //!< .wire only: the thickness given to every bar
};

//! Reads a pattern or .wire and checks every thickness at the chosen cell size against d_min.
//! Throws InputError for an unreadable file or options out of range (--thickness on a pattern),
//! InfeasibleError "PATH: ORBIT: thickness T at the S cell (...) is below d_min D (--d-min)".
CellSource read_cell_source(const std::string& path, const CellSourceOptions& options);

struct MeshedCell {
  CellMesh cell;
  double seconds = 0;  //!< mesher wall time
};

//! Inflates and meshes the cell (stage "mesh" of `log`) and checks that its tiling is one
//! connected solid without enclosed voids; InfeasibleError "PATH: ..." otherwise.
MeshedCell mesh_printable_cell(const CellSource& source, const CellSourceOptions& options, StageLog& log);

//! A meshed cell in figures (report.json's "cell" object).
struct CellStats {
  int tets = 0;
  double volume_fraction = 0;
  double min_dihedral_deg = 0, max_dihedral_deg = 0;
  int snapped_vertices = 0, unsnapped_vertices = 0;
  int enclosed_pockets = 0;  //!< CellMesh::enclosed_pockets
  int resolution = 0;
  double volume_estimate_fraction = 0;
  double offset_mm = 0;
  int nodes = 0;
  static CellStats of(const CellMesh& cell);
  Json to_json() const;
};

}  // namespace fabkit::texture
