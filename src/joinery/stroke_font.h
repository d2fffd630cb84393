// Single-stroke vector font for laser-engraved part labels (thesis chapter 3): each
// character is a few open polylines that the beam follows once, so a label costs one pass instead
// of the outline-and-fill of an ordinary font. Glyphs are drawn on a 4 × 6 grid (cap height 6) by
// hand for this project; only the characters part labels need are included.
#pragma once

#include <string_view>
#include <vector>

#include "core/polygon2.h"

namespace fabkit::joinery {

//! An open polyline (mm); consecutive points are joined, the last is not joined to the first.
using Polyline2 = std::vector<Vec2>;

//! Glyph cell as multiples of the text height: every stroke of the k-th character lies in
//! [k·kStrokeGlyphAdvance, k·kStrokeGlyphAdvance + kStrokeGlyphWidth] × [0, 1] (before rotation).
inline constexpr double kStrokeGlyphWidth = 4.0 / 6.0;
inline constexpr double kStrokeGlyphAdvance = 1.0;  //!< width plus a gap of half the width
//! Every character stroke_text accepts (upper case only: labels are ids, and one case keeps the
//! glyph set small and unambiguous; '0' is slashed to tell it from 'O').
inline constexpr std::string_view kStrokeFontCharacters = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZ-#.:/ ";

//! Strokes of `text` with cap height height_mm (> 0), its baseline starting at `origin` and
//! running at angle_rad (counter-clockwise from +x) about `origin`. Spaces advance without strokes.
//! Throws InputError for a character outside kStrokeFontCharacters (named with its position) or a
//! non-finite or non-positive height.
std::vector<Polyline2> stroke_text(std::string_view text, double height_mm, Vec2 origin,
                                   double angle_rad = 0);

//! Size (mm) of the unrotated box [0, w] × [0, h] that holds stroke_text(text, height_mm, 0):
//! w = ((n − 1)·kStrokeGlyphAdvance + kStrokeGlyphWidth)·height_mm for n characters, h = height_mm;
//! (0, 0) for empty text. Same errors as stroke_text.
Vec2 text_extent(std::string_view text, double height_mm);

}  // namespace fabkit::joinery
