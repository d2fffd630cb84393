// Slices, joints and slits (joinery/slices.h) against closed forms: a cube's and a sphere's
// cross-sections and chord lengths, the slit width of thesis eq. 3.1, and slit areas.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/shapes.h"
#include "joinery/slices.h"

namespace fabkit::joinery {
namespace {


TEST(Slices, LineIntervalsFollowTheNonZeroRule) {
  const Polygons2 square = {{Vec2(0, 0), Vec2(4, 0), Vec2(4, 4), Vec2(0, 4)}};
  auto iv = line_intervals(square, Vec2(-1, 1), Vec2(1, 0));
  ASSERT_EQ(iv.size(), 1u);
  EXPECT_NEAR(iv[0][0], 1.0, 1e-12);
  EXPECT_NEAR(iv[0][1], 5.0, 1e-12);
  // With a clockwise hole [1, 3]²: two intervals.
  const Polygons2 frame = {square[0], {Vec2(1, 1), Vec2(1, 3), Vec2(3, 3), Vec2(3, 1)}};
  iv = line_intervals(frame, Vec2(-1, 2), Vec2(2, 0));  // d of length 2: t in half units
  ASSERT_EQ(iv.size(), 2u);
  EXPECT_NEAR(iv[0][0], 0.5, 1e-12);
  EXPECT_NEAR(iv[0][1], 1.0, 1e-12);
  EXPECT_NEAR(iv[1][0], 2.0, 1e-12);
  EXPECT_NEAR(iv[1][1], 2.5, 1e-12);
  EXPECT_TRUE(line_intervals(square, Vec2(-1, 5), Vec2(1, 0)).empty());
}

TEST(Slices, SlitWidthFollowsEquation3_1) {
  EXPECT_NEAR(slit_width(std::numbers::pi / 2, 3.0), 3.0, 1e-12);
  EXPECT_NEAR(slit_width(std::numbers::pi / 4, 3.0), 6.0, 1e-12);  // tan 45° = 1
  EXPECT_NEAR(slit_width(std::numbers::pi / 3, 2.0), (std::tan(std::numbers::pi / 6) + 1) * 2.0, 1e-12);
}

TEST(Slices, WaffleOfACubeHasFullHeightJointsAndHalfDepthSlits) {
  const Mesh box = shapes::cube(100.0, 4);
  WaffleOptions o;
  o.spacing_mm = 25;
  o.thickness_mm = 3;
  const Structure s = waffle_structure(box, o);
  ASSERT_EQ(s.slices.size(), 8u);
  ASSERT_EQ(s.joints.size(), 16u);
  for (const Slice& slice : s.slices) EXPECT_NEAR(signed_area(slice.region), 100.0 * 100.0, 1e-6);
  for (const Joint& j : s.joints) {
    EXPECT_NEAR(j.length(), 100.0, 1e-9);
    EXPECT_NEAR(j.direction.z(), -1.0, 1e-12);  // the y slice is lowered onto the x slice
    EXPECT_NEAR(j.angle_rad, std::numbers::pi / 2, 1e-12);
  }
  // Each slice gets 4 slits of width τ and depth 50 (half the joint): 10 000 − 4·3·50.
  const auto cut = slit_regions(s, o.thickness_mm);
  for (const Polygons2& r : cut) EXPECT_NEAR(signed_area(r), 10000.0 - 4 * 3 * 50, 1e-3);
  // The x slices (b) are slit from the top, the y slices (a) from the bottom: a point just above
  // the middle of a joint is cut away in its x slice and kept in its y slice.
  const Joint& j = s.joints[0];
  const Vec3 above = j.middle() + Vec3(0, 0, 10);
  const Slice& a = s.slices[j.a];
  const Slice& b = s.slices[j.b];
  const auto inside = [](const Polygons2& r, const Vec2& p) {
    for (const auto& iv : line_intervals(r, p, Vec2(1, 0)))
      if (iv[0] < 0 && iv[1] > 0) return true;
    return false;
  };
  EXPECT_GT(std::abs(b.plane.normal().x()), 0.5);
  EXPECT_FALSE(inside(cut[j.b], b.plane.to_2d(above)));
  EXPECT_TRUE(inside(cut[j.a], a.plane.to_2d(above)));
}

TEST(Slices, SphereJointsAreItsChords) {
  const double r = 50.0;
  const Mesh sphere = shapes::icosphere(5, r);
  WaffleOptions o;
  o.spacing_mm = 25;
  const Structure s = waffle_structure(sphere, o);
  ASSERT_EQ(s.slices.size(), 8u);
  EXPECT_EQ(s.joints.size(), 12u);  // the four corner crossings (|x| = |y| = 37.5) miss the sphere
  for (const Joint& j : s.joints) {
    const Vec3 m = j.middle();
    const double chord = 2 * std::sqrt(r * r - m.x() * m.x() - m.y() * m.y());
    EXPECT_NEAR(j.length(), chord, 0.01 * chord);
    EXPECT_NEAR(m.z(), 0.0, 0.2);
  }
  // The section at x = 12.5 is a disc of radius √(r² − x²).
  const double rr = r * r - 12.5 * 12.5;
  int discs = 0;
  for (const Slice& slice : s.slices) {
    if (std::abs(std::abs(slice.plane.origin.x()) - 12.5) < 1e-9 && std::abs(slice.plane.normal().x()) > 0.5) {
      EXPECT_NEAR(signed_area(slice.region), std::numbers::pi * rr, 0.01 * std::numbers::pi * rr);
      ++discs;
    }
  }
  EXPECT_EQ(discs, 2);
}

TEST(Slices, RibbonOfADiscIsAnAnnulusAndOfAnArcAPartialOne) {
  // Section: disc of radius 50 (1 024-gon); trace: its boundary. Depth 8 → annulus.
  const int n = 1024;
  Polygon2 circle;
  for (int i = 0; i < n; ++i) circle.push_back(50.0 * Vec2(std::cos(2 * std::numbers::pi * i / n), std::sin(2 * std::numbers::pi * i / n)));
  const Polygons2 disc = {circle};
  const double annulus = std::numbers::pi * (50.0 * 50.0 - 42.0 * 42.0);
  EXPECT_NEAR(signed_area(ribbon_region(disc, circle, true, 8.0)), annulus, 0.002 * annulus);
  // Half the boundary (open arc): half the annulus plus the two round ends' quarter discs inside.
  Polygon2 half(circle.begin(), circle.begin() + n / 2 + 1);
  const double area = signed_area(ribbon_region(disc, half, false, 8.0));
  EXPECT_NEAR(area, 0.5 * annulus + 2 * (std::numbers::pi * 64.0 / 4), 0.02 * annulus);
  // Deeper than the radius: the whole disc (degenerate ribbon = solid section).
  EXPECT_NEAR(signed_area(ribbon_region(disc, circle, true, 60.0)), signed_area(disc), 1e-6 * signed_area(disc));
}

}  // namespace
}  // namespace fabkit::joinery
