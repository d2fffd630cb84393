// Greedy field-aligned sampling (joinery/sampling.h): the selected traces satisfy the thesis's
// distribution and stability constraints, checked independently of the sampler (plane angles from
// the planes, geodesic distances by separate heat solves, connectivity by union–find).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <numeric>

#include "core/field/cross_field.h"
#include "core/shapes.h"
#include "joinery/sampling.h"
#include "testing.h"

namespace fabkit::joinery {
namespace {


int nearest_vertex(const Mesh& m, const Vec3& p) {
  int best = 0;
  for (int v = 1; v < m.num_vertices(); ++v)
    if ((m.positions[v] - p).squaredNorm() < (m.positions[best] - p).squaredNorm()) best = v;
  return best;
}

void check_constraints(const Mesh& mesh, const Sampling& s, double r, double delta) {
  ASSERT_GE(s.traces.size(), 3u);
  const HeatGeodesicSolver geo(mesh);
  // Stability: every trace after the first meets an earlier one at a plane angle within δ of 90°.
  std::vector<int> parent(s.traces.size());
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (size_t t = 1; t < s.traces.size(); ++t) {
    bool fit = false;
    for (const auto& m : s.intersections) {
      if (m.a != static_cast<int>(t) || m.b >= m.a) continue;
      const double angle =
          std::acos(std::min(1.0, std::abs(s.traces[m.a].plane.normal().dot(s.traces[m.b].plane.normal()))));
      fit = fit || angle >= std::numbers::pi / 2 - delta - 1e-9;
      parent[find(m.a)] = find(m.b);
    }
    EXPECT_TRUE(fit) << "trace " << t;
  }
  int roots = 0;
  for (size_t t = 0; t < s.traces.size(); ++t) roots += find(static_cast<int>(t)) == static_cast<int>(t);
  EXPECT_EQ(roots, 1);
  // Intersections pairwise farther than r (geodesic, measured between the nearest vertices: the
  // slack is 3 % of r for the heat method plus how far each point is from its vertex).
  for (size_t i = 0; i < s.intersections.size(); ++i) {
    const Vec3& pi = s.intersections[i].point;
    const int vi = nearest_vertex(mesh, pi);
    const Eigen::VectorXd d = geo.distance(vi);
    for (size_t j = i + 1; j < s.intersections.size(); ++j) {
      const Vec3& pj = s.intersections[j].point;
      const int vj = nearest_vertex(mesh, pj);
      const double slack = 0.03 * r + (mesh.positions[vi] - pi).norm() + (mesh.positions[vj] - pj).norm();
      EXPECT_GT(d[vj], r - slack) << i << " " << j;
    }
  }
}

TEST(Sampling, SphereTracesAreSpreadStableAndConnected) {
  const Mesh mesh = shapes::icosphere(4, 50.0);
  const Topology topo = build_topology(mesh);
  const CrossField field = compute_cross_field(mesh, topo);
  const HeatGeodesicSolver geo(mesh);
  SamplingOptions o;
  o.radius_mm = 25;
  o.trace.max_plane_distance_mm = 1.0;
  o.face_stride = 3;
  const Sampling s = sample_traces(mesh, topo, field.directions, geo, o);
  std::printf("sphere: %d candidates, %zu traces, %zu intersections\n", s.candidates, s.traces.size(),
              s.intersections.size());
  check_constraints(mesh, s, o.radius_mm, o.delta_rad);
}

// hand at 400 mm with its cross-field and the CLI's default sampling options (r = 5 % of the
// bounding-box diagonal).
struct HandSetup {
  Mesh mesh = testing::load_model_scaled("hand", 400.0);
  Topology topo = build_topology(mesh);
  CrossField field = compute_cross_field(mesh, topo);
  SamplingOptions options() const {
    Vec3 lo = mesh.positions[0], hi = lo;
    for (const Vec3& p : mesh.positions) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const double diagonal = (hi - lo).norm();
    SamplingOptions o;
    o.radius_mm = 0.05 * diagonal;
    o.trace.max_plane_distance_mm = 0.01 * diagonal;
    o.face_stride = std::max(1, mesh.num_faces() / 3000);
    return o;
  }
};

TEST(Sampling, HandAtFivePercentOfTheDiagonal) {
  const HandSetup h;
  const Mesh& mesh = h.mesh;
  const auto t0 = std::chrono::steady_clock::now();
  const HeatGeodesicSolver geo(mesh);
  const SamplingOptions o = h.options();
  const auto& topo = h.topo;
  const auto& field = h.field;
  const Sampling s = sample_traces(mesh, topo, field.directions, geo, o);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("hand: %d faces, %d candidates, %zu traces, %zu intersections in %.2f s\n", mesh.num_faces(),
              s.candidates, s.traces.size(), s.intersections.size(), seconds);
  check_constraints(mesh, s, o.radius_mm, o.delta_rad);
}

TEST(Sampling, RigidSubstructuresAlsoCountAsStable) {
  // §3.4.3: a slice is also stable when locked in a triangle or a four-cycle of slices whose
  // intersection lines are pairwise non-parallel. Checked from the placed traces alone.
  const HandSetup h;
  const Mesh& mesh = h.mesh;
  const HeatGeodesicSolver geo(mesh);
  SamplingOptions o = h.options();
  const auto& topo = h.topo;
  const auto& field = h.field;
  const Sampling plain = sample_traces(mesh, topo, field.directions, geo, o);
  o.rigid_substructures = true;
  const Sampling s = sample_traces(mesh, topo, field.directions, geo, o);
  std::printf("hand: %zu traces with perfect fits only, %zu with rigid substructures (%d fit, %d triangle, %d four-cycle)\n",
              plain.traces.size(), s.traces.size(), s.stable_by_fit, s.stable_by_triangle, s.stable_by_four_cycle);
  EXPECT_EQ(s.stable_by_fit + s.stable_by_triangle + s.stable_by_four_cycle, static_cast<int>(s.traces.size()) - 1);
  EXPECT_GE(s.traces.size(), plain.traces.size());
  const int n = static_cast<int>(s.traces.size());
  std::vector<std::vector<char>> meets(n, std::vector<char>(n, 0));
  for (const auto& m : s.intersections) meets[m.a][m.b] = meets[m.b][m.a] = 1;
  const auto normal = [&](int i) { return s.traces[i].plane.normal(); };
  const auto line = [&](int i, int j) { return Vec3(normal(i).cross(normal(j)).normalized()); };
  const auto apart = [&](const std::vector<Vec3>& lines) {
    for (size_t x = 0; x < lines.size(); ++x)
      for (size_t y = x + 1; y < lines.size(); ++y)
        if (std::acos(std::min(1.0, std::abs(lines[x].dot(lines[y])))) < o.delta_rad) return false;
    return true;
  };
  for (int t = 1; t < n; ++t) {
    bool stable = false;
    for (int j = 0; j < t && !stable; ++j)
      stable = meets[t][j] && std::acos(std::min(1.0, std::abs(normal(t).dot(normal(j))))) >= std::numbers::pi / 2 - o.delta_rad - 1e-9;
    for (int j = 0; j < t && !stable; ++j)
      for (int k = j + 1; k < t && !stable; ++k) {
        if (!meets[t][j] || !meets[t][k]) continue;
        stable = meets[j][k] && apart({line(t, j), line(t, k), line(j, k)});
        for (int l = 0; l < t && !stable; ++l)
          stable = l != j && l != k && meets[j][l] && meets[k][l] && apart({line(t, j), line(j, l), line(l, k), line(k, t)});
      }
    EXPECT_TRUE(stable) << "trace " << t;
  }
}

}  // namespace
}  // namespace fabkit::joinery
