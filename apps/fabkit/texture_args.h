// Options the texture subcommands share: how a pattern or .wire cell is sized, thickened and
// meshed (texture/cell_source.h), as the CLI spells them.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "core/units.h"
#include "texture/cell_source.h"

namespace fabkit::cli {

struct CellSourceArgs {
  std::string cell_size;  // empty: the pattern's cell_size_mm (5 mm for a .wire)
  std::string thickness;  // .wire only; empty: 0.5 mm
  std::string d_min;      // empty: 0.3 mm
  int resolution = 0;     // 0: automatic
  bool any_given() const { return !cell_size.empty() || !thickness.empty() || !d_min.empty() || resolution != 0; }

  texture::CellSourceOptions options() const {
    texture::CellSourceOptions o;
    o.resolution = resolution;
    o.validate();  // the resolution first, as before any length
    o.d_min_mm = d_min.empty() ? 0.3 : parse_length_mm(d_min, "--d-min");
    o.cell_size_mm = cell_size.empty() ? 0.0 : parse_length_mm(cell_size, "--cell-size");
    o.thickness_mm = thickness.empty() ? 0.0 : parse_length_mm(thickness, "--thickness");
    return o;
  }
};

inline void add_cell_source_options(CLI::App& cmd, CellSourceArgs& args) {
  cmd.add_option("--cell-size", args.cell_size,
                 "Cell size (e.g. 5mm); geometry and thicknesses scale with it (default: the pattern's "
                 "cell_size_mm, 5mm for .wire)");
  cmd.add_option("--thickness", args.thickness, ".wire only: thickness of every bar (default 0.5mm)");
  cmd.add_option("--d-min", args.d_min, "Thinnest printable bar; thinner ones are rejected (default 0.3mm)");
  cmd.add_option("--resolution", args.resolution, "Mesher grid intervals across the cell (even; 0 = automatic)")
      ->capture_default_str();
}

//! report.json parameters of a cell source, as the texture commands record them.
inline void record_cell_source(Json& parameters, const texture::CellSource& source,
                               const texture::CellSourceOptions& o) {
  if (source.wire_file) parameters["thickness_mm"] = source.thickness_mm;
  parameters["cell_size_mm"] = source.cell_size_mm;
  parameters["d_min_mm"] = o.d_min_mm;
  parameters["resolution"] = o.resolution;
}

}  // namespace fabkit::cli
