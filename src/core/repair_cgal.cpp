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
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/alpha_wrap_3.h>

#include <memory>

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

bool self_intersects(const SurfaceMesh& sm) { return PMP::does_self_intersect(sm); }

}  // namespace

double one_sided_hausdorff(const Mesh& a, const Mesh& b, int samples, double buried_probe) {
  const bool ignore_points_inside_b = buried_probe > 0.0;
  TriangleList tris;
  for (const Tri& t : b.faces) {
    Kernel::Triangle_3 tri(to_point(b.positions[t[0]]), to_point(b.positions[t[1]]),
                           to_point(b.positions[t[2]]));
    if (!tri.is_degenerate()) tris.push_back(tri);
  }
  if (tris.empty() || a.faces.empty()) return 0.0;
  Tree tree(tris.begin(), tris.end());
  tree.accelerate_distance_queries();
  // Inside test for the "visible" variant: b must be closed (it is a repair result).
  SurfaceMesh b_mesh;
  std::unique_ptr<CGAL::Side_of_triangle_mesh<SurfaceMesh, Kernel>> inside;
  if (ignore_points_inside_b) {
    std::vector<Point> pts;
    for (const Vec3& p : b.positions) pts.push_back(to_point(p));
    std::vector<Polygon> polys;
    for (const Tri& t : b.faces) polys.push_back({std::size_t(t[0]), std::size_t(t[1]), std::size_t(t[2])});
    PMP::polygon_soup_to_polygon_mesh(pts, polys, b_mesh);
    inside = std::make_unique<CGAL::Side_of_triangle_mesh<SurfaceMesh, Kernel>>(b_mesh);
  }
  double total_area = 0.0;
  for (int f = 0; f < a.num_faces(); ++f) total_area += face_area(a, f);
  std::mt19937_64 rng(12345);  // fixed: same input, same answer
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  double worst2 = 0.0;
  // A point is buried when b's material lies on both sides of a's surface there: p ± δn both
  // inside b. Orientation-free, so an inside-out or inconsistently oriented input works too.
  auto buried = [&](const Vec3& p, const Vec3& n) {
    if (n.squaredNorm() == 0.0) return false;
    return (*inside)(to_point(p + buried_probe * n)) == CGAL::ON_BOUNDED_SIDE &&
           (*inside)(to_point(p - buried_probe * n)) == CGAL::ON_BOUNDED_SIDE;
  };
  auto probe = [&](const Vec3& p, const Vec3& n) {
    const double d2 = tree.squared_distance(to_point(p));
    if (d2 <= worst2) return;
    if (inside && buried(p, n)) return;
    worst2 = d2;
  };
  std::vector<Vec3> vertex_normal(a.positions.size(), Vec3::Zero());
  for (int f = 0; f < a.num_faces(); ++f)
    for (int v : a.faces[f]) vertex_normal[v] = face_normal(a, f);  // any incident face will do
  for (std::size_t v = 0; v < a.positions.size(); ++v) probe(a.positions[v], vertex_normal[v]);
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
                v * (a.positions[t[2]] - a.positions[t[0]]),
            face_normal(a, f));
    }
  }
  return std::sqrt(worst2);
}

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

  auto step = [&](double fraction, const char* what) {
    if (opt.on_progress) opt.on_progress(fraction, what);
  };
  step(0.0, "cleaning");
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

  step(0.1, "filling holes");
  // 4. Stitch coincident borders, then fill holes.
  if (!CGAL::is_closed(sm)) {
    const std::size_t stitched = PMP::stitch_borders(sm);
    if (stitched) add(s, "stitched " + std::to_string(stitched) + " border edge pairs");
    std::tie(s.holes_filled, s.holes_unfilled) = fill_holes(sm);
    if (s.holes_filled) add(s, "filled " + std::to_string(s.holes_filled) + " holes");
  }

  step(0.3, "self-intersections");
  // 5. Self-intersections. Two candidates, and the one that keeps the input surface closest wins:
  // local remeshing of the intersecting regions (CGAL's experimental remove_self_intersections,
  // detail elsewhere untouched) and, when that fails or moves the surface by more than
  // max_deviation_fraction, an alpha wrap (closed, manifold, intersection-free by construction,
  // detail lost only below alpha). Measured on cow: see BENCHMARKS.md "repair".
  const double tolerance = opt.max_deviation_fraction * diagonal;
  // Fidelity of a clean candidate, both ways:
  //  - input -> candidate, skipping input points buried inside the candidate (material on both
  //    sides, probed at 3 wrap offsets: a self-intersecting input has surface inside its own
  //    volume, which no clean surface can keep);
  //  - candidate -> hole-filled input, so a candidate that grew or shrank is caught, while hole
  //    patches (away from the input by design) are compared with the patches we chose.
  const Mesh filled = to_mesh(sm);
  const double buried_probe = 3.0 * opt.wrap_offset_fraction * diagonal;
  auto fidelity = [&](const Mesh& candidate) {
    return std::max(one_sided_hausdorff(input, candidate, opt.hausdorff_samples, buried_probe),
                    one_sided_hausdorff(candidate, filled, opt.hausdorff_samples));
  };
  MeshInfo check;
  double deviation = 0.0;
  bool have = false;
  if (!self_intersects(sm) && s.holes_unfilled == 0) {
    result.mesh = to_mesh(sm);
    check = mesh_info(result.mesh);
    have = check.clean();
    if (have) deviation = fidelity(result.mesh);
  } else if (s.holes_unfilled == 0) {
    SurfaceMesh local = sm;
    const bool fixed = PMP::experimental::remove_self_intersections(local, CGAL::parameters::preserve_genus(false));
    local.collect_garbage();
    if (fixed) {
      Mesh candidate = to_mesh(local);
      MeshInfo info = mesh_info(candidate);
      if (info.clean()) {
        result.mesh = std::move(candidate);
        check = info;
        deviation = fidelity(result.mesh);
        have = true;
        s.self_intersections_removed_locally = true;
        s.candidates.emplace_back("local remeshing", deviation);
      }
    }
  }
  if (!have || deviation > tolerance) {
    step(0.5, "alpha wrap");
    // Wrap the hole-filled surface when it is closed (wrapping an open soup would give a
    // double-sided sheet), else the cleaned soup.
    SurfaceMesh wrap;
    if (CGAL::is_closed(sm)) {
      CGAL::alpha_wrap_3(sm, opt.wrap_alpha_fraction * diagonal, opt.wrap_offset_fraction * diagonal, wrap);
    } else {
      CGAL::alpha_wrap_3(soup_points, soup_polygons, opt.wrap_alpha_fraction * diagonal,
                         opt.wrap_offset_fraction * diagonal, wrap);
    }
    Mesh candidate = to_mesh(wrap);
    MeshInfo info = mesh_info(candidate);
    const double wrap_deviation = info.clean() ? fidelity(candidate) : 0.0;
    if (info.clean()) s.candidates.emplace_back("alpha wrap", wrap_deviation);
    if (info.clean() && (!have || wrap_deviation < deviation)) {
      result.mesh = std::move(candidate);
      check = info;
      deviation = wrap_deviation;
      have = true;
      s.self_intersections_removed_locally = false;
      s.alpha_wrapped = true;
      add(s, "replaced the surface by an alpha wrap (alpha " + std::to_string(opt.wrap_alpha_fraction * diagonal) +
                 ", offset " + std::to_string(opt.wrap_offset_fraction * diagonal) + ")");
    }
  }
  if (s.self_intersections_removed_locally) add(s, "removed self-intersections by local remeshing");
  if (!have) throw InfeasibleError("repair could not produce a clean mesh");
  if (check.volume && *check.volume < 0) {
    for (Tri& t : result.mesh.faces) std::swap(t[1], t[2]);
    add(s, "flipped orientation to face outward");
    check = mesh_info(result.mesh);
  }
  s.after = check;
  step(0.9, "measuring");
  if (s.changed()) {
    s.hausdorff_mm = deviation;
    s.hausdorff_input_to_result_mm = one_sided_hausdorff(input, result.mesh, opt.hausdorff_samples);
    s.hausdorff_symmetric_mm =
        std::max(s.hausdorff_input_to_result_mm, one_sided_hausdorff(result.mesh, input, opt.hausdorff_samples));
  }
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
  j["candidates"] = Json::array();
  for (const auto& [method, dev] : s.candidates) j["candidates"].push_back({{"method", method}, {"fidelity_mm", dev}});
  j["hausdorff_input_to_result_mm"] = s.hausdorff_input_to_result_mm;
  j["hausdorff_symmetric_mm"] = s.hausdorff_symmetric_mm;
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

Mesh prepare_one_component(const Mesh& input, const std::string& name, RepairMode mode, const std::string& why,
                           RepairSummary* summary_out, const StageLog& log) {
  RepairOptions options;
  if (const auto cb = log.detail_callback()) options.on_progress = [cb](double f, const char* what) { cb(f, what); };
  Mesh mesh = prepare_input(input, name, mode, summary_out, options);
  InfoOptions info_options;
  info_options.self_intersections = false;
  const MeshInfo info = mesh_info(mesh, info_options);
  if (info.components != 1)
    throw InputError(name + ": " + std::to_string(info.components) + " separate components; " + why);
  return mesh;
}

}  // namespace fabkit
