// Polygon booleans and offsets against closed-form areas, the integer round trip, and the range
// check.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "core/error.h"
#include "core/polygon2.h"

namespace fabkit {
namespace {


Polygon2 square(double x0, double y0, double size) {
  return {{x0, y0}, {x0 + size, y0}, {x0 + size, y0 + size}, {x0, y0 + size}};
}

void expect_oriented(const Polygons2& polys) {
  // Outer rings CCW: with no holes expected, every ring has positive area.
  for (const Polygon2& p : polys) EXPECT_GT(signed_area(p), 0.0);
}

TEST(Polygon2, SignedAreaOfSquareAndItsReverse) {
  Polygon2 sq = square(1.0, 2.0, 3.0);
  EXPECT_DOUBLE_EQ(signed_area(sq), 9.0);
  std::reverse(sq.begin(), sq.end());
  EXPECT_DOUBLE_EQ(signed_area(sq), -9.0);
  EXPECT_EQ(signed_area(Polygon2{{0, 0}, {1, 1}}), 0.0);
}

TEST(Polygon2, BooleansOfOverlappingSquaresMatchClosedForm) {
  // [0,2]² and [1,3]² overlap in [1,2]²: |A∪B| = 7, |A∩B| = 1, |A−B| = 3, |A⊕B| = 6.
  const Polygons2 a = {square(0, 0, 2)}, b = {square(1, 1, 2)};
  for (FillRule fill : {FillRule::kNonZero, FillRule::kEvenOdd}) {
    const Polygons2 u = polygon_union(a, b, fill);
    ASSERT_EQ(u.size(), 1u);
    EXPECT_NEAR(signed_area(u), 7.0, 1e-9);
    expect_oriented(u);
    const Polygons2 i = polygon_intersection(a, b, fill);
    EXPECT_NEAR(signed_area(i), 1.0, 1e-9);
    expect_oriented(i);
    const Polygons2 d = polygon_difference(a, b, fill);
    EXPECT_NEAR(signed_area(d), 3.0, 1e-9);
    expect_oriented(d);
    const Polygons2 x = polygon_xor(a, b, fill);
    EXPECT_NEAR(signed_area(x), 6.0, 1e-9);
  }
}

TEST(Polygon2, HolesAreClockwiseAndFillRulesDiffer) {
  // A 4×4 square with a 2×2 square inside, both CCW: non-zero fills the inner one (winding 2),
  // even-odd makes it a hole.
  const Polygons2 nested = {square(0, 0, 4), square(1, 1, 2)};
  const Polygons2 nonzero = simplify_polygons(nested, FillRule::kNonZero);
  EXPECT_NEAR(signed_area(nonzero), 16.0, 1e-9);
  const Polygons2 evenodd = simplify_polygons(nested, FillRule::kEvenOdd);
  ASSERT_EQ(evenodd.size(), 2u);
  EXPECT_NEAR(signed_area(evenodd), 12.0, 1e-9);
  int holes = 0;
  for (const Polygon2& p : evenodd) holes += signed_area(p) < 0;
  EXPECT_EQ(holes, 1);
  // Cutting a hole by difference gives the same ring structure.
  const Polygons2 ring = polygon_difference({square(0, 0, 4)}, {square(1, 1, 2)});
  EXPECT_NEAR(signed_area(ring), 12.0, 1e-9);
}

TEST(Polygon2, OffsetOfSquareMatchesClosedFormForEachJoin) {
  const double a = 2.0, d = 0.5;
  const Polygons2 sq = {square(-1.0, 3.0, a)};
  // Round joins: Minkowski sum with a disc, a² + 4ad + πd². Flattening each arc within
  // arc_tolerance loses at most tolerance × arc length of area.
  OffsetOptions round;
  round.arc_tolerance_mm = 1e-3;
  const Polygons2 r = offset_polygons(sq, d, round);
  ASSERT_EQ(r.size(), 1u);
  const double exact_round = a * a + 4 * a * d + std::numbers::pi * d * d;
  EXPECT_LE(signed_area(r), exact_round + 1e-9);
  EXPECT_GE(signed_area(r), exact_round - round.arc_tolerance_mm * 2 * std::numbers::pi * d - 1e-9);
  // The default tolerance (0.01 mm) obeys the same bound.
  EXPECT_NEAR(signed_area(offset_polygons(sq, d)), exact_round, 0.01 * 2 * std::numbers::pi * d);
  // Miter joins (limit 2 ≥ √2 keeps the corners sharp): a² + 4ad + 4d².
  const Polygons2 m = offset_polygons(sq, d, {.join = JoinType::kMiter, .miter_limit = 2.0});
  EXPECT_NEAR(signed_area(m), a * a + 4 * a * d + 4 * d * d, 1e-9);
  // Square joins: each corner square d² loses the triangle beyond distance d from the vertex,
  // of area (d(√2 − 1))², leaving a² + 4ad + 4d²(2√2 − 2).
  const Polygons2 s = offset_polygons(sq, d, {.join = JoinType::kSquare});
  EXPECT_NEAR(signed_area(s), a * a + 4 * a * d + 4 * d * d * (2 * std::sqrt(2.0) - 2), 1e-6);
  // Shrinking keeps the corners sharp for every join: (a − 2d)².
  for (JoinType join : {JoinType::kRound, JoinType::kMiter, JoinType::kSquare}) {
    const Polygons2 in = offset_polygons(sq, -d, {.join = join});
    EXPECT_NEAR(signed_area(in), (a - 2 * d) * (a - 2 * d), 1e-9);
  }
  // Shrinking past the inradius leaves nothing.
  EXPECT_TRUE(offset_polygons(sq, -1.5).empty());
}

TEST(Polygon2, RoundTripStaysWithinOneMicrometre) {
  std::mt19937 rng(3);
  for (double extent : {1.0, 1e3, 1e6, 0.999 * kMaxCoordinateMm}) {
    std::uniform_real_distribution<double> coord(-extent, extent);
    // A star-free convex-ish ring: random radii around a random centre keep it simple.
    Polygon2 poly;
    const Vec2 c(coord(rng) * 0.5, coord(rng) * 0.5);
    for (int k = 0; k < 32; ++k) {
      const double t = 2 * std::numbers::pi * k / 32;
      poly.push_back(c + 0.4 * extent * Vec2(std::cos(t), std::sin(t)));
    }
    // simplify is a no-op on a simple CCW ring, so every output point is a rounded input point.
    const Polygons2 out = simplify_polygons({poly});
    ASSERT_EQ(out.size(), 1u);
    ASSERT_EQ(out[0].size(), poly.size()) << "extent " << extent;
    for (const Vec2& q : out[0]) {
      double best = 1e300;
      for (const Vec2& p : poly) best = std::min(best, (p - q).norm());
      EXPECT_LE(best, 1e-3) << "extent " << extent;  // 1 µm = 1e-3 mm
      EXPECT_LE(best, 1e-6 * std::max(1.0, extent / 1e6)) << "extent " << extent;
    }
  }
}

TEST(Polygon2, CleanRemovesNearCollinearAndDuplicateVertices) {
  Polygon2 p = square(0, 0, 1);
  p.insert(p.begin() + 1, Vec2(0.5, 1e-6));    // 1 µm off the bottom edge
  p.insert(p.begin() + 3, Vec2(1.0, 1e-8));    // 10 nm from the corner
  const Polygons2 cleaned = clean_polygons({p}, 1e-4);
  ASSERT_EQ(cleaned.size(), 1u);
  EXPECT_EQ(cleaned[0].size(), 4u);
  EXPECT_NEAR(signed_area(cleaned), 1.0, 1e-5);
  EXPECT_TRUE(clean_polygons({Polygon2{{0, 0}, {1, 0}, {2, 1e-9}}}).empty());
}

TEST(Polygon2, OutOfRangeOrNonFiniteInputThrows) {
  const Polygons2 ok = {square(0, 0, 1)};
  const Polygons2 far = {square(2 * kMaxCoordinateMm, 0, 1)};
  const Polygons2 nan = {{{0, 0}, {1, 0}, {std::nan(""), 1}}};
  EXPECT_THROW(polygon_union(ok, far), InputError);
  EXPECT_THROW(polygon_intersection(far, ok), InputError);
  EXPECT_THROW(polygon_difference(ok, nan), InputError);
  EXPECT_THROW(polygon_xor(nan, ok), InputError);
  EXPECT_THROW(offset_polygons(far, 1.0), InputError);
  EXPECT_THROW(offset_polygons(ok, 2 * kMaxCoordinateMm), InputError);
  EXPECT_THROW(offset_polygons(ok, 1.0, {.miter_limit = 0.5}), InputError);
  EXPECT_THROW(offset_polygons(ok, 1.0, {.arc_tolerance_mm = 0.0}), InputError);
  EXPECT_THROW(simplify_polygons(far), InputError);
  EXPECT_THROW(clean_polygons(far), InputError);
  EXPECT_NO_THROW(polygon_union(ok, {square(kMaxCoordinateMm - 1, 0, 1)}));
}

}  // namespace
}  // namespace fabkit
