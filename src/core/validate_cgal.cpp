// Mesh diagnostics. Only the self-intersection test needs CGAL (exact predicates).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <numeric>

#include "core/error.h"
#include "core/union_find.h"
#include "core/validate.h"

namespace fabkit {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;

bool is_degenerate(const Mesh& mesh, const Tri& t) {
  if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return true;
  const Vec3& a = mesh.positions[t[0]];
  const Vec3& b = mesh.positions[t[1]];
  const Vec3& c = mesh.positions[t[2]];
  return CGAL::collinear(Point(a.x(), a.y(), a.z()), Point(b.x(), b.y(), b.z()), Point(c.x(), c.y(), c.z()));
}

}  // namespace

std::vector<std::pair<int, int>> self_intersecting_pairs(const Mesh& mesh) {
  // Build a valid polygon mesh from the non-degenerate faces: orient_polygon_soup duplicates
  // non-manifold vertices so CGAL's mesh-based test (which handles faces sharing an edge or a
  // vertex correctly) applies. Faces keep their index through `face_ids`.
  std::vector<Point> points;
  points.reserve(mesh.positions.size());
  for (const Vec3& p : mesh.positions) points.emplace_back(p.x(), p.y(), p.z());
  std::vector<std::vector<std::size_t>> polygons;
  std::vector<int> face_ids;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Tri& t = mesh.faces[f];
    if (is_degenerate(mesh, t)) continue;
    polygons.push_back({std::size_t(t[0]), std::size_t(t[1]), std::size_t(t[2])});
    face_ids.push_back(f);
  }
  if (polygons.empty()) return {};
  namespace PMP = CGAL::Polygon_mesh_processing;
  // Orientation may flip polygons but never reorders or drops them; it only adds points.
  PMP::orient_polygon_soup(points, polygons);
  SurfaceMesh sm;
  PMP::polygon_soup_to_polygon_mesh(points, polygons, sm);
  FABKIT_ASSERT(sm.number_of_faces() == polygons.size(), "soup to mesh dropped faces");
  std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> pairs;
  PMP::self_intersections(sm, std::back_inserter(pairs));
  std::vector<std::pair<int, int>> out;
  out.reserve(pairs.size());
  for (const auto& [a, b] : pairs) {
    // polygon_soup_to_polygon_mesh adds faces in soup order, so face index == soup index.
    int fa = face_ids[static_cast<std::size_t>(a)], fb = face_ids[static_cast<std::size_t>(b)];
    if (fa > fb) std::swap(fa, fb);
    out.emplace_back(fa, fb);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

MeshInfo mesh_info(const Mesh& mesh, const InfoOptions& options) {
  MeshInfo info;
  info.vertices = mesh.num_vertices();
  info.faces = mesh.num_faces();
  info.bbox = bounding_box(mesh);
  if (mesh.faces.empty()) return info;
  const Topology topo = build_topology(mesh);
  info.edges = topo.num_edges();

  std::vector<char> referenced(mesh.positions.size(), 0);
  for (const Tri& t : mesh.faces)
    for (int v : t) referenced[v] = 1;
  info.isolated_vertices = static_cast<int>(std::count(referenced.begin(), referenced.end(), 0));

  for (int f = 0; f < info.faces; ++f) {
    if (is_degenerate(mesh, mesh.faces[f])) ++info.degenerate_faces;
    info.area += face_area(mesh, f);
  }

  // Edges: boundary, non-manifold, orientation consistency.
  UnionFind face_components(info.faces);
  UnionFind boundary_graph(info.vertices);
  std::vector<char> on_boundary(info.vertices, 0);
  for (int e = 0; e < info.edges; ++e) {
    const int valence = topo.edge_valence(e);
    const int* fs = &topo.edge_face_list[topo.edge_face_offsets[e]];
    for (int i = 1; i < valence; ++i) face_components.unite(fs[0], fs[i]);
    if (valence == 1) {
      ++info.boundary_edges;
      boundary_graph.unite(topo.edges[e][0], topo.edges[e][1]);
      on_boundary[topo.edges[e][0]] = on_boundary[topo.edges[e][1]] = 1;
    } else if (valence > 2) {
      ++info.non_manifold_edges;
    } else {
      // Same direction in both faces means inconsistent orientation.
      auto goes_forward = [&](int f) {
        const Tri& t = mesh.faces[f];
        for (int k = 0; k < 3; ++k)
          if (t[k] == topo.edges[e][0] && t[(k + 1) % 3] == topo.edges[e][1]) return true;
        return false;
      };
      if (goes_forward(fs[0]) == goes_forward(fs[1])) ++info.inconsistent_edges;
    }
  }
  std::vector<char> seen_root(info.faces, 0);
  for (int f = 0; f < info.faces; ++f) {
    const int r = face_components.find(f);
    if (!seen_root[r]) {
      seen_root[r] = 1;
      ++info.components;
    }
  }
  std::vector<char> seen_loop(info.vertices, 0);
  for (int v = 0; v < info.vertices; ++v) {
    if (!on_boundary[v]) continue;
    const int r = boundary_graph.find(v);
    if (!seen_loop[r]) {
      seen_loop[r] = 1;
      ++info.boundary_loops;
    }
  }

  // Non-manifold vertices: the faces around v, linked across manifold edges through v, must form
  // a single fan.
  for (int v = 0; v < info.vertices; ++v) {
    const int begin = topo.vertex_face_offsets[v], end = topo.vertex_face_offsets[v + 1];
    const int n = end - begin;
    if (n <= 1) continue;
    UnionFind fan(n);
    auto local = [&](int f) {
      for (int i = begin; i < end; ++i)
        if (topo.vertex_face_list[i] == f) return i - begin;
      return -1;
    };
    for (int i = begin; i < end; ++i) {
      const int f = topo.vertex_face_list[i];
      for (int k = 0; k < 3; ++k) {
        const int e = topo.face_edges[f][k];
        if (topo.edges[e][0] != v && topo.edges[e][1] != v) continue;
        if (topo.edge_valence(e) != 2) continue;
        const int g = topo.neighbor(f, k);
        const int j = local(g);
        if (j >= 0) fan.unite(i - begin, j);
      }
    }
    int roots = 0;
    for (int i = 0; i < n; ++i) roots += fan.find(i) == i;
    if (roots > 1) ++info.non_manifold_vertices;
  }

  int referenced_count = info.vertices - info.isolated_vertices;
  info.euler_characteristic = referenced_count - info.edges + info.faces;
  const bool manifold = info.non_manifold_edges == 0 && info.non_manifold_vertices == 0;
  if (manifold) {
    // χ = 2c − 2g − b summed over components (orientable surfaces).
    const int twice_genus = 2 * info.components - info.euler_characteristic - info.boundary_loops;
    if (twice_genus >= 0 && twice_genus % 2 == 0) info.genus = twice_genus / 2;
  }
  info.watertight = manifold && info.boundary_edges == 0 && info.inconsistent_edges == 0;
  if (info.watertight) info.volume = signed_volume(mesh);
  if (options.self_intersections)
    info.self_intersections = static_cast<int>(self_intersecting_pairs(mesh).size());
  return info;
}

Json to_json(const MeshInfo& info) {
  Json j;
  j["vertices"] = info.vertices;
  j["faces"] = info.faces;
  j["edges"] = info.edges;
  j["components"] = info.components;
  j["boundary_loops"] = info.boundary_loops;
  j["boundary_edges"] = info.boundary_edges;
  j["non_manifold_edges"] = info.non_manifold_edges;
  j["non_manifold_vertices"] = info.non_manifold_vertices;
  j["degenerate_faces"] = info.degenerate_faces;
  j["inconsistent_edges"] = info.inconsistent_edges;
  j["isolated_vertices"] = info.isolated_vertices;
  j["self_intersections"] = info.self_intersections;
  j["euler_characteristic"] = info.euler_characteristic;
  j["genus"] = info.genus ? Json(*info.genus) : Json(nullptr);
  j["watertight"] = info.watertight;
  j["volume"] = info.volume ? Json(*info.volume) : Json(nullptr);
  j["area"] = info.area;
  j["bbox"] = {{"min", {info.bbox.min.x(), info.bbox.min.y(), info.bbox.min.z()}},
               {"max", {info.bbox.max.x(), info.bbox.max.y(), info.bbox.max.z()}},
               {"diagonal", info.bbox.diagonal()}};
  return j;
}

void require_watertight(const Mesh& mesh, const std::string& what, bool self_intersections) {
  if (mesh.empty()) throw InputError(what + ": no faces");
  InfoOptions options;
  options.self_intersections = self_intersections;
  const MeshInfo info = mesh_info(mesh, options);
  std::string problems;
  const auto add = [&problems](int n, const char* what) {
    if (n > 0) problems += (problems.empty() ? "" : ", ") + std::to_string(n) + " " + what;
  };
  add(info.boundary_edges, "boundary edges");
  add(info.non_manifold_edges, "non-manifold edges");
  add(info.non_manifold_vertices, "non-manifold vertices");
  add(info.inconsistent_edges, "inconsistently oriented edges");
  if (self_intersections) add(info.self_intersections, "self-intersecting face pairs");
  if (!problems.empty() || !info.watertight)
    throw InputError(what + ": not a closed, manifold, consistently oriented surface (" +
                     (problems.empty() ? std::string("not watertight") : problems) + "); repair it first");
}

}  // namespace fabkit
