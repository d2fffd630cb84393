#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/detect_features.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Surface_mesh.h>

#include <cmath>
#include <functional>
#include <numeric>
#include <vector>

#include "core/error.h"
#include "flexmold/remesh.h"

namespace fabkit::flexmold {

namespace {
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;
namespace PMP = CGAL::Polygon_mesh_processing;
// Sharp polylines (connected sets of sharp edges) shorter than `min_length` are unconstrained:
// on scanned or finely tessellated organic models they are noise at the simulation's scale
// (armadillo: 125 sharp edges in short runs), and the remeshing kept slivers along them
// (armadillo at D/30: 120 faces under 10°, on which the simulated stretch blew up to 29–70, so no
// initial patch came off under 1.5). A cube's edges (one 1.2 m polyline) stay.
void drop_short_features(const SurfaceMesh& sm, SurfaceMesh::Property_map<SurfaceMesh::Edge_index, bool>& constrained,
                         double min_length) {
  std::vector<int> parent(sm.number_of_vertices());
  std::iota(parent.begin(), parent.end(), 0);
  const std::function<int(int)> find = [&](int v) { return parent[v] == v ? v : parent[v] = find(parent[v]); };
  for (auto e : sm.edges())
    if (constrained[e]) {
      const int a = static_cast<int>(sm.vertex(e, 0).idx()), b = static_cast<int>(sm.vertex(e, 1).idx());
      parent[find(a)] = find(b);
    }
  std::vector<double> length(parent.size(), 0.0);
  auto edge_length = [&](SurfaceMesh::Edge_index e) {
    return std::sqrt(CGAL::squared_distance(sm.point(sm.vertex(e, 0)), sm.point(sm.vertex(e, 1))));
  };
  for (auto e : sm.edges())
    if (constrained[e]) length[find(static_cast<int>(sm.vertex(e, 0).idx()))] += edge_length(e);
  for (auto e : sm.edges())
    if (constrained[e] && length[find(static_cast<int>(sm.vertex(e, 0).idx()))] < min_length) constrained[e] = false;
}

}  // namespace

Mesh remesh_uniform(const Mesh& mesh, double target_edge_mm, int iterations, double feature_angle_deg) {
  if (!(target_edge_mm > 0)) throw InputError("remesh: the target edge length must be positive");
  if (mesh.faces.empty()) throw InputError("remesh: the mesh has no faces");
  SurfaceMesh sm;
  std::vector<SurfaceMesh::Vertex_index> vs;
  vs.reserve(mesh.positions.size());
  for (const Vec3& p : mesh.positions) vs.push_back(sm.add_vertex(Point(p.x(), p.y(), p.z())));
  for (const Tri& f : mesh.faces)
    if (sm.add_face(vs[f[0]], vs[f[1]], vs[f[2]]) == SurfaceMesh::null_face())
      throw InputError("remesh: the mesh is not manifold");
  auto constrained = sm.add_property_map<SurfaceMesh::Edge_index, bool>("e:constrained", false).first;
  PMP::detect_sharp_edges(sm, feature_angle_deg, constrained);
  drop_short_features(sm, constrained, 2.0 * target_edge_mm);
  PMP::isotropic_remeshing(faces(sm), target_edge_mm, sm,
                           CGAL::parameters::number_of_iterations(iterations)
                               .edge_is_constrained_map(constrained)
                               .protect_constraints(false)
                               .relax_constraints(false));
  sm.collect_garbage();
  Mesh out;
  out.positions.reserve(sm.number_of_vertices());
  for (auto v : sm.vertices()) {
    const Point& p = sm.point(v);
    out.positions.emplace_back(p.x(), p.y(), p.z());
  }
  for (auto f : sm.faces()) {
    Tri t{};
    int k = 0;
    for (auto v : CGAL::vertices_around_face(sm.halfedge(f), sm)) t[k++] = static_cast<int>(v.idx());
    out.faces.push_back(t);
  }
  return out;
}

}  // namespace fabkit::flexmold
