// Part labels of the mesh-joinery pipeline: the step number engraved on every part with
// single-stroke text (joinery/stroke_font.h), placed in the material, readable, and as large as fits.
#pragma once

#include <string_view>

#include "joinery/sheets.h"
#include "joinery/stroke_font.h"

namespace fabkit::joinery {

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

}  // namespace fabkit::joinery
