#include "texture/coverage.h"

#include <algorithm>
#include <cmath>

namespace fabkit::texture {

EnuPoint CoverageGrid::center(int cell) const {
  const int i = cell % nx, j = cell / nx;
  return {log_e_min + (i + 0.5) * (log_e_max - log_e_min) / nx, nu_min + (j + 0.5) * (nu_max - nu_min) / ny};
}

std::vector<EnuPoint> convex_hull(std::vector<EnuPoint> p) {
  std::sort(p.begin(), p.end());
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  auto cross = [](const EnuPoint& o, const EnuPoint& a, const EnuPoint& b) {
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  };
  std::vector<EnuPoint> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

CoverageMask coverage_of(const std::vector<EnuPoint>& points, const CoverageGrid& grid, double radius_cells) {
  CoverageMask mask(grid.cells(), 0);
  const double dx = (grid.log_e_max - grid.log_e_min) / grid.nx, dy = (grid.nu_max - grid.nu_min) / grid.ny;
  const std::vector<EnuPoint> hull = convex_hull(points);
  auto inside_hull = [&](const EnuPoint& q) {
    if (hull.size() < 3) return false;
    for (size_t i = 0; i < hull.size(); ++i) {
      const EnuPoint& a = hull[i];
      const EnuPoint& b = hull[(i + 1) % hull.size()];
      if ((b[0] - a[0]) * (q[1] - a[1]) - (b[1] - a[1]) * (q[0] - a[0]) < 0) return false;
    }
    return true;
  };
  for (int c = 0; c < grid.cells(); ++c) {
    const EnuPoint q = grid.center(c);
    bool in = inside_hull(q);
    for (size_t i = 0; !in && i < points.size(); ++i) {
      const double u = (q[0] - points[i][0]) / dx, v = (q[1] - points[i][1]) / dy;
      in = u * u + v * v <= radius_cells * radius_cells;
    }
    mask[c] = in;
  }
  return mask;
}

int covered_cells(const CoverageMask& mask) { return static_cast<int>(std::count(mask.begin(), mask.end(), 1)); }

CoverageMask mask_union(const CoverageMask& a, const CoverageMask& b) {
  if (a.empty()) return b;
  CoverageMask u(a.size());
  for (size_t i = 0; i < a.size(); ++i) u[i] = a[i] || b[i];
  return u;
}

std::vector<int> greedy_cover(const std::vector<CoverageMask>& sets, double fraction, int max_sets) {
  CoverageMask all;
  for (const CoverageMask& s : sets) all = mask_union(all, s);
  const int total = covered_cells(all);
  std::vector<int> chosen;
  if (total == 0) return chosen;
  CoverageMask covered(all.size(), 0);
  int count = 0;
  while (static_cast<int>(chosen.size()) < max_sets && count < fraction * total) {
    int best = -1, gain_best = 0;
    for (size_t s = 0; s < sets.size(); ++s) {
      int gain = 0;
      for (size_t c = 0; c < all.size(); ++c) gain += sets[s][c] && !covered[c];
      if (gain > gain_best) {
        gain_best = gain;
        best = static_cast<int>(s);
      }
    }
    if (best < 0) break;
    chosen.push_back(best);
    for (size_t c = 0; c < all.size(); ++c)
      if (sets[best][c] && !covered[c]) {
        covered[c] = 1;
        ++count;
      }
  }
  return chosen;
}

}  // namespace fabkit::texture
