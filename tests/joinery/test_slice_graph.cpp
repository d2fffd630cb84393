// Slice graph (joinery/slice_graph.h): divergence (eq. 3.2) by hand, sink sets on graphs whose
// best maximal independent set is known, acyclicity kept by the flips, and divergence that never
// goes up.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "joinery/slice_graph.h"

namespace fabkit::joinery {
namespace {


Vec3 at_degrees(double deg) { return Vec3(std::cos(deg * std::numbers::pi / 180), std::sin(deg * std::numbers::pi / 180), 0); }

TEST(SliceGraph, DivergenceFollowsEquation3_2) {
  EXPECT_EQ(divergence({}), 0.0);
  EXPECT_EQ(divergence({at_degrees(30)}), 0.0);
  // Segments at 0°, 10°, 90°: min over i of max over j: i = 10° gives max(10, 80) = 80°.
  EXPECT_NEAR(divergence({at_degrees(0), at_degrees(10), at_degrees(90)}) * 180 / std::numbers::pi, 80.0, 1e-9);
  // Parallel segments (either sign): a perfect fit.
  EXPECT_NEAR(divergence({Vec3::UnitZ(), -Vec3::UnitZ(), Vec3::UnitZ()}), 0.0, 1e-12);
}

TEST(SliceGraph, WaffleGraphSinksOneFamilyAndHasOnlyPerfectFits) {
  // Complete bipartite K(4,5): x slices 0..3, y slices 4..8, every crossing vertical.
  std::vector<GraphEdge> edges;
  for (int x = 0; x < 4; ++x)
    for (int y = 4; y < 9; ++y) edges.push_back({x, y, Vec3::UnitZ()});
  const auto sinks = find_sink_set(9, edges, {1000, 7});
  // Maximal independent sets of K(4,5) are exactly the two sides; both have 20 incident arcs,
  // so either is optimal, and nothing mixed is independent.
  EXPECT_TRUE(sinks == std::vector<int>({0, 1, 2, 3}) || sinks == std::vector<int>({4, 5, 6, 7, 8}));
  const SliceGraph g = build_slice_graph(9, edges);
  EXPECT_TRUE(g.acyclic());
  for (double d : g.node_divergence()) EXPECT_NEAR(d, 0.0, 1e-12);
  EXPECT_EQ(g.topological_order().size(), 9u);
}

TEST(SliceGraph, SinkSetOnACycleAndAStar) {
  // C6: the best maximal independent set has 3 nodes (6 arcs); a random one may have 2.
  std::vector<GraphEdge> c6;
  for (int i = 0; i < 6; ++i) c6.push_back({i, (i + 1) % 6, Vec3::UnitX()});
  EXPECT_EQ(find_sink_set(6, c6, {2000, 3}).size(), 3u);
  // Star with 5 leaves: the leaves (5 arcs) beat the centre alone (5 arcs, found... tie) — both
  // score 5, so check that the result is maximal and independent.
  std::vector<GraphEdge> star;
  for (int i = 1; i <= 5; ++i) star.push_back({0, i, Vec3::UnitX()});
  const auto s = find_sink_set(6, star, {100, 5});
  EXPECT_TRUE(s == std::vector<int>({0}) || s == std::vector<int>({1, 2, 3, 4, 5}));
}

TEST(SliceGraph, FlipsNeverRaiseDivergenceNorCreateCycles) {
  // Random geometric graph: 120 slices, ~400 intersections with random directions.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<GraphEdge> edges;
  for (int e = 0; e < 400; ++e) {
    const int a = static_cast<int>(rng() % 120), b = static_cast<int>(rng() % 120);
    if (a == b) continue;
    edges.push_back({a, b, Vec3(u(rng), u(rng), u(rng)).normalized()});
  }
  GraphOptions none;
  none.max_flips = 0;
  const SliceGraph initial = build_slice_graph(120, edges, none);
  const SliceGraph g = build_slice_graph(120, edges);
  ASSERT_TRUE(initial.acyclic());
  ASSERT_TRUE(g.acyclic());
  double before = 0, after = 0;
  for (double d : initial.node_divergence()) before += d;
  for (double d : g.node_divergence()) after += d;
  EXPECT_LE(after, before);
  EXPECT_LT(after, 0.9 * before);  // the flips do something on a random graph
  // Sinks only receive.
  for (size_t e = 0; e < g.edges.size(); ++e) {
    const int t = g.forward[e] ? g.edges[e].a : g.edges[e].b;
    EXPECT_FALSE(g.sink[t]);
  }
  std::printf("random graph: total divergence %.1f° → %.1f°\n", before * 180 / std::numbers::pi, after * 180 / std::numbers::pi);
}

}  // namespace
}  // namespace fabkit::joinery
