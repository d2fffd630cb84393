// The mate numbers engraved beside the slits of a part (beyond the thesis, whose pieces carry
// only their own label): each slit is labelled with the step number of the piece that slides
// into it, so the maker can find which slit takes which piece.
#pragma once

#include <vector>

#include "joinery/sheets.h"
#include "joinery/slices.h"

namespace fabkit::joinery {

//! Engraves on `part` (piece `piece` of `structure`, nominal outline in part.cut) the step number
//! step_of[mate] beside the closed end of each of its slits: along the slit (text up = away from
//! it) on either side of its closed end, or on its axis behind it, at a cap height of
//! 0.3 × the joint's length clamped to [2, 4] mm, going down by 0.75× to 1.5 mm until the text
//! box lies in the material. Returns the number of slits labelled; `has_joint` tells whether the
//! piece has any joint at all.
int add_mate_labels(Part& part, const Structure& structure, int piece, const std::vector<int>& step_of,
                    double thickness_mm, bool* has_joint = nullptr);

}  // namespace fabkit::joinery
