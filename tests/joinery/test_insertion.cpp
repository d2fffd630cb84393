// Insertion sweeps (joinery/insertion.h) against hand-computed overlaps: the classic cross-lap
// (thesis Fig. 3.4) lowered, lifted, pushed sideways and with slits too narrow; the crossing width
// of oblique plates (τ·cot(α/2)) against eq. 3.1; a ring slid over a post; a notched piece; parallel
// plates; the static check; a waffle box from waffle_structure; timings.
//
// Unless said otherwise τ = 3 mm and the tolerance is 0.05 mm, which shrinks both materials: a
// piece's overlap is then measured inside its material shrunk by 0.05, against the other's
// footprint computed from its material shrunk by 0.05.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include <Eigen/Geometry>

#include "core/error.h"
#include "core/shapes.h"
#include "joinery/insertion.h"
#include "plates.h"

namespace fabkit::joinery {
namespace {

constexpr double kTau = 3.0;
constexpr double kTol = 0.05;

using testing::plane;
using testing::rect;

// A 100 × 40 plate (x ∈ [−50, 50], y ∈ [0, 40] in its frame) with an optional slit of `width`
// centred on x = 0: from the top down to y = 20 (`from_top`) or from the bottom up to y = 20.
Polygons2 plate(double width, bool from_top) {
  const Polygons2 outline = {rect(-50, 0, 50, 40)};
  if (width <= 0) return outline;
  const Polygon2 slit = from_top ? rect(-width / 2, 20, width / 2, 41) : rect(-width / 2, -1, width / 2, 20);
  return polygon_difference(outline, {slit});
}

// The cross-lap of thesis Fig. 3.4: A stands in the plane x = 0 (frame y, z), slit from the top;
// B, in the plane y = 0 (frame x, z), is the moving piece with the given slit from the bottom.
std::vector<MovingPiece> cross_lap(double slit_a, double slit_b, const Vec3& direction_b) {
  MovingPiece a{plane(Vec3::Zero(), Vec3::UnitY(), Vec3::UnitZ()), plate(slit_a, true), Vec3::Zero()};
  MovingPiece b{plane(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitZ()), plate(slit_b, false), direction_b};
  return {a, b};
}

double overlap(const std::vector<Collision>& c) {
  double sum = 0;
  for (const Collision& x : c) sum += x.overlap_mm2;
  return sum;
}

// The joint's lower half, z ∈ [0, 20], shrunk at both ends: the length along which A has
// material on the line and the slit halves face each other.
constexpr double kHalfJoint = 20 - 2 * kTol;

TEST(Insertion, CrossLapLoweredFromAboveFits) {
  const auto c = insertion_collisions(cross_lap(kTau, kTau, -Vec3::UnitZ()), {0, 1}, kTau, kTol);
  EXPECT_TRUE(c.empty()) << c.size() << " collisions, " << overlap(c) << " mm²";
}

TEST(Insertion, CrossLapWithoutTheMovingSlitCollides) {
  const auto c = insertion_collisions(cross_lap(kTau, 0, -Vec3::UnitZ()), {0, 1}, kTau, kTol);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].step, 1);
  EXPECT_EQ(c[0].piece, 1);
  EXPECT_EQ(c[0].other, 0);
  // A's plate is τ thick across B's plane over A's material on the line, z ∈ [0.05, 19.95].
  EXPECT_NEAR(c[0].overlap_mm2, kTau * kHalfJoint, 1e-3);
}

TEST(Insertion, SlitTooNarrowBy0_2mmCollides) {
  // B's slit 0.2 mm narrow: its walls at ±1.4, ±1.45 once shrunk, A's plate spans ±1.5.
  auto c = insertion_collisions(cross_lap(kTau, kTau - 0.2, -Vec3::UnitZ()), {0, 1}, kTau, kTol);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].overlap_mm2, 2 * (0.1 - kTol) * kHalfJoint, 1e-3);
  // A's slit 0.2 mm narrow: A keeps material at 1.45 ≤ |y| ≤ 1.5, inside B's thickness, up to
  // z = 39.95; at 90° it projects onto all of A's thickness across B's plane (|x| ≤ 1.5), and B is
  // solid above its slit (z ≥ 20.05).
  c = insertion_collisions(cross_lap(kTau - 0.2, kTau, -Vec3::UnitZ()), {0, 1}, kTau, kTol);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].overlap_mm2, kTau * (39.95 - 20.05), 1e-3);
  // Narrower than the tolerance (0.04 mm per side < 0.05): contact, no collision.
  EXPECT_TRUE(insertion_collisions(cross_lap(kTau - 0.08, kTau - 0.08, -Vec3::UnitZ()), {0, 1}, kTau, kTol).empty());
}

TEST(Insertion, CrossLapPushedSidewaysOrLiftedCollides) {
  // Along +x: relative to B, A's footprint (|x| ≤ 1.5, z ∈ [0.05, 19.95]) comes from +x and
  // crosses B's half x ∈ [1.55, 49.95] beside the slit.
  auto c = insertion_collisions(cross_lap(kTau, kTau, Vec3::UnitX()), {0, 1}, kTau, kTol);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].overlap_mm2, (49.95 - 1.55) * kHalfJoint, 1e-3);
  // Along +z (from below, slit trailing): A's footprint passes B's solid top half.
  c = insertion_collisions(cross_lap(kTau, kTau, Vec3::UnitZ()), {0, 1}, kTau, kTol);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].overlap_mm2, kTau * (39.95 - 20.05), 1e-3);
  // The direction need not be unit.
  c = insertion_collisions(cross_lap(kTau, kTau, Vec3(0, 0, -7)), {0, 1}, kTau, kTol);
  EXPECT_TRUE(c.empty());
}

TEST(Insertion, StaticCheckForPlacedPieces) {
  // Zero direction: only the final position counts.
  EXPECT_TRUE(insertion_collisions(cross_lap(kTau, kTau, Vec3::Zero()), {0, 1}, kTau, kTol).empty());
  auto c = insertion_collisions(cross_lap(0, 0, Vec3::Zero()), {0, 1}, kTau, kTol);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].overlap_mm2, kTau * (40 - 2 * kTol), 1e-3);
  // Only A slit: B overlaps A's plate along A's lower half only.
  c = insertion_collisions(cross_lap(kTau, 0, Vec3::Zero()), {0, 1}, kTau, kTol);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].overlap_mm2, kTau * kHalfJoint, 1e-3);
  // A moving piece whose sweep would collide (lifted) but that is placed: none.
  EXPECT_TRUE(insertion_collisions(cross_lap(kTau, kTau, Vec3::Zero()), {1, 0}, kTau, kTol).empty());
}

TEST(Insertion, OrderDecidesWhoMovesAndWhatStands) {
  // Order {1, 0}: B is placed first (its direction is irrelevant), A moves along its own
  // direction. A lowered along −z: its slit (at the top) trails, B's plate meets A's solid half.
  auto pieces = cross_lap(kTau, kTau, -Vec3::UnitZ());
  pieces[0].direction = -Vec3::UnitZ();
  auto c = insertion_collisions(pieces, {1, 0}, kTau, kTol);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].step, 1);
  EXPECT_EQ(c[0].piece, 0);
  EXPECT_EQ(c[0].other, 1);
  // A lifted from below (+z) onto B, its top slit leading: fits.
  pieces[0].direction = Vec3::UnitZ();
  EXPECT_TRUE(insertion_collisions(pieces, {1, 0}, kTau, kTol).empty());
  // A piece alone, or not listed: nothing to check.
  EXPECT_TRUE(insertion_collisions(pieces, {1}, kTau, kTol).empty());
  EXPECT_TRUE(insertion_collisions(pieces, {}, kTau, kTol).empty());
}

TEST(Insertion, CrossingWidthIsTauCotHalfAlpha) {
  EXPECT_NEAR(plate_crossing_width(std::numbers::pi / 2, kTau), kTau, 1e-12);
  EXPECT_NEAR(plate_crossing_width(std::numbers::pi / 3, kTau), std::sqrt(3.0) * kTau, 1e-12);
  EXPECT_NEAR(plate_crossing_width(std::numbers::pi / 4, kTau), kTau / std::tan(std::numbers::pi / 8), 1e-12);
  // Wider than eq. 3.1 below 90°.
  for (double deg : {30.0, 45.0, 60.0, 80.0})
    EXPECT_GT(plate_crossing_width(deg * std::numbers::pi / 180, kTau), slit_width(deg * std::numbers::pi / 180, kTau) + 1e-3);
  // The footprint itself, two unslit plates placed statically at 60° and 45° about the z axis:
  // A's plate crosses B's mid-plane in a band of that width over A's material z ∈ [0.05, 39.95].
  for (double deg : {60.0, 45.0}) {
    const double a = deg * std::numbers::pi / 180;
    MovingPiece q{plane(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitZ()), plate(0, true), Vec3::Zero()};
    MovingPiece p{plane(Vec3::Zero(), Vec3(std::cos(a), std::sin(a), 0), Vec3::UnitZ()), plate(0, false),
                  Vec3::Zero()};
    const auto c = insertion_collisions({q, p}, {0, 1}, kTau, kTol);
    ASSERT_EQ(c.size(), 1u);
    EXPECT_NEAR(c[0].overlap_mm2, plate_crossing_width(a, kTau) * (40 - 2 * kTol), 1e-3) << deg << "°";
  }
}

TEST(Insertion, ObliqueCrossLapAt60Degrees) {
  // Standing q in the plane y = 0 (frame x, z), slit from the top; moving p in the plane at 60°
  // about the z axis (frame (cos 60°, sin 60°, 0), z), slit from the bottom, lowered along −z.
  const double a = std::numbers::pi / 3, c60 = 0.5;
  const auto lap = [&](double slit_q, double slit_p) {
    MovingPiece q{plane(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitZ()), plate(slit_q, true), Vec3::Zero()};
    MovingPiece p{plane(Vec3::Zero(), Vec3(std::cos(a), std::sin(a), 0), Vec3::UnitZ()), plate(slit_p, false),
                  -Vec3::UnitZ()};
    return insertion_collisions({q, p}, {0, 1}, kTau, kTol);
  };
  const double w = plate_crossing_width(a, kTau) / 2;  // 2.598
  const double l31 = slit_width(a, kTau) / 2;            // 2.366
  // Slits of the crossing width pass.
  EXPECT_TRUE(lap(2 * w, 2 * w).empty());
  // Eq. 3.1 in the moving piece: its walls (±2.416 once shrunk) cut into q's band |x| ≤ 2.598 over
  // the lower half of the joint.
  auto c = lap(2 * w, 2 * l31);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].overlap_mm2, 2 * (w - l31 - kTol) * kHalfJoint, 1e-3);
  // Eq. 3.1 in the standing piece: q keeps material at 2.416 ≤ |δ| ≤ 2.598 beside its slit (up to
  // z = 39.95), which reaches into p's thickness; across p's plane that sliver covers a width
  // (w − δ)/cos 60° (the parallelogram's tip), against p's solid top half z ∈ [20.05, 39.95].
  c = lap(2 * l31, 2 * w);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].overlap_mm2, 2 * (w - l31 - kTol) / c60 * (39.95 - 20.05), 1e-3);
  // Eq. 3.1 in both: both overlaps, and the sliver's sweep also covers p's material at
  // x ∈ [2.416, 2.598] between the two, z ∈ [19.95, 20.05], and beside p's rounded slit-end corner
  // (a 0.05 square less a quarter disc; Clipper flattens that arc to within 0.01 mm, hence 2e-3).
  c = lap(2 * l31, 2 * l31);
  ASSERT_EQ(c.size(), 1u);
  const double between = (w - l31 - kTol) * 2 * kTol + kTol * kTol * (1 - std::numbers::pi / 4);
  EXPECT_NEAR(c[0].overlap_mm2, 2 * (w - l31 - kTol) * (kHalfJoint + (39.95 - 20.05) / c60) + 2 * between, 2e-3);
  // Unwidened τ slits collide far more.
  c = lap(kTau, kTau);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_GT(c[0].overlap_mm2, 2 * (w - kTau / 2 - kTol) * kHalfJoint);
}

TEST(Insertion, ObliqueOverlapDoesNotDependOnPlacementOrFrames) {
  // The 60° lap with eq. 3.1 slits in the moving piece, rigidly moved (rotation + translation),
  // and with the moving piece's frame mirrored (u → −u, material x → −x): same overlap.
  const double a = std::numbers::pi / 3;
  const double w = plate_crossing_width(a, kTau) / 2, l31 = slit_width(a, kTau) / 2;
  const double expected = 2 * (w - l31 - kTol) * kHalfJoint;
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()) *
                             Eigen::AngleAxisd(-1.9, Vec3(-2, 1, 0.5).normalized()))
                                .toRotationMatrix();
  const Vec3 shift(120, -35, 17);
  for (bool mirrored : {false, true}) {
    MovingPiece q{plane(shift, r * Vec3::UnitX(), r * Vec3::UnitZ()), plate(2 * w, true), Vec3::Zero()};
    Polygons2 pm = plate(2 * l31, false);
    Vec3 pu(std::cos(a), std::sin(a), 0);
    if (mirrored) {
      for (Polygon2& ring : pm) {
        for (Vec2& v : ring) v.x() = -v.x();
        std::reverse(ring.begin(), ring.end());
      }
      pu = -pu;
    }
    MovingPiece p{plane(shift, r * pu, r * Vec3::UnitZ()), pm, r * -Vec3::UnitZ()};
    const auto c = insertion_collisions({q, p}, {0, 1}, kTau, kTol);
    ASSERT_EQ(c.size(), 1u);
    EXPECT_NEAR(c[0].overlap_mm2, expected, 1e-3) << "mirrored " << mirrored;
  }
}

TEST(Insertion, DivergentInsertionNeedsTheTrapezoidalSlit) {
  // The 90° cross-lap with B lowered 10° off the joint line, d = (sin 10°, 0, −cos 10°) (thesis
  // Fig. 3.6). Relative to B, A's footprint |x| ≤ 1.5, z ≤ 19.95 slides along +d: at height z it
  // spans x ∈ [−1.5, 1.5 + (19.95 − z)·tan 10°].
  const double th = 10 * std::numbers::pi / 180, tn = std::tan(th);
  const Vec3 d(std::sin(th), 0, -std::cos(th));
  // A τ-wide slit: the overlap beyond the shrunk wall x = 1.55, for z ∈ [0.05, 19.95]:
  // ∫ (u·tan θ − 0.05) du over u = 19.95 − z from 0.05/tan θ to 19.9.
  auto c = insertion_collisions(cross_lap(kTau, kTau, d), {0, 1}, kTau, kTol);
  ASSERT_EQ(c.size(), 1u);
  const double u0 = kTol / tn, u1 = 19.9;
  EXPECT_NEAR(c[0].overlap_mm2, tn * (u1 * u1 - u0 * u0) / 2 - kTol * (u1 - u0), 1e-3);
  // The slit widened into the rectangle's sweep along d (a parallelogram leaning towards +x): fits.
  auto pieces = cross_lap(kTau, 0, d);
  const Polygon2 r = rect(-kTau / 2, 0, kTau / 2, 20);
  const Vec2 far = 100 * Vec2(d.x(), d.z());
  const Polygon2 slit = {r[3], r[0], r[0] + far, r[1] + far, r[2] + far, r[2]};  // hull of r and r + far
  pieces[1].material = polygon_difference(pieces[1].material, {slit});
  EXPECT_TRUE(insertion_collisions(pieces, {0, 1}, kTau, kTol).empty());
}

// Independent check of the exact footprint: whether the normal segment through a point y of p's
// mid-plane meets q's plate, by 1D clipping — the part of the segment inside q's slab, projected
// into q's plane, against q's material (line_intervals).
bool covered(const MovingPiece& p, const MovingPiece& q, const Vec2& y, double tau) {
  const Vec3 np = p.plane.normal(), nq = q.plane.normal(), x = p.plane.to_3d(y);
  // |nq·(x + s·np − q.origin)| ≤ τ/2 and |s| ≤ τ/2.
  const double h = nq.dot(x - q.plane.origin), k = nq.dot(np);
  double s0 = -tau / 2, s1 = tau / 2;
  if (std::abs(k) > 1e-12) {
    double a = (-tau / 2 - h) / k, b = (tau / 2 - h) / k;
    if (a > b) std::swap(a, b);
    s0 = std::max(s0, a);
    s1 = std::min(s1, b);
  } else if (std::abs(h) > tau / 2) {
    return false;
  }
  if (s0 > s1) return false;
  const Vec2 a0 = q.plane.to_2d(x + s0 * np), a1 = q.plane.to_2d(x + s1 * np);
  for (const auto& iv : line_intervals(q.material, a0, a1 - a0))
    if (iv[0] <= 1 && iv[1] >= 0) return true;
  return false;
}

bool inside(const Polygons2& region, const Vec2& y) {
  for (const auto& iv : line_intervals(region, y, Vec2(1, 0)))
    if (iv[0] <= 0 && iv[1] >= 0) return true;
  return false;
}

TEST(Insertion, FootprintMatchesPointSamplingOfTheThickPlates) {
  // Random planes through points near the origin, random quadrilaterals and triangles; static, no
  // tolerance. Jittered sampling (0.05 mm cells) of p's material near the line: seen within
  // 0.1 mm² of footprints of 60–320 mm².
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uni(-1, 1), jitter(0, 1);
  const auto random_polygon = [&](int corners) {
    Polygon2 poly;
    for (int i = 0; i < corners; ++i) {
      const double a = 2 * std::numbers::pi * (i + 0.4 * uni(rng)) / corners, r = 25 + 10 * uni(rng);
      poly.push_back(Vec2(r * std::cos(a), r * std::sin(a)));
    }
    return Polygons2{poly};
  };
  int compared = 0;
  for (int trial = 0; trial < 8; ++trial) {
    Vec3 n1(uni(rng), uni(rng), uni(rng)), n2(uni(rng), uni(rng), uni(rng));
    const double angle = std::acos(std::abs(n1.normalized().dot(n2.normalized())));
    if (angle < 0.3) continue;  // nearly parallel: footprints too wide for this sampling
    MovingPiece q{SlicePlane::through(5 * Vec3(uni(rng), uni(rng), uni(rng)), n1), random_polygon(3 + trial % 3),
                  Vec3::Zero()};
    MovingPiece p{SlicePlane::through(5 * Vec3(uni(rng), uni(rng), uni(rng)), n2), random_polygon(4 + trial % 2),
                  Vec3::Zero()};
    const auto c = insertion_collisions({q, p}, {0, 1}, kTau, 0.0);
    const double computed = c.empty() ? 0.0 : c[0].overlap_mm2;
    // The line in p's frame, to skip points far from it.
    const Vec3 l = p.plane.normal().cross(q.plane.normal()).normalized();
    const Vec2 l2(l.dot(p.plane.u), l.dot(p.plane.v));
    const Vec3 np = p.plane.normal(), nq = q.plane.normal();
    const double det = np.cross(nq).squaredNorm();
    const Vec3 on = (np.dot(p.plane.origin) * nq.cross(np.cross(nq)) + nq.dot(q.plane.origin) * np.cross(nq).cross(np)) / det;
    const Vec2 o2 = p.plane.to_2d(on);
    const double reach = plate_crossing_width(angle, kTau) / 2 + 0.1;
    const double h = 0.05;
    double sampled = 0;
    for (double y0 = -36; y0 < 36; y0 += h)  // the polygons lie within radius 35
      for (double x0 = -36; x0 < 36; x0 += h) {
        const Vec2 y(x0 + h * jitter(rng), y0 + h * jitter(rng));
        const Vec2 rel = y - o2;
        if (std::abs(rel.x() * l2.y() - rel.y() * l2.x()) > reach) continue;
        if (inside(p.material, y) && covered(p, q, y, kTau)) sampled += h * h;
      }
    EXPECT_NEAR(computed, sampled, 0.25 + 0.002 * sampled) << "trial " << trial << ", angle " << angle;
    if (sampled > 5) ++compared;
  }
  EXPECT_GE(compared, 6);
}

TEST(Insertion, BoundaryCrossingTheLineObliquelyWidensTheFootprint) {
  // A (plane x = 0, frame y, z) has a sloped top z = 20 + y, B (plane y = 0) is solid and placed.
  // Across B's thickness (|y| ≤ 1.5) A's plate reaches z = 20 + 1.5 (minus the tolerance normal
  // to the slope, 0.05·√2), so the footprint is |x| ≤ 1.5 for z ∈ [0.05, 21.5 − 0.05√2].
  MovingPiece a{plane(Vec3::Zero(), Vec3::UnitY(), Vec3::UnitZ()),
                {{Vec2(-10, 0), Vec2(10, 0), Vec2(10, 30), Vec2(-10, 10)}}, Vec3::Zero()};
  MovingPiece b{plane(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitZ()), plate(0, false), Vec3::Zero()};
  const auto c = insertion_collisions({a, b}, {0, 1}, kTau, kTol);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].overlap_mm2, kTau * (21.5 - kTol * std::sqrt(2.0) - kTol), 1e-3);
}

TEST(Insertion, RingSlidOverAPost) {
  // A short post (plane x = 0, y ∈ [−20, 20], z ∈ [45, 55]) stands; a square ring in the plane
  // y = 0 (outer [−30, 30] × [20, 80], hole [−10, 10] × [40, 60]) ends with the post in its hole.
  MovingPiece post{plane(Vec3::Zero(), Vec3::UnitY(), Vec3::UnitZ()), {rect(-20, 45, 20, 55)}, Vec3::Zero()};
  Polygon2 hole = rect(-10, 40, 10, 60);
  std::reverse(hole.begin(), hole.end());
  const Polygons2 ring_region = {rect(-30, 20, 30, 80), hole};
  MovingPiece ring{plane(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitZ()), ring_region, -Vec3::UnitZ()};
  // Lowered over it without a slit: the post passes through the ring's bottom bar z ∈ [20, 40].
  auto c = insertion_collisions({post, ring}, {0, 1}, kTau, kTol);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].overlap_mm2, kTau * (39.95 - 20.05), 1e-3);
  // Placed there (zero direction): the post is inside the hole.
  ring.direction = Vec3::Zero();
  EXPECT_TRUE(insertion_collisions({post, ring}, {0, 1}, kTau, kTol).empty());
  // With a slit path through the bottom bar, lowered: fits. Slid sideways instead: the post
  // crosses the ring's side bar x ∈ [10, 30] over its height z ∈ [45, 55].
  ring.material = polygon_difference(ring_region, {rect(-kTau / 2, 19, kTau / 2, 41)});
  ring.direction = -Vec3::UnitZ();
  EXPECT_TRUE(insertion_collisions({post, ring}, {0, 1}, kTau, kTol).empty());
  ring.direction = Vec3::UnitX();
  c = insertion_collisions({post, ring}, {0, 1}, kTau, kTol);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].overlap_mm2, (29.95 - 10.05) * (54.95 - 45.05), 1e-3);
}

TEST(Insertion, PiecesThatNeverMeet) {
  // Far apart: the moving piece's sweep misses the other's box.
  auto pieces = cross_lap(0, 0, -Vec3::UnitZ());
  pieces[1].plane.origin = Vec3(500, 0, 0);
  EXPECT_TRUE(insertion_collisions(pieces, {0, 1}, kTau, kTol).empty());
  // Boxes overlap but the line misses the material: an L-shaped piece in the plane y = 0 whose
  // notch [50, 100] × [20, 40] holds a standing piece (plane x = 75, y ∈ [−20, 20], z ∈ [25, 40]).
  MovingPiece stand{plane(Vec3(75, 0, 0), Vec3::UnitY(), Vec3::UnitZ()), {rect(-20, 25, 20, 40)}, Vec3::Zero()};
  MovingPiece notched{plane(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitZ()),
                      {{Vec2(0, 0), Vec2(100, 0), Vec2(100, 20), Vec2(50, 20), Vec2(50, 40), Vec2(0, 40)}},
                      Vec3::UnitZ()};
  EXPECT_TRUE(insertion_collisions({stand, notched}, {0, 1}, kTau, kTol).empty());  // from below
  notched.direction = -Vec3::UnitZ();  // from above: through the foot z ∈ [0, 20]
  const auto c = insertion_collisions({stand, notched}, {0, 1}, kTau, kTol);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].overlap_mm2, kTau * (19.95 - 0.05), 1e-3);
}

TEST(Insertion, ParallelPlates) {
  // Both in planes y = const (frame x, z): q = [0, 100] × [0, 40] at y = 0, p = [50, 150] × [0, 40].
  const auto run = [&](double offset, const Vec3& direction, const Polygons2& p_region) {
    MovingPiece q{plane(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitZ()), {rect(0, 0, 100, 40)}, Vec3::Zero()};
    MovingPiece p{plane(Vec3(0, offset, 0), Vec3::UnitX(), Vec3::UnitZ()), p_region, direction};
    return insertion_collisions({q, p}, {0, 1}, kTau, kTol);
  };
  const Polygons2 shifted = {rect(50, 0, 150, 40)};
  const double static_overlap = (99.95 - 50.05) * (39.95 - 0.05);
  auto c = run(0, Vec3::Zero(), shifted);  // coplanar
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].overlap_mm2, static_overlap, 1e-3);
  c = run(0.5 * kTau, Vec3::Zero(), shifted);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].overlap_mm2, static_overlap, 1e-3);
  EXPECT_EQ(run(kTau - 0.1, Vec3::Zero(), shifted).size(), 1u);
  EXPECT_TRUE(run(kTau, Vec3::Zero(), shifted).empty());  // faces touching
  EXPECT_TRUE(run(2 * kTau, Vec3::Zero(), shifted).empty());
  // Disjoint coplanar p = [150, 250] × [0, 40]: arriving along +x (from −x) it passes through q;
  // along −x (from +x) it does not.
  const Polygons2 beside = {rect(150, 0, 250, 40)};
  EXPECT_TRUE(run(0, Vec3::Zero(), beside).empty());
  EXPECT_TRUE(run(0, -Vec3::UnitX(), beside).empty());
  c = run(0, Vec3::UnitX(), beside);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].overlap_mm2, (249.95 - 150.05) * (39.95 - 0.05), 1e-3);
  // A mirrored frame for q (u = −x, normal +y, same 3D region) changes nothing.
  MovingPiece q{plane(Vec3(100, 0, 0), -Vec3::UnitX(), Vec3::UnitZ()), {rect(0, 0, 100, 40)}, Vec3::Zero()};
  MovingPiece p{plane(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitZ()), shifted, Vec3::Zero()};
  c = insertion_collisions({q, p}, {0, 1}, kTau, kTol);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].overlap_mm2, static_overlap, 1e-3);
}

TEST(Insertion, NearlyParallelPlatesMatchTheParallelCase) {
  // p tilted by ε about the vertical line x = 75, y = 0: above the 1e-6 rad threshold (the
  // crossing path: a band 2W = τ·cot(ε/2), 6 km wide at ε = 1e-6) and below it (the parallel path)
  // the overlap is the coplanar one with q's shrunk end face x = 99.95 seen at 24.95·cos ε from
  // the axis in p's frame and slanting across p's thickness by (τ/2)·sin ε.
  for (double eps : {1e-2, 1e-3, 1e-5, 1e-7}) {
    MovingPiece q{plane(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitZ()), {rect(0, 0, 100, 40)}, Vec3::Zero()};
    const Vec3 u(std::cos(eps), std::sin(eps), 0);
    MovingPiece p{plane(Vec3(75, 0, 0), u, Vec3::UnitZ()), {rect(-25, 0, 75, 40)}, Vec3::Zero()};
    const auto c = insertion_collisions({q, p}, {0, 1}, kTau, kTol);
    ASSERT_EQ(c.size(), 1u) << eps;
    const double width = 24.95 * (1 + std::cos(eps)) + kTau / 2 * std::sin(eps);
    EXPECT_NEAR(c[0].overlap_mm2, width * (39.95 - 0.05), 1e-3) << eps;
  }
}

TEST(Insertion, WaffleBoxAssemblesAndFailsLifted) {
  // waffle_structure of a 100 mm cube, spacing 25: 4 x slices (slit from the top) placed, then 4 y
  // slices lowered along −z (slit from the bottom). Lifted from below instead, every y slice
  // passes through all 4 x slices.
  const Mesh box = shapes::cube(100.0, 4);
  WaffleOptions o;
  o.spacing_mm = 25;
  o.thickness_mm = kTau;
  const Structure s = waffle_structure(box, o);
  ASSERT_EQ(s.slices.size(), 8u);
  const auto regions = slit_regions(s, kTau);
  std::vector<MovingPiece> pieces;
  std::vector<int> order;
  for (size_t i = 0; i < s.slices.size(); ++i) {
    const bool y_slice = std::abs(s.slices[i].plane.normal().y()) > 0.5;
    pieces.push_back({s.slices[i].plane, regions[i], y_slice ? Vec3(-Vec3::UnitZ()) : Vec3::Zero()});
    order.push_back(static_cast<int>(i));
  }
  auto c = insertion_collisions(pieces, order, kTau, kTol);
  EXPECT_TRUE(c.empty()) << c.size() << " collisions";
  for (MovingPiece& p : pieces)
    if (!p.direction.isZero()) p.direction = Vec3::UnitZ();
  c = insertion_collisions(pieces, order, kTau, kTol);
  EXPECT_EQ(c.size(), 16u);
}

TEST(Insertion, RejectsBadInput) {
  const auto pieces = cross_lap(kTau, kTau, -Vec3::UnitZ());
  EXPECT_THROW(insertion_collisions(pieces, {0, 2}, kTau), InputError);
  EXPECT_THROW(insertion_collisions(pieces, {0, 0}, kTau), InputError);
  EXPECT_THROW(insertion_collisions(pieces, {0, 1}, 0.0), InputError);
  EXPECT_THROW(insertion_collisions(pieces, {0, 1}, kTau, -1.0), InputError);
  auto off_plane = pieces;
  off_plane[1].direction = Vec3(0, 1, -1);  // B's normal is ±y
  EXPECT_THROW(insertion_collisions(off_plane, {0, 1}, kTau), InputError);
}

TEST(Insertion, Timings) {
  // 120 random 100 × 40 rectangles (random planes, centres in a 200 mm cube, random in-plane
  // directions), then a 60 + 60 waffle grid (every y slice crosses every x slice): printed, not
  // asserted (except that the correct waffle is collision-free).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(-1, 1);
  std::vector<MovingPiece> pieces;
  std::vector<int> order;
  for (int i = 0; i < 120; ++i) {
    Vec3 n;
    do n = Vec3(uni(rng), uni(rng), uni(rng));
    while (n.norm() < 0.1);
    SlicePlane pl = SlicePlane::through(100 * Vec3(uni(rng), uni(rng), uni(rng)), n);
    const double a = std::numbers::pi * uni(rng);
    pieces.push_back({pl, {rect(-50, -20, 50, 20)}, std::cos(a) * pl.u + std::sin(a) * pl.v});
    order.push_back(i);
  }
  auto t0 = std::chrono::steady_clock::now();
  auto c = insertion_collisions(pieces, order, kTau, kTol);
  double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::printf("120 random rectangles: %zu colliding pairs in %.1f ms\n", c.size(), ms);

  const Mesh box = shapes::cube(300.0, 4);
  WaffleOptions o;
  o.spacing_mm = 5;
  o.thickness_mm = kTau;
  const Structure s = waffle_structure(box, o);
  const auto regions = slit_regions(s, kTau);
  pieces.clear();
  order.clear();
  for (size_t i = 0; i < s.slices.size(); ++i) {
    const bool y_slice = std::abs(s.slices[i].plane.normal().y()) > 0.5;
    pieces.push_back({s.slices[i].plane, regions[i], y_slice ? Vec3(-Vec3::UnitZ()) : Vec3::Zero()});
    order.push_back(static_cast<int>(i));
  }
  t0 = std::chrono::steady_clock::now();
  c = insertion_collisions(pieces, order, kTau, kTol);
  ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::printf("waffle %zu slices, %zu joints: %zu colliding pairs in %.1f ms\n", s.slices.size(), s.joints.size(),
              c.size(), ms);
  EXPECT_TRUE(c.empty());
}

}  // namespace
}  // namespace fabkit::joinery
