// VSA patches (thesis §4.4, Fig. 4.4 left, Fig. 4.19: Variational Shape Approximation [CSAD04])
// through CGAL's Surface_mesh_approximation with the L21 metric (normal deviation to planar
// proxies, area weighted), the metric of [CSAD04] that clusters portions of similar normals.
//
// With a proxy count, the approximation is seeded with `oversampling` times more proxies and
// merged back down (the merge of CSAD04 §4, via CGAL's find_best_merge/merge): CGAL's seeding
// then Lloyd iterations stall when one proxy spans two flat regions while another region holds
// two seeds (on a cube every seeding method leaves a proxy across an edge with 6 proxies: the
// partition floods from both seeds on the same side), whereas extra proxies first settle one per
// region and the zero-cost merges inside a region come first.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Variational_shape_approximation.h>

#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/error.h"
#include "flexmold/patches.h"

namespace fabkit::flexmold {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = Kernel::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point3>;
using FaceIndex = SurfaceMesh::Face_index;
using VertexPointMap = SurfaceMesh::Property_map<SurfaceMesh::Vertex_index, Point3>;
namespace vsa = CGAL::Surface_mesh_approximation;
using L21Metric = vsa::L21_metric_plane_proxy<SurfaceMesh, VertexPointMap, Kernel>;
using Approximation = CGAL::Variational_shape_approximation<SurfaceMesh, VertexPointMap, L21Metric, Kernel>;

vsa::Seeding_method to_cgal(VsaSeeding seeding) {
  switch (seeding) {
    case VsaSeeding::kIncremental:
      return vsa::INCREMENTAL;
    case VsaSeeding::kRandom:
      return vsa::RANDOM;
    case VsaSeeding::kHierarchical:
      break;
  }
  return vsa::HIERARCHICAL;
}

}  // namespace

PatchLayout vsa_patches(const Mesh& mesh, const VsaOptions& options) {
  if (mesh.empty()) throw InputError("vsa_patches: empty mesh");
  const int limit = mesh.num_faces() / 3;  // CGAL's range for the proxy count is [1, #F/3)
  if (options.proxies < 0 || (options.proxies > 0 && options.proxies >= limit))
    throw InputError("vsa_patches: proxies = " + std::to_string(options.proxies) + ", expected 1.." +
                     std::to_string(limit - 1) + " for " + std::to_string(mesh.num_faces()) + " faces");
  if (!(options.min_error_drop >= 0.0 && options.min_error_drop < 1.0))
    throw InputError("vsa_patches: min_error_drop must be in [0, 1)");
  if (options.proxies == 0 && options.min_error_drop == 0.0)
    throw InputError("vsa_patches: set proxies or min_error_drop");
  if (options.relaxations < 0 || options.iterations < 0 || options.oversampling < 1)
    throw InputError("vsa_patches: relaxations and iterations must be >= 0, oversampling >= 1");

  SurfaceMesh surface;
  std::vector<SurfaceMesh::Vertex_index> vertex;
  vertex.reserve(mesh.positions.size());
  for (const Vec3& p : mesh.positions) vertex.push_back(surface.add_vertex(Point3(p.x(), p.y(), p.z())));
  std::vector<int> input_face;  // Surface_mesh face -> Mesh face
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Tri& t = mesh.faces[f];
    // Zero-area faces have no normal for the L21 metric; make_patches_connected assigns them.
    if (CGAL::collinear(surface.point(vertex[t[0]]), surface.point(vertex[t[1]]),
                        surface.point(vertex[t[2]])))
      continue;
    const FaceIndex added = surface.add_face(vertex[t[0]], vertex[t[1]], vertex[t[2]]);
    if (added == SurfaceMesh::null_face())
      throw InputError("vsa_patches: face " + std::to_string(f) +
                       " is non-manifold or inconsistently oriented; repair the mesh first");
    FABKIT_ASSERT(static_cast<size_t>(added.idx()) == input_face.size(), "Surface_mesh face numbering");
    input_face.push_back(f);
  }
  if (options.proxies > 0 && static_cast<int>(input_face.size()) / 3 <= options.proxies)
    throw InputError("vsa_patches: too many zero-area faces for " + std::to_string(options.proxies) +
                     " proxies");

  const int faces = static_cast<int>(input_face.size());
  const int seeded =
      options.proxies > 0 ? std::min(options.proxies * options.oversampling, std::max(faces / 3 - 1, 1)) : 0;
  const VertexPointMap points = surface.points();
  const L21Metric metric(surface, points);
  Approximation approximation(surface, points, metric);
  if (options.seeding == VsaSeeding::kRandom) std::srand(options.seed);
  // CGAL ignores a zero max_number_of_proxies / min_error_drop and applies the other criterion.
  approximation.initialize_seeds(CGAL::parameters::seeding_method(to_cgal(options.seeding))
                                     .max_number_of_proxies(static_cast<std::size_t>(seeded))
                                     .min_error_drop(options.min_error_drop)
                                     .number_of_relaxations(static_cast<std::size_t>(options.relaxations)));
  approximation.run(static_cast<std::size_t>(options.iterations));
  // Merge down to the requested count: each time the adjacent pair whose merged L21 error grows
  // least, then a short relaxation.
  while (options.proxies > 0 && static_cast<int>(approximation.number_of_proxies()) > options.proxies) {
    const auto pair = approximation.find_best_merge(false);
    if (!pair) break;
    approximation.merge(pair->first, pair->second);
    approximation.run(static_cast<std::size_t>(std::min(options.relaxations, 2)));
  }
  approximation.run(static_cast<std::size_t>(options.iterations));
  auto proxy = surface.add_property_map<FaceIndex, std::size_t>("f:fabkit_proxy", 0).first;
  approximation.proxy_map(proxy);

  PatchLayout layout{std::vector<int>(mesh.num_faces(), -1), 0};
  for (FaceIndex f : surface.faces()) {
    const int p = static_cast<int>(proxy[f]);
    layout.face_patch[input_face[f.idx()]] = p;
    layout.patches = std::max(layout.patches, p + 1);
  }
  // VSA grows proxies by flooding, so they come out connected; this also assigns skipped faces.
  return make_patches_connected(mesh, build_topology(mesh), std::move(layout));
}

}  // namespace fabkit::flexmold
