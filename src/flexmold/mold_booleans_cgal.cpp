#include <CGAL/Polygon_mesh_processing/bbox.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/convex_hull_3.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>
#include <unordered_map>

#include "core/error.h"
#include "core/point_index.h"
#include "core/union_find.h"
#include "core/validate.h"
#include "flexmold/cgal_mesh.h"
#include "flexmold/mold_booleans.h"

namespace fabkit::flexmold {
namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
using namespace cgal_mesh;

BoolMesh convex_hull(const std::vector<Vec3>& points) {
  std::vector<BoolKernel::Point_3> p;
  p.reserve(points.size());
  for (const Vec3& q : points) p.emplace_back(q.x(), q.y(), q.z());
  BoolMesh sm;
  CGAL::convex_hull_3(p.begin(), p.end(), sm);
  return sm;
}

// Balanced pairwise union: small meshes meet small meshes.
BoolMesh union_all(std::vector<BoolMesh> parts) {
  FABKIT_ASSERT(!parts.empty(), "union of nothing");
  while (parts.size() > 1) {
    std::vector<BoolMesh> next;
    next.reserve((parts.size() + 1) / 2);
    for (std::size_t i = 0; i + 1 < parts.size(); i += 2) {
      BoolMesh out;
      // Pieces that meet only along an edge or at a vertex (prisms of two cuts ending at one
      // junction) have a non-manifold union, which corefinement refuses: the second piece is
      // then moved by a tiny amount (10⁻⁷, 10⁻⁶, 10⁻⁵ of its size) so they overlap or part.
      bool ok = PMP::corefine_and_compute_union(parts[i], parts[i + 1], out);
      for (int attempt = 0; !ok && attempt < 3; ++attempt) {
        const auto box = CGAL::Polygon_mesh_processing::bbox(parts[i + 1]);
        const double size = std::hypot(box.xmax() - box.xmin(), box.ymax() - box.ymin(), box.zmax() - box.zmin());
        const double step = std::pow(10.0, attempt - 7) * size;
        const BoolKernel::Vector_3 shift(0.5377 * step, -0.3183 * step, 0.7808 * step);
        for (auto v : parts[i + 1].vertices()) parts[i + 1].point(v) = parts[i + 1].point(v) + shift;
        out.clear();
        ok = PMP::corefine_and_compute_union(parts[i], parts[i + 1], out);
      }
      FABKIT_ASSERT(ok, "union of cut pieces failed");
      next.push_back(std::move(out));
    }
    if (parts.size() % 2 == 1) next.push_back(std::move(parts.back()));
    parts = std::move(next);
  }
  return std::move(parts.front());
}

// shell − ∪ cutters by corefinement, exact until the rounding to doubles. The exact result may
// hold distinct vertices a rounding apart, whose faces then degenerate: those are collapsed.
// Returns nothing if the rounded mesh is still not closed or intersects itself.
// Rounding the exact result to doubles — and mold.stl's floats — can put two vertices at one
// position (an STL, which has no indices, then shows non-manifold edges there). Vertices closer
// than `tolerance` (the caller: 2e-7 D, a few float ulps; 1e-6 D already welded thin cut tips
// into self-intersections on hand) become one (union over a grid of that cell size, the lowest index's position)
// and the faces that collapse go.
void weld_close_vertices(Mesh& m, double tolerance, const Mesh& shell) {
  // Only pairs with a vertex the boolean created: two input vertices that close are the input's
  // (they passed its checks) and would collapse the same way in every retry.
  std::set<std::array<double, 3>> original;
  for (const Vec3& p : shell.positions) original.insert({p.x(), p.y(), p.z()});
  auto is_original = [&](int v) {
    const Vec3& p = m.positions[v];
    return original.count({p.x(), p.y(), p.z()}) > 0;
  };
  weld_vertices(m, tolerance, [&](int v, int w) { return !(is_original(v) && is_original(w)); });
}

// Closed components far too small to be a mold piece (slivers left between neighbouring cutters,
// where two cuts meet at a sharp angle) would print as loose crumbs: they are dropped. Returns how

int drop_fragments(Mesh& m, double min_volume) {
  UnionFind sets(m.num_faces());
  std::map<std::pair<int, int>, int> edge_face;
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = m.faces[f][k], b = m.faces[f][(k + 1) % 3];
      const auto [it, fresh] = edge_face.emplace(std::minmax(a, b), f);
      if (!fresh) sets.unite(f, it->second);
    }
  std::unordered_map<int, double> volume;
  for (int f = 0; f < m.num_faces(); ++f) {
    const Tri& t = m.faces[f];
    volume[sets.find(f)] += m.positions[t[0]].dot(m.positions[t[1]].cross(m.positions[t[2]])) / 6.0;
  }
  int dropped = 0;
  for (const auto& [r, v] : volume) dropped += std::abs(v) < min_volume;
  if (dropped == 0) return 0;
  std::vector<Tri> faces;
  for (int f = 0; f < m.num_faces(); ++f)
    if (std::abs(volume[sets.find(f)]) >= min_volume) faces.push_back(m.faces[f]);
  m.faces = std::move(faces);
  remove_unreferenced_vertices(m);
  return dropped;
}

// shell − ∪ cutters, rounded to doubles, vertices within weld_tolerance welded; nullopt if the rounded solid is not clean (closed,
// manifold, no degenerate faces, no self-intersections), so the caller retries in a more
// general position.
std::optional<Mesh> subtract(const Mesh& shell, std::vector<BoolMesh> cutters, double weld_tolerance,
                             int& fragments) {
  Mesh m;
  if (cutters.empty()) {
    m = shell;
  } else {
    BoolMesh cutter = union_all(std::move(cutters));
    BoolMesh solid = to_surface_mesh<BoolMesh>(shell);
    BoolMesh out;
    const bool ok = PMP::corefine_and_compute_difference(solid, cutter, out);
    FABKIT_ASSERT(ok, "subtracting the cuts and vents from the shell failed");
    m = to_mesh(out);
  }
  // The corefinement lists vertices in an order that varies from run to run (the solid itself
  // does not); welding keeps the first of two close vertices, so the order is fixed first, and
  // with it the written files.
  canonicalize(m);
  weld_close_vertices(m, weld_tolerance, shell);
  fragments = drop_fragments(m, 1e-4 * std::abs(signed_volume(m)));
  InfoOptions check;
  check.self_intersections = true;
  const MeshInfo info = mesh_info(m, check);
  if (!info.clean() || info.non_manifold_vertices > 0) return std::nullopt;
  return m;
}

}  // namespace

std::optional<Mesh> subtract_cutters(const Mesh& shell, const std::vector<std::vector<Vec3>>& pieces,
                                     const std::vector<Mesh>& channels, const Vec3& shift, double weld_tolerance,
                                     int& fragments, int* flat_pieces) {
  std::vector<BoolMesh> cutters;
  for (auto piece : pieces) {
    for (Vec3& p : piece) p += shift;
    // A hull of coplanar sections is flat, not a solid, and cuts nothing (measured against the
    // piece's own size: a short piece at a crease is small but real).
    BoolMesh hull = convex_hull(piece);
    const auto box = PMP::bbox(hull);
    const double size = std::hypot(box.xmax() - box.xmin(), box.ymax() - box.ymin(), box.zmax() - box.zmin());
    if (!CGAL::is_closed(hull) || hull.number_of_faces() < 4 ||
        !(CGAL::to_double(PMP::volume(hull)) > 1e-9 * size * size * size)) {
      if (flat_pieces) ++*flat_pieces;
      continue;
    }
    cutters.push_back(std::move(hull));
  }
  for (Mesh m : channels) {
    for (Vec3& p : m.positions) p += shift;
    cutters.push_back(to_surface_mesh<BoolMesh>(m));
  }
  return subtract(shell, std::move(cutters), weld_tolerance, fragments);
}

}  // namespace fabkit::flexmold
