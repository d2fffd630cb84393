#include "core/mesh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "core/error.h"

namespace fabkit {

BBox bounding_box(const Mesh& mesh) {
  BBox box;
  if (mesh.positions.empty()) return box;
  box.min = box.max = mesh.positions[0];
  for (const Vec3& p : mesh.positions) {
    box.min = box.min.cwiseMin(p);
    box.max = box.max.cwiseMax(p);
  }
  return box;
}

Vec3 face_normal(const Mesh& mesh, int f) {
  const Tri& t = mesh.faces[f];
  const Vec3 n = (mesh.positions[t[1]] - mesh.positions[t[0]])
                     .cross(mesh.positions[t[2]] - mesh.positions[t[0]]);
  const double len = n.norm();
  return len > 0 ? Vec3(n / len) : Vec3::Zero();
}

double face_area(const Mesh& mesh, int f) {
  const Tri& t = mesh.faces[f];
  return 0.5 * (mesh.positions[t[1]] - mesh.positions[t[0]])
                   .cross(mesh.positions[t[2]] - mesh.positions[t[0]])
                   .norm();
}

Vec3 face_centroid(const Mesh& mesh, int f) {
  const Tri& t = mesh.faces[f];
  return (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) / 3.0;
}

double signed_volume(const Mesh& mesh) {
  // Sum of signed tetrahedra (origin, a, b, c); relative to the bbox centre for accuracy.
  const BBox box = bounding_box(mesh);
  const Vec3 o = 0.5 * (box.min + box.max);
  double v = 0.0;
  for (const Tri& t : mesh.faces) {
    v += (mesh.positions[t[0]] - o).dot((mesh.positions[t[1]] - o).cross(mesh.positions[t[2]] - o));
  }
  return v / 6.0;
}

double mean_edge_length(const Mesh& mesh) {
  if (mesh.faces.empty()) return 0.0;
  double sum = 0.0;
  for (const Tri& t : mesh.faces) {
    for (int k = 0; k < 3; ++k) sum += (mesh.positions[t[k]] - mesh.positions[t[(k + 1) % 3]]).norm();
  }
  return sum / (3.0 * static_cast<double>(mesh.faces.size()));
}

double scale_to_size(Mesh& mesh, double size_mm) {
  if (!(size_mm > 0) || !std::isfinite(size_mm)) throw InputError("--size must be a positive length");
  const BBox box = bounding_box(mesh);
  const double extent = box.extent().maxCoeff();
  if (!(extent > 0)) throw InputError("mesh has zero extent; cannot scale it to a size");
  const double s = size_mm / extent;
  for (Vec3& p : mesh.positions) p = box.min + s * (p - box.min);
  return s;
}

void transform(Mesh& mesh, const Eigen::Matrix3d& rotation, const Vec3& translation) {
  for (Vec3& p : mesh.positions) p = rotation * p + translation;
}

void append(Mesh& mesh, const Mesh& other) {
  const int offset = mesh.num_vertices();
  mesh.positions.insert(mesh.positions.end(), other.positions.begin(), other.positions.end());
  mesh.faces.reserve(mesh.faces.size() + other.faces.size());
  for (const Tri& t : other.faces) mesh.faces.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
}

std::vector<int> remove_unreferenced_vertices(Mesh& mesh) {
  std::vector<int> remap(mesh.positions.size(), -1);
  for (const Tri& t : mesh.faces)
    for (int v : t) remap[v] = 0;
  int next = 0;
  for (std::size_t v = 0; v < remap.size(); ++v) {
    if (remap[v] == 0) {
      mesh.positions[next] = mesh.positions[v];
      remap[v] = next++;
    }
  }
  mesh.positions.resize(next);
  for (Tri& t : mesh.faces)
    for (int& v : t) v = remap[v];
  return remap;
}

void canonicalize(Mesh& mesh) {
  const int n = mesh.num_vertices();
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  auto key = [&](int v) {
    const Vec3& p = mesh.positions[v];
    return std::array<double, 3>{p.x(), p.y(), p.z()};
  };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key(a) < key(b); });
  std::vector<int> remap(n);
  std::vector<Vec3> positions(n);
  for (int i = 0; i < n; ++i) {
    remap[order[i]] = i;
    positions[i] = mesh.positions[order[i]];
  }
  mesh.positions = std::move(positions);
  for (Tri& t : mesh.faces) {
    for (int& v : t) v = remap[v];
    const int k = static_cast<int>(std::min_element(t.begin(), t.end()) - t.begin());
    std::rotate(t.begin(), t.begin() + k, t.end());
  }
  std::sort(mesh.faces.begin(), mesh.faces.end());
}

int Topology::neighbor(int f, int k) const {
  const int e = face_edges[f][k];
  if (edge_valence(e) != 2) return -1;
  const int a = edge_face_list[edge_face_offsets[e]];
  const int b = edge_face_list[edge_face_offsets[e] + 1];
  return a == f ? b : a;
}

namespace {

// CSR from (key, value) pairs with keys in [0, n).
void build_csr(int n, const std::vector<std::pair<int, int>>& pairs, std::vector<int>& offsets,
               std::vector<int>& list) {
  offsets.assign(n + 1, 0);
  for (const auto& [k, v] : pairs) ++offsets[k + 1];
  std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
  list.resize(pairs.size());
  std::vector<int> cursor(offsets.begin(), offsets.end() - 1);
  for (const auto& [k, v] : pairs) list[cursor[k]++] = v;
}

}  // namespace

Topology build_topology(const Mesh& mesh) {
  Topology topo;
  const int nf = mesh.num_faces();
  // Sort the 3F half-edges by their undirected key; runs of equal keys are one edge.
  struct HalfEdge {
    std::uint64_t key;
    int face;
    int k;
  };
  std::vector<HalfEdge> hes;
  hes.reserve(3 * static_cast<std::size_t>(nf));
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      std::uint32_t a = mesh.faces[f][k], b = mesh.faces[f][(k + 1) % 3];
      if (a > b) std::swap(a, b);
      hes.push_back({(std::uint64_t(a) << 32) | b, f, k});
    }
  }
  std::sort(hes.begin(), hes.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return x.key != y.key ? x.key < y.key : x.face < y.face;
  });
  topo.face_edges.assign(nf, {-1, -1, -1});
  std::vector<std::pair<int, int>> edge_faces;
  edge_faces.reserve(hes.size());
  for (std::size_t i = 0; i < hes.size();) {
    std::size_t j = i;
    const int e = topo.num_edges();
    topo.edges.push_back({static_cast<int>(hes[i].key >> 32), static_cast<int>(hes[i].key & 0xffffffffu)});
    while (j < hes.size() && hes[j].key == hes[i].key) {
      topo.face_edges[hes[j].face][hes[j].k] = e;
      edge_faces.emplace_back(e, hes[j].face);
      ++j;
    }
    i = j;
  }
  build_csr(topo.num_edges(), edge_faces, topo.edge_face_offsets, topo.edge_face_list);
  std::vector<std::pair<int, int>> vertex_faces;
  vertex_faces.reserve(hes.size());
  for (int f = 0; f < nf; ++f)
    for (int v : mesh.faces[f]) vertex_faces.emplace_back(v, f);
  build_csr(mesh.num_vertices(), vertex_faces, topo.vertex_face_offsets, topo.vertex_face_list);
  return topo;
}

}  // namespace fabkit
