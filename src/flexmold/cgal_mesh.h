// CGAL's Surface_mesh and fabkit's Mesh, both ways, for the CGAL translation units of the
// FlexMolds solid (offset_surface_cgal.cpp, mold_booleans_cgal.cpp). Internal: include it only
// from *_cgal.cpp files.
#pragma once

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <type_traits>
#include <vector>

#include "core/error.h"
#include "core/mesh.h"

namespace fabkit::flexmold::cgal_mesh {

using Epick = CGAL::Exact_predicates_inexact_constructions_kernel;
using Epeck = CGAL::Exact_predicates_exact_constructions_kernel;
using EpickMesh = CGAL::Surface_mesh<Epick::Point_3>;
// The booleans run on exact constructions: the cut pieces share their cross-sections exactly and
// the union/difference chain feeds its own output back in, so intersection points are kept exact
// until the single rounding at the end (checked for self-intersections there).
using BoolKernel = Epeck;
using BoolMesh = CGAL::Surface_mesh<BoolKernel::Point_3>;

// Mesh → CGAL Surface_mesh. Returns false (leaving `sm` partial) for a face that would make
// it non-manifold (e.g. a vertex where two fans of faces meet).
template <class SM>
bool to_surface_mesh(const Mesh& mesh, SM& sm) {
  using P = typename SM::Point;
  std::vector<typename SM::Vertex_index> v;
  v.reserve(mesh.positions.size());
  for (const Vec3& p : mesh.positions) v.push_back(sm.add_vertex(P(p.x(), p.y(), p.z())));
  for (const Tri& t : mesh.faces)
    if (sm.add_face(v[t[0]], v[t[1]], v[t[2]]) == SM::null_face()) return false;
  return true;
}

template <class SM>
SM to_surface_mesh(const Mesh& mesh) {
  SM sm;
  FABKIT_ASSERT(to_surface_mesh(mesh, sm), "mesh is not an oriented 2-manifold");
  return sm;
}

// A coordinate as a double converted from its exact value. A lazy exact number's own to_double
// comes from its interval, which is tighter if the exact value happened to be computed before (by
// a predicate, say), so the same point could round differently from run to run (measured: 5
// vertices of a torus mold moved by 7e-15 mm).
template <class FT>
double exact_to_double(const FT& x) {
  if constexpr (std::is_same_v<FT, BoolKernel::FT>) {
    return CGAL::to_double(CGAL::exact(x));
  } else {
    return CGAL::to_double(x);
  }
}

template <class SM>
Mesh to_mesh(const SM& sm) {
  Mesh mesh;
  std::vector<int> id(sm.number_of_vertices() + sm.number_of_removed_vertices(), -1);
  for (auto v : sm.vertices()) {
    const auto& p = sm.point(v);
    id[v.idx()] = mesh.num_vertices();
    mesh.positions.emplace_back(exact_to_double(p.x()), exact_to_double(p.y()), exact_to_double(p.z()));
  }
  for (auto f : sm.faces()) {
    Tri t{};
    int k = 0;
    for (auto v : CGAL::vertices_around_face(sm.halfedge(f), sm)) {
      FABKIT_ASSERT(k < 3, "boolean result has a non-triangular face");
      t[k++] = id[v.idx()];
    }
    mesh.faces.push_back(t);
  }
  return mesh;
}

}  // namespace fabkit::flexmold::cgal_mesh
