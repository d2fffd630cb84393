// The geometry sweeps of thesis §5.3 "Searching the space of topologies", steps 1 and 4: a
// topology's variants on a grid of node offsets (every free barycentric coordinate from a list;
// the implied one must stay inside the offset bounds) and thicknesses (every node orbit's from a
// list), the admissible ones (texture/admissible.h), each meshed and homogenized (§5.4).
//
// The full grid has up to 5^9 · 2^5 points per topology (the thesis ran it as cluster jobs), so a
// sweep visits it in a fixed pseudo-random order (an affine permutation of the mixed-radix index)
// and keeps the first `variants` admissible points: a deterministic, evenly spread sample, the
// whole grid when it is small.
#pragma once

#include <vector>

#include "core/report.h"
#include "texture/elasticity.h"
#include "texture/enumerate.h"
#include "texture/pattern.h"

namespace fabkit::texture {

struct SweepGrid {
  std::vector<double> offsets;         //!< values of every free barycentric coordinate
  std::vector<double> thicknesses_mm;  //!< values of every node orbit's thickness (at cell_size_mm)
  int variants = 6;                    //!< admissible points kept per topology, ≥ 1
  int attempts = 400;                  //!< grid points tried per kept point at most
  int resolution = 16;                 //!< mesher resolution (even, ≥ 8)
  Json to_json() const;
};

struct SweepMaterial {
  double youngs_modulus_mpa = 200;
  double poisson_ratio = 0.35;
  double cell_size_mm = 5;
  double d_min_mm = 0.3;
  Json to_json() const;
};

//! One homogenized variant.
struct SweepPoint {
  int topology = 0;
  std::vector<double> parameters;  //!< Pattern::parameters() of the variant (cell_size_mm units)
  double E = 0, nu = 0, G = 0, anisotropy = 0;  //!< axis means (describe_compliance)
  double volume_fraction = 0;
  Json to_json() const;
  static SweepPoint from_json(const Json& j);
};

struct TopologySweep {
  int topology = 0;
  double grid_points = 0;  //!< size of the full grid
  int tried = 0;           //!< grid points visited
  int inadmissible = 0;    //!< rejected before meshing
  int failed = 0;          //!< rejected after meshing (disconnected, enclosed voids)
  std::vector<SweepPoint> points;
  double seconds = 0;
  Json to_json() const;
  static TopologySweep from_json(const Json& j);
};

//! The pattern of a topology at the sweep's cell size (default offsets and thickness).
Pattern topology_pattern(const EnumeratedTopology& topology, const SweepMaterial& material);

//! The admissible variants of `base` on the grid, in visiting order (at most grid.variants).
std::vector<Pattern> sweep_variants(const Pattern& base, const SweepGrid& grid, const SweepMaterial& material,
                                    TopologySweep* counts = nullptr);

//! Sweeps one topology: its variants, meshed at grid.resolution and homogenized.
TopologySweep sweep_topology(const EnumeratedTopology& topology, const SweepGrid& grid,
                             const SweepMaterial& material);

//! `grid` with every node orbit's thickness drawn from `thicknesses_mm` instead, and `variants`
//! points kept.
SweepGrid with_thicknesses(const SweepGrid& grid, std::vector<double> thicknesses_mm, int variants);

//! Sweeps one topology on each grid in turn: the points in grid order, counts and seconds summed.
TopologySweep sweep_topology(const EnumeratedTopology& topology, const std::vector<SweepGrid>& grids,
                             const SweepMaterial& material);

}  // namespace fabkit::texture
