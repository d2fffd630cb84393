// The laser cutter's files of the mesh-joinery pipeline: one SVG and one DXF per packed sheet,
// in real millimetres, cuts and engravings on their own layers (see joinery/sheets.h for frames).
#pragma once

#include <string>
#include <vector>

#include "joinery/sheets.h"

namespace fabkit::joinery {

//! Writes sheet `sheet` (0-based) as SVG in real millimetres (width="600mm" height="400mm"
//! viewBox="0 0 600 400"), y flipped so the drawing is not mirrored, no fills, hairline strokes of
//! 0.1 mm: <g id="engrave"> blue #0000ff first, then <g id="cut"> red #ff0000 with each closed
//! ring as a path, smallest ring first (holes and nested parts are cut before what contains them,
//! so nothing moves before it is cut); then the optional <g id="sheet"> border (see SheetOptions).
//! Written to a temporary file beside `path` and renamed into place. Throws InputError
//! ("PATH: cannot write ...") if it cannot be written, and for a sheet or placement out of range.
void write_sheet_svg(const std::string& path, const std::vector<Part>& parts, const Packing& packing,
                     int sheet, const SheetOptions& options);

//! The same sheet as ASCII DXF R12 in mm ($INSUNITS = 4): layer CUT (colour 1, red) with one
//! closed POLYLINE per ring (same order as the SVG), layer ENGRAVE (colour 5, blue) with one open
//! POLYLINE per engraved polyline. No sheet border. Same errors as write_sheet_svg.
void write_sheet_dxf(const std::string& path, const std::vector<Part>& parts, const Packing& packing,
                     int sheet, const SheetOptions& options);

}  // namespace fabkit::joinery
