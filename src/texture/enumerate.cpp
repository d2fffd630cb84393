#include "texture/enumerate.h"

#include <algorithm>
#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>

#include "core/error.h"
#include "texture/pattern.h"

namespace fabkit::texture {

namespace {

// All node positions of the 3×3×3 block are multiples of 1/12 (halves, thirds and quarters of
// the unit cube corners), so they are merged exactly as integers in units of 1/12.
constexpr int kScale = 12;
constexpr int kPeriod = 2 * kScale;
constexpr int kRange = kScale + kPeriod;  // |coordinate| ≤ 36 in the block
constexpr int kSide = 2 * kRange + 1;

using IVec3 = Eigen::Vector3i;

int small_find(int* parent, int a) {
  while (parent[a] != a) a = parent[a] = parent[parent[a]];
  return a;
}

// Everything filters 2, 4 and 5 need about one base pair, expanded over the block.
struct PairData {
  int components = 0;                               // of the expanded graph of this pair alone
  std::vector<std::pair<int, int>> node_component;  // (block node, component), by node
  std::vector<std::pair<int, int>> cell_valence;    // (closed-cell node, incident edges)
  int full_tet_edge = -1;                           // this pair is tet edge vi–vj (index 0..5)
  int sub_tet_edge = -1;  // this pair is vi–mij or mij–vj of tet edge (index 0..5)
};

class Enumerator {
 public:
  explicit Enumerator(const EnumerateOptions& options) : options_(options) { precompute(); }

  // Number of filters the candidate passes, in order (0 = none, 5 = all). The criteria are
  // those of §5.3 (connected, no coinciding edges, no dangling edges, max node valence, "valences
  // computed on the graph after periodic tiling"), preceded by the authors' self-intersection test.
  int classify(const int* pairs, int n) {
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j)
        if (!compatible_[pairs[i] * kNumBasePairs + pairs[j]]) return 0;
    if (!connected(pairs, n)) return 1;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (pair_[pairs[i]].full_tet_edge >= 0 &&
            pair_[pairs[i]].full_tet_edge == pair_[pairs[j]].sub_tet_edge)
          return 2;
    for (int i = 0; i < n; ++i)
      for (const auto& [node, count] : pair_[pairs[i]].cell_valence) valence_[node] += count;
    bool dangling = false, too_many = false;
    for (int i = 0; i < n; ++i)
      for (const auto& [node, count] : pair_[pairs[i]].cell_valence) {
        dangling |= valence_[node] == 1;
        too_many |= valence_[node] > options_.max_valence;
      }
    for (int i = 0; i < n; ++i)
      for (const auto& [node, count] : pair_[pairs[i]].cell_valence) valence_[node] = 0;
    if (dangling) return 3;
    return too_many ? 4 : 5;
  }

 private:
  void precompute();
  bool connected(const int* pairs, int n);

  const EnumerateOptions& options_;
  std::vector<PairData> pair_ = std::vector<PairData>(kNumBasePairs);
  std::vector<char> compatible_;  // 105×105, filter 1
  // [p*105+q], p<q: the (component of p, component of q) pairs that share a block node.
  std::vector<std::vector<std::pair<int, int>>> overlap_;
  std::vector<int> valence_;  // scratch, per closed-cell node
  std::vector<int> parent_;   // scratch union-find over components
};

void Enumerator::precompute() {
  const auto& nodes = base_nodes();
  std::array<IVec3, kNumBaseNodes> base;
  for (int n = 0; n < kNumBaseNodes; ++n) base[n] = (nodes[n].position * kScale).array().round().cast<int>();

  // The isometries of the block: O_h followed by the 27 translations (filter 2, "no two members related by a symmetry").
  std::vector<std::pair<CubeSymmetry, IVec3>> isometries;
  for (const CubeSymmetry& g : cube_symmetries())
    for (int i = -1; i <= 1; ++i)
      for (int j = -1; j <= 1; ++j)
        for (int k = -1; k <= 1; ++k) isometries.emplace_back(g, IVec3(i, j, k) * kPeriod);

  std::vector<int> block_id(kSide * kSide * kSide, -1);
  std::vector<IVec3> block_pos;
  auto id_of = [&](const IVec3& p) {
    int& id = block_id[((p.x() + kRange) * kSide + p.y() + kRange) * kSide + p.z() + kRange];
    if (id < 0) {
      id = static_cast<int>(block_pos.size());
      block_pos.push_back(p);
    }
    return id;
  };
  std::vector<int> cell_id;  // block node → closed-cell node or −1
  int cell_nodes = 0;
  auto cell_of = [&](int b) {
    if (static_cast<int>(cell_id.size()) <= b) cell_id.resize(b + 1, -2);
    if (cell_id[b] == -2) cell_id[b] = block_pos[b].cwiseAbs().maxCoeff() <= kScale ? cell_nodes++ : -1;
    return cell_id[b];
  };

  std::vector<int> parent, comp_label;
  for (int p = 0; p < kNumBasePairs; ++p) {
    const BaseEdge e = base_pair(p);
    std::vector<std::pair<int, int>> edges;
    edges.reserve(isometries.size());
    for (const auto& [g, t] : isometries) {
      const int u = id_of(g * base[e[0]] + t), v = id_of(g * base[e[1]] + t);
      edges.emplace_back(std::min(u, v), std::max(u, v));
    }
    // Edges merged by endpoint positions (filters 4–5).
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());

    std::vector<int> touched;
    for (const auto& [u, v] : edges) {
      touched.push_back(u);
      touched.push_back(v);
    }
    std::sort(touched.begin(), touched.end());
    touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
    auto local = [&](int b) {
      return static_cast<int>(std::lower_bound(touched.begin(), touched.end(), b) - touched.begin());
    };
    parent.resize(touched.size());
    std::iota(parent.begin(), parent.end(), 0);
    std::map<int, int> valence;
    for (const auto& [u, v] : edges) {
      const int a = small_find(parent.data(), local(u)), b = small_find(parent.data(), local(v));
      if (a != b) parent[a] = b;
      for (int w : {u, v})
        if (cell_of(w) >= 0) ++valence[cell_of(w)];
    }
    PairData& data = pair_[p];
    comp_label.assign(touched.size(), -1);
    for (size_t i = 0; i < touched.size(); ++i) {
      int& label = comp_label[small_find(parent.data(), static_cast<int>(i))];
      if (label < 0) label = data.components++;
      data.node_component.emplace_back(touched[i], label);
    }
    data.cell_valence.assign(valence.begin(), valence.end());
  }

  // Filter 3: tet edge t = vi–vj has midpoint node 4 + t (symmetry.h numbering).
  int t = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j, ++t) {
      pair_[base_pair_index(i, j)].full_tet_edge = t;
      pair_[base_pair_index(i, 4 + t)].sub_tet_edge = t;
      pair_[base_pair_index(4 + t, j)].sub_tet_edge = t;
    }

  // Filter 1 is pairwise: edges sharing a node are neighbours and never intersect by definition.
  compatible_.assign(kNumBasePairs * kNumBasePairs, 1);
  overlap_.resize(kNumBasePairs * kNumBasePairs);
  for (int p = 0; p < kNumBasePairs; ++p)
    for (int q = p + 1; q < kNumBasePairs; ++q) {
      const BaseEdge a = base_pair(p), b = base_pair(q);
      const bool share = a[0] == b[0] || a[0] == b[1] || a[1] == b[0] || a[1] == b[1];
      if (!share && segment_distance(nodes[a[0]].position, nodes[a[1]].position, nodes[b[0]].position,
                                     nodes[b[1]].position) <= options_.intersection_tolerance)
        compatible_[p * kNumBasePairs + q] = compatible_[q * kNumBasePairs + p] = 0;
      // Components of two pairs' graphs join where they share a node.
      auto& links = overlap_[p * kNumBasePairs + q];
      const auto& x = pair_[p].node_component;
      const auto& y = pair_[q].node_component;
      for (size_t i = 0, j = 0; i < x.size() && j < y.size();) {
        if (x[i].first < y[j].first)
          ++i;
        else if (y[j].first < x[i].first)
          ++j;
        else
          links.emplace_back(x[i++].second, y[j++].second);
      }
      std::sort(links.begin(), links.end());
      links.erase(std::unique(links.begin(), links.end()), links.end());
    }
  valence_.assign(cell_nodes, 0);
}

bool Enumerator::connected(const int* pairs, int n) {
  // Filter 2 on the components of each pair's own graph: the union graph is connected iff these
  // components, linked where they share a block node, form one group.
  int offset[4] = {0, 0, 0, 0};
  for (int i = 0; i < n; ++i) offset[i + 1] = offset[i] + pair_[pairs[i]].components;
  const int total = offset[n];
  parent_.resize(total);
  std::iota(parent_.begin(), parent_.end(), 0);
  int groups = total;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const bool swap = pairs[i] > pairs[j];
      const int p = swap ? pairs[j] : pairs[i], q = swap ? pairs[i] : pairs[j];
      const int op = swap ? offset[j] : offset[i], oq = swap ? offset[i] : offset[j];
      for (const auto& [cp, cq] : overlap_[p * kNumBasePairs + q]) {
        const int a = small_find(parent_.data(), op + cp), b = small_find(parent_.data(), oq + cq);
        if (a != b) {
          parent_[a] = b;
          --groups;
        }
      }
    }
  return groups == 1;
}

std::vector<int> face_nodes() {
  // Base nodes on the tet face v1v2v3 (x = 1, the cell face): no weight on v0.
  std::vector<int> out;
  for (int n = 0; n < kNumBaseNodes; ++n)
    if (base_nodes()[n].barycentric[0] == 0.0) out.push_back(n);
  return out;
}

}  // namespace

std::string Interface::key() const {
  std::string key = "nodes ";
  if (nodes.empty()) key += "none";
  for (size_t i = 0; i < nodes.size(); ++i) key += (i ? "," : "") + base_nodes()[nodes[i]].name;
  key += "; edges ";
  if (edges.empty()) key += "none";
  for (size_t i = 0; i < edges.size(); ++i) key += (i ? "," : "") + base_edge_name(edges[i]);
  return key;
}

Interface interface_of(const std::vector<BaseEdge>& edges) {
  // §5.3 "Tileability" / Fig. 5.11: the family is the set of nodes and edges on the cell faces.
  // Each of the 48 tetrahedra meets the cell boundary in one image of face v1v2v3, so that face
  // of the base tetrahedron determines the whole interface.
  static const std::vector<int> on_face = face_nodes();
  auto is_face = [&](int n) { return std::binary_search(on_face.begin(), on_face.end(), n); };
  Interface f;
  for (const BaseEdge& e : edges) {
    for (int n : e)
      if (is_face(n)) f.nodes.push_back(n);
    if (is_face(e[0]) && is_face(e[1])) f.edges.push_back({std::min(e[0], e[1]), std::max(e[0], e[1])});
  }
  std::sort(f.nodes.begin(), f.nodes.end());
  f.nodes.erase(std::unique(f.nodes.begin(), f.nodes.end()), f.nodes.end());
  std::sort(f.edges.begin(), f.edges.end());
  f.edges.erase(std::unique(f.edges.begin(), f.edges.end()), f.edges.end());
  return f;
}

Enumeration enumerate_topologies(const EnumerateOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (options.max_edges < 1 || options.max_edges > 3)
    throw InputError("enumerate: max_edges must be 1, 2 or 3");
  Enumerator enumerator(options);
  Enumeration result;
  std::int64_t passed[6] = {0, 0, 0, 0, 0, 0};
  std::vector<std::vector<int>> survivors;
  std::int64_t total = 0;
  for (int k = 1; k <= options.max_edges; ++k) {
    std::int64_t c = 1;
    for (int i = 0; i < k; ++i) c = c * (kNumBasePairs - i) / (i + 1);
    total += c;
  }
  result.candidates = total;
  std::int64_t done = 0;
  auto visit = [&](const int* pairs, int n) {
    const int level = enumerator.classify(pairs, n);
    for (int s = 0; s < level; ++s) ++passed[s + 1];
    if (level == 5) survivors.emplace_back(pairs, pairs + n);
    if (options.progress && ++done % 4096 == 0) options.progress(static_cast<double>(done) / total);
  };
  int pick[3];
  for (pick[0] = 0; pick[0] < kNumBasePairs; ++pick[0]) visit(pick, 1);
  if (options.max_edges >= 2)
    for (pick[0] = 0; pick[0] < kNumBasePairs; ++pick[0])
      for (pick[1] = pick[0] + 1; pick[1] < kNumBasePairs; ++pick[1]) visit(pick, 2);
  if (options.max_edges >= 3)
    for (pick[0] = 0; pick[0] < kNumBasePairs; ++pick[0])
      for (pick[1] = pick[0] + 1; pick[1] < kNumBasePairs; ++pick[1])
        for (pick[2] = pick[1] + 1; pick[2] < kNumBasePairs; ++pick[2]) visit(pick, 3);
  if (options.progress) options.progress(1.0);

  const char* names[5] = {"no self-intersection", "connected", "no coinciding edges", "no dangling edges",
                          "max valence"};
  for (int s = 0; s < 5; ++s) result.stages.push_back({names[s], passed[s + 1]});

  std::map<std::string, int> family_of;
  for (const std::vector<int>& pairs : survivors) {
    EnumeratedTopology t;
    t.id = static_cast<int>(result.topologies.size()) + 1;
    for (int p : pairs) t.edges.push_back(base_pair(p));
    std::sort(t.edges.begin(), t.edges.end());
    const Pattern pattern = Pattern::from_topology(t.edges);
    const WireNetwork wire = expand_pattern(pattern);
    t.node_orbits = pattern.node_orbits();
    t.node_orbit_sizes.assign(t.node_orbits.size(), 0);
    t.edge_orbit_sizes.assign(t.edges.size(), 0);
    for (int o : wire.node_orbit) ++t.node_orbit_sizes[o];
    for (int o : wire.edge_orbit) ++t.edge_orbit_sizes[o];
    t.printable_at_default = support_test(wire).printable;
    Interface face = interface_of(t.edges);
    auto [it, added] = family_of.emplace(face.key(), static_cast<int>(result.families.size()));
    if (added) result.families.push_back({it->second, std::move(face), {}});
    t.family = it->second;
    result.families[t.family].members.push_back(t.id);
    result.topologies.push_back(std::move(t));
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

std::string topologies_json(const Enumeration& enumeration) {
  using Json = nlohmann::ordered_json;
  Json topologies = Json::array();
  for (const EnumeratedTopology& t : enumeration.topologies) {
    Json edges = Json::array(), names = Json::array(), node_orbits = Json::array(),
         edge_orbits = Json::array();
    for (size_t i = 0; i < t.edges.size(); ++i) {
      edges.push_back({t.edges[i][0], t.edges[i][1]});
      names.push_back(base_edge_name(t.edges[i]));
      edge_orbits.push_back({{"edge", base_edge_name(t.edges[i])}, {"size", t.edge_orbit_sizes[i]}});
    }
    for (size_t i = 0; i < t.node_orbits.size(); ++i)
      node_orbits.push_back({{"node", base_nodes()[t.node_orbits[i]].name}, {"size", t.node_orbit_sizes[i]}});
    topologies.push_back({{"id", t.id},
                          {"edges", edges},
                          {"edge_names", names},
                          {"node_orbits", node_orbits},
                          {"edge_orbits", edge_orbits},
                          {"printable_at_default", t.printable_at_default},
                          {"family", t.family}});
  }
  Json families = Json::array();
  for (const InterfaceFamily& f : enumeration.families)
    families.push_back(
        {{"id", f.id}, {"key", f.interface.key()}, {"size", f.members.size()}, {"members", f.members}});
  // One entry per line: readable, and diffs between runs show which topologies changed.
  auto lines = [](const Json& list) {
    std::string out = "[\n";
    for (size_t i = 0; i < list.size(); ++i)
      out += "  " + list[i].dump() + (i + 1 < list.size() ? ",\n" : "\n");
    return out + " ]";
  };
  return "{\n \"topologies\": " + lines(topologies) + ",\n \"families\": " + lines(families) + "\n}\n";
}

}  // namespace fabkit::texture
