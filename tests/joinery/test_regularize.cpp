// Global regularization (joinery/regularize.h, thesis §3.4.5) on a capped cylinder: rings
// z = const placed unevenly and one loop through the axis crossing them all. Checked against
// invariants nobody here wrote: the rings only translate (plane normals, hence every plane angle
// and perfect fit, unchanged), the same pairs still cross, the intersections stay more than r
// apart, and the spacing of the intersections along the axial loop becomes more even.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/shapes.h"
#include "joinery/regularize.h"

namespace fabkit::joinery {
namespace {

Trace loop_trace(const Mesh& mesh, const Topology& topology, const SlicePlane& plane) {
  Trace t;
  t.plane = plane;
  t.closed = true;
  const Polygons2 section = cross_section(mesh, topology, plane);
  EXPECT_EQ(section.size(), 1u);
  for (const Vec2& q : section[0]) t.curve.points.push_back(plane.to_3d(q));
  t.curve.closed = true;
  t.start_point = t.curve.points[0];
  t.length = polyline_length(t.curve);
  return t;
}

double cv(const std::vector<double>& v) {
  double mean = 0, var = 0;
  for (double x : v) mean += x;
  mean /= v.size();
  for (double x : v) var += (x - mean) * (x - mean);
  return std::sqrt(var / v.size()) / mean;
}

TEST(Regularize, UnevenRingsOnACylinderMoveTowardsEvenSpacing) {
  const Mesh mesh = shapes::cylinder(20.0, 200.0, 64, 100, true);
  const Topology topology = build_topology(mesh);
  Sampling s;
  // The axial loop first (plane x = 0), then rings at uneven heights.
  s.traces.push_back(loop_trace(mesh, topology, SlicePlane::through(Vec3(0, 0, 100), Vec3::UnitX())));
  const std::vector<double> heights = {30, 50, 60, 120, 170};
  for (double z : heights) s.traces.push_back(loop_trace(mesh, topology, SlicePlane::through(Vec3(0, 0, z), Vec3::UnitZ())));
  const double tol = 1.0;
  const double before = cv(intersection_spacings(s.traces, tol));
  const auto gaps = [&](const Sampling& x) {
    std::vector<double> z;
    for (size_t k = 1; k < x.traces.size(); ++k) z.push_back(x.traces[k].plane.origin.z());
    std::sort(z.begin(), z.end());
    std::vector<double> g;
    for (size_t k = 0; k + 1 < z.size(); ++k) g.push_back(z[k + 1] - z[k]);
    return g;
  };
  const double gaps_before = cv(gaps(s));
  std::vector<Vec3> normals;
  for (const Trace& t : s.traces) normals.push_back(t.plane.normal());
  RegularizeOptions o;
  o.radius_mm = 8.0;
  o.crossing_tol_mm = tol;
  o.max_passes = 20;
  const RegularizeResult r = regularize_traces(mesh, topology, s, o);
  EXPECT_GT(r.moves, 0);
  EXPECT_NEAR(r.spacing_cv_before, before, 1e-12);
  EXPECT_LT(r.spacing_cv_after, r.spacing_cv_before);
  EXPECT_LT(cv(gaps(s)), gaps_before);  // the ring heights themselves are more even
  // Translations only: every normal unchanged.
  for (size_t k = 0; k < s.traces.size(); ++k) EXPECT_NEAR((s.traces[k].plane.normal() - normals[k]).norm(), 0.0, 1e-12);
  // Every ring still crosses the axial loop twice and nothing else; intersections > r apart.
  EXPECT_EQ(s.intersections.size(), 2 * heights.size());
  for (size_t i = 0; i < s.intersections.size(); ++i)
    for (size_t j = i + 1; j < s.intersections.size(); ++j)
      EXPECT_GT((s.intersections[i].point - s.intersections[j].point).norm(), o.radius_mm);
  // Rings stay inside the cylinder's height.
  for (size_t k = 1; k < s.traces.size(); ++k) {
    EXPECT_GT(s.traces[k].plane.origin.z(), 0.0);
    EXPECT_LT(s.traces[k].plane.origin.z(), 200.0);
  }
}

TEST(Regularize, RetraceFollowsAMovedPlane) {
  const Mesh mesh = shapes::cylinder(20.0, 200.0, 64, 100, true);
  const Topology topology = build_topology(mesh);
  const Trace ring = loop_trace(mesh, topology, SlicePlane::through(Vec3(0, 0, 50), Vec3::UnitZ()));
  SlicePlane moved = ring.plane;
  moved.origin.z() += 7.0;
  const Trace t = retrace(mesh, topology, ring, moved);
  ASSERT_TRUE(t.closed);
  // A circle of radius 20 (inscribed 64-gon perimeter), at the new height.
  EXPECT_NEAR(t.length, 64 * 2 * 20 * std::sin(std::numbers::pi / 64), 1e-6);
  for (const Vec3& p : t.curve.points) EXPECT_NEAR(p.z(), 57.0, 1e-9);
}

}  // namespace
}  // namespace fabkit::joinery
