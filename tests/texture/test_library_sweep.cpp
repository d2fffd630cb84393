// The geometry sweeps of thesis §5.3 steps 1 and 4 (texture/library_sweep.h): variants lie on
// the grid, are admissible and distinct, the same on every call, and the whole grid is visited
// when it is small; homogenized points respect the Voigt bound E ≤ φ E_b; the thick- and
// thin-bar grids of the fine sweep give stiffer and softer solids than each other (more
// material in the same cell never softens it).
#include "texture/library_sweep.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "texture/admissible.h"
#include "texture/pattern_gradient.h"

namespace fabkit::texture {
namespace {

const Enumeration& topologies() {
  static const Enumeration e = enumerate_topologies();
  return e;
}

const EnumeratedTopology& first_where(bool (*pred)(const EnumeratedTopology&)) {
  for (const EnumeratedTopology& t : topologies().topologies)
    if (pred(t)) return t;
  throw std::runtime_error("no such topology");
}

int offset_dofs(const EnumeratedTopology& t) {
  int d = 0;
  for (int n : t.node_orbits) d += base_nodes()[n].dofs();
  return d;
}

TEST(LibrarySweep, VariantsLieOnTheGridAreAdmissibleDistinctAndRepeatable) {
  const EnumeratedTopology& t =
      first_where([](const EnumeratedTopology& t) { return offset_dofs(t) >= 3 && t.printable_at_default; });
  SweepGrid grid{{0.2, 0.35, 0.5, 0.65, 0.8}, {0.3, 0.7}, 12, 400, 16};
  const SweepMaterial m;
  TopologySweep counts;
  const std::vector<Pattern> v = sweep_variants(topology_pattern(t, m), grid, m, &counts);
  ASSERT_FALSE(v.empty());
  EXPECT_LE(v.size(), 12u);
  EXPECT_EQ(counts.tried, static_cast<int>(v.size()) + counts.inadmissible);
  std::set<std::vector<double>> seen;
  const int offsets = offset_dofs(t);
  for (const Pattern& p : v) {
    EXPECT_EQ(inadmissible_reason(p, m.cell_size_mm, m.d_min_mm), "");
    const std::vector<double> q = p.parameters();
    for (int i = 0; i < static_cast<int>(q.size()); ++i) {
      const auto& values = i < offsets ? grid.offsets : grid.thicknesses_mm;
      EXPECT_NE(std::find(values.begin(), values.end(), q[i]), values.end()) << i << " " << q[i];
    }
    EXPECT_TRUE(seen.insert(q).second);
  }
  const std::vector<Pattern> again = sweep_variants(topology_pattern(t, m), grid, m);
  ASSERT_EQ(again.size(), v.size());
  for (size_t k = 0; k < v.size(); ++k) EXPECT_EQ(again[k].parameters(), v[k].parameters());
}

TEST(LibrarySweep, ASmallGridIsVisitedWhole) {
  // Vertex nodes only: no offsets, so the grid is the thicknesses of the node orbits.
  const EnumeratedTopology& t = first_where([](const EnumeratedTopology& t) {
    return offset_dofs(t) == 0 && t.node_orbits.size() >= 2 && t.printable_at_default;
  });
  SweepGrid grid{{0.5}, {0.3, 0.5, 0.7}, 1000, 400, 16};
  const SweepMaterial m;
  TopologySweep counts;
  const std::vector<Pattern> v = sweep_variants(topology_pattern(t, m), grid, m, &counts);
  double points = 1;
  for (size_t k = 0; k < t.node_orbits.size(); ++k) points *= 3;
  EXPECT_EQ(counts.grid_points, points);
  EXPECT_EQ(counts.tried, static_cast<int>(points));
  EXPECT_EQ(static_cast<double>(v.size() + counts.inadmissible), points);
}

TEST(LibrarySweep, NodesOnFacesAndInsideDrawOnlyPointsOfTheirSimplex) {
  // A face node's two offsets are barycentric coordinates; the third, 1 − a − b, must lie in the
  // offset bounds [0.05, 0.95] too. Of the 25 pairs of {0.2, 0.35, 0.5, 0.65, 0.8}, the 10 with
  // a + b ≤ 0.95 are points of the face (4 + 3 + 2 + 1), and only those are drawn: no variant
  // is refused for its barycentric coordinates. The interior node's triples: the 10 of 125
  // with a sum ≤ 0.95 (1 + 3 + 3 + 3).
  for (const auto& [kind, tuples] : {std::pair{NodeKind::kFace, 10}, std::pair{NodeKind::kInterior, 10}}) {
    static NodeKind want;
    want = kind;
    // One such node, and edge nodes (5 offsets each) besides.
    const EnumeratedTopology& t = first_where([](const EnumeratedTopology& t) {
      int with = 0, others = 0;
      for (int n : t.node_orbits) {
        const NodeKind k = base_nodes()[n].kind;
        with += k == want;
        others += k != want && k != NodeKind::kEdge && k != NodeKind::kVertex;
      }
      return with == 1 && others == 0;
    });
    int points = tuples;
    for (int n : t.node_orbits) points *= base_nodes()[n].kind == NodeKind::kEdge ? 5 : 1;
    SweepGrid grid{{0.2, 0.35, 0.5, 0.65, 0.8}, {0.5}, 1000, 400, 16};
    const SweepMaterial m;
    TopologySweep counts;
    const Pattern base = topology_pattern(t, m);
    const std::vector<Pattern> v = sweep_variants(base, grid, m, &counts);
    EXPECT_EQ(counts.grid_points, points) << t.id;
    EXPECT_EQ(counts.tried, points) << t.id;
    for (const Pattern& p : v) EXPECT_NO_THROW(validate_pattern(p));
  }
}

TEST(LibrarySweep, PointsRespectTheVoigtBound) {
  // C^H ≼ φ C_b (Voigt), hence 1/E = S_11 ≥ 1/(φ E_b) in every axis: E ≤ φ E_b.
  const EnumeratedTopology& t =
      first_where([](const EnumeratedTopology& t) { return offset_dofs(t) >= 1 && t.printable_at_default; });
  SweepGrid grid{{0.35, 0.5, 0.65}, {0.5, 0.7}, 3, 400, 10};
  const SweepMaterial m;
  const TopologySweep s = sweep_topology(t, grid, m);
  ASSERT_FALSE(s.points.empty());
  for (const SweepPoint& p : s.points) {
    EXPECT_GT(p.E, 0);
    EXPECT_LT(p.E, p.volume_fraction * m.youngs_modulus_mpa);
    EXPECT_GT(p.anisotropy, 0);
    EXPECT_GT(p.nu, -1);
    EXPECT_LT(p.nu, 0.5);
  }
  // The JSON round trip keeps every figure.
  const TopologySweep back = TopologySweep::from_json(s.to_json());
  ASSERT_EQ(back.points.size(), s.points.size());
  EXPECT_EQ(back.points[0].parameters, s.points[0].parameters);
  EXPECT_EQ(back.points[0].E, s.points[0].E);
}

TEST(LibrarySweep, ThickAndThinGridsAddUpAndOrderTheStiffness) {
  const EnumeratedTopology& t =
      first_where([](const EnumeratedTopology& t) { return offset_dofs(t) >= 1 && t.printable_at_default; });
  const SweepGrid grid{{0.35, 0.5, 0.65}, {0.5}, 1, 400, 16};
  const SweepGrid thick = with_thicknesses(grid, {1.0, 1.4}, 1), thin = with_thicknesses(grid, {0.3}, 1);
  EXPECT_EQ(thick.offsets, grid.offsets);
  EXPECT_EQ(thick.resolution, grid.resolution);
  const SweepMaterial m;
  const TopologySweep all = sweep_topology(t, {grid, thick, thin}, m);
  std::vector<TopologySweep> parts;
  for (const SweepGrid& g : {grid, thick, thin}) parts.push_back(sweep_topology(t, g, m));
  int tried = 0;
  std::vector<std::vector<double>> params;
  for (const TopologySweep& s : parts) {
    ASSERT_FALSE(s.points.empty()) << s.to_json().dump();
    tried += s.tried;
    for (const SweepPoint& p : s.points) params.push_back(p.parameters);
  }
  EXPECT_EQ(all.tried, tried);
  ASSERT_EQ(all.points.size(), params.size());
  for (size_t k = 0; k < params.size(); ++k) EXPECT_EQ(all.points[k].parameters, params[k]);

  const int offsets = offset_dofs(t);
  PatternGradientOptions g;
  g.resolution = grid.resolution;
  g.derivatives = false;
  for (const SweepPoint& p : parts[1].points) {
    for (size_t i = offsets; i < p.parameters.size(); ++i)
      EXPECT_TRUE(p.parameters[i] == 1.0 || p.parameters[i] == 1.4) << p.parameters[i];
    // The same offsets with every bar at d_min: a subset of this solid, so softer in every axis.
    std::vector<double> q = p.parameters;
    std::fill(q.begin() + offsets, q.end(), m.d_min_mm);
    Pattern x = topology_pattern(t, m);
    x.set_parameters(q);
    const PatternGradient h = pattern_gradient(x, g);
    for (int a = 0; a < 3; ++a) EXPECT_GT(h.S(a, a), 1 / p.E) << a;
  }
  for (const SweepPoint& p : parts[2].points)
    for (size_t i = offsets; i < p.parameters.size(); ++i) EXPECT_EQ(p.parameters[i], m.d_min_mm);
}

}  // namespace
}  // namespace fabkit::texture
