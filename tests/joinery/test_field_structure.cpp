// From traces to an assemblable structure (joinery/field_structure.h), on the configuration of
// thesis Fig. 3.11 / §3.5: three mutually orthogonal ring ribbons on a sphere, each meeting the
// other two twice, which cannot be assembled as they are (closed rings cannot interlock twice).
// After the splits: at most one ribbon is still a whole ring (the thesis: "leaving only one
// annular ribbon"), every pair of pieces meets once, and every insertion of the computed order
// sweeps free of the standing pieces. Checked from the geometry of the result (joints found
// again, the independent sweep of insertion.h), not from the code's own counters.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numeric>

#include "core/shapes.h"
#include "joinery/assembly.h"
#include "joinery/field_structure.h"
#include "joinery/isoperimetric.h"

namespace fabkit::joinery {
namespace {

Sampling three_rings(const Mesh& mesh, const Topology& topology) {
  Sampling s;
  for (int axis = 0; axis < 3; ++axis) {
    const Vec3 n = Vec3::Unit(axis);
    Trace t;
    t.plane = SlicePlane::through(Vec3::Zero(), n);
    const Polygons2 section = cross_section(mesh, topology, t.plane);
    EXPECT_EQ(section.size(), 1u);
    for (const Vec2& q : section[0]) t.curve.points.push_back(t.plane.to_3d(q));
    t.closed = true;
    t.start_point = t.curve.points[0];
    s.traces.push_back(t);
  }
  return s;
}

bool has_hole(const Polygons2& region) {
  for (const Polygon2& ring : region)
    if (signed_area(ring) < 0) return true;
  return false;
}

TEST(FieldStructure, ThreeOrthogonalRingsAreSplitUntilAtMostOneRingRemains) {
  const Mesh mesh = shapes::icosphere(4, 100.0);
  const Topology topology = build_topology(mesh);
  const Sampling sampling = three_rings(mesh, topology);
  FieldStructureOptions o;
  o.depth_mm = 15;
  o.thickness_mm = 3;
  o.graph.sinks.tries = 200;
  const FieldStructure fs = build_field_structure(mesh, topology, sampling, o, 1.0);
  const Structure& s = fs.structure;
  // Before: 3 pairs × 2 segments. Every pair of rings met twice, so at least 3 carvings.
  EXPECT_GE(fs.double_removed, 3);
  int rings = 0;
  for (const Slice& p : s.slices) rings += has_hole(p.region);
  EXPECT_LE(rings, 1);
  EXPECT_GE(s.slices.size(), 4u);  // "decomposed into at least four pieces" (§3.5)
  // One segment per pair of pieces, found again from the pieces' geometry.
  std::map<std::pair<int, int>, int> pairs;
  for (size_t i = 0; i < s.slices.size(); ++i)
    for (size_t j = i + 1; j < s.slices.size(); ++j) {
      const auto joints = slice_joints(s.slices[i], s.slices[j], o.min_joint_mm);
      EXPECT_LE(joints.size(), 1u) << "pieces " << i << ", " << j;
      if (!joints.empty()) pairs[{static_cast<int>(i), static_cast<int>(j)}] = 1;
    }
  EXPECT_EQ(pairs.size(), s.joints.size());
  // Connected through its joints, acyclic, and the order puts every head before its tails.
  std::vector<int> parent(s.slices.size());
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const Joint& j : s.joints) parent[find(j.a)] = find(j.b);
  for (size_t i = 0; i < s.slices.size(); ++i) EXPECT_EQ(find(static_cast<int>(i)), find(0));
  ASSERT_EQ(fs.order.size(), s.slices.size());
  std::vector<int> step(s.slices.size());
  for (size_t k = 0; k < fs.order.size(); ++k) step[fs.order[k]] = static_cast<int>(k);
  for (const Joint& j : s.joints) EXPECT_GT(step[j.a], step[j.b]) << "piece " << j.a << " plugs onto a later one";
  // Every piece keeps a joint, and the remaining segments all touch the sphere (proper).
  std::vector<int> joints_of(s.slices.size(), 0);
  for (const Joint& j : s.joints) {
    ++joints_of[j.a];
    ++joints_of[j.b];
    EXPECT_NEAR(std::max(j.start.norm(), j.end.norm()), 100.0, 1.5);
  }
  for (int c : joints_of) EXPECT_GE(c, 1);
  EXPECT_GT(fs.isoperimetric_number, 0.0);
  // The order can be built with straight insertions: each piece slides in without passing
  // through a standing one.
  Structure built = s;
  const InsertionPlan plan = plan_insertions(built, fs.order, o.thickness_mm, true);
  EXPECT_EQ(plan.blocked, 0);
  const std::vector<Polygons2> cut = slit_regions(built, o.thickness_mm);
  std::vector<MovingPiece> moving;
  for (size_t i = 0; i < built.slices.size(); ++i) moving.push_back({built.slices[i].plane, cut[i], built.slices[i].insertion});
  EXPECT_TRUE(insertion_collisions(moving, fs.order, o.thickness_mm).empty());
  for (const Polygons2& r : cut) EXPECT_EQ(region_pieces(r).size(), 1u);  // slits cut nothing apart
}

TEST(FieldStructure, IntersectionGraphOfTheUnsplitRingsIsTheOctahedron) {
  // §3.5.2: nodes = intersections, arcs = consecutive intersections along a ribbon. Three great
  // rings cross at the 6 axis points and each ring runs through 4 of them: the octahedron's edge
  // graph, 12 arcs, all degrees 4 (the thesis's four-ring example of Fig. 3.14 gives the
  // cuboctahedron the same way).
  const Mesh mesh = shapes::icosphere(4, 100.0);
  const Topology topology = build_topology(mesh);
  const Sampling sampling = three_rings(mesh, topology);
  Structure s;
  std::vector<Polygon2> curves;
  std::vector<char> closed;
  for (int i = 0; i < 3; ++i) {
    Slice sl;
    sl.id = i;
    sl.source = i;
    sl.plane = sampling.traces[i].plane;
    Polygon2 c;
    for (const Vec3& p : sampling.traces[i].curve.points) c.push_back(sl.plane.to_2d(p));
    sl.region = ribbon_region(cross_section(mesh, topology, sl.plane), c, true, 15.0);
    curves.push_back(c);
    closed.push_back(1);
    s.slices.push_back(sl);
  }
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j)
      for (const Joint& jt : slice_joints(s.slices[i], s.slices[j], 6.0)) s.joints.push_back(jt);
  ASSERT_EQ(s.joints.size(), 6u);  // 3 pairs × 2 crossings
  for (Joint& j : s.joints)
    if (j.end.norm() > j.start.norm()) std::swap(j.start, j.end);
  const auto arcs = intersection_graph(s, curves, closed, std::vector<char>(3, 1));
  EXPECT_EQ(arcs.size(), 12u);
  std::vector<int> degree(6, 0);
  for (const auto& a : arcs) ++degree[a[0]], ++degree[a[1]];
  for (int d : degree) EXPECT_EQ(d, 4);
  // Octahedron: the best U is a face triangle, 3 nodes with 6 boundary arcs: h = 2.
  EXPECT_NEAR(isoperimetric_number(6, arcs).value, 2.0, 1e-12);
}

}  // namespace
}  // namespace fabkit::joinery
