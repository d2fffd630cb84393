// The booleans of a FlexMold (thesis §4.3, cuts "subtracted from the volume by performing boolean
// operations"): the shell minus the cut pieces and vent channels, by exact corefinement (CGAL,
// mold_booleans_cgal.cpp), rounded once, welded and checked.
#pragma once

#include <optional>
#include <vector>

#include "core/mesh.h"

namespace fabkit::flexmold {

//! shell − ∪ (convex hulls of `pieces`, each translated by `shift`) − ∪ (`channels` translated by
//! `shift`), exact until the rounding to doubles; then vertices the boolean created closer than
//! weld_tolerance are welded, and closed components under 1e-4 of the volume dropped (counted in
//! `fragments`). Hulls that are flat (no volume: coplanar sections) cut nothing and are counted
//! in *flat_pieces when given. Returns nothing if the rounded solid is not clean (closed,
//! manifold, without degenerate faces or self-intersections), so the caller can retry in a more
//! general position (another shift). The output's order is canonical, so the same input gives
//! the same mesh.
std::optional<Mesh> subtract_cutters(const Mesh& shell, const std::vector<std::vector<Vec3>>& pieces,
                                     const std::vector<Mesh>& channels, const Vec3& shift, double weld_tolerance,
                                     int& fragments, int* flat_pieces);

}  // namespace fabkit::flexmold
