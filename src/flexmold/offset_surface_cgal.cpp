// The outer surface of a FlexMold by CGAL Mesh_3 (see offset_surface.h and mold_solid.h).
#include <CGAL/Labeled_mesh_domain_3.h>
#include <CGAL/Mesh_complex_3_in_triangulation_3.h>
#include <CGAL/Mesh_criteria_3.h>
#include <CGAL/Mesh_triangulation_3.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/refine_mesh_3.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <unordered_map>

#include "core/error.h"
#include "core/union_find.h"
#include "core/validate.h"
#include "flexmold/cgal_mesh.h"
#include "flexmold/mold_solid.h"
#include "flexmold/offset_surface.h"

namespace fabkit::flexmold {
namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
using namespace cgal_mesh;

// Per vertex, a representative of its connected component (through faces).
std::vector<int> vertex_components(const Mesh& mesh) {
  UnionFind groups(mesh.num_vertices());
  for (const Tri& t : mesh.faces) {
    groups.unite(t[1], t[0]);
    groups.unite(t[2], t[0]);
  }
  for (int v = 0; v < mesh.num_vertices(); ++v) groups.find(v);
  return groups.parent;
}

// ---------------------------------------------------------------------------------------------
// Outer surface: the level set dist = thickness of the "inflated" object (§4.3), by CGAL Mesh_3's
// restricted-Delaunay facet refinement alone (no cell criteria) with the manifold option (closed,
// manifold output). Mesh_3 rather than the older Surface_mesher: the latter orders its bad
// vertices and edges by address (std::set<Vertex_handle>), so the same input gave slightly
// different surfaces from run to run (CGAL #6240); sequential Mesh_3 hashes time stamps instead.

// The thickened object: its interior and everything within `offset` of it. value() is
// f = signed distance − offset (negative inside; continuous and 1-Lipschitz), exact near the
// level set f = 0 and sign-only elsewhere. Most of the mesher's queries are Voronoi vertices
// away from the level set, so two grids answer them without a closest-point query:
//  - coarse cells (≥ offset) that no triangle's bbox grown by `offset` touches are farther than
//    `offset` from the surface, hence on one side of it, found once by ray parity (a closest-point
//    query from deep inside, e.g. a sphere's centre, would visit every triangle);
//  - in the other cells, fine cells (a quarter of the coarse size) keep the signed distance at
//    their centre: |f(q) − f(centre)| ≤ half the cell diagonal decides the sign when it can.
// Exact values are also cached per point: each Voronoi vertex is an end of four dual edges.
class ThickenedObject {
 public:
  ThickenedObject(const Mesh& object, const ObjectField& field, double offset)
      : field_(&field), offset_(offset) {
    const BBox box = bounding_box(object);
    const double pad = 2 * offset;
    origin_ = box.min - Vec3::Constant(pad);
    const Vec3 extent = box.extent() + Vec3::Constant(2 * pad);
    cell_ = std::max(offset, extent.maxCoeff() / 128.0);
    fine_ = cell_ / 4;
    for (int a = 0; a < 3; ++a) dims_[a] = std::max(1, static_cast<int>(std::ceil(extent[a] / cell_)));
    state_.assign(static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2], kUnknown);
    for (const Tri& t : object.faces) {
      Vec3 lo = object.positions[t[0]], hi = lo;
      for (int k = 1; k < 3; ++k) {
        lo = lo.cwiseMin(object.positions[t[k]]);
        hi = hi.cwiseMax(object.positions[t[k]]);
      }
      auto c0 = cell_of(lo - Vec3::Constant(offset)), c1 = cell_of(hi + Vec3::Constant(offset));
      for (int a = 0; a < 3; ++a) {
        c0[a] = std::max(c0[a], 0);
        c1[a] = std::min(c1[a], dims_[a] - 1);
      }
      for (int i = c0[0]; i <= c1[0]; ++i)
        for (int j = c0[1]; j <= c1[1]; ++j)
          for (int k = c0[2]; k <= c1[2]; ++k) state_[index(i, j, k)] = kNear;
    }
  }

  struct Value {
    double f = 0;        //!< signed distance − offset where exact, else ±1 (sign only)
    bool exact = false;
  };

  Value value(const Vec3& q) const {
    const auto c = cell_of(q);
    for (int a = 0; a < 3; ++a)
      if (c[a] < 0 || c[a] >= dims_[a]) return {1.0, false};  // beyond the padded box
    char& s = state_[index(c[0], c[1], c[2])];
    if (s == kUnknown) s = field_->index().contains(q) ? kFarInside : kFarOutside;
    if (s != kNear) return {s == kFarInside ? -1.0 : 1.0, false};

    std::array<std::int64_t, 3> fc{};
    for (int a = 0; a < 3; ++a) fc[a] = static_cast<std::int64_t>(std::floor((q[a] - origin_[a]) / fine_));
    const std::uint64_t key = (static_cast<std::uint64_t>(fc[0]) << 42) ^
                              (static_cast<std::uint64_t>(fc[1]) << 21) ^ static_cast<std::uint64_t>(fc[2]);
    auto [it, fresh] = fine_sd_.try_emplace(key, 0.0);
    if (fresh) {
      const Vec3 centre = origin_ + fine_ * Vec3(fc[0] + 0.5, fc[1] + 0.5, fc[2] + 0.5);
      it->second = exact_f(centre);
    }
    const double h = 0.8660254037844386 * fine_;  // half the fine cell's diagonal
    if (it->second > h) return {1.0, false};
    if (it->second < -h) return {-1.0, false};

    const std::array<double, 3> bits{q.x(), q.y(), q.z()};
    if (auto hit = exact_.find(bits); hit != exact_.end()) return {hit->second, true};
    if (exact_.size() > 4'000'000) exact_.clear();
    const double f = exact_f(q);
    exact_.emplace(bits, f);
    return {f, true};
  }

  bool inside(const Vec3& q) const { return value(q).f < 0; }

 private:
  static constexpr char kUnknown = 0, kNear = 1, kFarInside = 2, kFarOutside = 3;
  struct BitsHash {
    std::size_t operator()(const std::array<double, 3>& p) const {
      std::size_t h = 0;
      for (double x : p) h = h * 0x9E3779B97F4A7C15ull ^ std::hash<double>{}(x);
      return h;
    }
  };

  double exact_f(const Vec3& q) const {
    const ClosestPoint cp = field_->closest(q);
    // Nearer than `offset` the side cannot change the sign of f, so an ambiguous pseudonormal is
    // not worth a ray-parity test there.
    const bool out = field_->outside(q, cp, cp.distance >= offset_);
    return (out ? cp.distance : -cp.distance) - offset_;
  }

  std::array<int, 3> cell_of(const Vec3& q) const {
    std::array<int, 3> c{};
    for (int a = 0; a < 3; ++a) {
      const double x = std::floor((q[a] - origin_[a]) / cell_);
      c[a] = static_cast<int>(std::clamp(x, -1.0, static_cast<double>(dims_[a])));
    }
    return c;
  }
  std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * dims_[1] + j) * dims_[0] + i;
  }

  const ObjectField* field_;
  double offset_;
  Vec3 origin_;
  double cell_, fine_;
  std::array<int, 3> dims_{};
  mutable std::vector<char> state_;  // per coarse cell: kNear, or the cached side of a far one
  mutable std::unordered_map<std::uint64_t, double> fine_sd_;  // f at fine cell centres
  mutable std::unordered_map<std::array<double, 3>, double, BitsHash> exact_;
};

// Where the segment [a, b] crosses the level set f = 0 of the thickened object, if its ends are
// on opposite sides: Illinois (regula falsi) steps on the exact distance values, bisection where
// only the sign is known; ~5 distance queries per dual edge instead of ~17 for sign-only
// bisection (Labeled_mesh_domain_3's own). The result is within `tolerance` of the level set.
std::optional<Vec3> level_set_crossing(const ThickenedObject& object, Vec3 a, Vec3 b,
                                       double tolerance) {
  auto fa = object.value(a), fb = object.value(b);
  if ((fa.f < 0) == (fb.f < 0)) return std::nullopt;
  int kept = 0;  // Illinois: which end stayed twice in a row (−1 a, +1 b)
  for (int it = 0; it < 200; ++it) {
    const double gap = (b - a).norm();
    Vec3 x;
    if (fa.exact && fb.exact && gap > tolerance) {
      const double w = fa.f / (fa.f - fb.f);
      x = a + std::clamp(w, 0.02, 0.98) * (b - a);
    } else {
      x = 0.5 * (a + b);
    }
    const auto fx = object.value(x);
    if (gap <= tolerance || (fx.exact && std::abs(fx.f) <= tolerance)) return x;
    if ((fx.f < 0) == (fa.f < 0)) {
      a = x, fa = fx;
      if (kept == 1 && fb.exact) fb.f *= 0.5;
      kept = 1;
    } else {
      b = x, fb = fx;
      if (kept == -1 && fa.exact) fa.f *= 0.5;
      kept = -1;
    }
  }
  return 0.5 * (a + b);
}

using LabeledDomain = CGAL::Labeled_mesh_domain_3<Epick>;

// The thickened object as a Mesh_3 domain: inside (label 1) where f < 0, within a bounding
// sphere. Labeled_mesh_domain_3 with its dual-edge intersection replaced by level_set_crossing
// (Mesh_3 calls the domain through its static type, so this shadowing member is the one used).
class OffsetDomain : public LabeledDomain {
 public:
  OffsetDomain(const ThickenedObject& object, const Vec3& center, double radius, double tolerance)
      : LabeledDomain(LabeledDomain::create_implicit_mesh_domain(
            [obj = &object](const Epick::Point_3& p) {
              return obj->inside(Vec3(p.x(), p.y(), p.z())) ? -1.0 : 1.0;
            },
            Epick::Sphere_3(Epick::Point_3(center.x(), center.y(), center.z()), radius * radius),
            CGAL::parameters::relative_error_bound = 1e-6)),
        object_(&object), center_(center), radius_(radius), tolerance_(tolerance) {}

  //! The index of every vertex on the surface (subdomains 0 outside, 1 inside).
  Index surface_index() const { return index_from_surface_patch_index(Surface_patch_index(0, 1)); }

  class Construct_intersection {
   public:
    explicit Construct_intersection(const OffsetDomain& d) : d_(&d) {}
    Intersection operator()(const Epick::Segment_3& seg) const {
      return clip_and_solve(to_vec(seg.source()), to_vec(seg.target()), false);
    }
    Intersection operator()(const Epick::Ray_3& ray) const {
      const Vec3 o = to_vec(ray.source()), dv = to_vec(ray.point(1)) - o;
      const double reach = (o - d_->center_).norm() + 2 * d_->radius_;  // past the far side
      return clip_and_solve(o, o + reach / std::max(dv.norm(), 1e-300) * dv, true);
    }
    Intersection operator()(const Epick::Line_3& line) const {
      const Vec3 o = to_vec(line.point(0)), dv = to_vec(line.point(1)) - o;
      const Vec3 dir = dv / std::max(dv.norm(), 1e-300);
      const double along = (d_->center_ - o).dot(dir), r = d_->radius_;
      return clip_and_solve(o + (along - 2 * r) * dir, o + (along + 2 * r) * dir, true);
    }

   private:
    static Vec3 to_vec(const Epick::Point_3& p) { return {p.x(), p.y(), p.z()}; }

    // Clips [a, b] to the bounding sphere (outside it f > 0), then brackets the root. Dual edges
    // of flat Delaunay cells end at huge circumcentres, so the line is parametrized from the end
    // nearer the centre, where the quadratic is well conditioned; with both ends beyond 1e6
    // radii the coordinates themselves are too coarse and the edge is skipped.
    Intersection clip_and_solve(Vec3 a, Vec3 b, bool clip_always) const {
      const Vec3& c = d_->center_;
      const double radius = d_->radius_;
      if ((a - c).squaredNorm() > (b - c).squaredNorm()) std::swap(a, b);
      const Vec3 oc = a - c;
      if (oc.norm() > 1e6 * radius) return {};
      const double len = (b - a).norm();
      if (!(len > 0)) return {};
      const Vec3 dir = (b - a) / len;
      const double half_b = oc.dot(dir), cc = oc.squaredNorm() - radius * radius;
      const double disc = half_b * half_b - cc;
      if (disc <= 0) return {};
      const double root = std::sqrt(disc);
      const double s0 = std::max(0.0, -half_b - root), s1 = std::min(len, -half_b + root);
      if (s0 >= s1) return {};
      if (clip_always || s0 > 0 || s1 < len) {
        b = a + s1 * dir;
        a = a + s0 * dir;
      }
      const std::optional<Vec3> x = level_set_crossing(*d_->object_, a, b, d_->tolerance_);
      if (!x) return {};  // an empty Intersection has dimension 0
      return Intersection(Epick::Point_3(x->x(), x->y(), x->z()), d_->surface_index(), 2);
    }

    const OffsetDomain* d_;
  };
  Construct_intersection construct_intersection_object() const {
    return Construct_intersection(*this);
  }

 private:
  const ThickenedObject* object_;
  Vec3 center_;
  double radius_, tolerance_;
};

using MeshTr = CGAL::Mesh_triangulation_3<OffsetDomain, CGAL::Default, CGAL::Sequential_tag>::type;
using C3t3 = CGAL::Mesh_complex_3_in_triangulation_3<MeshTr>;
using MeshCriteria = CGAL::Mesh_criteria_3<MeshTr>;

// Points on the offset surface to start the Delaunay refinement from (the mesher's own random
// rays from one centre miss components and holes): per object component the six axis-extreme
// vertices pushed out along the axis (dist = offset exactly there), and about 200 vertices in
// all pushed out along their normal, each located by bisection.
std::vector<Vec3> seed_points(const Mesh& object, const ObjectField& field,
                              const ThickenedObject& inside, double offset, double spacing) {
  const int nv = object.num_vertices();
  const std::vector<int> component = vertex_components(object);
  std::vector<char> used(nv, 0);
  for (const Tri& t : object.faces) used[t[0]] = used[t[1]] = used[t[2]] = 1;
  std::vector<std::pair<int, Vec3>> starts;  // vertex, direction
  std::map<int, std::array<int, 6>> extreme;  // per component: argmax/argmin of x, y, z
  for (int v = 0; v < nv; ++v) {
    if (!used[v]) continue;
    auto [it, fresh] = extreme.try_emplace(component[v], std::array<int, 6>{v, v, v, v, v, v});
    for (int a = 0; a < 3; ++a) {
      if (object.positions[v][a] > object.positions[it->second[2 * a]][a]) it->second[2 * a] = v;
      if (object.positions[v][a] < object.positions[it->second[2 * a + 1]][a])
        it->second[2 * a + 1] = v;
    }
  }
  for (const auto& [r, ext] : extreme)
    for (int k = 0; k < 6; ++k)
      starts.push_back({ext[k], (k % 2 == 0 ? 1.0 : -1.0) * Vec3::Unit(k / 2)});
  const int stride = std::max(1, nv / 200);
  for (int v = 0; v < nv; v += stride)
    if (used[v] && field.vertex_normals()[v].norm() > 0) starts.push_back({v, field.vertex_normals()[v]});

  std::vector<Vec3> seeds;
  for (const auto& [v, dir] : starts) {
    const Vec3& o = object.positions[v];
    double lo = 0, hi = 3 * offset;
    if (inside.inside(o + hi * dir)) continue;
    for (int it = 0; it < 60 && hi - lo > 1e-9 * offset; ++it) {
      const double mid = 0.5 * (lo + hi);
      (inside.inside(o + mid * dir) ? lo : hi) = mid;
    }
    // Near-duplicate seeds (a vertex that is both extreme and sampled) would make degenerate
    // Delaunay edges that the refinement cannot resolve.
    const Vec3 seed = o + hi * dir;
    bool fresh = true;
    for (const Vec3& s : seeds) fresh = fresh && (s - seed).norm() >= spacing;
    if (fresh) seeds.push_back(seed);
  }
  return seeds;
}

// The facets of the restricted Delaunay triangulation as a closed mesh, every component oriented
// to bound a volume (outer ones outward, nested ones inward).
Mesh restricted_facets(const C3t3& c3t3) {
  std::vector<Epick::Point_3> points;
  std::vector<std::array<std::size_t, 3>> triangles;
  std::unordered_map<MeshTr::Vertex_handle, std::size_t> id;
  const MeshTr& tr = c3t3.triangulation();
  auto index_of = [&](MeshTr::Vertex_handle v) {
    auto [it, fresh] = id.try_emplace(v, points.size());
    if (fresh) points.push_back(tr.point(v).point());
    return it->second;
  };
  for (auto f = c3t3.facets_in_complex_begin(); f != c3t3.facets_in_complex_end(); ++f) {
    const int i = f->second;
    triangles.push_back({index_of(f->first->vertex((i + 1) & 3)),
                         index_of(f->first->vertex((i + 2) & 3)),
                         index_of(f->first->vertex((i + 3) & 3))});
  }
  FABKIT_ASSERT(!triangles.empty(), "offset surface: the mesher produced no facet");
  PMP::orient_polygon_soup(points, triangles);
  EpickMesh sm;
  PMP::polygon_soup_to_polygon_mesh(points, triangles, sm);
  FABKIT_ASSERT(CGAL::is_closed(sm), "offset surface is not closed");
  PMP::orient_to_bound_a_volume(sm);
  return to_mesh(sm);
}

// Keeps the outward-oriented components: the inward ones bound enclosed voids of the thickened
// object, filled here (a sealed pocket inside the shell would trap powder or resin).
Mesh drop_voids(const Mesh& all) {
  const std::vector<int> component = vertex_components(all);
  std::unordered_map<int, double> volume;
  for (const Tri& t : all.faces)
    volume[component[t[0]]] +=
        all.positions[t[0]].dot(all.positions[t[1]].cross(all.positions[t[2]])) / 6.0;
  Mesh outer;
  outer.positions = all.positions;
  for (const Tri& t : all.faces)
    if (volume[component[t[0]]] > 0) outer.faces.push_back(t);
  remove_unreferenced_vertices(outer);
  return outer;
}

}  // namespace

Mesh offset_mesh(const Mesh& object, const ObjectField& field, double offset, double facet_size,
                 double facet_distance) {
  const ThickenedObject thickened(object, field, offset);
  const BBox box = bounding_box(object);
  const Vec3 c = 0.5 * (box.min + box.max);
  const double radius = 0.5 * box.diagonal() + 2 * offset;

  const OffsetDomain domain(thickened, c, radius, 1e-6 * radius);
  C3t3 c3t3;
  MeshTr& tr = c3t3.triangulation();
  for (const Vec3& s : seed_points(object, field, thickened, offset, 0.25 * facet_size)) {
    const MeshTr::Vertex_handle v = tr.insert(MeshTr::Point(MeshTr::Bare_point(s.x(), s.y(), s.z())));
    if (v == MeshTr::Vertex_handle()) continue;  // hidden (cannot happen with zero weights)
    c3t3.set_dimension(v, 2);
    c3t3.set_index(v, domain.surface_index());
  }
  FABKIT_ASSERT(tr.dimension() == 3, "offset surface: too few seed points");
  // Facets: angles ≥ 30° (within the mesher's termination guarantee), Delaunay balls of radius
  // ≤ facet_size, centres ≤ facet_distance from the level set; cells are not refined.
  namespace params = CGAL::parameters;
  const MeshCriteria criteria(params::facet_angle = 30.0, params::facet_size = facet_size,
                              params::facet_distance = facet_distance);
  CGAL::refine_mesh_3(c3t3, domain, criteria, params::no_perturb(), params::no_exude(),
                      params::manifold());

  return drop_voids(restricted_facets(c3t3));
}

Mesh offset_surface(const Mesh& object, double distance_mm, double facet_size_mm, double facet_distance_mm) {
  if (object.empty()) throw InputError("offset surface: the object has no faces");
  if (!(distance_mm > 0) || !(facet_size_mm > 0) || !(facet_distance_mm > 0))
    throw InputError("offset surface: distance, facet size and facet distance must be positive");
  require_watertight(object, "offset surface: the object", true);
  const ObjectField field(object);
  return offset_mesh(object, field, distance_mm, facet_size_mm, facet_distance_mm);
}

}  // namespace fabkit::flexmold
