// Laser-cut output of the mesh-joinery pipeline (thesis chapter 3, issue 4): flat parts with holes
// and slits are kerf-compensated, labelled with single-stroke text (joinery/stroke_font.h), packed
// onto as few rectangular sheets as possible and written as one SVG and one DXF per sheet.
//
// Frames: a part lives in its own frame (mm, y up, polygon2 conventions: outer rings CCW, holes
// CW). A sheet is [0, width_mm] × [0, height_mm] with y up; a placement maps a part point p to
// R(angle_rad)·p + offset on its sheet. The writers flip y for SVG (whose y runs down) so that the
// drawing is never mirrored: what the laser cuts is what the part frame shows from above.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/polygon2.h"
#include "joinery/stroke_font.h"

namespace fabkit::joinery {

//! One flat part to cut.
struct Part {
  int id = 0;                      //!< caller's id (kept, not interpreted)
  std::string name;                //!< used in error messages
  Polygons2 cut;                   //!< closed outlines (mm): outer rings CCW, holes and slits CW
  std::vector<Polyline2> engrave;  //!< open polylines (mm) engraved, expected inside the material
};

//! Kerf compensation: grows the material of `cut` by kerf_mm/2 on every side (outer rings move
//! out, holes and slits shrink), so that after the beam has burnt away kerf_mm of width centred on
//! the path, the part has its nominal size. Joins are mitred (squared off beyond 2·kerf/2), so a
//! rectangle stays a rectangle: at a convex corner the beam's round end leaves the nominal sharp
//! corner anyway, and inside corners (of slits) become sharp on the path and are rounded by the
//! beam to radius kerf/2, which no path can avoid. A hole or slit narrower than kerf_mm vanishes
//! (the beam alone already cuts it wider than nominal). kerf_mm = 0 returns the outlines cleaned.
//! Throws InputError for a negative or non-finite kerf_mm and for the polygon2 range errors.
Polygons2 kerf_compensate(const Polygons2& cut, double kerf_mm);

//! Label placement for add_label (mm).
struct LabelOptions {
  double height_mm = 5;      //!< preferred cap height
  double min_height_mm = 2;  //!< smallest cap height tried (heights go down by 0.8× per step)
  double clearance_mm = 1;   //!< least distance from the text box to any cut outline
};

//! Engraves `text` (stroke_font.h characters) on `part`: appends its strokes to part.engrave at the
//! largest cap height in [min_height_mm, height_mm] whose text box, grown by clearance_mm, lies in
//! the material (not in a hole or slit), running along the part's minimum-area-rectangle long
//! side, else across it, else along x; at the candidate nearest the material's centroid (candidates
//! every half height). Returns false and leaves the part unchanged if no height fits. Call it on
//! the nominal outline, before kerf_compensate. Throws InputError for bad text or options.
bool add_label(Part& part, std::string_view text, const LabelOptions& options = {});

//! Sheet size and packing rules (mm).
struct SheetOptions {
  double width_mm = 600;   //!< sheet size along x
  double height_mm = 400;  //!< sheet size along y
  double spacing_mm = 3;   //!< least distance between the cut outlines of two parts (≥ 0)
  double margin_mm = 5;    //!< least distance from any cut outline to the sheet edge (≥ 0)
  bool rotate = true;      //!< try rotations (0°, 90°, 180°, 270° and the same from the minimum-area
                           //!< rectangle angle); false keeps every part at angle 0
  //! Packing raster cell (mm); 0 = automatic, max(width, height)/1500 (0.4 mm on 600 × 400). Gaps
  //! between parts exceed spacing_mm by up to about two cells; a finer raster packs tighter but
  //! costs time and memory (≈ 9 bytes per cell per sheet).
  double grid_mm = 0;
  //! SVG only: draw the sheet outline in <g id="sheet"> (grey #808080, 0.1 mm), for viewing. Laser
  //! software must ignore that colour/layer (or set this false) so that it is not cut.
  bool sheet_border = true;
};

//! Where one part goes: sheet point = R(angle_rad)·p + offset for a part point p.
struct Placement {
  int part = 0;   //!< index into the parts vector given to pack_parts (not Part::id)
  int sheet = 0;  //!< 0-based sheet index
  double angle_rad = 0;
  Vec2 offset = Vec2::Zero();
};

struct Packing {
  int sheets = 0;                     //!< number of sheets used
  std::vector<Placement> placements;  //!< one per part, placements[k].part == k
  double usage = 0;                   //!< total part area (holes subtracted) / (sheets × sheet area)
};

//! Packs every part onto as few sheets as possible: parts go largest first (convex-hull area),
//! each onto the first sheet where it fits, at the orientation and raster position that keeps its
//! top edge lowest (then leftmost). Overlap is tested on a conservative raster of the real outlines
//! grown by spacing/2, so parts may interlock and small parts may sit inside holes of larger ones
//! (the writers order cuts inside-out); the result always keeps spacing_mm between outlines and
//! margin_mm from the edges. Throws InputError for bad options, a part without a positive-area
//! outline, and a part that fits no sheet at any tried orientation:
//! "part NAME (W x H mm) does not fit the W x H mm sheet (...)".
Packing pack_parts(const std::vector<Part>& parts, const SheetOptions& options);

//! The point p of a part, placed on its sheet.
Vec2 to_sheet(const Placement& placement, const Vec2& p);
//! The part's cut outlines placed on its sheet (orientation kept: rotations preserve it).
Polygons2 placed_cut(const Part& part, const Placement& placement);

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
