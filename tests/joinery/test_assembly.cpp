// Insertion planning (joinery/assembly.h) on a hand-built configuration where the least divergent
// slide is impossible, as on hand.off's S-shaped ribbons: piece P (plane y = 0) is a C-shaped
// ribbon whose lower bar crosses the joint line below its joint with H (plane x = 0). Sliding
// down onto H (the joint's direction, tried first) drags that lower bar through H's material
// above the joint; sliding up is free of H but passes through a third, unjoined piece X that
// stands below P. Clearing the collision with H would take the joint itself, so the fix has to
// come from the other direction: a clearance cut out of P where X sweeps through it (when that
// leaves P whole), or placing P before X (when it does not).
//
// Every verdict is checked independently of the planner: the final slit outlines are swept again
// with insertion_collisions (insertion.h), P must stay one part, and the joint's middle must still
// be material. Then the widened slit's area against the closed form of a rectangle's sweep, and
// pieces that their slits cut apart, split into one piece per part (split_cut_apart_pieces).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "joinery/assembly.h"
#include "plates.h"

namespace fabkit::joinery {
namespace {

constexpr double kTau = 3.0;

using testing::plane;
using testing::rect;

enum { kH = 0, kX = 1, kP = 2 };

// H: plane x = 0, y ∈ [−50, 50], z ∈ [0, 40]. P: plane y = 0, an upper bar z ∈ [0, 40], a lower
// bar z ∈ [−14, −6] (both x ∈ [−50, 50]) and a side bar x ∈ [30, 50] joining them. X: the
// horizontal plate z = −20 over x ∈ [x0, x1], y ∈ [−10, 10]; it meets neither H nor P where it
// stands (at z = −20 P has no material, and X stays clear of x = 0 or of H's z range).
// The joint P–H is the z axis over z ∈ [0, 40]; its direction is −z, so sliding P down is the
// first choice.
Structure c_ribbon(double x0, double x1) {
  Structure s;
  s.slices.resize(3);
  s.slices[kH] = {kH, plane(Vec3::Zero(), Vec3::UnitY(), Vec3::UnitZ()), {rect(-50, 0, 50, 40)}, -1, Vec3::Zero()};
  s.slices[kX] = {kX, plane(Vec3(0, 0, -20), Vec3::UnitX(), Vec3::UnitY()), {rect(x0, -10, x1, 10)}, -1, Vec3::Zero()};
  const Polygons2 c = polygon_union({rect(-50, 0, 50, 40), rect(30, -14, 50, 1), rect(-50, -14, 50, -6)}, {});
  s.slices[kP] = {kP, plane(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitZ()), c, -1, Vec3::Zero()};
  Joint j;
  j.a = kP;
  j.b = kH;
  j.start = Vec3(0, 0, 40);
  j.end = Vec3(0, 0, 0);
  j.direction = -Vec3::UnitZ();
  j.angle_rad = std::numbers::pi / 2;
  s.joints = {j};
  return s;
}

// P's final straight slide: its slit (20 mm, from the joint's middle out through the bar's edge)
// plus 2τ of lead-in; it is brought to the start of it freely (insertion.h, MovingPiece).
constexpr double kTravel = 20 + 2 * kTau;

// The independent check: every piece, with all its slits, slides in along its planned direction
// without passing through a standing piece, and P is one part that still holds its joint.
void expect_assembles(const Structure& s, const std::vector<int>& order) {
  const std::vector<Polygons2> cut = slit_regions(s, kTau);
  std::vector<MovingPiece> moving;
  for (size_t i = 0; i < s.slices.size(); ++i) moving.push_back({s.slices[i].plane, cut[i], s.slices[i].insertion});
  moving[kP].travel_mm = kTravel;
  EXPECT_TRUE(insertion_collisions(moving, order, kTau).empty());
  EXPECT_EQ(region_pieces(cut[kP]).size(), 1u);
  EXPECT_TRUE(region_contains(s.slices[kP].region, s.slices[kP].plane.to_2d(s.joints[0].middle())));
}

TEST(Assembly, TheLeastDivergentSlideDragsTheRibbonThroughItsOwnMate) {
  // Sanity check of the configuration: P sliding down (the first choice) hits H, sliding up it
  // hits X and only X.
  const Structure s = c_ribbon(-55, -40);
  for (const double sense : {-1.0, 1.0}) {
    Structure t = s;
    t.slices[kP].insertion = sense * Vec3::UnitZ();
    if (t.joints[0].direction.dot(t.slices[kP].insertion) < 0) {
      t.joints[0].direction = -t.joints[0].direction;
      std::swap(t.joints[0].start, t.joints[0].end);
    }
    const std::vector<Polygons2> c = slit_regions(t, kTau);
    std::vector<MovingPiece> moving;
    for (int i = 0; i < 3; ++i) moving.push_back({t.slices[i].plane, c[i], t.slices[i].insertion});
    moving[kP].travel_mm = kTravel;
    const std::vector<Collision> hits = insertion_collisions(moving, {kH, kX, kP}, kTau);
    ASSERT_EQ(hits.size(), 1u) << "sense " << sense;
    EXPECT_EQ(hits[0].other, sense < 0 ? kH : kX);
  }
}

TEST(Assembly, ClearanceCutAlongTheSecondDirectionWhenTheFirstHitsTheMate) {
  // X under the end of the lower bar: cutting what X sweeps through (x < −40, z < 7.5) leaves P
  // whole with its joint, so P slides up after the cut.
  Structure s = c_ribbon(-55, -40);
  const double area = signed_area(s.slices[kP].region);
  const std::vector<int> order = {kH, kX, kP};
  const InsertionPlan plan = plan_insertions(s, order, kTau, true);
  EXPECT_EQ(plan.blocked, 0);
  EXPECT_EQ(plan.clearance_cuts, 1);
  EXPECT_GT(s.slices[kP].insertion.z(), 0.9);  // up, not the first choice
  expect_assembles(s, order);
  // The cut takes the lower bar's end and the upper bar's corner below X's sweep: x ∈ [−50, −40]
  // of the lower bar (80 mm²) and of the upper bar up to z ≈ 7.5 (≈ 75 mm²), with 0.1 mm margins.
  const double removed = area - signed_area(s.slices[kP].region);
  EXPECT_GT(removed, 140.0);
  EXPECT_LT(removed, 200.0);
}

TEST(Assembly, ReorderingPlacesTheRibbonBeforeThePieceItsOtherDirectionHits) {
  // X under the middle of the lower bar: a clearance would cut the bar's left part off, so P is
  // blocked in this order; placing P before X (H, which it plugs onto, stays earlier) frees the
  // upward slide, and X, which plugs onto nothing, is then placed clear of P.
  Structure s = c_ribbon(-20, 20);
  std::vector<int> order = {kH, kX, kP};
  Structure fixed = s;
  EXPECT_EQ(plan_insertions(fixed, order, kTau, true).blocked, 1);
  const InsertionPlan plan = plan_insertions_reordering(s, order, kTau, 4);
  EXPECT_EQ(plan.blocked, 0);
  EXPECT_EQ(plan.reordered, 1);
  EXPECT_EQ(plan.clearance_cuts, 0);
  EXPECT_LT(std::find(order.begin(), order.end(), kP), std::find(order.begin(), order.end(), kX));
  EXPECT_LT(std::find(order.begin(), order.end(), kH), std::find(order.begin(), order.end(), kP));
  expect_assembles(s, order);
  EXPECT_DOUBLE_EQ(signed_area(s.slices[kP].region), signed_area(c_ribbon(-20, 20).slices[kP].region));
}

TEST(Assembly, BlockedPiecesSayWhy) {
  // With X under the middle and no reordering, P is blocked by collisions (not by its slits).
  Structure s = c_ribbon(-20, 20);
  const InsertionPlan plan = plan_insertions(s, {kH, kX, kP}, kTau, true);
  ASSERT_EQ(plan.blocked_pieces.size(), 1u);
  EXPECT_EQ(plan.blocked_pieces[0].piece, kP);
  EXPECT_EQ(plan.blocked_pieces[0].step, 2);
  EXPECT_FALSE(plan.blocked_pieces[0].cut_apart);
  ASSERT_FALSE(plan.collisions.empty());
  EXPECT_EQ(plan.collisions[0].other, kH);  // reported along the least divergent slide
}

// A widened slit (thesis Fig. 3.6) is the sweep of the other plate's band over the slide: the
// Minkowski sum of the w × ℓ slit rectangle with the segment t = (T + overshoot)·d, whose area is
// wℓ + |t|·(ℓ·|sin φ| + w·|cos φ|), φ the angle between d and the joint line.
TEST(Assembly, WidenedSlitSweepsOnlyAsFarAsTheSlide) {
  Structure s = c_ribbon(-55, -40);
  Slice& p = s.slices[kP];
  p.region = {rect(-50, 0, 50, 40)};  // the upper bar alone: the slit runs 20 mm from the middle up
  Joint j = s.joints[0];
  j.direction = Vec3::UnitZ();
  std::swap(j.start, j.end);
  const double area0 = signed_area(slit_rectangle(p, j, kTau));  // not widened: insertion zero
  const double l = 20 + 1.0, w = area0 / l;                     // overshoot 1 mm past the edge
  EXPECT_NEAR(w, kTau, 1e-3);
  const double phi = 30 * std::numbers::pi / 180;
  p.insertion = Vec3(std::sin(phi), 0, std::cos(phi));
  for (const double travel : {10.0, 25.0}) {
    p.travel_mm = travel;
    const double t = travel + 1.0;
    EXPECT_NEAR(signed_area(slit_rectangle(p, j, kTau)), w * l + t * (l * std::sin(phi) + w * std::cos(phi)), 1e-6)
        << "travel " << travel;
  }
  p.travel_mm = 0;  // unknown slide: swept out of the piece, farther than 100 mm
  EXPECT_GT(signed_area(slit_rectangle(p, j, kTau)), w * l + 100 * (l * std::sin(phi) + w * std::cos(phi)));
}

// A piece cut in two by its own widened slit: P slides down at 20° off its joint with H over an
// unknown length, so the slit's sweep runs on through the lower bar and cuts its left end off.
// That end holds P's joint with G (plane x = −30). K (plane z = −3, y ∈ [−20, −5]) joins G to a
// tab of H, so splitting P keeps the structure in one group.
Structure cut_apart_ribbon(bool bridge) {
  Structure s = c_ribbon(-55, -40);
  s.slices.resize(2);  // H and X; X is replaced by G
  const double a = 20 * std::numbers::pi / 180;
  Slice p = c_ribbon(-55, -40).slices[kP];
  p.insertion = Vec3(std::sin(a), 0, -std::cos(a));
  s.slices[kX] = {kX, plane(Vec3(-30, 0, 0), Vec3::UnitY(), Vec3::UnitZ()), {rect(-20, -20, 20, 0)}, -1, Vec3::Zero()};
  s.slices.push_back(p);
  Joint g;  // P plugs onto G along −z over the lower bar's height
  g.a = kP;
  g.b = kX;
  g.start = Vec3(-30, 0, -6);
  g.end = Vec3(-30, 0, -14);
  g.direction = -Vec3::UnitZ();
  g.angle_rad = std::numbers::pi / 2;
  s.joints.push_back(g);
  if (bridge) {
    s.slices[kH].region = polygon_union({rect(-50, 0, 50, 40), rect(-20, -5, -5, 0.5)}, {});
    s.slices.push_back({3, plane(Vec3(0, 0, -3), Vec3::UnitX(), Vec3::UnitY()), {rect(-40, -20, 10, -5)}, -1, Vec3::Zero()});
    for (const int head : {kH, kX}) {
      Joint k;  // K plugs onto H's tab and onto G, along y
      k.a = 3;
      k.b = head;
      k.start = Vec3(head == kH ? 0 : -30, -20, -3);
      k.end = Vec3(head == kH ? 0 : -30, -5, -3);
      k.direction = Vec3::UnitY();
      k.angle_rad = std::numbers::pi / 2;
      s.joints.push_back(k);
    }
  }
  return s;
}

TEST(Assembly, PiecesCutApartByTheirSlitsBecomeOnePiecePerPart) {
  Structure s = cut_apart_ribbon(true);
  ASSERT_EQ(region_pieces(slit_regions(s, kTau)[kP]).size(), 2u);
  std::vector<int> order = {kH, kX, 3, kP};
  const double area = signed_area(slit_regions(s, kTau)[kP]);
  const CutApartSplit split = split_cut_apart_pieces(s, order, kTau);
  EXPECT_EQ(split.split, 1);
  EXPECT_EQ(split.dropped, 0);
  ASSERT_EQ(s.slices.size(), 5u);
  // The two parts take P's place at the end of the order; their joints: H with the upper bar
  // (which holds the joint's middle, z = 20), G with the lower bar's left end (x = −30).
  ASSERT_EQ(order.size(), 5u);
  EXPECT_EQ(std::vector<int>(order.begin(), order.begin() + 2), (std::vector<int>{kH, kX}));
  EXPECT_NEAR(std::abs(s.slices[order[2]].plane.normal().z()), 1.0, 1e-12);  // K, renumbered after the parts
  const std::vector<Polygons2> cut = slit_regions(s, kTau);
  double parts_area = 0;
  for (const int q : {order[3], order[4]}) {
    EXPECT_EQ(region_pieces(cut[q]).size(), 1u);
    parts_area += signed_area(cut[q]);
    int joints = 0;
    for (const Joint& j : s.joints)
      if (j.a == q) {
        ++joints;
        const Vec2 x = s.slices[q].plane.to_2d(j.middle());
        EXPECT_TRUE(x.y() > 0 ? j.b == kH : j.b == kX) << "part " << q << " holds the joint at " << x.transpose();
        EXPECT_NEAR(x.x(), j.b == kH ? 0 : -30, 1e-9);
      }
    EXPECT_EQ(joints, 1);
  }
  EXPECT_NEAR(parts_area, area, 1e-6);  // nothing lost: the parts are the cut piece
  EXPECT_EQ(s.joints.size(), 4u);
}

TEST(Assembly, ASplitThatWouldCutTheStructureInTwoIsNotMade) {
  // Without K, P is the only link between H and G: its parts would fall into two groups.
  Structure s = cut_apart_ribbon(false);
  ASSERT_EQ(region_pieces(slit_regions(s, kTau)[kP]).size(), 2u);
  std::vector<int> order = {kH, kX, kP};
  const CutApartSplit split = split_cut_apart_pieces(s, order, kTau);
  EXPECT_EQ(split.split, 0);
  EXPECT_EQ(s.slices.size(), 3u);
  EXPECT_EQ(order, (std::vector<int>{kH, kX, kP}));
}

}  // namespace
}  // namespace fabkit::joinery
