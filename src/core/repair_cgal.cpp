// Mesh repair over CGAL's Polygon Mesh Processing. Order of the steps matters: soup-level clean-up
// first (merging duplicate points makes later topology meaningful), then orientation (which splits
// non-manifold vertices), debris removal, stitching and hole filling, and only then
// self-intersection removal, because hole patches can themselves intersect the surface.
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_mesh_to_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/repair_self_intersections.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/stitch_borders.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/alpha_wrap_3.h>

#include <random>
#include <sstream>

#include "core/error.h"
#include "core/repair.h"

namespace fabkit {

namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;
using Polygon = std::vector<std::size_t>;

Point to_point(const Vec3& p) { return Point(p.x(), p.y(), p.z()); }

Mesh to_mesh(const SurfaceMesh& sm) {
  Mesh m;
  std::vector<int> index(sm.number_of_vertices() + sm.number_of_removed_vertices(), -1);
  for (auto v : sm.vertices()) {
    index[v.idx()] = m.num_vertices();
    const Point& p = sm.point(v);
    m.positions.emplace_back(p.x(), p.y(), p.z());
  }
  for (auto f : sm.faces()) {
    Tri t{};
    int k = 0;
    for (auto v : CGAL::vertices_around_face(sm.halfedge(f), sm)) {
      if (k < 3) t[k] = index[v.idx()];
      ++k;
    }
    FABKIT_ASSERT(k == 3, "repair produced a non-triangle face");
    m.faces.push_back(t);
  }
  return m;
}

void add(RepairSummary& s, const std::string& action) { s.actions.push_back(action); }

// Removes connected components with less than `fraction` of the total area.
int remove_debris(SurfaceMesh& sm, double fraction) {
  auto fcc = sm.add_property_map<SurfaceMesh::Face_index, std::size_t>("f:cc", 0).first;
  const std::size_t n = PMP::connected_components(sm, fcc);
  if (n <= 1) {
    sm.remove_property_map(fcc);
    return 0;
  }
  std::vector<double> area(n, 0.0);
  double total = 0.0;
  for (auto f : sm.faces()) {
    const double a = PMP::face_area(f, sm);
    area[fcc[f]] += a;
    total += a;
  }
  std::vector<std::size_t> drop;
  for (std::size_t c = 0; c < n; ++c)
    if (area[c] < fraction * total) drop.push_back(c);
  if (!drop.empty()) {
    PMP::remove_connected_components(sm, drop, fcc);
    sm.collect_garbage();
  }
  sm.remove_property_map(fcc);
  return static_cast<int>(drop.size());
}

// Fills every hole: refine-and-fair first (smooth patch), falling back to a plain minimal-area
// triangulation when fairing fails.
std::pair<int, int> fill_holes(SurfaceMesh& sm) {
  std::vector<SurfaceMesh::Halfedge_index> cycles;
  PMP::extract_boundary_cycles(sm, std::back_inserter(cycles));
  int filled = 0, failed = 0;
  for (auto h : cycles) {
    if (!sm.is_border(h)) continue;  // already closed by an earlier fill
    std::vector<SurfaceMesh::Face_index> new_faces;
    std::vector<SurfaceMesh::Vertex_index> new_vertices;
    bool ok = std::get<0>(PMP::triangulate_refine_and_fair_hole(
        sm, h, std::back_inserter(new_faces), std::back_inserter(new_vertices)));
    if (!ok) {
      new_faces.clear();
      PMP::triangulate_hole(sm, h, std::back_inserter(new_faces));
      ok = !new_faces.empty();
    }
    ok ? ++filled : ++failed;
  }
  return {filled, failed};
}

// Triangle soup AABB tree used for the sampled Hausdorff distance.
using TriangleList = std::vector<Kernel::Triangle_3>;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, TriangleList::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

// One-sided: max over samples of `a` of the distance to `b`.
double one_sided_hausdorff(const Mesh& a, const Mesh& b, int samples) {
  TriangleList tris;
  for (const Tri& t : b.faces) {
    Kernel::Triangle_3 tri(to_point(b.positions[t[0]]), to_point(b.positions[t[1]]),
                           to_point(b.positions[t[2]]));
    if (!tri.is_degenerate()) tris.push_back(tri);
  }
  if (tris.empty() || a.faces.empty()) return 0.0;
  Tree tree(tris.begin(), tris.end());
  tree.accelerate_distance_queries();
  double total_area = 0.0;
  for (int f = 0; f < a.num_faces(); ++f) total_area += face_area(a, f);
  std::mt19937_64 rng(12345);  // fixed: same input, same answer
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  double worst2 = 0.0;
  auto probe = [&](const Vec3& p) { worst2 = std::max(worst2, tree.squared_distance(to_point(p))); };
  for (const Vec3& p : a.positions) probe(p);
  const double density = total_area > 0 ? samples / total_area : 0.0;
  for (int f = 0; f < a.num_faces(); ++f) {
    const Tri& t = a.faces[f];
    const double expected = density * face_area(a, f);
    int count = static_cast<int>(expected);
    if (uni(rng) < expected - count) ++count;
    for (int i = 0; i < count; ++i) {
      double u = uni(rng), v = uni(rng);
      if (u + v > 1) u = 1 - u, v = 1 - v;
      probe(a.positions[t[0]] + u * (a.positions[t[1]] - a.positions[t[0]]) +
            v * (a.positions[t[2]] - a.positions[t[0]]));
    }
  }
  return std::sqrt(worst2);
}

bool self_intersects(const SurfaceMesh& sm) { return PMP::does_self_intersect(sm); }

}  // namespace

double hausdorff_distance(const Mesh& a, const Mesh& b, int samples) {
  return std::max(one_sided_hausdorff(a, b, samples), one_sided_hausdorff(b, a, samples));
}

RepairMode parse_repair_mode(const std::string& text) {
  if (text == "auto") return RepairMode::kAuto;
  if (text == "off") return RepairMode::kOff;
  throw InputError("--repair: expected 'auto' or 'off', got '" + text + "'");
}

RepairResult repair_mesh(const Mesh& input, const RepairOptions& opt) {
  RepairResult result;
  RepairSummary& s = result.summary;
  s.before = mesh_info(input);
  if (input.faces.empty()) throw InputError("mesh has no faces");
  const double diagonal = s.before.bbox.diagonal();

  // 1. Soup clean-up: duplicate points, degenerate and duplicate polygons, isolated points.
  std::vector<Point> points;
  points.reserve(input.positions.size());
  for (const Vec3& p : input.positions) points.push_back(to_point(p));
  std::vector<Polygon> polygons;
  polygons.reserve(input.faces.size());
  for (const Tri& t : input.faces) polygons.push_back({std::size_t(t[0]), std::size_t(t[1]), std::size_t(t[2])});
  const std::size_t n_points = points.size(), n_polygons = polygons.size();
  PMP::repair_polygon_soup(points, polygons);
  s.merged_vertices = static_cast<int>(n_points - points.size());
  s.removed_faces = static_cast<int>(n_polygons - polygons.size());
  if (s.merged_vertices) add(s, "merged or removed " + std::to_string(s.merged_vertices) + " duplicate/isolated vertices");
  if (s.removed_faces) add(s, "removed " + std::to_string(s.removed_faces) + " degenerate or duplicate faces");
  if (polygons.empty()) throw InfeasibleError("mesh has no non-degenerate faces left to repair");
  const std::vector<Point> soup_points = points;
  const std::vector<Polygon> soup_polygons = polygons;

  // 2. Consistent orientation; non-manifold vertices are duplicated so a halfedge mesh exists.
  const std::size_t before_orient = points.size();
  PMP::orient_polygon_soup(points, polygons);
  s.split_non_manifold_vertices = static_cast<int>(points.size() - before_orient);
  if (s.split_non_manifold_vertices)
    add(s, "split " + std::to_string(s.split_non_manifold_vertices) + " non-manifold vertices");
  SurfaceMesh sm;
  PMP::polygon_soup_to_polygon_mesh(points, polygons, sm);

  // 3. Debris.
  s.removed_components = remove_debris(sm, opt.min_component_area_fraction);
  if (s.removed_components) add(s, "removed " + std::to_string(s.removed_components) + " tiny components");

  // 4. Stitch coincident borders, then fill holes.
  if (!CGAL::is_closed(sm)) {
    const std::size_t stitched = PMP::stitch_borders(sm);
    if (stitched) add(s, "stitched " + std::to_string(stitched) + " border edge pairs");
    std::tie(s.holes_filled, s.holes_unfilled) = fill_holes(sm);
    if (s.holes_filled) add(s, "filled " + std::to_string(s.holes_filled) + " holes");
  }

  // 5. Self-intersections: local remeshing of the intersecting regions (keeps detail elsewhere).
  if (self_intersects(sm)) {
    s.self_intersections_removed_locally =
        PMP::experimental::remove_self_intersections(sm, CGAL::parameters::preserve_genus(false));
    sm.collect_garbage();
    if (s.self_intersections_removed_locally) add(s, "removed self-intersections by local remeshing");
  }

  result.mesh = to_mesh(sm);
  MeshInfo check = mesh_info(result.mesh);
  // 6. Last resort: an alpha wrap of the cleaned soup is closed, manifold and intersection-free by
  // construction, at the cost of detail below alpha.
  if (!check.clean() || s.holes_unfilled > 0) {
    SurfaceMesh wrap;
    CGAL::alpha_wrap_3(soup_points, soup_polygons, opt.wrap_alpha_fraction * diagonal,
                       opt.wrap_offset_fraction * diagonal, wrap);
    result.mesh = to_mesh(wrap);
    s.alpha_wrapped = true;
    add(s, "replaced the surface by an alpha wrap (alpha " + std::to_string(opt.wrap_alpha_fraction * diagonal) +
               ", offset " + std::to_string(opt.wrap_offset_fraction * diagonal) + ")");
    check = mesh_info(result.mesh);
  }
  if (!check.clean()) throw InfeasibleError("repair could not produce a clean mesh");
  if (check.volume && *check.volume < 0) {
    for (Tri& t : result.mesh.faces) std::swap(t[1], t[2]);
    add(s, "flipped orientation to face outward");
    check = mesh_info(result.mesh);
  }
  s.after = check;
  s.hausdorff_mm = s.changed() ? hausdorff_distance(input, result.mesh, opt.hausdorff_samples) : 0.0;
  s.hausdorff_over_diagonal = diagonal > 0 ? s.hausdorff_mm / diagonal : 0.0;
  return result;
}

Json to_json(const RepairSummary& s) {
  Json j;
  j["changed"] = s.changed();
  j["actions"] = s.actions;
  j["merged_vertices"] = s.merged_vertices;
  j["removed_faces"] = s.removed_faces;
  j["removed_components"] = s.removed_components;
  j["split_non_manifold_vertices"] = s.split_non_manifold_vertices;
  j["holes_filled"] = s.holes_filled;
  j["self_intersections_removed_locally"] = s.self_intersections_removed_locally;
  j["alpha_wrapped"] = s.alpha_wrapped;
  j["hausdorff_mm"] = s.hausdorff_mm;
  j["hausdorff_over_diagonal"] = s.hausdorff_over_diagonal;
  j["before"] = to_json(s.before);
  j["after"] = to_json(s.after);
  return j;
}

Mesh prepare_input(const Mesh& mesh, const std::string& path, RepairMode mode, RepairSummary* summary_out,
                   const RepairOptions& options) {
  const MeshInfo info = mesh_info(mesh);
  if (info.clean()) {
    if (summary_out) {
      *summary_out = RepairSummary{};
      summary_out->before = summary_out->after = info;
    }
    return mesh;
  }
  if (mode == RepairMode::kOff) {
    std::ostringstream msg;
    msg << path << ": mesh is not clean (" << info.boundary_edges << " boundary edges, "
        << info.non_manifold_edges << " non-manifold edges, " << info.non_manifold_vertices
        << " non-manifold vertices, " << info.degenerate_faces << " degenerate faces, "
        << info.self_intersections << " self-intersecting face pairs, " << info.inconsistent_edges
        << " inconsistently oriented edges); rerun with --repair auto";
    throw InputError(msg.str());
  }
  RepairResult r = repair_mesh(mesh, options);
  if (summary_out) *summary_out = r.summary;
  return std::move(r.mesh);
}

}  // namespace fabkit
