// Laser-cut output of the mesh-joinery pipeline (thesis chapter 3): flat parts with holes and
// slits are kerf-compensated and packed onto as few rectangular sheets as possible; their labels
// are in joinery/sheet_labels.h, the SVG and DXF files in joinery/sheet_files.h.
//
// Frames: a part lives in its own frame (mm, y up, polygon2 conventions: outer rings CCW, holes
// CW). A sheet is [0, width_mm] × [0, height_mm] with y up; a placement maps a part point p to
// R(angle_rad)·p + offset on its sheet. The writers flip y for SVG (whose y runs down) so that the
// drawing is never mirrored: what the laser cuts is what the part frame shows from above.
#pragma once

#include <string>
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

//! Throws InputError for a sheet size or spacing that is not positive, a negative margin, or a
//! sheet with no room inside its margin.
void check_sheet_options(const SheetOptions& options);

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

}  // namespace fabkit::joinery
