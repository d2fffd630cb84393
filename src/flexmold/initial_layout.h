// The initial patch layout of a FlexMold (thesis §4.2.1 "Initial Patch Decomposition", §4.4):
// one of the decompositions of flexmold/patches.h at a patch count set from the surface area,
// then neighbours with similar normals merged (π/16, §4.4).
#pragma once

#include <string>

#include "flexmold/patches.h"

namespace fabkit::flexmold {

enum class PatchMethod { kAuto, kVsa, kVoronoi, kField };
//! "auto" / "vsa" / "voronoi" / "field"; InputError otherwise.
PatchMethod parse_patch_method(const std::string& text);
const char* patch_method_name(PatchMethod method);

//! About one patch per disk of radius D/7 for VSA, D/8.5 for the Voronoi and field cells, in
//! [8, 200]: sphere 16 and 24, hand 16 and 24 patches. The thesis starts finer (Table 4.1: bunny
//! 138 patches); on hand, 65 Voronoi patches (D/14) took 108 s to end in 2 pieces, 24 patches
//! 91 s to end in one, 12 patches 33 s in 2; VSA with 16 ends in one in 60 s, Voronoi with 16 in
//! 2 (BENCHMARKS.md 2026-12-17 07:15). `area_mm2` is the surface's, `diagonal_mm` its bounding
//! box diagonal D.
int initial_patch_count(PatchMethod method, double area_mm2, double diagonal_mm);

struct InitialLayout {
  PatchLayout layout;     //!< after the merge
  int before_merge = 0;   //!< patches of the decomposition before the merge
};

//! The decomposition `method` (not kAuto) of `mesh` into `count` patches (VSA: CGAL's variational
//! shape approximation; Voronoi: geodesic Voronoi + Lloyd; field: the Voronoi cells under the L∞
//! metric of the surface's cross-field), merged by normals at kMergeAngleRad.
InitialLayout initial_layout(const Mesh& mesh, const Topology& topology, PatchMethod method, int count,
                             unsigned seed);

}  // namespace fabkit::flexmold
