// Field-aligned traces (joinery/traces.h) on a cylinder, whose curvature-aligned cross-field has
// closed-form streamlines: circles around the axis and straight lines along it.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <numbers>

#include "core/field/cross_field.h"
#include "core/shapes.h"
#include "core/spatial.h"
#include "joinery/traces.h"
#include "testing.h"

namespace fabkit::joinery {
namespace {


TEST(Traces, CylinderTracesAreCirclesAndAxialLines) {
  const double r = 20, height = 100;
  const int around = 48;
  const Mesh mesh = shapes::cylinder(r, height, around, 25, true);
  const Topology topo = build_topology(mesh);
  const CrossField field = compute_cross_field(mesh, topo);
  // A face on the side, half way up.
  int face = -1;
  for (int f = 0; f < mesh.num_faces() && face < 0; ++f) {
    const Tri& t = mesh.faces[f];
    const Vec3 c = (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) / 3.0;
    if (std::abs(c.z() - 0.5 * height) < 3 && std::abs(face_normal(mesh, f).z()) < 0.1) face = f;
  }
  ASSERT_GE(face, 0);
  int circles = 0, lines = 0;
  for (int arm : {0, 1}) {
    const Trace t = trace_from_face(mesh, topo, field.directions, face, arm);
    const Vec3 n = t.plane.normal();
    for (const Vec3& p : t.curve.points) EXPECT_NEAR((p - t.plane.origin).dot(n), 0.0, 1e-6);
    if (std::abs(n.z()) > 0.99) {
      // Around the axis: a closed loop, the regular polygon inscribed in the circle.
      ++circles;
      EXPECT_TRUE(t.closed);
      const double polygon = 2 * around * r * std::sin(std::numbers::pi / around);
      EXPECT_NEAR(t.length, polygon, 0.02 * polygon);
    } else {
      // Along the axis: at least the side's full height, in a plane through the axis.
      ++lines;
      EXPECT_LT(std::abs(n.z()), 0.01);
      EXPECT_GE(t.length, 0.97 * height);
      EXPECT_FALSE(t.closed);
    }
  }
  EXPECT_EQ(circles, 1);
  EXPECT_EQ(lines, 1);
}

TEST(Traces, RejectsBadArguments) {
  const Mesh mesh = shapes::icosphere(2, 10);
  const Topology topo = build_topology(mesh);
  const std::vector<Vec3> field(mesh.faces.size(), Vec3::UnitX());
  EXPECT_THROW(trace_from_face(mesh, topo, field, -1, 0), std::exception);
  EXPECT_THROW(trace_from_face(mesh, topo, field, 0, 2), std::exception);
  EXPECT_THROW(trace_from_face(mesh, topo, std::vector<Vec3>(3, Vec3::UnitX()), 0, 0), std::exception);
}

}  // namespace
}  // namespace fabkit::joinery

namespace fabkit::joinery {
namespace {

TEST(Traces, HandTracesFollowTheCrossField) {
  // A real scan (libcgal-demo hand, scaled to 400 mm): 150 traces from spread-out faces.
  const Mesh mesh = testing::load_model_scaled("hand", 400.0);
  const Topology topo = build_topology(mesh);
  const CrossField field = compute_cross_field(mesh, topo);
  TraceOptions options;
  options.max_plane_distance_mm = 2.0;
  const SpatialIndex index(mesh);
  int open = 0, closed = 0, segments = 0;
  double longest = 0, misalignment = 0;
  for (int k = 0; k < 150; ++k) {
    const int face = static_cast<int>((static_cast<long long>(k) * 7919) % mesh.num_faces());
    const Trace t = trace_from_face(mesh, topo, field.directions, face, k % 2, options);
    if (t.curve.points.empty()) continue;
    EXPECT_NEAR((t.start_point - t.plane.origin).norm(), 0.0, 1e-12);
    // The arc follows the field (§3.4.1): each segment's direction, in the plane of the face under
    // it, against the nearest arm of that face's cross (0° aligned, 45° the worst a cross allows;
    // 22.5° on average for directions that ignore the field).
    for (size_t i = 0; i + 1 < t.curve.points.size(); ++i) {
      const Vec3 mid = 0.5 * (t.curve.points[i] + t.curve.points[i + 1]);
      const ClosestPoint c = index.closest_point(mid);
      const Vec3 nf = face_normal(mesh, c.face);
      Vec3 d = t.curve.points[i + 1] - t.curve.points[i];
      d -= d.dot(nf) * nf;
      if (d.norm() < 1e-9) continue;
      const Vec3 arm = field.directions[c.face], other = nf.cross(arm);
      const double along = std::max(std::abs(d.normalized().dot(arm)), std::abs(d.normalized().dot(other)));
      misalignment += std::acos(std::min(1.0, along)) * 180.0 / std::numbers::pi;
      ++segments;
    }
    EXPECT_GT(t.length, 0.0);
    (t.closed ? closed : open) += 1;
    longest = std::max(longest, t.length);
  }
  EXPECT_GT(open + closed, 140);
  EXPECT_GT(longest, 100.0);  // some traces run along a finger or around the palm
  ASSERT_GT(segments, 1000);
  const double mean = misalignment / segments;
  std::printf("hand: %d open, %d closed traces, longest %.1f mm, mean misalignment %.1f deg\n", open, closed,
              longest, mean);
  EXPECT_LT(mean, 12.0);
}

}  // namespace
}  // namespace fabkit::joinery
