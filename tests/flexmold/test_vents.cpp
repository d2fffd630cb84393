// Casting orientation and air vents (flexmold/vents.h, thesis §4.3.1): maxima counted on shapes
// whose maxima are known (box top face, sphere, flat torus ring, two bumps), the orientation
// checked against a brute-force count over the same directions, and the shaking cover's effect.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>

#include "core/error.h"
#include "core/shapes.h"
#include "flexmold/vents.h"

namespace fabkit::flexmold {
namespace {

// A sphere of radius R with two Gaussian bumps at ±40° from +z in the xz plane: radially
// displaced, so still closed and embedded; along +z it has exactly two maxima (the bump tops),
// separated by a saddle on the z axis.
Mesh two_bumps(double radius = 30) {
  Mesh m = shapes::icosphere(4, 1.0);
  const double s = std::sin(40 * std::numbers::pi / 180), c = std::cos(40 * std::numbers::pi / 180);
  const Vec3 b1(s, 0, c), b2(-s, 0, c);
  for (Vec3& p : m.positions) {
    const Vec3 u = p.normalized();
    const double g = std::exp(-(u - b1).squaredNorm() / 0.15) + std::exp(-(u - b2).squaredNorm() / 0.15);
    p = radius * (1 + 0.8 * g) * u;
  }
  return m;
}

TEST(Vents, SphereDirectionsAreUnitAndSpread) {
  const auto dirs = sphere_directions(256);
  ASSERT_EQ(dirs.size(), 256u);
  Vec3 sum = Vec3::Zero();
  double closest = 2;
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    EXPECT_NEAR(dirs[i].norm(), 1.0, 1e-12);
    sum += dirs[i];
    for (std::size_t j = 0; j < i; ++j) closest = std::min(closest, (dirs[i] - dirs[j]).norm());
  }
  EXPECT_LT(sum.norm() / 256, 0.01);  // balanced over the sphere
  // Even spread: the nearest pair is not much closer than the mean spacing √(4π/n).
  EXPECT_GT(closest, 0.5 * std::sqrt(4 * std::numbers::pi / 256));
  EXPECT_THROW(sphere_directions(0), InputError);
}

TEST(Vents, RotationToZ) {
  for (const Vec3& up : {Vec3(0, 0, 1), Vec3(0, 0, -1), Vec3(1, 2, 3), Vec3(0.3, -1, -0.2)}) {
    const Eigen::Matrix3d r = rotation_to_z(up);
    EXPECT_LT((r * up.normalized() - Vec3::UnitZ()).norm(), 1e-12);
    EXPECT_LT((r * r.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  }
}

TEST(Vents, BoxTopFaceIsOneMaximumRegion) {
  const Mesh box = shapes::cube(10, 4);
  const HeightAnalysis analysis(box);
  const auto top = analysis.maxima(Vec3::UnitZ());
  ASSERT_EQ(top.size(), 1u);
  EXPECT_EQ(top[0].region.size(), 25u);  // the 5 × 5 vertices of the top face
  EXPECT_NEAR(top[0].height, 10, 1e-12);
  EXPECT_NEAR(box.positions[top[0].vertex].x(), 5, 1e-9);  // representative: the face centre
  EXPECT_NEAR(box.positions[top[0].vertex].y(), 5, 1e-9);
  // Any tilted direction: one maximum, the corner farthest along it.
  const Vec3 tilted(0.3, -0.2, 1);
  const auto corner = analysis.maxima(tilted);
  ASSERT_EQ(corner.size(), 1u);
  EXPECT_EQ(corner[0].region.size(), 1u);
  EXPECT_LT((box.positions[corner[0].vertex] - Vec3(10, 0, 10)).norm(), 1e-9);
}

TEST(Vents, SphereHasOneMaximumInEveryDirection) {
  const Mesh sphere = shapes::icosphere(3, 30);
  const HeightAnalysis analysis(sphere);
  for (const Vec3& up : sphere_directions(200)) {
    const auto maxima = analysis.maxima(up);
    ASSERT_EQ(maxima.size(), 1u);
    double best = -1e9;
    for (const Vec3& p : sphere.positions) best = std::max(best, up.dot(p));
    EXPECT_NEAR(maxima[0].height, best, 1e-9);  // the top
  }
}

TEST(Vents, FlatTorusMaximaFormOneRing) {
  const int nu = 48, nv = 24;  // nv divisible by 4: a vertex ring lies exactly on the top circle
  const Mesh torus = shapes::torus(20, 5, nu, nv);
  const HeightAnalysis analysis(torus);
  const auto maxima = analysis.maxima(Vec3::UnitZ());
  ASSERT_EQ(maxima.size(), 1u);
  EXPECT_EQ(maxima[0].region.size(), static_cast<std::size_t>(nu));
  for (int v : maxima[0].region) {
    EXPECT_NEAR(torus.positions[v].z(), 5, 1e-9);
    EXPECT_NEAR(torus.positions[v].head<2>().norm(), 20, 1e-9);
  }
  // With the shaking cone the ring needs a single vent.
  EXPECT_EQ(analysis.shaking_cover(Vec3::UnitZ(), maxima, 10 * std::numbers::pi / 180).size(), 1u);
}

TEST(Vents, TwoBumpsHaveTwoMaximaAndShakingMergesThem) {
  const Mesh m = two_bumps();
  const HeightAnalysis analysis(m);
  const auto maxima = analysis.maxima(Vec3::UnitZ());
  ASSERT_EQ(maxima.size(), 2u);
  // One on each bump, mirror images of each other.
  const Vec3 a = m.positions[maxima[0].vertex], b = m.positions[maxima[1].vertex];
  EXPECT_LT(a.x() * b.x(), 0);
  EXPECT_NEAR(maxima[0].height, maxima[1].height, 0.5);
  // No shaking: each bump's flank drains only to its own top, so both vents are needed.
  EXPECT_EQ(analysis.shaking_cover(Vec3::UnitZ(), maxima, 0).size(), 2u);
  // Tilting by 60° lets the air cross the saddle between the bumps: one vent covers all.
  const auto merged = analysis.shaking_cover(Vec3::UnitZ(), maxima, 60 * std::numbers::pi / 180);
  EXPECT_EQ(merged.size(), 1u);
  EXPECT_THROW(analysis.shaking_cover(Vec3::UnitZ(), maxima, 2.0), InputError);
}

// The cover is a set of the direction's maxima, at least one and at most all of them; near +z the
// 60° cone lets the air of one bump cross the saddle to the other, so one vent serves both.
TEST(Vents, ShakingCoverPicksDistinctMaximaAndMergesTheBumpsNearUp) {
  const Mesh m = two_bumps();
  const HeightAnalysis analysis(m);
  int near_up = 0;
  for (const Vec3& up : sphere_directions(40)) {
    const auto maxima = analysis.maxima(up);
    ASSERT_GE(maxima.size(), 1u);
    for (double deg : {0.0, 10.0, 60.0}) {
      const auto kept = analysis.shaking_cover(up, maxima, deg * std::numbers::pi / 180);
      const std::set<int> distinct(kept.begin(), kept.end());
      EXPECT_EQ(distinct.size(), kept.size());
      EXPECT_GE(kept.size(), 1u);
      EXPECT_LE(kept.size(), maxima.size());
      for (int k : kept) EXPECT_TRUE(k >= 0 && k < static_cast<int>(maxima.size())) << k;
      if (deg == 60.0 && up.z() > std::cos(20 * std::numbers::pi / 180)) {
        EXPECT_EQ(kept.size(), 1u) << "up " << up.transpose();
        ++near_up;
      }
    }
  }
  EXPECT_GE(near_up, 1);
}

// S_v straight from §4.3.1, by a plain search: the vertices connected to v above its downward
// cone of aperture π − 2α.
std::vector<char> shaking_region(const Mesh& m, const std::vector<std::vector<int>>& ring, int v,
                                 const Vec3& up, double alpha) {
  std::vector<char> in(m.num_vertices(), 0);
  std::vector<int> stack{v};
  in[v] = 1;
  while (!stack.empty()) {
    const int x = stack.back();
    stack.pop_back();
    for (int y : ring[x]) {
      const Vec3 d = m.positions[y] - m.positions[v];
      if (in[y] || up.dot(d) < -std::sin(alpha) * d.norm() - 1e-9) continue;
      in[y] = 1;
      stack.push_back(y);
    }
  }
  return in;
}

TEST(Vents, ShakingCoverCoversEveryVertex) {
  // Every vertex with a maximum in its region S_v must have a kept one there; checked on a
  // coarse bumpy shape (several maxima in tilted directions) with an independent search.
  Mesh m = shapes::icosphere(3, 1.0);
  for (Vec3& p : m.positions) {
    const Vec3 u = p.normalized();
    p = 30 * (1 + 0.15 * std::sin(5 * u.x()) * std::cos(4 * u.y()) + 0.1 * std::sin(7 * u.z())) * u;
  }
  const HeightAnalysis analysis(m);
  std::vector<std::vector<int>> ring(m.num_vertices());
  for (const Tri& t : m.faces)
    for (int k = 0; k < 3; ++k) ring[t[k]].push_back(t[(k + 1) % 3]);
  for (const Vec3& up : sphere_directions(3)) {
    for (double deg : {0.0, 10.0, 25.0}) {
      const auto maxima = analysis.maxima(up);
      const auto kept = analysis.shaking_cover(up, maxima, deg * std::numbers::pi / 180);
      ASSERT_GE(maxima.size(), 1u);
      EXPECT_LE(kept.size(), maxima.size());
      for (int v = 0; v < m.num_vertices(); ++v) {
        const auto region = shaking_region(m, ring, v, up, deg * std::numbers::pi / 180);
        bool drained = false, covered = false;
        for (const HeightMaximum& h : maxima)
          for (int w : h.region) drained = drained || region[w];
        for (int k : kept)
          for (int w : maxima[k].region) covered = covered || region[w];
        EXPECT_TRUE(covered || !drained) << "vertex " << v << " at " << deg << "°";
      }
    }
  }
}

TEST(Vents, PlanPicksTheFewestMaximaOverTheSampledDirections) {
  const Mesh m = two_bumps();
  VentOptions options;
  options.directions = 200;
  const VentPlan plan = plan_vents(m, options);
  ASSERT_EQ(plan.directions.size(), 200u);
  ASSERT_EQ(plan.maxima_count.size(), 200u);
  // Brute force over the same directions.
  const HeightAnalysis analysis(m);
  int fewest = 1 << 30;
  for (std::size_t i = 0; i < plan.directions.size(); ++i) {
    const int count = static_cast<int>(analysis.maxima(plan.directions[i]).size());
    EXPECT_EQ(count, plan.maxima_count[i]);
    fewest = std::min(fewest, count);
  }
  EXPECT_EQ(plan.maxima_count[plan.direction], fewest);
  EXPECT_EQ(fewest, 1);  // seen from the side, only one bump top traps air
  EXPECT_EQ(plan.maxima.size(), 1u);
  EXPECT_LT((plan.up - plan.directions[plan.direction]).norm(), 1e-15);
  ASSERT_EQ(plan.vents.size(), 1u);
  EXPECT_EQ(plan.pour, plan.vents[0]);
}

TEST(Vents, PourHoleIsTheHighestKeptMaximum) {
  VentOptions options;
  options.shaking_angle_deg = 0;
  for (const Mesh& m : {two_bumps(), shapes::torus(20, 5, 40, 18), shapes::genus_slab(2, 2)}) {
    const VentPlan plan = plan_vents(m, options);
    ASSERT_FALSE(plan.vents.empty());
    ASSERT_GE(plan.pour, 0);
    EXPECT_NE(std::find(plan.vents.begin(), plan.vents.end(), plan.pour), plan.vents.end());
    for (int v : plan.vents) EXPECT_GE(plan.maxima[plan.pour].height, plan.maxima[v].height);
  }
}

TEST(Vents, BadInputIsRejected) {
  VentOptions options;
  options.shaking_angle_deg = 95;
  EXPECT_THROW(plan_vents(shapes::icosphere(1), options), InputError);
  EXPECT_THROW(plan_vents(Mesh{}), InputError);
}

}  // namespace
}  // namespace fabkit::flexmold
