// Coverage in (log E, ν) (texture/coverage.h): hulls, rasterized areas against the polygon's
// exact area, and the greedy covering set of thesis §5.3 step 4.
#include "texture/coverage.h"

#include <gtest/gtest.h>

namespace fabkit::texture {
namespace {

TEST(Coverage, HullOfASquareWithInnerPoints) {
  const auto h = convex_hull({{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0.5}, {0.2, 0.7}, {0.5, 0}});
  ASSERT_EQ(h.size(), 4u);  // the collinear (0.5, 0) is dropped
  EXPECT_EQ(h[0], (EnuPoint{0, 0}));
  EXPECT_EQ(h[1], (EnuPoint{1, 0}));  // counter-clockwise
  EXPECT_EQ(h[2], (EnuPoint{1, 1}));
}

TEST(Coverage, RasterAreaMatchesTheTriangle) {
  // Triangle (−1, −0.5), (1, −0.5), (0, 0.3): area ½ · 2 · 0.8 = 0.8 decades × ν.
  const CoverageGrid g;
  const CoverageMask m = coverage_of({{-1, -0.5}, {1, -0.5}, {0, 0.3}}, g, 0.0);
  EXPECT_NEAR(covered_cells(m) * g.cell_area(), 0.8, 0.01);
  // Two points only: each covers the cells within the radius around it.
  const CoverageMask two = coverage_of({{0, 0}, {1, 0.2}}, g, 2.0);
  EXPECT_GE(covered_cells(two), 2 * 9);
  EXPECT_LE(covered_cells(two), 2 * 16);
}

TEST(Coverage, GreedyCoverPicksTheLargestGainFirst) {
  // Cells 0..9. A = {0..5}, B = {0..2, 6}, C = {3..5, 7..9}, D = {6}: greedy takes A, then C
  // (3 new), then B or D (1 new: B, the lower index).
  auto set = [](std::initializer_list<int> cells) {
    CoverageMask m(10, 0);
    for (int c : cells) m[c] = 1;
    return m;
  };
  const std::vector<CoverageMask> sets = {set({0, 1, 2, 3, 4, 5}), set({0, 1, 2, 6}), set({3, 4, 5, 7, 8, 9}),
                                          set({6})};
  EXPECT_EQ(greedy_cover(sets, 1.0, 6), (std::vector<int>{0, 2, 1}));
  EXPECT_EQ(greedy_cover(sets, 0.9, 6), (std::vector<int>{0, 2}));
  EXPECT_EQ(greedy_cover(sets, 1.0, 1), (std::vector<int>{0}));
}

}  // namespace
}  // namespace fabkit::texture
