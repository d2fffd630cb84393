// Symmetry group, base nodes, pattern expansion, support test, pattern JSON and .wire files.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <set>

#include "core/error.h"
#include "testing.h"
#include "texture/pattern.h"
#include "texture/symmetry.h"
#include "texture/wire_io.h"

namespace fabkit::texture {
namespace {

// The message of the InputError `f` throws ("" if none).
template <class F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

int id(const char* name) { return find_base_node(name); }
BaseEdge edge(const char* a, const char* b) { return {id(a), id(b)}; }

std::vector<std::array<long long, 9>> as_keys(const std::vector<CubeSymmetry>& g) {
  std::vector<std::array<long long, 9>> keys;
  for (const CubeSymmetry& m : g) {
    std::array<long long, 9> k;
    for (int i = 0; i < 9; ++i) k[i] = m(i / 3, i % 3);
    keys.push_back(k);
  }
  return keys;
}

TEST(Symmetry, CubeGroupHas48DistinctSignedPermutationsClosedUnderComposition) {
  const auto& group = cube_symmetries();
  ASSERT_EQ(group.size(), 48u);
  EXPECT_EQ(group[0], CubeSymmetry::Identity());
  const auto keys = as_keys(group);
  const std::set<std::array<long long, 9>> distinct(keys.begin(), keys.end());
  EXPECT_EQ(distinct.size(), 48u);
  int reflections = 0;
  for (const CubeSymmetry& g : group) {
    const int det = static_cast<int>(std::lround(g.cast<double>().determinant()));
    EXPECT_TRUE(det == 1 || det == -1);
    reflections += det == -1;
    EXPECT_EQ(g * g.transpose(), CubeSymmetry::Identity());  // orthogonal
    for (int r = 0; r < 3; ++r) EXPECT_EQ(g.row(r).cwiseAbs().sum(), 1);
  }
  EXPECT_EQ(reflections, 24);
  for (const CubeSymmetry& a : group)
    for (const CubeSymmetry& b : group) EXPECT_TRUE(distinct.count(as_keys({a * b})[0]));
}

TEST(Symmetry, BaseTetrahedronImagesTileTheCube) {
  const auto& v = base_tetrahedron();
  const double volume = std::abs((v[1] - v[0]).cross(v[2] - v[0]).dot(v[3] - v[0])) / 6.0;
  EXPECT_NEAR(48.0 * volume, 8.0, 1e-12);
  // Almost every point of the cube lies inside exactly one image g·T (g⁻¹·p ∈ T).
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int s = 0; s < 2000; ++s) {
    const Vec3 p(u(rng), u(rng), u(rng));
    int inside = 0;
    for (const CubeSymmetry& g : cube_symmetries())
      inside += in_base_tetrahedron(apply_symmetry(g.transpose(), p), -1e-12);
    EXPECT_EQ(inside, 1) << p.transpose();
  }
}

TEST(Symmetry, FifteenBaseNodesWithTheDegreesOfFreedomOfFig58) {
  const auto& nodes = base_nodes();
  std::map<int, int> by_dofs;
  for (int n = 0; n < kNumBaseNodes; ++n) {
    ++by_dofs[nodes[n].dofs()];
    EXPECT_TRUE(in_base_tetrahedron(nodes[n].position));
    EXPECT_EQ(find_base_node(nodes[n].name), n);
    // A node sits at the centroid of its simplex.
    Vec3 c = Vec3::Zero();
    for (int k : nodes[n].simplex) c += base_tetrahedron()[k] / static_cast<double>(nodes[n].simplex.size());
    EXPECT_LT((c - nodes[n].position).norm(), 1e-15);
  }
  EXPECT_EQ(by_dofs, (std::map<int, int>{{0, 4}, {1, 6}, {2, 4}, {3, 1}}));
  EXPECT_EQ(nodes[id("V3")].position, Vec3(1, 1, 1));
  EXPECT_EQ(nodes[id("E3")].position, Vec3(1, 0.5, 0));                             // midpoint of v1v2
  EXPECT_LT((nodes[id("F0")].position - Vec3(1, 2.0 / 3, 1.0 / 3)).norm(), 1e-15);  // face v1v2v3
  EXPECT_EQ(nodes[id("T0")].position, Vec3(0.75, 0.5, 0.25));
  EXPECT_EQ(find_base_node("X9"), -1);
  for (int p = 0; p < kNumBasePairs; ++p) {
    const BaseEdge e = base_pair(p);
    EXPECT_LT(e[0], e[1]);
    EXPECT_EQ(base_pair_index(e[0], e[1]), p);
    EXPECT_EQ(base_pair_index(e[1], e[0]), p);
  }
}

TEST(Symmetry, OffsetsMoveANodeOnItsSimplex) {
  const double t = 0.25;
  EXPECT_LT((base_node_position(id("E3"), std::vector<double>{t}) - Vec3(1, t, 0)).norm(), 1e-15);
  const Vec3 f = base_node_position(id("F3"), std::vector<double>{0.2, 0.3});  // face v0v1v2, z = 0
  EXPECT_NEAR(f.z(), 0.0, 1e-15);
  EXPECT_LT((f - (0.2 * Vec3(1, 0, 0) + 0.3 * Vec3(1, 1, 0))).norm(), 1e-15);
  const Vec3 c = base_node_position(id("T0"), std::vector<double>{0.1, 0.2, 0.3});
  EXPECT_TRUE(in_base_tetrahedron(c, -1e-3));
}

TEST(Symmetry, OrbitsPartitionTheNodesOfAnExpandedPattern) {
  // A topology touching all 15 base nodes: 15 node orbits; the orbit sizes are 48 / stabilizer.
  Pattern p =
      Pattern::from_topology({edge("V0", "V1"), edge("V2", "V3"), edge("E0", "E1"), edge("E2", "E3"),
                              edge("E4", "E5"), edge("F0", "F1"), edge("F2", "F3"), edge("T0", "V0")});
  const WireNetwork w = expand_pattern(p);
  const std::vector<int> orbit = point_orbits(w.positions, true);
  std::map<int, int> size;
  for (int o : orbit) ++size[o];
  EXPECT_EQ(size.size(), 15u);
  // point_orbits and the expansion's orbit ids are the same partition.
  std::map<int, int> a_to_b;
  for (size_t i = 0; i < orbit.size(); ++i) {
    auto [it, added] = a_to_b.emplace(orbit[i], w.node_orbit[i]);
    EXPECT_EQ(it->second, w.node_orbit[i]);
  }
  std::multiset<int> sizes;
  for (auto [o, n] : size) sizes.insert(n);
  // V0 1, V1 6, V2 12, V3 8, E0 6, E1 12, E2 8, E3 E4 E5 24, F0 48 (on the cell faces, both
  // copies), F1 F2 F3 24, T0 48.
  EXPECT_EQ(sizes, (std::multiset<int>{1, 6, 6, 8, 8, 12, 12, 24, 24, 24, 24, 24, 24, 48, 48}));
  int total = 0;
  for (auto [o, n] : size) total += n;
  EXPECT_EQ(total, static_cast<int>(w.positions.size()));
  const std::vector<int> eo = edge_orbits(w.positions, w.edges, true);
  for (size_t e = 0; e < w.edges.size(); ++e)
    for (size_t f = 0; f < w.edges.size(); ++f) EXPECT_EQ(eo[e] == eo[f], w.edge_orbit[e] == w.edge_orbit[f]);
}

TEST(Pattern, CellEdgesGiveTheSimpleCubicLattice) {
  // v2–v3 is half of the cell edge x = y = 1: its images are the 12 cell edges, split at midpoints.
  const WireNetwork w = expand_pattern(Pattern::from_topology({edge("V2", "V3")}));
  EXPECT_EQ(w.positions.size(), 8u + 12u);
  EXPECT_EQ(w.edges.size(), 24u);
  for (const auto& e : w.edges) {
    const Vec3 d = w.positions[e[1]] - w.positions[e[0]];
    EXPECT_NEAR(d.norm(), 1.0, 1e-15);
    EXPECT_NEAR(d.cwiseAbs().maxCoeff(), 1.0, 1e-15);  // axis-aligned
  }
}

TEST(Pattern, CentreToFaceCentresGivesThreeAxisLines) {
  const WireNetwork w = expand_pattern(Pattern::from_topology({edge("V1", "V0")}));
  EXPECT_EQ(w.positions.size(), 7u);
  EXPECT_EQ(w.edges.size(), 6u);
  EXPECT_EQ(w.positions[0], Vec3::Zero());  // used base nodes come first
  EXPECT_EQ(w.node_orbit, (std::vector<int>{0, 1, 1, 1, 1, 1, 1}));
  EXPECT_TRUE(support_test(w).printable);
}

TEST(Pattern, ThicknessFollowsTheOrbits) {
  Pattern p = Pattern::from_topology({edge("V0", "V1"), edge("V1", "V2")}, ThicknessOn::kEdges);
  p.thickness_mm = {0.4, 0.8};
  const WireNetwork w = expand_pattern(p);
  ASSERT_EQ(w.thickness_mm.size(), w.edges.size());
  for (size_t e = 0; e < w.edges.size(); ++e) EXPECT_EQ(w.thickness_mm[e], w.edge_orbit[e] == 0 ? 0.4 : 0.8);
  EXPECT_NO_THROW(validate_pattern(p));
  const std::vector<ParameterInfo> info = p.parameter_info();
  ASSERT_EQ(info.size(), p.parameters().size());
  EXPECT_EQ(info.back().name, "V1-V2.thickness_mm");
}

TEST(Support, Fig512ExamplesOnHandMadeNetworks) {
  WireNetwork w;
  // A periodic column along z with a horizontal bar: the bar's far end is supported by the
  // breadth-first search at its level; the column bottom is supported through the periodic copy.
  w.positions = {Vec3(0, 0, -1), Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(0.5, 0, 0)};
  w.edges = {{0, 1}, {1, 2}, {1, 3}};
  EXPECT_TRUE(support_test(w).printable);
  // A node whose only neighbour is above it has no support.
  w.positions.push_back(Vec3(0.5, 0, -0.5));
  w.edges.push_back({1, 4});
  const SupportResult r = support_test(w);
  EXPECT_FALSE(r.printable);
  EXPECT_EQ(r.unsupported_nodes, (std::vector<int>{4}));
}

TEST(Support, AVShapedTopologyIsUnprintable) {
  // V0–E0–E3: the images of E3 below the x axis hang from two nodes above them (Fig. 5.12 top).
  const WireNetwork w = expand_pattern(Pattern::from_topology({edge("V0", "E0"), edge("E0", "E3")}));
  const SupportResult r = support_test(w);
  EXPECT_FALSE(r.printable);
  for (int n : r.unsupported_nodes) EXPECT_EQ(w.node_orbit[n], 2);  // node orbits V0, E0, E3
}

TEST(PatternFile, JsonRoundTrip) {
  Pattern p =
      Pattern::from_topology({edge("E3", "T0"), edge("V0", "E3"), edge("T0", "F1")}, ThicknessOn::kEdges);
  p.offsets[id("E3")] = {0.3};
  p.offsets[id("T0")] = {0.2, 0.3, 0.25};
  p.offsets[id("F1")] = {0.1, 0.6};
  p.thickness_mm = {0.4, 0.55, 1.25};
  p.cell_size_mm = 7.5;
  p.bounds.thickness_max_mm = 3.0;
  const std::string dir = testing::temp_dir();
  write_pattern(dir + "/p.json", p);
  const Pattern q = read_pattern(dir + "/p.json");
  EXPECT_EQ(q.edges, p.edges);
  EXPECT_EQ(q.parameters(), p.parameters());
  EXPECT_EQ(q.thickness_on, p.thickness_on);
  EXPECT_EQ(q.cell_size_mm, 7.5);
  EXPECT_EQ(q.bounds.thickness_max_mm, 3.0);
  EXPECT_EQ(pattern_to_json(q), pattern_to_json(p));
}

TEST(PatternFile, MinimalFileGetsDefaults) {
  const Pattern p =
      parse_pattern(R"({"format": "fabkit-pattern", "version": 1, "edges": [["V0", 1]]})", "m.json");
  EXPECT_EQ(p.edges, (std::vector<BaseEdge>{{0, 1}}));
  EXPECT_EQ(p.thickness_mm, (std::vector<double>{0.5, 0.5}));
  EXPECT_EQ(p.cell_size_mm, 5.0);
}

TEST(PatternFile, BadFilesGiveOneLineErrorsNamingTheFile) {
  const std::string head = R"({"format": "fabkit-pattern", "version": 1, )";
  auto err = [&](const std::string& body) {
    return input_error([&] { parse_pattern(head + body, "p.json"); });
  };
  EXPECT_EQ(input_error([] {
              parse_pattern("{\n\"format\": \"fabkit-pattern\",\n\"edges\": [[\"V0\" \"V1\"]]}", "p.json");
            }).rfind("p.json: line 3: malformed JSON", 0),
            0u);
  EXPECT_NE(err(R"("edges": [["V0", "X1"]]})").find("p.json: /edges/0/1: unknown node 'X1'"),
            std::string::npos);
  EXPECT_NE(err(R"("edges": [["V0", 15]]})").find("/edges/0/1: unknown node id 15"), std::string::npos);
  EXPECT_NE(err(R"("edges": []})").find("/edges"), std::string::npos);
  EXPECT_NE(err(R"("edges": [["V0", "V0"]]})").find("to itself"), std::string::npos);
  EXPECT_NE(err(R"("edges": [["V0", "V1"], ["V1", "V0"]]})").find("duplicate edge V0-V1"), std::string::npos);
  EXPECT_NE(err(R"("edges": [["V0", "E3"]], "offsets": {"E3": [0.99]}})").find("outside its bounds"),
            std::string::npos);
  EXPECT_NE(err(R"("edges": [["V0", "E3"]], "offsets": {"E3": [0.5, 0.1]}})").find("takes 1 offsets"),
            std::string::npos);
  EXPECT_NE(err(R"("edges": [["V0", "E3"]], "offsets": {"T0": [0.2, 0.2, 0.2]}})").find("not used"),
            std::string::npos);
  EXPECT_NE(err(R"("edges": [["V0", "E3"]], "thickness_mm": {"V0": 0.1}})")
                .find("V0.thickness_mm = 0.1 is outside"),
            std::string::npos);
  EXPECT_NE(err(R"("edges": [["V0", "E3"]], "thickness_on": "edges", "thickness_mm": {"V0-E4": 1}})")
                .find("not in"),
            std::string::npos);
  EXPECT_NE(err(R"("edges": [["V0", "E3"]], "colour": "red"})").find("/colour: unknown key"),
            std::string::npos);
  EXPECT_NE(err(R"("edges": [["V0", "V3"], ["V1", "E2"]]})").find("intersect"),
            std::string::npos);  // E2 on v0v3
  EXPECT_NE(err(R"("edges": [["V0", "V1"], ["V0", "E0"]]})").find("overlap"), std::string::npos);
  EXPECT_NE(input_error([] {
              parse_pattern(R"({"format": "x", "version": 1, "edges": [[0, 1]]})", "p.json");
            }).find("/format"),
            std::string::npos);
  EXPECT_NE(input_error([] { read_pattern("/nonexistent/p.json"); }).find("/nonexistent/p.json: cannot open"),
            std::string::npos);
  for (const std::string& e : {err(R"("edges": [["V0", "X1"]]})"), err(R"("edges": 3})")})
    EXPECT_EQ(e.find('\n'), std::string::npos);
}

TEST(WireFile, RoundTripRecoversNetworkAndTopology) {
  Pattern p = Pattern::from_topology({edge("V0", "E3"), edge("E3", "T0"), edge("T0", "V3")});
  const WireNetwork w = expand_pattern(p);
  const std::string path = testing::temp_dir() + "/t.wire";
  write_wire(path, w);
  const WireNetwork r = read_wire(path);
  ASSERT_EQ(r.positions.size(), w.positions.size());
  for (size_t i = 0; i < w.positions.size(); ++i) EXPECT_EQ(r.positions[i], w.positions[i]);
  EXPECT_EQ(r.edges, w.edges);
  EXPECT_EQ(topology_from_wire(r, path), p.edges);
  WireNetwork o = r;
  compute_orbits(o);
  EXPECT_EQ(o.node_orbit, w.node_orbit);
  EXPECT_EQ(o.edge_orbit, w.edge_orbit);
}

TEST(WireFile, AcceptsTheZeroOneCellAndPolylines) {
  const std::string centred = "v -0.5 -0.5 0\nv 0.5 -0.5 0\nv 0 0 0\nl 1 3 2\n";
  const std::string corner = "# corner cell\nv 0 0 0.5\nv 1 0 0.5\nv 0.5 0.5 0.5\nl 1 3 2\n";
  const WireNetwork a = parse_wire(centred, "a.wire"), b = parse_wire(corner, "b.wire");
  ASSERT_EQ(a.positions.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_LT((a.positions[i] - b.positions[i]).norm(), 1e-15);
  EXPECT_EQ(a.positions[1], Vec3(1, -1, 0));
  EXPECT_EQ(a.edges, (std::vector<std::array<int, 2>>{{0, 2}, {1, 2}}));
}

TEST(WireFile, MalformedLinesAreInputErrorsWithTheLine) {
  auto err = [](const std::string& text) { return input_error([&] { parse_wire(text, "w.wire"); }); };
  EXPECT_EQ(err("v 0 0 0\nv 0.5 0\nl 1 2\n"), "w.wire: line 2: expected 'v x y z'");
  EXPECT_EQ(err("v 0 0 0\nv 0.5 0 zz\nl 1 2\n"), "w.wire: line 2: 'zz' is not a finite number");
  EXPECT_EQ(err("v 0 0 0\nv 0.5 0 nan\nl 1 2\n"), "w.wire: line 2: 'nan' is not a finite number");
  EXPECT_EQ(err("v 0 0 0\nv 0.5 0 0\nl 1 3\n"), "w.wire: line 3: node index 3 but only 2 nodes");
  EXPECT_EQ(err("v 0 0 0\nv 0.5 0 0\nl 1 -1\n"),
            "w.wire: line 3: node index -1 (indices are 1-based, positive)");
  EXPECT_EQ(err("v 0 0 0\nv 0.5 0 0\nl 2 2\n"), "w.wire: line 3: edge from node 2 to itself");
  EXPECT_EQ(err("v 0 0 0\nv 0.5 0 0\nl 1\n"),
            "w.wire: line 3: expected 'l i j' (two or more 1-based node indices)");
  EXPECT_EQ(err("v 0 0 0\nf 1 2 3\n"), "w.wire: line 2: unknown directive 'f' (expected v or l)");
  EXPECT_EQ(err(""), "w.wire: no nodes ('v x y z' lines)");
  EXPECT_EQ(err("v 0 0 0\n"), "w.wire: no edges ('l i j' lines)");
  EXPECT_NE(err("v 0 0 0\nv 3 0 0\nl 1 2\n").find("fits none of the cells"), std::string::npos);
  EXPECT_NE(input_error([] { read_wire("/nonexistent/a.wire"); }).find("cannot open"), std::string::npos);
  // A network that is not the symmetric expansion of base edges.
  const WireNetwork lone = parse_wire("v 0 0 0\nv 0.5 0 0\nl 1 2\n", "w.wire");
  EXPECT_NE(input_error([&] { topology_from_wire(lone, "w.wire"); }).find("not O_h-symmetric"),
            std::string::npos);
}

}  // namespace
}  // namespace fabkit::texture
