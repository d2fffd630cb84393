#include "texture/symmetry.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "core/error.h"
#include "core/union_find.h"

namespace fabkit::texture {

namespace {

std::vector<CubeSymmetry> make_cube_symmetries() {
  // O_h = all signed permutation matrices (§5.3: the reflections about the 3 axis planes and the
  // 6 diagonal planes generate it); std::next_permutation from the sorted order puts the identity first.
  std::vector<CubeSymmetry> group;
  std::array<int, 3> perm = {0, 1, 2};
  do {
    for (int signs = 0; signs < 8; ++signs) {
      CubeSymmetry m = CubeSymmetry::Zero();
      for (int i = 0; i < 3; ++i) m(i, perm[i]) = (signs >> i) & 1 ? -1 : 1;
      group.push_back(m);
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  return group;
}

std::array<BaseNode, kNumBaseNodes> make_base_nodes() {
  const std::array<Vec3, 4>& v = base_tetrahedron();
  std::array<BaseNode, kNumBaseNodes> nodes;
  int n = 0;
  auto add = [&](std::string name, NodeKind kind, std::vector<int> simplex) {
    BaseNode& node = nodes[n++];
    node.name = std::move(name);
    node.kind = kind;
    node.simplex = std::move(simplex);
    node.barycentric.fill(0.0);
    node.position = Vec3::Zero();
    // Default position: the centroid of the node's simplex (Fig. 5.8: corners, edge midpoints,
    // face centroids, tet centroid).
    const double w = 1.0 / static_cast<double>(node.simplex.size());
    for (int c : node.simplex) {
      node.barycentric[c] = w;
      node.position += w * v[c];
    }
  };
  for (int i = 0; i < 4; ++i) add("V" + std::to_string(i), NodeKind::kVertex, {i});
  int e = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) add("E" + std::to_string(e++), NodeKind::kEdge, {i, j});
  for (int i = 0; i < 4; ++i) {
    std::vector<int> face;
    for (int c = 0; c < 4; ++c)
      if (c != i) face.push_back(c);
    add("F" + std::to_string(i), NodeKind::kFace, face);
  }
  add("T0", NodeKind::kInterior, {0, 1, 2, 3});
  return nodes;
}

// Wraps x into (−1, 1] (translation by multiples of the period 2).
double wrap_period(double x) { return x - 2.0 * std::ceil((x - 1.0) / 2.0); }

// Relabels arbitrary labels to 0, 1, … in order of first appearance.
std::vector<int> first_appearance_ids(const std::vector<int>& labels) {
  std::map<int, int> ids;
  std::vector<int> out(labels.size());
  for (size_t i = 0; i < labels.size(); ++i) {
    auto [it, added] = ids.emplace(labels[i], static_cast<int>(ids.size()));
    out[i] = it->second;
  }
  return out;
}

}  // namespace

const std::vector<CubeSymmetry>& cube_symmetries() {
  static const std::vector<CubeSymmetry> group = make_cube_symmetries();
  return group;
}

Vec3 apply_symmetry(const CubeSymmetry& g, const Vec3& p) { return g.cast<double>() * p; }

const std::array<Vec3, 4>& base_tetrahedron() {
  static const std::array<Vec3, 4> corners = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(1, 1, 1)};
  return corners;
}

const std::array<BaseNode, kNumBaseNodes>& base_nodes() {
  static const std::array<BaseNode, kNumBaseNodes> nodes = make_base_nodes();
  return nodes;
}

int find_base_node(std::string_view name) {
  const auto& nodes = base_nodes();
  for (int i = 0; i < kNumBaseNodes; ++i)
    if (nodes[i].name == name) return i;
  return -1;
}

std::string base_edge_name(const BaseEdge& edge) {
  return base_nodes()[edge[0]].name + "-" + base_nodes()[edge[1]].name;
}

int base_pair_index(int a, int b) {
  FABKIT_ASSERT(a != b && a >= 0 && b >= 0 && a < kNumBaseNodes && b < kNumBaseNodes, "bad base node pair");
  if (a > b) std::swap(a, b);
  // Rows 0..a−1 hold (kNumBaseNodes − 1 − r) pairs each.
  return a * (2 * kNumBaseNodes - a - 1) / 2 + (b - a - 1);
}

BaseEdge base_pair(int index) {
  FABKIT_ASSERT(index >= 0 && index < kNumBasePairs, "bad base pair index");
  int a = 0;
  while (index >= kNumBaseNodes - 1 - a) index -= kNumBaseNodes - 1 - a++;
  return {a, a + 1 + index};
}

Vec3 base_node_position(int node, std::span<const double> offsets) {
  const BaseNode& n = base_nodes().at(node);
  if (offsets.empty()) return n.position;
  FABKIT_ASSERT(static_cast<int>(offsets.size()) == n.dofs(), "wrong number of offsets for " + n.name);
  const std::array<Vec3, 4>& v = base_tetrahedron();
  double first = 1.0;
  Vec3 p = Vec3::Zero();
  for (int k = 0; k < n.dofs(); ++k) {
    first -= offsets[k];
    p += offsets[k] * v[n.simplex[k + 1]];
  }
  return p + first * v[n.simplex[0]];
}

bool in_base_tetrahedron(const Vec3& p, double tol) {
  return p.x() <= 1.0 + tol && p.x() >= p.y() - tol && p.y() >= p.z() - tol && p.z() >= -tol;
}

Vec3 orbit_representative(const Vec3& p, bool periodic) {
  std::array<double, 3> c;
  for (int i = 0; i < 3; ++i) c[i] = std::abs(periodic ? wrap_period(p[i]) : p[i]);
  std::sort(c.begin(), c.end(), std::greater<>());
  return Vec3(c[0], c[1], c[2]);
}

std::vector<int> point_orbits(const std::vector<Vec3>& points, bool periodic, double tol) {
  // The base tetrahedron is a strict fundamental domain, so two points share an orbit exactly
  // when their representatives coincide.
  PointIndex reps(tol);
  std::vector<int> ids(points.size());
  for (size_t i = 0; i < points.size(); ++i) ids[i] = reps.insert(orbit_representative(points[i], periodic));
  return ids;
}

std::vector<int> edge_orbits(const std::vector<Vec3>& points, const std::vector<std::array<int, 2>>& edges,
                             bool periodic, double tol) {
  PointIndex index(tol);
  std::vector<int> id_of(points.size());
  for (size_t i = 0; i < points.size(); ++i) id_of[i] = index.insert(points[i]);
  std::map<std::pair<int, int>, int> edge_of;
  for (size_t e = 0; e < edges.size(); ++e) {
    const int a = id_of[edges[e][0]], b = id_of[edges[e][1]];
    edge_of.emplace(std::minmax(a, b), static_cast<int>(e));
  }
  UnionFind orbits(static_cast<int>(edges.size()));
  const int shifts = periodic ? 1 : 0;
  for (size_t e = 0; e < edges.size(); ++e) {
    const Vec3& p = points[edges[e][0]];
    const Vec3& q = points[edges[e][1]];
    for (const CubeSymmetry& g : cube_symmetries()) {
      const Vec3 gp = apply_symmetry(g, p), gq = apply_symmetry(g, q);
      for (int i = -shifts; i <= shifts; ++i)
        for (int j = -shifts; j <= shifts; ++j)
          for (int k = -shifts; k <= shifts; ++k) {
            const Vec3 t(2.0 * i, 2.0 * j, 2.0 * k);
            const int a = index.find(gp + t), b = index.find(gq + t);
            if (a < 0 || b < 0) continue;
            auto it = edge_of.find(std::minmax(a, b));
            if (it != edge_of.end()) orbits.unite(static_cast<int>(e), it->second);
          }
    }
  }
  std::vector<int> roots(edges.size());
  for (size_t e = 0; e < edges.size(); ++e) roots[e] = orbits.find(static_cast<int>(e));
  return first_appearance_ids(roots);
}

}  // namespace fabkit::texture
