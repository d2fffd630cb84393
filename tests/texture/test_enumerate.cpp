// Topology enumeration of §5.3: the stage counts of the authors' enumerator, and the survivors
// re-checked by independent code (floating-point block tiling of expand_pattern's network).
#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <queue>
#include <set>

#include "core/error.h"
#include "texture/enumerate.h"
#include "texture/pattern.h"
#include "texture/wire_io.h"

namespace fabkit::texture {
namespace {

const Enumeration& full_enumeration() {
  static const Enumeration e = enumerate_topologies();
  return e;
}

TEST(Enumerate, StageCountsMatchTheAuthorsEnumerator) {
  const Enumeration& e = full_enumeration();
  EXPECT_EQ(e.candidates, 105 + 105 * 104 / 2 + 105 * 104 * 103 / 6);
  const std::vector<std::pair<std::string, std::int64_t>> expected = {{"no self-intersection", 155245},
                                                                      {"connected", 17049},
                                                                      {"no coinciding edges", 16743},
                                                                      {"no dangling edges", 9931},
                                                                      {"max valence", 1205}};
  ASSERT_EQ(e.stages.size(), expected.size());
  for (size_t s = 0; s < expected.size(); ++s) {
    EXPECT_EQ(e.stages[s].filter, expected[s].first);
    EXPECT_EQ(e.stages[s].count, expected[s].second) << e.stages[s].filter;
  }
  ASSERT_EQ(e.topologies.size(), 1205u);
  for (size_t i = 0; i < e.topologies.size(); ++i) EXPECT_EQ(e.topologies[i].id, static_cast<int>(i) + 1);
  RecordProperty("enumeration_seconds", std::to_string(e.seconds));
}

TEST(Enumerate, FewerEdgesGiveThePrefixOfTheFullRun) {
  EnumerateOptions options;
  options.max_edges = 1;
  const Enumeration one = enumerate_topologies(options);
  EXPECT_EQ(one.candidates, 105);
  std::vector<std::vector<BaseEdge>> singles;
  for (const auto& t : full_enumeration().topologies)
    if (t.edges.size() == 1) singles.push_back(t.edges);
  ASSERT_EQ(one.topologies.size(), singles.size());
  for (size_t i = 0; i < singles.size(); ++i) EXPECT_EQ(one.topologies[i].edges, singles[i]);
  options.max_edges = 4;
  EXPECT_THROW(enumerate_topologies(options), InputError);
}

// The 3×3×3 block of translated copies of a full-cell network, merged by position.
struct Block {
  std::vector<Vec3> positions;
  std::set<std::array<int, 2>> edges;
};

Block tile_block(const WireNetwork& w) {
  Block b;
  PointIndex index(1e-7);
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      for (int k = -1; k <= 1; ++k) {
        const Vec3 t(2.0 * i, 2.0 * j, 2.0 * k);
        for (const auto& e : w.edges) {
          const int u = index.insert(w.positions[e[0]] + t), v = index.insert(w.positions[e[1]] + t);
          b.edges.insert({std::min(u, v), std::max(u, v)});
        }
      }
  b.positions = index.points();
  return b;
}

TEST(Enumerate, SurvivorsPassTheFiltersOnAnIndependentFloatingPointTiling) {
  for (const EnumeratedTopology& t : full_enumeration().topologies) {
    ASSERT_TRUE(t.edges.size() >= 1 && t.edges.size() <= 3);
    EXPECT_NO_THROW(validate_pattern(Pattern::from_topology(t.edges))) << "topology " << t.id;
    const Block b = tile_block(expand_pattern(Pattern::from_topology(t.edges)));
    std::vector<std::vector<int>> adj(b.positions.size());
    for (const auto& e : b.edges) {
      adj[e[0]].push_back(e[1]);
      adj[e[1]].push_back(e[0]);
    }
    std::vector<char> seen(b.positions.size(), 0);
    std::queue<int> q;
    q.push(0);
    seen[0] = 1;
    int reached = 1;
    while (!q.empty()) {
      const int u = q.front();
      q.pop();
      for (int v : adj[u])
        if (!seen[v]) {
          seen[v] = 1;
          ++reached;
          q.push(v);
        }
    }
    EXPECT_EQ(reached, static_cast<int>(b.positions.size())) << "topology " << t.id << " not connected";
    for (size_t n = 0; n < b.positions.size(); ++n) {
      if (b.positions[n].cwiseAbs().maxCoeff() > 1.0 + 1e-9) continue;
      EXPECT_GE(adj[n].size(), 2u) << "topology " << t.id;
      EXPECT_LE(adj[n].size(), 7u) << "topology " << t.id;
    }
  }
}

TEST(Enumerate, FamiliesPartitionTheTopologiesByTheirCellFaceInterface) {
  const Enumeration& e = full_enumeration();
  int total = 0;
  std::set<std::string> keys;
  for (const InterfaceFamily& f : e.families) {
    total += static_cast<int>(f.members.size());
    EXPECT_TRUE(keys.insert(f.interface.key()).second);
  }
  EXPECT_EQ(total, 1205);
  // Fig. 5.11: the interface is the set of nodes and edges on the cell faces. Computed here from
  // the expanded network directly; it must be one per family and differ between families.
  std::map<int, std::pair<std::set<std::array<long long, 3>>, std::set<std::array<long long, 6>>>> by_family;
  std::set<std::pair<std::set<std::array<long long, 3>>, std::set<std::array<long long, 6>>>> distinct;
  for (const EnumeratedTopology& t : e.topologies) {
    EXPECT_EQ(e.families[t.family].interface.key(), interface_of(t.edges).key());
    const WireNetwork w = expand_pattern(Pattern::from_topology(t.edges));
    auto key = [](const Vec3& p) {
      return std::array<long long, 3>{std::llround(p.x() * 12), std::llround(p.y() * 12),
                                      std::llround(p.z() * 12)};
    };
    auto on_face = [](const Vec3& p, int axis) { return std::abs(std::abs(p[axis]) - 1.0) < 1e-9; };
    std::set<std::array<long long, 3>> nodes;
    std::set<std::array<long long, 6>> edges;
    std::vector<char> touched(w.positions.size(), 0);
    for (const auto& ed : w.edges) touched[ed[0]] = touched[ed[1]] = 1;
    for (size_t n = 0; n < w.positions.size(); ++n)
      for (int a = 0; a < 3; ++a)
        if (touched[n] && on_face(w.positions[n], a)) nodes.insert(key(w.positions[n]));
    for (const auto& ed : w.edges)
      for (int a = 0; a < 3; ++a)
        if (on_face(w.positions[ed[0]], a) && on_face(w.positions[ed[1]], a) &&
            w.positions[ed[0]][a] == w.positions[ed[1]][a]) {
          const auto p = key(w.positions[ed[0]]), q = key(w.positions[ed[1]]);
          edges.insert({std::min(p, q)[0], std::min(p, q)[1], std::min(p, q)[2], std::max(p, q)[0],
                        std::max(p, q)[1], std::max(p, q)[2]});
        }
    auto [it, added] = by_family.emplace(t.family, std::make_pair(nodes, edges));
    EXPECT_EQ(it->second, std::make_pair(nodes, edges)) << "topology " << t.id;
    if (added) {
      EXPECT_TRUE(distinct.insert(it->second).second) << "family " << t.family << " repeats an interface";
    }
  }
}

TEST(Enumerate, PrintabilityFlagIsTheSupportTestAtDefaultPositions) {
  int printable = 0;
  for (const EnumeratedTopology& t : full_enumeration().topologies) {
    printable += t.printable_at_default;
    EXPECT_EQ(t.printable_at_default,
              support_test(expand_pattern(Pattern::from_topology(t.edges))).printable);
  }
  EXPECT_GT(printable, 0);
  EXPECT_LT(printable, 1205);
  EXPECT_TRUE(full_enumeration().topologies[0].printable_at_default);  // V0–V1, axis lines
}

TEST(Enumerate, WiresRoundTripToTheSameTopologies) {
  for (const EnumeratedTopology& t : full_enumeration().topologies) {
    const WireNetwork w = expand_pattern(Pattern::from_topology(t.edges));
    const std::string name = "t" + std::to_string(t.id) + ".wire";
    EXPECT_EQ(topology_from_wire(parse_wire(wire_to_string(w), name), name), t.edges) << name;
  }
}

TEST(Enumerate, TopologiesJsonListsEveryTopologyAndFamily) {
  const Enumeration& e = full_enumeration();
  const auto doc = nlohmann::json::parse(topologies_json(e));
  ASSERT_EQ(doc["topologies"].size(), 1205u);
  EXPECT_EQ(doc["families"].size(), e.families.size());
  const auto& first = doc["topologies"][0];
  EXPECT_EQ(first["id"], 1);
  EXPECT_EQ(first["edges"], nlohmann::json::parse("[[0, 1]]"));
  EXPECT_EQ(first["edge_orbits"][0]["size"], 6);
  EXPECT_EQ(first["node_orbits"][1]["node"], "V1");
}

}  // namespace
}  // namespace fabkit::texture
