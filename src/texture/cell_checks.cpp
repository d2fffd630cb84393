#include "texture/cell_checks.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <numeric>
#include <unordered_map>

#include "core/point_index.h"

namespace fabkit::texture {

VoidCount count_enclosed_voids(const std::vector<double>& phi, int n, double min_depth) {
  const auto at = [n](int i, int j, int k) { return (static_cast<size_t>(i) * n + j) * n + k; };
  std::vector<std::array<int, 3>> lift(phi.size());
  std::vector<char> seen(phi.size(), 0);
  VoidCount count;
  std::vector<size_t> queue;
  for (size_t s = 0; s < phi.size(); ++s) {
    if (seen[s] || phi[s] < 0) continue;
    bool percolates = false;
    double depth = phi[s];
    queue.assign(1, s);
    seen[s] = 1;
    lift[s] = {static_cast<int>(s / (static_cast<size_t>(n) * n)), static_cast<int>((s / n) % n), static_cast<int>(s % n)};
    for (size_t q = 0; q < queue.size(); ++q) {
      const size_t cur = queue[q];
      const std::array<int, 3> l = lift[cur];
      const std::array<int, 3> c{static_cast<int>(cur / (static_cast<size_t>(n) * n)), static_cast<int>((cur / n) % n),
                                 static_cast<int>(cur % n)};
      depth = std::max(depth, phi[cur]);
      for (int a = 0; a < 3; ++a)
        for (int d = -1; d <= 1; d += 2) {
          std::array<int, 3> m = l, w = c;
          m[a] += d;
          w[a] += d;
          if (w[a] < 0) w[a] += n;
          if (w[a] >= n) w[a] -= n;
          const size_t id = at(w[0], w[1], w[2]);
          if (phi[id] < 0) continue;
          if (seen[id]) {
            if (lift[id] != m) percolates = true;
            continue;
          }
          seen[id] = 1;
          lift[id] = m;
          queue.push_back(id);
        }
    }
    if (!percolates) ++(depth < min_depth ? count.pockets : count.voids);
  }
  return count;
}

void surface_defects(const Mesh& surface, SurfaceCheck* check, std::vector<int>* bad) {
  SurfaceCheck c;
  std::unordered_map<std::uint64_t, int> directed;  // (u, v) → count
  directed.reserve(surface.faces.size() * 3);
  for (const Tri& f : surface.faces)
    for (int k = 0; k < 3; ++k)
      ++directed[(static_cast<std::uint64_t>(f[k]) << 32) | static_cast<std::uint32_t>(f[(k + 1) % 3])];
  std::vector<char> flagged(surface.positions.size(), 0);
  for (const auto& [key, count] : directed) {
    const std::uint64_t u = key >> 32, v = key & 0xffffffffu;
    const auto it = directed.find((v << 32) | u);
    const int back = it == directed.end() ? 0 : it->second;
    if (back != 0 && count == 1 && back == 1) continue;
    if (back == 0) ++c.boundary_edges;
    else ++c.non_manifold_edges;
    flagged[u] = flagged[v] = 1;
  }
  // One fan per vertex: the link edges (next → previous corner) must form a single cycle.
  std::vector<std::vector<std::pair<int, int>>> link(surface.positions.size());
  for (const Tri& f : surface.faces)
    for (int k = 0; k < 3; ++k) link[f[k]].push_back({f[(k + 1) % 3], f[(k + 2) % 3]});
  for (size_t vi = 0; vi < link.size(); ++vi) {
    const auto& l = link[vi];
    if (l.empty()) continue;
    std::unordered_map<int, int> next;
    bool non_manifold = false;
    for (const auto& [a, b] : l)
      if (!next.emplace(a, b).second) non_manifold = true;
    if (!non_manifold) {
      int steps = 0, x = l[0].first;
      do {
        const auto it = next.find(x);
        if (it == next.end()) {
          non_manifold = true;
          break;
        }
        x = it->second;
        ++steps;
      } while (x != l[0].first && steps <= static_cast<int>(l.size()));
      if (steps != static_cast<int>(l.size())) non_manifold = true;
    }
    if (non_manifold) {
      ++c.non_manifold_vertices;
      flagged[vi] = 1;
    }
  }
  c.closed = c.boundary_edges == 0 && c.non_manifold_edges == 0;
  c.manifold = c.non_manifold_edges == 0 && c.non_manifold_vertices == 0;
  for (const Tri& f : surface.faces)
    c.volume += surface.positions[f[0]].dot(surface.positions[f[1]].cross(surface.positions[f[2]])) / 6.0;
  if (check) *check = c;
  if (bad)
    for (size_t v = 0; v < flagged.size(); ++v)
      if (flagged[v]) bad->push_back(static_cast<int>(v));
}

SurfaceCheck check_surface(const Mesh& surface) {
  SurfaceCheck c;
  surface_defects(surface, &c, nullptr);
  return c;
}

std::string TilingConnectivity::describe() const {
  if (connected()) return "";
  if (pieces != 1) return "the material is " + std::to_string(pieces) + " separate pieces in every cell";
  if (rank < 3)
    return std::string("the material of neighbouring cells does not connect (") +
           (rank == 0 ? "floating pieces" : rank == 1 ? "separate rods" : "separate layers") + ")";
  return "the tiling is " + std::to_string(index) + " interpenetrating networks that never touch";
}

TilingConnectivity material_connectivity(const CellMesh& cell) {
  const auto& nodes = cell.tets.nodes;
  const int n = static_cast<int>(nodes.size());
  const double s = cell.cell_size_mm, tol = 1e-9 * s;
  // Torus classes: coordinates on the max faces fold onto the min faces; shift = which folded.
  PointIndex index(tol);
  std::vector<int> cls(n);
  std::vector<std::array<int, 3>> shift(n);
  for (int v = 0; v < n; ++v) {
    Vec3 p = nodes[v];
    for (int a = 0; a < 3; ++a) {
      shift[v][a] = p[a] > s - tol ? 1 : 0;
      if (shift[v][a]) p[a] -= s;
    }
    cls[v] = index.insert(p);
  }
  const int nc = index.size();
  // Class graph from the tet edges, each with the lattice offset it crosses.
  std::vector<std::vector<std::pair<int, std::array<int, 3>>>> adj(nc);
  for (const auto& t : cell.tets.tets)
    for (int q = 0; q < 4; ++q)
      for (int r = q + 1; r < 4; ++r) {
        const int u = t[q], v = t[r];
        std::array<int, 3> d;
        for (int a = 0; a < 3; ++a) d[a] = shift[v][a] - shift[u][a];
        adj[cls[u]].push_back({cls[v], d});
        adj[cls[v]].push_back({cls[u], {-d[0], -d[1], -d[2]}});
      }
  TilingConnectivity out;
  std::vector<char> seen(nc, 0);
  std::vector<std::array<int, 3>> lift(nc);
  std::vector<std::array<long long, 3>> periods;
  std::vector<int> queue;
  for (int start = 0; start < nc; ++start) {
    if (seen[start] || adj[start].empty()) continue;
    ++out.pieces;
    seen[start] = 1;
    lift[start] = {0, 0, 0};
    queue.assign(1, start);
    for (size_t q = 0; q < queue.size(); ++q) {
      const int u = queue[q];
      for (const auto& [v, d] : adj[u]) {
        const std::array<int, 3> want{lift[u][0] + d[0], lift[u][1] + d[1], lift[u][2] + d[2]};
        if (!seen[v]) {
          seen[v] = 1;
          lift[v] = want;
          queue.push_back(v);
        } else if (out.pieces == 1 && want != lift[v]) {
          const std::array<long long, 3> p{want[0] - lift[v][0], want[1] - lift[v][1], want[2] - lift[v][2]};
          if (std::find(periods.begin(), periods.end(), p) == periods.end()) periods.push_back(p);
        }
      }
    }
  }
  // Rank and index of the period lattice: the gcd of all 3×3 minors is its index when nonzero.
  const auto det = [](const auto& a, const auto& b, const auto& c) {
    return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
  };
  long long g = 0;
  const size_t np = periods.size();
  for (size_t i = 0; i < np; ++i)
    for (size_t j = i + 1; j < np; ++j)
      for (size_t k = j + 1; k < np; ++k) g = std::gcd(g, std::llabs(det(periods[i], periods[j], periods[k])));
  if (g != 0) {
    out.rank = 3;
    out.index = static_cast<int>(g);
  } else {
    // Rank 2 if two periods are independent, 1 if any period, else 0.
    bool two = false;
    for (size_t i = 0; i < np && !two; ++i)
      for (size_t j = i + 1; j < np && !two; ++j) {
        const auto& a = periods[i];
        const auto& b = periods[j];
        two = a[1] * b[2] != a[2] * b[1] || a[0] * b[2] != a[2] * b[0] || a[0] * b[1] != a[1] * b[0];
      }
    out.rank = two ? 2 : (np > 0 ? 1 : 0);
  }
  return out;
}

}  // namespace fabkit::texture
