#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/detect_features.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Polygon_mesh_processing/repair_degeneracies.h>
#include <CGAL/Polygon_mesh_processing/shape_predicates.h>
#include <CGAL/Surface_mesh.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <numeric>
#include <vector>

#include "core/error.h"
#include "core/union_find.h"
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
  UnionFind groups(static_cast<int>(sm.number_of_vertices()));
  for (auto e : sm.edges())
    if (constrained[e]) groups.unite(static_cast<int>(sm.vertex(e, 0).idx()), static_cast<int>(sm.vertex(e, 1).idx()));
  std::vector<double> length(groups.parent.size(), 0.0);
  auto edge_length = [&](SurfaceMesh::Edge_index e) {
    return std::sqrt(CGAL::squared_distance(sm.point(sm.vertex(e, 0)), sm.point(sm.vertex(e, 1))));
  };
  for (auto e : sm.edges())
    if (constrained[e]) length[groups.find(static_cast<int>(sm.vertex(e, 0).idx()))] += edge_length(e);
  for (auto e : sm.edges())
    if (constrained[e] && length[groups.find(static_cast<int>(sm.vertex(e, 0).idx()))] < min_length) constrained[e] = false;
}

// Caps (an angle over 160°) and needles (longest edge over 4 × the shortest): on them the
// deformation gradient is ill-conditioned and a tiny vertex motion reads as a huge stretch.
constexpr double kCapAngleDeg = 160.0;
constexpr double kNeedleRatio = 4.0;
double cap_cosine() { return std::cos(kCapAngleDeg * std::numbers::pi / 180.0); }

bool is_badly_shaped(SurfaceMesh::Face_index f, const SurfaceMesh& sm) {
  return PMP::is_cap_triangle_face(f, sm, cap_cosine()) != SurfaceMesh::null_halfedge() ||
         PMP::is_needle_triangle_face(f, sm, kNeedleRatio) != SurfaceMesh::null_halfedge();
}

// The remeshing leaves caps and needles along the sharp polylines it keeps where the surface
// turns too fast for the target edge (ChineseDragon-10kv at D/30: 9 faces with an angle under
// 10°, all on its 30 kept sharp edges; the worst initial patch reached stretch 3.2 on one of them
// and no layout came off under 1.5). Their edges are released and the faces removed by edge flips
// and collapses (CGAL's remove_almost_degenerate_faces, experimental in CGAL 5.5): the feature is
// given up only where it cannot be honoured at this resolution.
void remove_badly_shaped(SurfaceMesh& sm, SurfaceMesh::Property_map<SurfaceMesh::Edge_index, bool>& constrained,
                        double target_edge_mm) {
  bool any = false;
  for (auto f : sm.faces()) {
    if (!is_badly_shaped(f, sm)) continue;
    any = true;
    for (auto h : CGAL::halfedges_around_face(sm.halfedge(f), sm)) constrained[sm.edge(h)] = false;
  }
  if (!any) return;
  PMP::experimental::remove_almost_degenerate_faces(faces(sm), sm, cap_cosine(), kNeedleRatio, target_edge_mm,
                                                    CGAL::parameters::edge_is_constrained_map(constrained));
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
  remove_badly_shaped(sm, constrained, target_edge_mm);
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
