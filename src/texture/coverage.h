// The region of (log E, ν) space a set of nearly isotropic patterns covers (thesis §5.3 steps
// 3–4, Fig. 5.3): per topology the convex hull of its points ("a rough estimate of each
// topology's coverage by taking the convex hull associated with its nearly isotropic geometric
// configurations"), rasterized so that unions, areas and the greedy minimal covering set of
// step 4 are counts of grid cells.
#pragma once

#include <array>
#include <vector>

namespace fabkit::texture {

using EnuPoint = std::array<double, 2>;  //!< (log10 E/MPa, ν)

struct CoverageGrid {
  double log_e_min = -4, log_e_max = 3;  //!< E from 0.1 kPa to 1 GPa
  double nu_min = -1, nu_max = 0.5;
  int nx = 280, ny = 150;  //!< cells of 0.025 decades × 0.01
  int cells() const { return nx * ny; }
  double cell_area() const { return (log_e_max - log_e_min) / nx * (nu_max - nu_min) / ny; }
  EnuPoint center(int cell) const;
};

using CoverageMask = std::vector<char>;  //!< one flag per grid cell

//! Andrew's monotone chain, counter-clockwise, collinear points dropped (fewer than 3 points:
//! the distinct points).
std::vector<EnuPoint> convex_hull(std::vector<EnuPoint> points);

//! Cells whose centre lies in the convex hull of `points` or within `radius_cells` cells (per
//! axis, elliptic) of one of them (so that a topology with one or two points still covers a
//! little).
CoverageMask coverage_of(const std::vector<EnuPoint>& points, const CoverageGrid& grid, double radius_cells = 1.0);

int covered_cells(const CoverageMask& mask);
CoverageMask mask_union(const CoverageMask& a, const CoverageMask& b);

//! Greedy set cover (step 4): repeatedly the set adding the most uncovered cells of the union of
//! all sets, until `fraction` of that union is covered or `max_sets` are chosen. Returns the
//! chosen indices in the order picked; ties go to the lower index.
std::vector<int> greedy_cover(const std::vector<CoverageMask>& sets, double fraction, int max_sets);

}  // namespace fabkit::texture
