// The cuts of a FlexMold as solids (thesis §4.3, "cuts are modeled as solid V-shaped prisms"):
// each cut polyline becomes convex pieces, the hulls of consecutive cross-sections, which
// mold_booleans.h subtracts from the shell.
//
// Cross-section at a polyline point p with frame (T along the
// polyline, N the surface normal made orthogonal to T, B = T × N): a trapezoid symmetric about N,
// whose sides pass through p ± gap/2·B and open by the V's half-angle β outwards, from depth
// −cut_depth (inside the cavity) to a height h beyond the outer surface:
//   corners p + s·N ± (gap/2 + s·tan β)·B  for s ∈ {−depth, h}.
// One convex piece per polyline segment: the hull of its two end sections. Consecutive pieces
// share their section exactly, so their union needs no new intersection points.
#pragma once

#include <vector>

#include "core/mesh.h"
#include "flexmold/object_field.h"

namespace fabkit::flexmold {

//! The prisms' dimensions (mm; tan_half is the tangent of the V's half-angle).
struct CutGeometry {
  double gap, tan_half, depth, thickness, margin;
};

//! The convex pieces (each the point set whose hull is the piece) of the V-shaped prisms of
//! `cuts` (polylines on the object; closed when the last point repeats the first). Cuts meeting
//! nearly in line at a junction are joined first; each cut is refined onto the surface;
//! sections stop short (blind) where the shell is pinched against another part and narrow to a
//! gap-wide slab where the V would nick the cavity wall (counted in blind_sections and
//! slab_sections). `followed` receives each cut as the prisms follow it (refined onto the
//! surface; a closed cut ends with its first point again). Throws InputError for a point that is
//! not finite.
std::vector<std::vector<Vec3>> cut_pieces(const std::vector<std::vector<Vec3>>& cuts, const ObjectField& field,
                                          const CutGeometry& g, int& blind_sections, int& slab_sections,
                                          std::vector<std::vector<Vec3>>& followed);

}  // namespace fabkit::flexmold
