// Insertion planning for an assembly order (thesis §3.3.2, §3.6, and the sweep check beyond the
// thesis): each piece's insertion direction, the orientation of its slits, a sweep of every
// insertion into the partly built structure, and a measurement of the slits as cut.
#pragma once

#include <vector>

#include "joinery/insertion.h"
#include "joinery/slices.h"

namespace fabkit::joinery {

struct InsertionPlan {
  //! Pieces whose insertion collides with the standing pieces in every direction tried.
  int blocked = 0;
  //! Pieces that slide along another direction than their least divergent one (eq. 3.2) or the
  //! opposite sense, because that one collided.
  int reoriented = 0;
  std::vector<Collision> collisions;  //!< of the chosen insertions (step = index in order)
  struct Blocked {
    int step = 0, piece = 0;
    //! True if, along every direction tried, its slits cut it, or a piece it plugs onto, into
    //! several parts (it may then have no collision listed); false if every direction that leaves
    //! them whole collides.
    bool cut_apart = false;
  };
  std::vector<Blocked> blocked_pieces;
  //! For each blocked piece, one entry per direction tried whose sweep leaves the piece whole and
  //! hits only standing pieces it is not joined to: those hits. Placing the piece before them
  //! (or them after it) frees that direction; plan_insertions_reordering tries it.
  std::vector<std::vector<Collision>> escapes;
  int reordered = 0;                  //!< pieces moved earlier in the order to avoid a collision
  int clearance_cuts = 0;             //!< pieces trimmed where a standing plate sweeps through them
};

//! Walks the order. For a piece that plugs onto earlier ones (joints with a == piece), when
//! `choose` is set, tries as insertion direction each of its joint directions, in both senses,
//! the least divergent first (eq. 3.2: the direction whose largest angle to the others is
//! smallest), orients its joints so that their direction has a positive component along it (the
//! open ends of its slits lead as it slides onto the heads), widens its slits
//! (Fig. 3.6, see slit_rectangle) and sweeps it into the standing pieces (insertion_collisions);
//! keeps the first that does not collide and cuts neither the piece nor those it plugs onto apart.
//! If none is free, along each direction that collided (least divergent first) cuts out of the
//! piece the region the standing plates it hits sweep through, and keeps the first cut that
//! leaves it one part with all its joints and slides free. Without `choose` the given insertions
//! are only checked.
//! Pieces that plug onto nothing are placed (insertion zero) and checked where they stand.
//! The checks use the standing pieces' slits known at that step; later slits only remove
//! material, so a verdict of no collision stays true for the parts as cut.
InsertionPlan plan_insertions(Structure& structure, const std::vector<int>& order, double thickness_mm, bool choose);

//! plan_insertions with `choose`, then repairs by reordering (at most `max_trials` re-plans): for a
//! blocked piece whose sweep along some direction (its chosen one or another it tried, see
//! InsertionPlan::escapes) passes only through standing pieces it is not joined to, either the
//! blocked piece moves to just before the earliest of them (when everything it plugs onto is
//! still earlier) or they move, in their order, to just after it (when nothing plugging onto them
//! comes earlier); a move is kept if fewer insertions are blocked. `order` is updated.
InsertionPlan plan_insertions_reordering(Structure& structure, std::vector<int>& order, double thickness_mm,
                                         int max_trials = 16);

struct CutApartSplit {
  int split = 0;    //!< pieces that their slits cut into several parts, now one piece per part
  int dropped = 0;  //!< parts left without a joint (or under the minimum area), dropped
};

//! Beyond the thesis (its splits, §3.5.3–3.5.6, act before the slits exist): a piece whose slits,
//! as planned, cut it into several parts would fall apart on the laser cutter. Each such piece
//! becomes one piece per part (the part with its slits cut, same plane and source); each of its
//! joints goes to the part holding the joint line just beside the slit's closed end, on the side
//! where that piece keeps its material; parts holding no joint, or smaller than `min_area_mm2`,
//! are dropped. A piece is left as it is if splitting it would cut the structure into more groups
//! of joined pieces (its parts bridge them). In `order` the parts take the piece's place, so every
//! piece still comes after the pieces it plugs onto. Insertions must be planned again afterwards.
CutApartSplit split_cut_apart_pieces(Structure& structure, std::vector<int>& order, double thickness_mm,
                                     double min_area_mm2 = 1.0);

struct SlitMargin {
  double min_margin_mm = 0.0;  //!< least (gap across the slit − λ of eq. 3.1) over all slits
  int slits = 0;               //!< slits measured (two per joint)
  int widened = 0;             //!< slits wider than λ somewhere along them (trapezoidal)
};

//! Measures every slit in the cut outlines `regions` (slit_regions): across the slit at a quarter,
//! half and three quarters of the way from the joint's middle to its open end, the width of the
//! gap in the material around the joint line, minus the λ the plates need (eq. 3.1).
SlitMargin slit_margin(const Structure& structure, const std::vector<Polygons2>& regions, double thickness_mm);

}  // namespace fabkit::joinery
