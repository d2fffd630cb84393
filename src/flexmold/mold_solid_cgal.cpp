// The solid mold of thesis §4.3 and its vent channels (§4.3.1). CGAL parts: Mesh_3's facet
// refinement for the offset (outer) surface, convex hulls for the cut prism pieces, corefinement for
// the booleans, self-intersection tests for the checks.
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Labeled_mesh_domain_3.h>
#include <CGAL/Mesh_complex_3_in_triangulation_3.h>
#include <CGAL/Mesh_criteria_3.h>
#include <CGAL/Mesh_triangulation_3.h>
#include <CGAL/Polygon_mesh_processing/bbox.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_degeneracies.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>
#include <CGAL/refine_mesh_3.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <numbers>
#include <numeric>
#include <optional>
#include <set>
#include <string>
#include <type_traits>
#include <unordered_map>

#include "core/error.h"
#include "core/shapes.h"
#include "core/spatial.h"
#include "core/point_index.h"
#include "core/union_find.h"
#include "core/validate.h"
#include "flexmold/mold_solid.h"

namespace fabkit::flexmold {
namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
using Epick = CGAL::Exact_predicates_inexact_constructions_kernel;
using Epeck = CGAL::Exact_predicates_exact_constructions_kernel;
using EpickMesh = CGAL::Surface_mesh<Epick::Point_3>;
// The booleans run on exact constructions: the cut pieces share their cross-sections exactly and
// the union/difference chain feeds its own output back in, so intersection points are kept exact
// until the single rounding at the end (checked for self-intersections there).
using BoolKernel = Epeck;
using BoolMesh = CGAL::Surface_mesh<BoolKernel::Point_3>;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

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

// Closed: every undirected edge in exactly two faces; oriented: traversed once each way.
void check_closed_oriented(const Mesh& mesh, const std::string& what) {
  std::vector<std::pair<int, int>> directed;
  directed.reserve(3 * mesh.faces.size());
  for (const Tri& t : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      if (t[k] == t[(k + 1) % 3] || t[k] < 0 || t[k] >= mesh.num_vertices())
        throw InputError(what + ": a face repeats a vertex or indexes out of range");
      directed.push_back({t[k], t[(k + 1) % 3]});
    }
  }
  std::sort(directed.begin(), directed.end());
  for (std::size_t i = 0; i < directed.size(); ++i) {
    if (i + 1 < directed.size() && directed[i] == directed[i + 1])
      throw InputError(what + ": not consistently oriented or not manifold (edge " +
                       std::to_string(directed[i].first) + "-" +
                       std::to_string(directed[i].second) + " traversed twice the same way)");
    const std::pair<int, int> back{directed[i].second, directed[i].first};
    if (!std::binary_search(directed.begin(), directed.end(), back))
      throw InputError(what + ": not closed (boundary edge " + std::to_string(back.second) +
                       "-" + std::to_string(back.first) + "); repair it first");
  }
}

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

std::array<double, 3> barycentric(const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 v0 = b - a, v1 = c - a, v2 = q - a;
  const double d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1);
  const double d20 = v2.dot(v0), d21 = v2.dot(v1);
  const double denom = d00 * d11 - d01 * d01;
  if (!(denom > 0)) return {1.0 / 3, 1.0 / 3, 1.0 / 3};
  const double beta = (d11 * d20 - d01 * d21) / denom;
  const double gamma = (d00 * d21 - d01 * d20) / denom;
  return {1 - beta - gamma, beta, gamma};
}

// Distance to the object, its inside/outside side and smooth normals. The side of a point comes
// from the angle-weighted pseudonormal of the closest feature (vertex, edge or face), which is
// exact for a closed manifold mesh (Bærentzen and Aanæs 2005); near-tangent cases fall back to
// the ray-parity test of SpatialIndex::contains.
class ObjectField {
 public:
  explicit ObjectField(const Mesh& object)
      : mesh_(object), index_(object), topology_(build_topology(object)) {
    const int nf = object.num_faces();
    face_normal_.resize(nf);
    vertex_normal_.assign(object.num_vertices(), Vec3::Zero());
    for (int f = 0; f < nf; ++f) {
      const Tri& t = object.faces[f];
      face_normal_[f] = face_normal(object, f);
      for (int k = 0; k < 3; ++k) {
        const Vec3 e1 = (object.positions[t[(k + 1) % 3]] - object.positions[t[k]]).normalized();
        const Vec3 e2 = (object.positions[t[(k + 2) % 3]] - object.positions[t[k]]).normalized();
        const double angle = std::acos(std::clamp(e1.dot(e2), -1.0, 1.0));
        vertex_normal_[t[k]] += angle * face_normal_[f];
      }
    }
    for (Vec3& n : vertex_normal_)
      if (n.norm() > 0) n.normalize();
  }

  const SpatialIndex& index() const { return index_; }
  ClosestPoint closest(const Vec3& p) const { return index_.closest_point(p); }
  double distance(const Vec3& p) const { return index_.closest_point(p).distance; }

  //! True iff p (with closest point c) lies outside the object. Without `exact`, a near-tangent
  //! case is answered "outside" instead of by a ray-parity test.
  bool outside(const Vec3& p, const ClosestPoint& c, bool exact = true) const {
    if (c.distance <= 0) return false;
    const Tri& t = mesh_.faces[c.face];
    const auto lambda = barycentric(c.point, mesh_.positions[t[0]], mesh_.positions[t[1]],
                                    mesh_.positions[t[2]]);
    constexpr double kTol = 1e-7;
    int zeros = 0, zero_at = -1, one_at = 0;
    for (int k = 0; k < 3; ++k) {
      if (lambda[k] <= kTol) ++zeros, zero_at = k;
      if (lambda[k] > lambda[one_at]) one_at = k;
    }
    Vec3 n = face_normal_[c.face];
    if (zeros >= 2) {
      n = vertex_normal_[t[one_at]];
    } else if (zeros == 1) {
      const int k = (zero_at + 1) % 3;  // edge t[k] -> t[k+1] is opposite vertex zero_at
      const int g = topology_.neighbor(c.face, k);
      if (g >= 0) n = face_normal_[c.face] + face_normal_[g];
    }
    const Vec3 d = p - c.point;
    const double s = d.dot(n) / (d.norm() * std::max(n.norm(), 1e-300));
    if (std::abs(s) < 0.1) return exact ? !index_.contains(p) : true;
    return s > 0;
  }

  //! Smooth unit normal at a surface point (vertex normals interpolated over its face).
  Vec3 normal_at(const ClosestPoint& c) const {
    const Tri& t = mesh_.faces[c.face];
    const auto lambda = barycentric(c.point, mesh_.positions[t[0]], mesh_.positions[t[1]],
                                    mesh_.positions[t[2]]);
    Vec3 n = Vec3::Zero();
    for (int k = 0; k < 3; ++k) n += std::clamp(lambda[k], 0.0, 1.0) * vertex_normal_[t[k]];
    return n.norm() > 0 ? Vec3(n.normalized()) : face_normal_[c.face];
  }

  const std::vector<Vec3>& vertex_normals() const { return vertex_normal_; }

 private:
  const Mesh& mesh_;
  SpatialIndex index_;
  Topology topology_;
  std::vector<Vec3> face_normal_, vertex_normal_;
};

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

Mesh mesh_offset(const Mesh& object, const ObjectField& field, double offset, double facet_size,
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

void check_manifold_and_self_intersection_free(const Mesh& mesh, const std::string& what) {
  EpickMesh sm;
  if (!to_surface_mesh(mesh, sm))
    throw InputError(what + " has a non-manifold vertex; repair it first");
  if (PMP::does_self_intersect(sm)) throw InputError(what + " intersects itself; repair it first");
}

// ---------------------------------------------------------------------------------------------
// Cuts: V-shaped prisms (§4.3). Cross-section at a polyline point p with frame (T along the
// polyline, N the surface normal made orthogonal to T, B = T × N): a trapezoid symmetric about N,
// whose sides pass through p ± gap/2·B and open by the V's half-angle β outwards, from depth
// −cut_depth (inside the cavity) to a height h beyond the outer surface:
//   corners p + s·N ± (gap/2 + s·tan β)·B  for s ∈ {−depth, h}.
// One convex piece per polyline segment: the hull of its two end sections. Consecutive pieces
// share their section exactly, so their union needs no new intersection points.

struct CutGeometry {
  double gap, tan_half, depth, thickness, margin;
};

// The V's cross-section; `depth` below the surface (≤ CutGeometry::depth where the object is thin).
// `tan_half` is the tangent of the V's half-angle (0: a slab as wide as the gap).
std::array<Vec3, 4> cut_section(const Vec3& p, const Vec3& n, const Vec3& b, double depth, double h,
                                double tan_half, const CutGeometry& g) {
  const double w0 = std::max(0.0, 0.5 * g.gap - depth * tan_half);
  const double w1 = 0.5 * g.gap + h * tan_half;
  return {p - depth * n - w0 * b, p - depth * n + w0 * b, p + h * n + w1 * b, p + h * n - w1 * b};
}

// A point that has travelled s from the surface along `dir` has run into another part of the
// object (a pinched region where the shells of two parts merge, an overhang, the other face of a
// concave crease) when it is nearer to the object than s/2 and than 0.5 mm, at a surface that does
// not face along `dir` (the surface it started from, below a tilted channel, does): going on
// would cut that part's cavity wall.
bool near_other_part(const ObjectField& field, const ClosestPoint& c, double s, const Vec3& dir) {
  return c.distance < std::min(0.5 * s, 0.5) && field.normal_at(c).dot(dir) < 0.3;
}

// A point q of a cut prism, at height s above its cut point `on_line`, nicks the cavity wall when
// it is inside the object, or within 0.05 mm of it (the inner surface tolerance), at a surface
// point farther than two gaps from the cut: the wall would be opened beside the cut. This catches
// what near_other_part lets through, surfaces facing along the prism, e.g. the far wall of a
// crevice the cut runs along (measured on bunny00 at --resolution 30: the wall nicked 0.75 mm,
// 2.4 mm above the cut, facing the same way).
bool nicks_wall(const ObjectField& field, const ClosestPoint& c, const Vec3& q, double s,
                const Vec3& on_line, const CutGeometry& g) {
  if (s <= g.gap || (c.point - on_line).norm() <= 2 * g.gap) return false;
  return c.distance < 0.05 || !field.outside(q, c);
}

// Where a cut prism must stop: at another part of the object, or at the wall beside the cut.
bool cut_blocked(const ObjectField& field, const ClosestPoint& c, const Vec3& q, double s, const Vec3& dir,
                 const Vec3& on_line, const CutGeometry& g) {
  return near_other_part(field, c, s, dir) || nicks_wall(field, c, q, s, on_line, g);
}

// Height of the section above p: the smallest s ≥ thickness (in steps) at which the section's top
// edge is beyond the outer surface by `margin` (concave regions need more than the thickness).
// If the shell is pinched against another part of the object first, or the V would nick the
// cavity wall, the cut stops short of it (the cut is blind there) and `blind` is set.
double cut_height(const ObjectField& field, const Vec3& p, const Vec3& n, const Vec3& b,
                  double depth, double tan_half, const CutGeometry& g, bool& blind) {
  const double step = 0.125 * g.thickness;
  double last = step;
  for (double s = step; s <= 4 * g.thickness; s += step) {
    const auto sec = cut_section(p, n, b, depth, s, tan_half, g);
    bool beyond = s >= g.thickness + g.margin;
    for (const Vec3& q : {Vec3(sec[2]), Vec3(sec[3]), Vec3(p + s * n)}) {
      const ClosestPoint c = field.closest(q);
      if (cut_blocked(field, c, q, s, n, p, g)) {
        blind = true;
        return last;
      }
      beyond = beyond && c.distance >= g.thickness + g.margin && field.outside(q, c);
    }
    if (beyond) return s;
    last = s;
  }
  blind = true;
  return last;
}

// One cross-section of a cut prism: the cut point, its frame, depth below and height above the
// surface, and the V's half-angle tangent.
struct Section {
  Vec3 p, n, b;
  double depth, h, tan_half;
  bool blind;
};

std::array<Vec3, 4> corners(const Section& s, const CutGeometry& g) {
  return cut_section(s.p, s.n, s.b, s.depth, s.h, s.tan_half, g);
}

// The section at p: the full V if it gets through the shell; else, where the V would nick the
// wall or meet another part, a slab as wide as the gap if that gets through (a narrow crevice
// the V does not fit in); else the blind V.
Section make_section(const ObjectField& field, const Vec3& p, const Vec3& n, const Vec3& b,
                     double depth, const CutGeometry& g) {
  Section sec{p, n, b, depth, 0, g.tan_half, false};
  sec.h = cut_height(field, p, n, b, depth, g.tan_half, g, sec.blind);
  if (sec.blind && g.tan_half > 0) {
    bool slab_blind = false;
    const double h = cut_height(field, p, n, b, depth, 0.0, g, slab_blind);
    if (!slab_blind) sec = {p, n, b, depth, h, 0.0, false};
  }
  return sec;
}

// A cut polyline comes with its points on the surface but its chords through it (simulation-mesh
// spacing, a few mm). The prism of a chord is the hull of two sections oriented by the normals
// at its ends, so where the surface bends between them the hull opens the cavity wall far wider
// than the gap. Chords are halved — midpoint moved onto the surface — until their end normals
// differ by < 10° and the midpoint lies within gap/4 of the chord (or the chord is min_step).
std::vector<Vec3> refine_on_surface(const std::vector<Vec3>& pts, bool closed, const ObjectField& field,
                                    double gap, double min_step) {
  const double cos_max = std::cos(10.0 * std::numbers::pi / 180.0);
  auto normal = [&](const Vec3& p) { return field.normal_at(field.closest(p)); };
  std::vector<Vec3> out;
  const int n = static_cast<int>(pts.size());
  const int segments = closed ? n : n - 1;
  std::function<void(const Vec3&, const Vec3&, const Vec3&, const Vec3&, int)> split =
      [&](const Vec3& a, const Vec3& na, const Vec3& b, const Vec3& nb, int level) {
        // out already ends with a; appends the inner points and b.
        if (level < 8 && (b - a).norm() > 2 * min_step) {
          const Vec3 mid = 0.5 * (a + b);
          const ClosestPoint c = field.closest(mid);
          if (na.dot(nb) < cos_max || c.distance > 0.25 * gap) {
            const Vec3 nm = field.normal_at(c);
            split(a, na, c.point, nm, level + 1);
            split(c.point, nm, b, nb, level + 1);
            return;
          }
        }
        out.push_back(b);
      };
  if (n < 2) return pts;
  out.push_back(pts[0]);
  Vec3 na = normal(pts[0]);
  for (int i = 0; i < segments; ++i) {
    const Vec3& b = pts[(i + 1) % n];
    const Vec3 nb = normal(b);
    split(out.back(), na, b, nb, 0);
    na = nb;
  }
  if (closed) out.pop_back();  // the first point again
  return out;
}

// The cut layout's polylines meet at junctions (exactly shared end points: the same simulation
// vertex). Where only two meet nearly in line, the prisms of their end sections would cross each
// other at a shallow angle right at the cavity wall — the same configuration for any shift of the cutters,
// which breaks the rounded boolean (measured on a torus: 121 self-intersections in every retry) —
// so the two become one polyline, whose section there follows the averaged tangent. Where three or
// more meet, each is extended by 0.3 gap along its end tangent, so that its end face
// lies inside the grooves of the others (whose half-width there is ≥ gap/2) instead of on their
// walls. Ends that meet nothing (slit tips) or meet at a corner stay as they are.
std::vector<std::vector<Vec3>> join_at_junctions(const std::vector<std::vector<Vec3>>& cuts, double gap) {
  using Key = std::array<double, 3>;
  auto key = [](const Vec3& p) { return Key{p.x(), p.y(), p.z()}; };
  std::vector<std::vector<Vec3>> lines;
  for (const auto& c : cuts)
    if (c.size() >= 2) lines.push_back(c);
  std::map<Key, std::vector<int>> ends;  // point → 2·line + end (0 front, 1 back)
  for (int i = 0; i < static_cast<int>(lines.size()); ++i) {
    if (key(lines[i].front()) == key(lines[i].back())) continue;  // already closed
    ends[key(lines[i].front())].push_back(2 * i);
    ends[key(lines[i].back())].push_back(2 * i + 1);
  }
  // Chain through the degree-2 junctions.
  std::vector<char> used(lines.size(), 0);
  auto away = [&](int end) {  // unit direction from the end point into its line
    const std::vector<Vec3>& l = lines[end / 2];
    return Vec3(end % 2 ? Vec3(l[l.size() - 2] - l.back()) : Vec3(l[1] - l.front())).normalized();
  };
  // The other line end at this end's point, if exactly two meet and the lines go on nearly
  // straight (turn ≤ 30°): a sharp corner inside one polyline would get a section along the
  // bisector, wide open across the cut (measured on hand: the wall nicked 0.69 mm), so lines
  // meeting at a corner keep their own end sections.
  auto partner = [&](int end) {
    const Vec3& p = end % 2 ? lines[end / 2].back() : lines[end / 2].front();
    const auto it = ends.find(key(p));  // closed lines have no entry
    if (it == ends.end() || it->second.size() != 2) return -1;
    const std::vector<int>& at = it->second;
    const int other = at[0] == end ? at[1] : at[0];
    if (!(away(end).dot(away(other)) < -std::cos(30.0 * std::numbers::pi / 180.0))) return -1;
    return other;
  };
  std::vector<std::vector<Vec3>> out;
  for (int start = 0; start < static_cast<int>(lines.size()); ++start) {
    if (used[start]) continue;
    // Walk back from the front to the chain's first line (or around a loop back to start).
    int line = start, front_end = 2 * start;
    for (int guard = 0; guard < static_cast<int>(lines.size()); ++guard) {
      const int q = partner(front_end);
      if (q < 0 || q / 2 == start) break;
      line = q / 2;
      front_end = q % 2 ? 2 * line : 2 * line + 1;  // the far end of that line
    }
    std::vector<Vec3> chain;
    int cur = line;
    bool reversed = front_end % 2 == 1;
    while (cur >= 0 && !used[cur]) {
      used[cur] = 1;
      std::vector<Vec3> pts = lines[cur];
      if (reversed) std::reverse(pts.begin(), pts.end());
      chain.insert(chain.end(), chain.empty() ? pts.begin() : pts.begin() + 1, pts.end());
      const int back_end = reversed ? 2 * cur : 2 * cur + 1;
      const int q = partner(back_end);
      if (q < 0) break;
      cur = q / 2;
      reversed = q % 2 == 1;
      if (used[cur]) {  // a loop: close it
        if (key(chain.back()) != key(chain.front())) chain.push_back(chain.front());
        break;
      }
    }
    out.push_back(std::move(chain));
  }
  // Extend the ends at junctions of three or more.
  for (auto& pts : out) {
    if (key(pts.front()) == key(pts.back())) continue;
    for (int side = 0; side < 2; ++side) {
      const Vec3& p = side ? pts.back() : pts.front();
      const auto it = ends.find(key(p));
      if (it == ends.end() || it->second.size() < 3) continue;
      const Vec3& q = side ? pts[pts.size() - 2] : pts[1];
      const Vec3 d = p - q;
      if (!(d.norm() > 0.0)) continue;
      const Vec3 tip = p + 0.3 * gap * d.normalized();
      if (side)
        pts.push_back(tip);
      else
        pts.insert(pts.begin(), tip);
    }
  }
  return out;
}

// cut_height checks each cross-section on its own, but a prism piece is the convex hull of two,
// which can reach where neither section does: another part of the object bulging between them (a
// finger beside the cut, closer at mid-chord than at either end; measured on hand at --resolution
// 30: the wall nicked 0.41 mm, 3.2 mm from the nearest cut), or, where consecutive sections are
// turned far apart (a crease, a corner of the polyline), the hull's faces spanning from one
// section's top to the other's foot, low over the wall beside the cut (0.08 mm there). This
// samples the hull's faces every ~0.4 mm with the tests of cut_height, each sample measured from
// the nearest point of the chord a.p–c.p along the interpolated normal.
bool piece_hits_wall(const ObjectField& field, const Section& a, const Section& c,
                     const CutGeometry& g) {
  const auto sa = corners(a, g), sc = corners(c, g);
  std::vector<Epick::Point_3> points;
  for (const auto* sec : {&sa, &sc})
    for (const Vec3& q : *sec) points.emplace_back(q.x(), q.y(), q.z());
  EpickMesh hull;
  CGAL::convex_hull_3(points.begin(), points.end(), hull);
  if (hull.number_of_faces() == 0) return false;  // flat: cuts nothing
  const Vec3 chord = c.p - a.p;
  const double chord2 = chord.squaredNorm();
  // Balls known to hold no surface point within 0.5 mm (both tests need one nearer): samples in
  // them need no query (the distance is 1-Lipschitz). The last few are kept.
  std::array<std::pair<Vec3, double>, 8> clear;
  clear.fill({Vec3::Zero(), 0.0});
  int next_clear = 0;
  auto hits = [&](const Vec3& q) {
    const double u = chord2 > 0 ? std::clamp((q - a.p).dot(chord) / chord2, 0.0, 1.0) : 0.0;
    const Vec3 on_line = a.p + u * chord;
    const Vec3 dir = ((1 - u) * a.n + u * c.n).normalized();
    const double s = (q - on_line).dot(dir);
    if (s <= 0) return false;  // the foot of the prism, inside the object
    for (const auto& [centre, radius] : clear)
      if ((q - centre).squaredNorm() < radius * radius) return false;
    const ClosestPoint cp = field.closest(q);
    if (cut_blocked(field, cp, q, s, dir, on_line, g)) return true;
    if (cp.distance > 0.6 && field.outside(q, cp)) {
      clear[next_clear] = {q, cp.distance - 0.5};
      next_clear = (next_clear + 1) % static_cast<int>(clear.size());
    }
    return false;
  };
  const double spacing = 0.4;
  for (const auto f : hull.faces()) {
    std::array<Vec3, 3> v;
    int k = 0;
    for (const auto h : CGAL::halfedges_around_face(hull.halfedge(f), hull)) {
      const auto& p = hull.point(hull.target(h));
      v[k++] = Vec3(p.x(), p.y(), p.z());
      if (k == 3) break;
    }
    const double longest = std::max({(v[1] - v[0]).norm(), (v[2] - v[1]).norm(), (v[0] - v[2]).norm()});
    const int m = std::max(1, static_cast<int>(std::ceil(longest / spacing)));
    for (int i = 0; i <= m; ++i)
      for (int j = 0; i + j <= m; ++j) {
        const double bi = static_cast<double>(i) / m, bj = static_cast<double>(j) / m;
        if (hits((1 - bi - bj) * v[0] + bi * v[1] + bj * v[2])) return true;
      }
  }
  return false;
}

// `followed` receives each cut as the prisms follow it (refined onto the surface; a closed cut
// ends with its first point again).
std::vector<std::vector<Vec3>> cut_pieces(const std::vector<std::vector<Vec3>>& cuts,
                                          const ObjectField& field, const CutGeometry& g,
                                          int& blind_sections, int& slab_sections,
                                          std::vector<std::vector<Vec3>>& followed) {
  std::vector<std::vector<Vec3>> pieces;
  const double min_step = std::max(0.25 * g.gap, 1e-3);
  for (const auto& raw : join_at_junctions(cuts, g.gap)) {
    std::vector<Vec3> pts;
    for (const Vec3& q : raw) {
      if (!q.allFinite()) throw InputError("cut polyline: a point is not finite");
      if (pts.empty() || (q - pts.back()).norm() >= min_step) pts.push_back(q);
    }
    bool closed = false;
    if (pts.size() >= 4 && (pts.back() - pts.front()).norm() < min_step) {
      pts.pop_back();
      closed = true;
    }
    pts = refine_on_surface(pts, closed, field, g.gap, min_step);
    followed.push_back(pts);
    if (closed) followed.back().push_back(pts.front());
    const int n = static_cast<int>(pts.size());
    if (n < 2) continue;  // a cut shorter than the gap cuts nothing
    std::vector<Section> sections(n);
    for (int i = 0; i < n; ++i) {
      const int prev = closed ? (i + n - 1) % n : std::max(i - 1, 0);
      const int next = closed ? (i + 1) % n : std::min(i + 1, n - 1);
      const Vec3 t = (pts[next] - pts[prev]).normalized();
      const ClosestPoint c = field.closest(pts[i]);
      Vec3 normal = field.normal_at(c);
      normal -= normal.dot(t) * t;
      if (normal.norm() < 1e-6) normal = t.unitOrthogonal();
      normal.normalize();
      const Vec3 b = t.cross(normal);
      // Below the surface the prism stays within the inner half of a thin part, so it cannot
      // reach the cavity wall on the far side.
      double depth = g.depth;
      if (const auto hit = field.index().ray_cast(pts[i] - 1e-4 * normal, -normal))
        depth = std::min(depth, 0.45 * (hit->t + 1e-4));
      sections[i] = make_section(field, pts[i], normal, b, depth, g);
    }
    const int segments = closed ? n : n - 1;
    // A piece that runs into another part or nicks the wall between its sections: narrow both
    // ends to slabs, then lower them a step at a time, until none does (each change is rechecked
    // with the neighbours it shares a section with).
    const double step = 0.125 * g.thickness;
    for (bool changed = true; changed;) {
      changed = false;
      for (int i = 0; i < segments; ++i) {
        Section& a = sections[i];
        Section& c = sections[(i + 1) % n];
        if (std::max(a.h, c.h) <= step || !piece_hits_wall(field, a, c, g)) continue;
        for (Section* sec : {&a, &c}) {
          if (sec->tan_half > 0) {
            sec->tan_half = 0;
            sec->blind = false;
            sec->h = cut_height(field, sec->p, sec->n, sec->b, sec->depth, 0.0, g, sec->blind);
          } else {
            sec->h = std::max(step, sec->h - step);
            sec->blind = true;
          }
        }
        changed = true;
      }
    }
    for (const Section& sec : sections) {
      blind_sections += sec.blind;
      slab_sections += sec.tan_half == 0 && g.tan_half > 0;
    }
    for (int i = 0; i < segments; ++i) {
      std::vector<Vec3> hull;
      for (const Section* sec : {&sections[i], &sections[(i + 1) % n]}) {
        const auto c = corners(*sec, g);
        hull.insert(hull.end(), c.begin(), c.end());
      }
      pieces.push_back(std::move(hull));
    }
  }
  return pieces;
}

// ---------------------------------------------------------------------------------------------
// Vent channels (§4.3.1): a cylinder from inside the cavity below a kept maximum out through the
// shell, along up if that leads straight out, else along the least tilted direction (≤ 45°) that
// does without passing near another part of the object (an overhang above the maximum).

// The distance along `dir` from `apex` at which a channel of radius r is clear of the shell, or
// a negative value if another part of the object (or nothing within `reach`) is met first.
double channel_exit(const ObjectField& field, const Vec3& apex, const Vec3& dir, double r,
                    double thickness, double margin, double reach) {
  const Vec3 side1 = dir.unitOrthogonal(), side2 = dir.cross(side1);
  const double step = 0.25 * std::min(r, thickness);
  for (double s = step; s < reach; s += step) {
    const Vec3 q = apex + s * dir;
    bool clear = true;
    for (const Vec3& x : {q, Vec3(q + r * side1), Vec3(q - r * side1), Vec3(q + r * side2),
                          Vec3(q - r * side2)}) {
      const ClosestPoint c = field.closest(x);
      if (s > r && near_other_part(field, c, s, dir)) return -1;
      clear = clear && c.distance >= thickness + margin && field.outside(x, c);
    }
    if (clear) return s;
  }
  return -1;
}

VentChannel vent_channel(const ObjectField& field, const Vec3& apex, const Vec3& up,
                         double diameter, double thickness, double margin, double reach,
                         bool& blocked) {
  VentChannel ch;
  ch.diameter_mm = diameter;
  const double r = 0.5 * diameter;
  std::vector<Vec3> dirs{up};
  const Vec3 e1 = up.unitOrthogonal(), e2 = up.cross(e1);
  for (double tilt_deg : {15.0, 30.0, 45.0})
    for (int k = 0; k < 8; ++k) {
      const double tilt = tilt_deg * std::numbers::pi / 180, phi = k * std::numbers::pi / 4;
      dirs.push_back(std::cos(tilt) * up +
                     std::sin(tilt) * (std::cos(phi) * e1 + std::sin(phi) * e2));
    }
  Vec3 dir = up;
  double exit = -1;
  for (const Vec3& d : dirs) {
    exit = channel_exit(field, apex, d, r, thickness, margin, reach);
    if (exit > 0) {
      dir = d;
      break;
    }
  }
  blocked = exit < 0;
  if (blocked) exit = reach;  // straight up through whatever is above
  double depth = std::max(r, 0.5);
  while (depth > 0.02 && !field.index().contains(apex - depth * dir)) depth *= 0.5;
  ch.bottom = apex - depth * dir;
  ch.top = apex + (exit + std::max(r, 0.5 * thickness)) * dir;
  return ch;
}

Mesh channel_mesh(const VentChannel& ch) {
  const double r = 0.5 * ch.diameter_mm;
  const Vec3 axis = ch.top - ch.bottom;
  const int around = std::clamp(static_cast<int>(std::ceil(2 * std::numbers::pi * r / 0.4)), 12, 48);
  Mesh m = shapes::cylinder(r, axis.norm(), around, 1, true);
  transform(m, rotation_to_z(axis).transpose(), ch.bottom);
  return m;
}

// ---------------------------------------------------------------------------------------------
// Booleans.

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

double distance_to_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

void check_options(const MoldOptions& o) {
  auto positive = [](double v) { return v > 0 && std::isfinite(v); };
  if (!positive(o.thickness_mm)) throw InputError("mold: thickness must be a positive length");
  if (!positive(o.cut_gap_mm) || o.cut_gap_mm >= o.thickness_mm)
    throw InputError("mold: the cut gap must be positive and below the thickness");
  if (!(o.cut_angle_deg >= 0 && o.cut_angle_deg <= 120))
    throw InputError("mold: the cut angle must be in [0°, 120°]");
  if (!positive(o.cut_depth_mm)) throw InputError("mold: the cut depth must be positive");
  if (!(o.facet_size_mm >= 0) || !(o.facet_distance_mm >= 0))
    throw InputError("mold: facet size and distance must be ≥ 0 (0 = automatic)");
  if (!positive(o.vent_diameter_mm) || !positive(o.pour_diameter_mm))
    throw InputError("mold: vent and pour hole diameters must be positive");
}

}  // namespace

Mesh MoldSolid::solid_in_casting_orientation() const {
  Mesh m = solid;
  transform(m, casting_rotation, Vec3::Zero());
  return m;
}

Mesh offset_surface(const Mesh& object, double distance_mm, double facet_size_mm,
                    double facet_distance_mm) {
  if (object.empty()) throw InputError("offset surface: the object has no faces");
  if (!(distance_mm > 0) || !(facet_size_mm > 0) || !(facet_distance_mm > 0))
    throw InputError("offset surface: distance, facet size and facet distance must be positive");
  check_closed_oriented(object, "offset surface: object");
  check_manifold_and_self_intersection_free(object, "offset surface: the object");
  const ObjectField field(object);
  return mesh_offset(object, field, distance_mm, facet_size_mm, facet_distance_mm);
}

namespace {

// One channel per vent kept by the plan; the highest kept maximum gets the pour hole.
std::vector<VentChannel> vent_channels(const Mesh& object, const ObjectField& field,
                                       const VentPlan& plan, const MoldOptions& options,
                                       double margin, int& blocked_count) {
  const double t = options.thickness_mm;
  const double reach = bounding_box(object).diagonal() + 4 * t;
  std::vector<VentChannel> channels;
  for (int m : plan.vents) {
    const bool pour = m == plan.pour;
    bool blocked = false;
    VentChannel ch = vent_channel(field, object.positions[plan.maxima[m].vertex], plan.up,
                                  pour ? options.pour_diameter_mm : options.vent_diameter_mm, t,
                                  margin, reach, blocked);
    blocked_count += blocked;
    ch.pour_hole = pour;
    ch.maximum = m;
    channels.push_back(ch);
  }
  return channels;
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
// many were.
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

// Sampled Hausdorff distance between the object and the cavity wall (see build_mold_solid), and
// the sample where it is reached (`at`).
double inner_surface_hausdorff(const Mesh& object, const ObjectField& field, const Mesh& solid,
                               const std::vector<std::vector<Vec3>>& cuts,
                               const std::vector<VentChannel>& channels, double gap, Vec3& at) {
  const SpatialIndex solid_index(solid);
  auto near_opening = [&](const Vec3& p) {
    for (const auto& cut : cuts)
      for (std::size_t i = 0; i + 1 < cut.size(); ++i)
        if (distance_to_segment(p, cut[i], cut[i + 1]) < 2 * gap) return true;
    // Inside a channel's cylinder (widened by the gap): where a channel meets the wall
    // obliquely its hole is an ellipse, longer than the diameter.
    for (const VentChannel& ch : channels) {
      const Vec3 axis = ch.top - ch.bottom;
      const double t = std::clamp((p - ch.bottom).dot(axis) / axis.squaredNorm(), 0.0, 1.0);
      const double r = 0.5 * ch.diameter_mm + gap;
      if ((p - (ch.bottom + t * axis)).norm() < r) return true;
    }
    return false;
  };
  double hausdorff = 0;
  for (int f = 0; f < object.num_faces(); ++f) {
    for (const Vec3& p : {face_centroid(object, f), object.positions[object.faces[f][0]]}) {
      const double d = solid_index.closest_point(p).distance;
      if (d > hausdorff && !near_opening(p)) {
        hausdorff = d;
        at = p;
      }
    }
  }
  // The other way: no mold material inside the cast, i.e. no vertex of the solid inside the
  // object farther than the tolerance from its surface (the cavity wall itself lies on it).
  for (const Vec3& p : solid.positions) {
    const ClosestPoint c = field.closest(p);
    if (c.distance > hausdorff && !field.outside(p, c)) {
      hausdorff = c.distance;
      at = p;
    }
  }
  return hausdorff;
}

}  // namespace

namespace {

struct OuterParameters {
  double facet_size, facet_distance, margin;
};

OuterParameters outer_parameters(const MoldOptions& options) {
  const double t = options.thickness_mm;
  OuterParameters p;
  p.facet_size = options.facet_size_mm > 0 ? options.facet_size_mm : t;
  p.facet_distance = options.facet_distance_mm > 0 ? options.facet_distance_mm : t / 25.0;
  // How far beyond the meshed outer surface cuts and channels reach, to cut it cleanly.
  p.margin = std::max(3 * p.facet_distance, 0.05 * t);
  return p;
}

}  // namespace

MoldSolid build_mold_base(const Mesh& object, const MoldOptions& options) {
  const auto t_start = Clock::now();
  check_options(options);
  if (object.empty()) throw InputError("mold: the object has no faces");
  check_closed_oriented(object, "mold: object");
  if (!(signed_volume(object) > 0))
    throw InputError("mold: the object is inside out (negative volume); reorient it");
  check_manifold_and_self_intersection_free(object, "mold: the object");
  const OuterParameters outer = outer_parameters(options);
  MoldSolid result;
  const ObjectField field(object);

  // §4.3: "the initial surface is first inflated" — the outer offset shell.
  result.outer = mesh_offset(object, field, options.thickness_mm, outer.facet_size, outer.facet_distance);
  result.stats.outer_faces = result.outer.num_faces();
  result.stats.seconds_offset = seconds_since(t_start);

  // §4.3.1: orientation, maxima, shaking cover; a channel per kept maximum.
  const auto t_vents = Clock::now();
  if (options.air_vents) {
    result.plan = plan_vents(object, options.vents);
    result.casting_rotation = rotation_to_z(result.plan.up);
    result.channels =
        vent_channels(object, field, result.plan, options, outer.margin, result.stats.blocked_vents);
    result.stats.air_vents = static_cast<int>(result.channels.size());
  }
  result.stats.seconds_vents = seconds_since(t_vents);
  return result;
}

MoldSolid build_mold_solid(const Mesh& object, const std::vector<std::vector<Vec3>>& cuts,
                           const MoldOptions& options) {
  return build_mold_solid(object, cuts, options, build_mold_base(object, options));
}

MoldSolid build_mold_solid(const Mesh& object, const std::vector<std::vector<Vec3>>& cuts,
                           const MoldOptions& options, MoldSolid base) {
  FABKIT_ASSERT(!base.outer.empty(), "build_mold_solid: the base has no outer surface (use build_mold_base)");
  const auto t_start = Clock::now();
  const double t = options.thickness_mm;
  const double margin = outer_parameters(options).margin;
  MoldSolid result = std::move(base);
  const ObjectField field(object);
  // The shell: the outer surface and the object itself (reversed) as the cavity wall.
  Mesh shell = result.outer;
  Mesh cavity = object;
  for (Tri& f : cavity.faces) std::swap(f[1], f[2]);
  append(shell, cavity);

  // §4.3: "cuts are modeled as solid V-shaped prisms and finally subtracted from the volume".
  const auto t_cuts = Clock::now();
  const CutGeometry geometry{options.cut_gap_mm,
                             std::tan(0.5 * options.cut_angle_deg * std::numbers::pi / 180.0),
                             options.cut_depth_mm, t, margin};
  std::vector<std::vector<Vec3>> followed;
  const std::vector<std::vector<Vec3>> pieces =
      cut_pieces(cuts, field, geometry, result.stats.blind_cut_sections,
                 result.stats.slab_cut_sections, followed);
  result.stats.cut_pieces = static_cast<int>(pieces.size());
  result.stats.seconds_prisms = seconds_since(t_cuts);
  std::vector<Mesh> channels;
  for (const VentChannel& ch : result.channels) channels.push_back(channel_mesh(ch));
  // Cuts often meet the object in exactly degenerate ways (a cut along a symmetric mesh's equator
  // has prism edges through mesh edges, a channel's end lands on a grid plane of a box); exact
  // corefinement copes, but rounding its result can break it. A fixed shift of the cutters by
  // 1e-6 of the diagonal (0.1 µm at 100 mm) puts them in general position at a scale doubles
  // resolve; should the rounded result still be broken, larger shifts (≤ 1e-4) are tried.
  const double diagonal = bounding_box(object).diagonal();
  const std::array<Vec3, 6> directions{Vec3(0.5377, 0.3183, 0.7808), Vec3(-0.7071, 0.5773, 0.4082),
                                       Vec3(0.2673, -0.8018, 0.5345), Vec3(-0.4364, -0.2182, 0.8729),
                                       Vec3(0.8165, 0.4082, -0.4082), Vec3(0.1104, 0.9934, 0.0331)};
  for (int attempt = 0;; ++attempt) {
    const Vec3 shift = std::pow(10.0, attempt / 2 - 6) * diagonal * directions[attempt].normalized();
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
        if (attempt == 0) ++result.stats.flat_cut_pieces;
        continue;
      }
      cutters.push_back(std::move(hull));
    }
    for (Mesh m : channels) {
      for (Vec3& p : m.positions) p += shift;
      cutters.push_back(to_surface_mesh<BoolMesh>(m));
    }
    if (auto solid = subtract(shell, std::move(cutters), 2e-7 * diagonal, result.stats.dropped_fragments)) {
      result.solid = std::move(*solid);
      break;
    }
    ++result.stats.boolean_retries;
    FABKIT_ASSERT(attempt + 1 < static_cast<int>(directions.size()),
                  "the mold is not closed or intersects itself after rounding the booleans");
  }
  result.stats.seconds_cuts = seconds_since(t_cuts);
  result.stats.seconds_booleans = result.stats.seconds_cuts - result.stats.seconds_prisms;
  const auto t_check = Clock::now();

  result.stats.cast_volume_ml = signed_volume(object) / 1000.0;
  result.stats.mold_volume_ml = signed_volume(result.solid) / 1000.0;
  result.stats.inner_surface_hausdorff_mm = inner_surface_hausdorff(
      object, field, result.solid, followed, result.channels, options.cut_gap_mm,
      result.stats.hausdorff_at);
  result.stats.seconds_check = seconds_since(t_check);
  result.stats.seconds_total =
      result.stats.seconds_offset + result.stats.seconds_vents + seconds_since(t_start);
  return result;
}

}  // namespace fabkit::flexmold
