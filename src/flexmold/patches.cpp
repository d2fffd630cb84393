// Patch layouts (thesis §4.2.1, §4.4): Voronoi/Lloyd partition, normal-based merging,
// subdivision, border polylines and pieces. The VSA call is in patches_cgal.cpp.
#include "flexmold/patches.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>
#include <random>
#include <set>
#include <string>
#include <tuple>

#include "core/error.h"
#include "core/union_find.h"

namespace fabkit::flexmold {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The two faces of a manifold edge, or {-1, -1}.
std::array<int, 2> edge_faces(const Topology& topology, int e) {
  if (topology.edge_valence(e) != 2) return {-1, -1};
  const int o = topology.edge_face_offsets[e];
  return {topology.edge_face_list[o], topology.edge_face_list[o + 1]};
}

void check_layout(int num_faces, const PatchLayout& layout, bool allow_unassigned, const char* what) {
  if (static_cast<int>(layout.face_patch.size()) != num_faces)
    throw InputError(std::string(what) + ": the layout has " + std::to_string(layout.face_patch.size()) +
                     " face labels for a mesh of " + std::to_string(num_faces) + " faces");
  const int lo = allow_unassigned ? -1 : 0;
  for (int f = 0; f < num_faces; ++f) {
    const int p = layout.face_patch[f];
    if (p < lo || p >= layout.patches)
      throw InputError(std::string(what) + ": face " + std::to_string(f) + " has patch id " +
                       std::to_string(p) + ", expected 0.." + std::to_string(layout.patches - 1));
  }
}

int num_topology_faces(const Topology& topology) { return static_cast<int>(topology.face_edges.size()); }

// Labels the edge-connected components of faces for which `same(f, g)` holds across the edge;
// components are numbered in the order of their smallest face. Returns the component count.
template <typename Same>
int label_components(const Topology& topology, std::vector<int>& component, Same same) {
  const int num_faces = num_topology_faces(topology);
  component.assign(num_faces, -1);
  int count = 0;
  std::vector<int> stack;
  for (int start = 0; start < num_faces; ++start) {
    if (component[start] >= 0) continue;
    component[start] = count;
    stack.push_back(start);
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      for (int k = 0; k < 3; ++k) {
        const int g = topology.neighbor(f, k);
        if (g < 0 || component[g] >= 0 || !same(f, g, topology.face_edges[f][k])) continue;
        component[g] = count;
        stack.push_back(g);
      }
    }
    ++count;
  }
  return count;
}

// Angle between two area-weighted normal sums; π when either cancels (such a patch never merges).
double normal_angle(const Vec3& a, double area_a, const Vec3& b, double area_b) {
  if (a.norm() <= 1e-9 * area_a || b.norm() <= 1e-9 * area_b) return std::numbers::pi;
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// Seeds of the Voronoi partition: farthest-point sampling by geodesic distance (§4.4, [Lév14]).
std::vector<int> farthest_point_seeds(const HeatGeodesicSolver& geodesic, const std::vector<int>& referenced,
                                      int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> pick(0, static_cast<int>(referenced.size()) - 1);
  std::vector<int> seeds{referenced[pick(rng)]};
  while (static_cast<int>(seeds.size()) < count) {
    const Eigen::VectorXd d = geodesic.distance(seeds);
    int best = -1;
    for (int v : referenced)  // +inf (a component without a seed yet) wins; ties: lowest index
      if (best < 0 || d[v] > d[best]) best = v;
    if (!(d[best] > 0.0)) break;  // every vertex is a seed already
    seeds.push_back(best);
  }
  return seeds;
}

// Faces to the nearest seed (mean of the three vertex distances); -1 where every seed is at +inf.
std::vector<int> assign_to_seeds(const Mesh& mesh, const std::vector<Eigen::VectorXd>& distance) {
  std::vector<int> label(mesh.num_faces(), -1);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Tri& t = mesh.faces[f];
    double best = kInf;
    for (size_t i = 0; i < distance.size(); ++i) {
      const Eigen::VectorXd& d = distance[i];
      const double df = (d[t[0]] + d[t[1]] + d[t[2]]) / 3.0;
      if (df < best) {
        best = df;
        label[f] = static_cast<int>(i);
      }
    }
  }
  return label;
}

// Lloyd step: the vertex of each cell nearest to the cell's area-weighted centroid, which
// minimizes Σ_f area_f·|x − c_f|² = A·|x − g|² + const over the cell's vertices.
std::vector<int> recentred_seeds(const Mesh& mesh, const std::vector<int>& label,
                                 const std::vector<int>& seeds) {
  const size_t k = seeds.size();
  std::vector<Vec3> moment(k, Vec3::Zero());
  std::vector<double> area(k, 0.0);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    if (label[f] < 0) continue;
    const double a = face_area(mesh, f);
    moment[label[f]] += a * face_centroid(mesh, f);
    area[label[f]] += a;
  }
  std::vector<int> best(k, -1);
  std::vector<double> best_d2(k, kInf);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const int i = label[f];
    if (i < 0 || !(area[i] > 0.0)) continue;
    const Vec3 g = moment[i] / area[i];
    for (int v : mesh.faces[f]) {
      const double d2 = (mesh.positions[v] - g).squaredNorm();
      if (d2 < best_d2[i] || (d2 == best_d2[i] && v < best[i])) {
        best_d2[i] = d2;
        best[i] = v;
      }
    }
  }
  std::vector<int> next = seeds;
  std::set<int> taken(seeds.begin(), seeds.end());
  for (size_t i = 0; i < k; ++i) {
    if (best[i] < 0 || best[i] == seeds[i] || taken.count(best[i])) continue;  // empty cell, or collision
    taken.erase(seeds[i]);
    taken.insert(best[i]);
    next[i] = best[i];
  }
  return next;
}

// Walks one border polyline from vertex `start` along border edge `first` until a corner (or,
// for a closed loop, back to `start`).
Polyline walk_polyline(const Mesh& mesh, const Topology& topology, const std::vector<int>& offsets,
                       const std::vector<int>& incident, const std::vector<char>& corner,
                       std::vector<int>& edge_polyline, int id, int start, int first) {
  Polyline line;
  int v = start, e = first;
  while (true) {
    edge_polyline[e] = id;
    line.vertices.push_back(v);
    line.edges.push_back(e);
    const int w = topology.edges[e][0] == v ? topology.edges[e][1] : topology.edges[e][0];
    line.length_mm += (mesh.positions[w] - mesh.positions[v]).norm();
    if (corner[w] || w == start) {
      line.vertices.push_back(w);
      break;
    }
    // A non-corner has exactly two border edges: continue on the other one.
    const int a = incident[offsets[w]], b = incident[offsets[w] + 1];
    e = a == e ? b : a;
    FABKIT_ASSERT(edge_polyline[e] < 0, "border walk met a visited edge at a non-corner vertex");
    v = w;
  }
  return line;
}

}  // namespace

std::vector<double> patch_areas(const Mesh& mesh, const PatchLayout& layout) {
  check_layout(mesh.num_faces(), layout, false, "patch_areas");
  std::vector<double> area(layout.patches, 0.0);
  for (int f = 0; f < mesh.num_faces(); ++f) area[layout.face_patch[f]] += face_area(mesh, f);
  return area;
}

std::vector<Vec3> patch_normals(const Mesh& mesh, const PatchLayout& layout) {
  check_layout(mesh.num_faces(), layout, false, "patch_normals");
  std::vector<Vec3> sum(layout.patches, Vec3::Zero());
  std::vector<double> area(layout.patches, 0.0);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const double a = face_area(mesh, f);
    sum[layout.face_patch[f]] += a * face_normal(mesh, f);
    area[layout.face_patch[f]] += a;
  }
  for (int p = 0; p < layout.patches; ++p)
    sum[p] = sum[p].norm() > 1e-9 * area[p] ? Vec3(sum[p].normalized()) : Vec3(Vec3::Zero());
  return sum;
}

std::vector<int> patch_components(const Topology& topology, const PatchLayout& layout) {
  check_layout(num_topology_faces(topology), layout, false, "patch_components");
  std::vector<int> component;
  label_components(topology, component,
                   [&](int f, int g, int) { return layout.face_patch[f] == layout.face_patch[g]; });
  std::vector<std::set<int>> seen(layout.patches);
  for (size_t f = 0; f < component.size(); ++f) seen[layout.face_patch[f]].insert(component[f]);
  std::vector<int> result(layout.patches);
  for (int p = 0; p < layout.patches; ++p) result[p] = static_cast<int>(seen[p].size());
  return result;
}

PatchLayout make_patches_connected(const Mesh& mesh, const Topology& topology, PatchLayout layout) {
  const int num_faces = mesh.num_faces();
  check_layout(num_faces, layout, true, "make_patches_connected");
  FABKIT_ASSERT(num_topology_faces(topology) == num_faces, "topology built on another mesh");
  std::vector<int>& label = layout.face_patch;

  // Each patch keeps its largest component (ties: the one with the smallest face).
  std::vector<int> component;
  const int count = label_components(
      topology, component, [&](int f, int g, int) { return label[f] >= 0 && label[f] == label[g]; });
  std::vector<double> component_area(count, 0.0);
  for (int f = 0; f < num_faces; ++f) component_area[component[f]] += face_area(mesh, f);
  std::vector<int> keep(layout.patches, -1);
  for (int f = 0; f < num_faces; ++f) {
    const int p = label[f];
    if (p >= 0 && (keep[p] < 0 || component_area[component[f]] > component_area[keep[p]]))
      keep[p] = component[f];
  }
  for (int f = 0; f < num_faces; ++f)
    if (label[f] >= 0 && component[f] != keep[label[f]]) label[f] = -1;

  // Breadth-first flood of the unassigned faces, in rounds: a face takes the patch of its first
  // neighbour (face-edge order) assigned before the round, so the result does not depend on the
  // visiting order, and each patch grows only by adjacent faces (it stays connected).
  std::vector<int> frontier;
  for (int f = 0; f < num_faces; ++f)
    if (label[f] < 0) frontier.push_back(f);
  while (!frontier.empty()) {
    std::vector<std::pair<int, int>> taken;
    std::vector<int> rest;
    for (int f : frontier) {
      int p = -1;
      for (int k = 0; k < 3 && p < 0; ++k) {
        const int g = topology.neighbor(f, k);
        if (g >= 0) p = label[g];
      }
      if (p >= 0)
        taken.emplace_back(f, p);
      else
        rest.push_back(f);
    }
    if (taken.empty()) break;
    for (auto [f, p] : taken) label[f] = p;
    frontier.swap(rest);
  }

  // Compact the surviving ids (relative order kept), then one new patch per leftover component.
  std::vector<int> remap(layout.patches, -1);
  int next = 0;
  for (int p = 0; p < layout.patches; ++p)
    if (keep[p] >= 0) remap[p] = next++;
  std::vector<int> leftover;
  label_components(topology, leftover, [&](int f, int g, int) { return label[f] < 0 && label[g] < 0; });
  std::vector<int> leftover_patch(num_faces, -1);
  for (int f = 0; f < num_faces; ++f) {
    if (label[f] >= 0) {
      label[f] = remap[label[f]];
    } else {
      if (leftover_patch[leftover[f]] < 0) leftover_patch[leftover[f]] = next++;
      label[f] = leftover_patch[leftover[f]];
    }
  }
  layout.patches = next;
  return layout;
}

PatchLayout voronoi_patches(const Mesh& mesh, const Topology& topology, const HeatGeodesicSolver& geodesic,
                            const VoronoiOptions& options) {
  if (mesh.empty()) throw InputError("voronoi_patches: empty mesh");
  if (options.patches < 1 || options.patches > mesh.num_faces())
    throw InputError("voronoi_patches: patches = " + std::to_string(options.patches) + ", expected 1.." +
                     std::to_string(mesh.num_faces()));
  if (options.lloyd_iterations < 0) throw InputError("voronoi_patches: lloyd_iterations must be >= 0");
  FABKIT_ASSERT(geodesic.num_vertices() == mesh.num_vertices(), "geodesic solver built on another mesh");

  std::vector<char> used(mesh.num_vertices(), 0);
  for (const Tri& t : mesh.faces)
    for (int v : t) used[v] = 1;
  std::vector<int> referenced;
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (used[v]) referenced.push_back(v);

  std::vector<int> seeds = farthest_point_seeds(geodesic, referenced, options.patches, options.seed);
  std::vector<Eigen::VectorXd> distance(seeds.size());
  for (size_t i = 0; i < seeds.size(); ++i) distance[i] = geodesic.distance(seeds[i]);
  std::vector<int> label = assign_to_seeds(mesh, distance);
  for (int it = 0; it < options.lloyd_iterations; ++it) {
    const std::vector<int> next = recentred_seeds(mesh, label, seeds);
    if (next == seeds) break;
    for (size_t i = 0; i < seeds.size(); ++i)
      if (next[i] != seeds[i]) distance[i] = geodesic.distance(next[i]);
    seeds = next;
    label = assign_to_seeds(mesh, distance);
  }
  return make_patches_connected(mesh, topology, {std::move(label), static_cast<int>(seeds.size())});
}

PatchLayout field_patches(const Mesh& mesh, const Topology& topology, const HeatGeodesicSolver& geodesic,
                          const std::vector<Vec3>& directions, const VoronoiOptions& options) {
  if (mesh.empty()) throw InputError("field_patches: empty mesh");
  if (options.patches < 1 || options.patches > mesh.num_faces())
    throw InputError("field_patches: patches = " + std::to_string(options.patches) + ", expected 1.." +
                     std::to_string(mesh.num_faces()));
  if (static_cast<int>(directions.size()) != mesh.num_faces())
    throw InputError("field_patches: " + std::to_string(directions.size()) + " field directions for " +
                     std::to_string(mesh.num_faces()) + " faces");
  if (options.lloyd_iterations < 0) throw InputError("field_patches: lloyd_iterations must be >= 0");
  FABKIT_ASSERT(geodesic.num_vertices() == mesh.num_vertices(), "geodesic solver built on another mesh");
  const int nv = mesh.num_vertices();
  std::vector<int> vertex_face(nv, -1);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int v : mesh.faces[f])
      if (vertex_face[v] < 0) vertex_face[v] = f;
  // Distance from seed s: its geodesic distance g times the L∞/L2 ratio of the direction to the
  // point in the seed's cross frame, max(|cos φ|, |sin φ|) with φ the angle between the
  // displacement (projected into the seed's tangent plane) and an arm: on a plane with a
  // constant cross this is exactly the L∞ norm in the field's frame.
  const auto distance_from = [&](int source) {
    Eigen::VectorXd d = geodesic.distance(source);
    const int f = vertex_face[source];
    const Vec3 n = face_normal(mesh, f);
    Vec3 u = directions[f] - directions[f].dot(n) * n;
    if (!u.allFinite() || !(u.norm() > 1e-12)) return d;  // no cross here: geodesic distance
    u.normalize();
    const Vec3 w = n.cross(u);
    for (int v = 0; v < nv; ++v) {
      const Vec3 x = mesh.positions[v] - mesh.positions[source];
      const double a = std::abs(x.dot(u)), b = std::abs(x.dot(w)), t = std::hypot(a, b);
      if (t > 1e-12 && std::isfinite(d[v])) d[v] *= std::max(a, b) / t;
    }
    return d;
  };

  std::vector<char> used(nv, 0);
  for (const Tri& t : mesh.faces)
    for (int v : t) used[v] = 1;
  std::vector<int> referenced;
  for (int v = 0; v < nv; ++v)
    if (used[v]) referenced.push_back(v);
  std::vector<int> seeds = farthest_point_seeds(geodesic, referenced, options.patches, options.seed);
  std::vector<Eigen::VectorXd> distance(seeds.size());
  for (size_t i = 0; i < seeds.size(); ++i) distance[i] = distance_from(seeds[i]);
  std::vector<int> label = assign_to_seeds(mesh, distance);
  for (int it = 0; it < options.lloyd_iterations; ++it) {
    const std::vector<int> next = recentred_seeds(mesh, label, seeds);
    if (next == seeds) break;
    for (size_t i = 0; i < seeds.size(); ++i)
      if (next[i] != seeds[i]) distance[i] = distance_from(next[i]);
    seeds = next;
    label = assign_to_seeds(mesh, distance);
  }
  return make_patches_connected(mesh, topology, {std::move(label), static_cast<int>(seeds.size())});
}

PatchLayout voronoi_patches(const Mesh& mesh, const VoronoiOptions& options) {
  if (mesh.empty()) throw InputError("voronoi_patches: empty mesh");
  const Topology topology = build_topology(mesh);
  const HeatGeodesicSolver geodesic(mesh);
  return voronoi_patches(mesh, topology, geodesic, options);
}

PatchLayout merge_by_normals(const Mesh& mesh, const Topology& topology, const PatchLayout& layout,
                             double angle_rad) {
  check_layout(mesh.num_faces(), layout, false, "merge_by_normals");
  FABKIT_ASSERT(num_topology_faces(topology) == mesh.num_faces(), "topology built on another mesh");
  const int n = layout.patches;
  std::vector<Vec3> normal(n, Vec3::Zero());  // Σ area·normal: merging two patches adds them
  std::vector<double> area(n, 0.0);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const double a = face_area(mesh, f);
    normal[layout.face_patch[f]] += a * face_normal(mesh, f);
    area[layout.face_patch[f]] += a;
  }
  std::vector<std::set<int>> adjacent(n);
  for (int e = 0; e < topology.num_edges(); ++e) {
    const auto [f, g] = edge_faces(topology, e);
    if (f < 0) continue;
    const int p = layout.face_patch[f], q = layout.face_patch[g];
    if (p == q) continue;
    adjacent[p].insert(q);
    adjacent[q].insert(p);
  }

  // Min-heap of candidate merges; an entry is stale once either patch changed (version) or died.
  using Entry = std::tuple<double, int, int, int, int>;  // angle, a < b, version a, version b
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> heap;
  std::vector<int> version(n, 0);
  const auto push = [&](int a, int b) {
    if (a > b) std::swap(a, b);
    heap.emplace(normal_angle(normal[a], area[a], normal[b], area[b]), a, b, version[a], version[b]);
  };
  for (int p = 0; p < n; ++p)
    for (int q : adjacent[p])
      if (p < q) push(p, q);
  UnionFind sets(n);
  while (!heap.empty()) {
    const auto [angle, a, b, va, vb] = heap.top();
    heap.pop();
    if (sets.find(a) != a || sets.find(b) != b || version[a] != va || version[b] != vb) continue;
    if (!(angle < angle_rad)) break;  // the smallest valid candidate: nothing else can merge
    // b joins a (a < b, so a set keeps its smallest id).
    sets.unite(a, b);
    normal[a] += normal[b];
    area[a] += area[b];
    for (int c : adjacent[b]) {
      adjacent[c].erase(b);
      if (c != a) {
        adjacent[c].insert(a);
        adjacent[a].insert(c);
      }
    }
    adjacent[a].erase(b);
    adjacent[b].clear();
    ++version[a];
    for (int c : adjacent[a]) push(a, c);
  }

  std::vector<int> remap(n, -1);
  int next = 0;
  for (int p = 0; p < n; ++p)
    if (sets.find(p) == p) remap[p] = next++;
  PatchLayout merged{std::vector<int>(mesh.num_faces()), next};
  for (int f = 0; f < mesh.num_faces(); ++f) merged.face_patch[f] = remap[sets.find(layout.face_patch[f])];
  return merged;
}

PatchLayout subdivide_patch(const Mesh& mesh, const PatchLayout& layout, int patch,
                            const VoronoiOptions& options) {
  check_layout(mesh.num_faces(), layout, false, "subdivide_patch");
  if (patch < 0 || patch >= layout.patches)
    throw InputError("subdivide_patch: patch " + std::to_string(patch) + " out of range 0.." +
                     std::to_string(layout.patches - 1));
  // The patch's faces as a mesh of their own (shared vertices stay shared, so its edge adjacency
  // is the original one restricted to the patch).
  Mesh part;
  std::vector<int> local(mesh.num_vertices(), -1), original_face;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    if (layout.face_patch[f] != patch) continue;
    Tri t;
    for (int k = 0; k < 3; ++k) {
      int& l = local[mesh.faces[f][k]];
      if (l < 0) {
        l = part.num_vertices();
        part.positions.push_back(mesh.positions[mesh.faces[f][k]]);
      }
      t[k] = l;
    }
    part.faces.push_back(t);
    original_face.push_back(f);
  }
  if (options.patches < 2 || options.patches > part.num_faces())
    throw InputError("subdivide_patch: " + std::to_string(options.patches) + " parts for a patch of " +
                     std::to_string(part.num_faces()) + " faces, expected 2.." +
                     std::to_string(part.num_faces()));
  const PatchLayout split = voronoi_patches(part, options);
  PatchLayout result = layout;
  for (int i = 0; i < part.num_faces(); ++i) {
    const int q = split.face_patch[i];
    result.face_patch[original_face[i]] = q == 0 ? patch : layout.patches + q - 1;
  }
  result.patches = layout.patches + split.patches - 1;
  return result;
}

CutLayout border_polylines(const Mesh& mesh, const Topology& topology, const PatchLayout& layout) {
  check_layout(mesh.num_faces(), layout, false, "border_polylines");
  FABKIT_ASSERT(num_topology_faces(topology) == mesh.num_faces(), "topology built on another mesh");
  const int num_edges = topology.num_edges(), num_vertices = mesh.num_vertices();
  std::vector<std::array<int, 2>> pair(num_edges, {-1, -1});  // sorted patch pair of a border edge
  for (int e = 0; e < num_edges; ++e) {
    const auto [f, g] = edge_faces(topology, e);
    if (f < 0 || layout.face_patch[f] == layout.face_patch[g]) continue;
    pair[e] = {std::min(layout.face_patch[f], layout.face_patch[g]),
               std::max(layout.face_patch[f], layout.face_patch[g])};
  }
  // Border edges around each vertex (CSR, ascending edge ids).
  std::vector<int> offsets(num_vertices + 1, 0), incident;
  for (int e = 0; e < num_edges; ++e)
    if (pair[e][0] >= 0)
      for (int v : topology.edges[e]) ++offsets[v + 1];
  std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
  incident.resize(offsets.back());
  std::vector<int> fill(offsets.begin(), offsets.end() - 1);
  for (int e = 0; e < num_edges; ++e)
    if (pair[e][0] >= 0)
      for (int v : topology.edges[e]) incident[fill[v]++] = e;

  CutLayout cuts;
  cuts.edge_polyline.assign(num_edges, -1);
  std::vector<char> corner(num_vertices, 0);
  for (int v = 0; v < num_vertices; ++v) {
    const int degree = offsets[v + 1] - offsets[v];
    corner[v] = degree > 0 && (degree != 2 || pair[incident[offsets[v]]] != pair[incident[offsets[v] + 1]]);
  }
  const auto add = [&](int start, int first, bool closed) {
    const int id = static_cast<int>(cuts.polylines.size());
    Polyline line =
        walk_polyline(mesh, topology, offsets, incident, corner, cuts.edge_polyline, id, start, first);
    line.patches = pair[first];
    line.closed = closed;
    cuts.polylines.push_back(std::move(line));
  };
  for (int v = 0; v < num_vertices; ++v) {
    if (!corner[v]) continue;
    cuts.corners.push_back(v);
    for (int i = offsets[v]; i < offsets[v + 1]; ++i)
      if (cuts.edge_polyline[incident[i]] < 0) add(v, incident[i], false);
  }
  // What is left are loops through no corner; each starts at its first edge's smaller vertex.
  for (int e = 0; e < num_edges; ++e) {
    if (pair[e][0] < 0 || cuts.edge_polyline[e] >= 0) continue;
    cuts.corners.push_back(topology.edges[e][0]);
    add(topology.edges[e][0], e, true);
  }
  std::sort(cuts.corners.begin(), cuts.corners.end());
  return cuts;
}

CutLayout split_polylines(const Mesh& mesh, const CutLayout& cuts, const std::vector<char>& select,
                          double max_length_mm, std::vector<int>& origin) {
  if (select.size() != cuts.polylines.size())
    throw InputError("split_polylines: " + std::to_string(select.size()) + " flags for " +
                     std::to_string(cuts.polylines.size()) + " polylines");
  if (!(max_length_mm > 0.0)) throw InputError("split_polylines: the segment length must be positive");
  CutLayout out;
  out.edge_polyline.assign(cuts.edge_polyline.size(), -1);
  out.corners = cuts.corners;
  origin.clear();
  const auto add = [&](Polyline line, int from) {
    const int id = static_cast<int>(out.polylines.size());
    for (int e : line.edges) out.edge_polyline[e] = id;
    out.polylines.push_back(std::move(line));
    origin.push_back(from);
  };
  for (int i = 0; i < static_cast<int>(cuts.polylines.size()); ++i) {
    const Polyline& line = cuts.polylines[i];
    const int edges = static_cast<int>(line.edges.size());
    int parts = static_cast<int>(std::ceil(line.length_mm / max_length_mm - 1e-9));
    if (line.closed) parts = std::max(parts, 2);
    parts = std::min(parts, edges);
    if (!select[i] || parts < 2) {
      add(line, i);
      continue;
    }
    // Cut at the vertex nearest to each k·length/parts along the line, at least one edge apart.
    std::vector<double> along(edges + 1, 0.0);
    for (int k = 0; k < edges; ++k)
      along[k + 1] = along[k] + (mesh.positions[line.vertices[k + 1]] - mesh.positions[line.vertices[k]]).norm();
    std::vector<int> cut_at{0};
    for (int k = 1; k < parts; ++k) {
      const double target = along[edges] * k / parts;
      int best = cut_at.back() + 1;
      for (int v = best; v <= edges - (parts - k); ++v)
        if (std::abs(along[v] - target) < std::abs(along[best] - target)) best = v;
      cut_at.push_back(best);
    }
    cut_at.push_back(edges);
    for (int k = 0; k + 1 < static_cast<int>(cut_at.size()); ++k) {
      Polyline seg;
      seg.patches = line.patches;
      seg.closed = false;
      seg.vertices.assign(line.vertices.begin() + cut_at[k], line.vertices.begin() + cut_at[k + 1] + 1);
      seg.edges.assign(line.edges.begin() + cut_at[k], line.edges.begin() + cut_at[k + 1]);
      seg.length_mm = along[cut_at[k + 1]] - along[cut_at[k]];
      if (k > 0) out.corners.push_back(seg.vertices.front());
      add(std::move(seg), i);
    }
  }
  std::sort(out.corners.begin(), out.corners.end());
  out.corners.erase(std::unique(out.corners.begin(), out.corners.end()), out.corners.end());
  return out;
}

PatchLayout pieces_from_cuts(const Topology& topology, const CutLayout& cuts, const std::vector<char>& kept) {
  if (kept.size() != cuts.polylines.size())
    throw InputError("pieces_from_cuts: " + std::to_string(kept.size()) + " kept flags for " +
                     std::to_string(cuts.polylines.size()) + " polylines");
  if (static_cast<int>(cuts.edge_polyline.size()) != topology.num_edges())
    throw InputError("pieces_from_cuts: the cut layout was built on another mesh");
  PatchLayout pieces;
  pieces.patches = label_components(topology, pieces.face_patch, [&](int, int, int e) {
    const int p = cuts.edge_polyline[e];
    return p < 0 || !kept[p];
  });
  return pieces;
}

double cut_length(const CutLayout& cuts, const std::vector<char>& kept) {
  if (kept.size() != cuts.polylines.size())
    throw InputError("cut_length: " + std::to_string(kept.size()) + " kept flags for " +
                     std::to_string(cuts.polylines.size()) + " polylines");
  double length = 0.0;
  for (size_t i = 0; i < kept.size(); ++i)
    if (kept[i]) length += cuts.polylines[i].length_mm;
  return length;
}

}  // namespace fabkit::flexmold
