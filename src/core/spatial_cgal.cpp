#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "core/error.h"
#include "core/spatial.h"

namespace fabkit {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = Kernel::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point3>;
using FaceIndex = SurfaceMesh::Face_index;
using Primitive = CGAL::AABB_face_graph_triangle_primitive<SurfaceMesh>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
using SideOfMesh = CGAL::Side_of_triangle_mesh<SurfaceMesh, Kernel, CGAL::Default, Tree>;

Point3 to_cgal(const Vec3& p) { return {p.x(), p.y(), p.z()}; }
Vec3 to_eigen(const Point3& p) { return {p.x(), p.y(), p.z()}; }

}  // namespace

struct SpatialIndex::Impl {
  SurfaceMesh surface;
  std::vector<int> input_face;  // Surface_mesh face index -> Mesh face index
  std::vector<int> index_face;  // Mesh face index -> Surface_mesh face index (-1: left out)
  Tree tree;
  std::unique_ptr<SideOfMesh> side;

  int face_of(FaceIndex f) const { return input_face[static_cast<std::size_t>(f.idx())]; }
};

SpatialIndex::SpatialIndex(const Mesh& mesh) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  // The Surface_mesh is only a container of triangles for the face-graph primitive that
  // Side_of_triangle_mesh requires. A face that it refuses (non-manifold edge or vertex,
  // inconsistent orientation) gets three private vertex copies, so every input triangle is kept
  // and the ray-parity sign still sees it.
  std::vector<SurfaceMesh::Vertex_index> vertex;
  vertex.reserve(mesh.positions.size());
  for (const Vec3& p : mesh.positions) vertex.push_back(s.surface.add_vertex(to_cgal(p)));
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Tri& t = mesh.faces[f];
    const Point3 a = to_cgal(mesh.positions[t[0]]), b = to_cgal(mesh.positions[t[1]]),
                 c = to_cgal(mesh.positions[t[2]]);
    if (CGAL::collinear(a, b, c)) continue;  // also catches repeated indices
    FaceIndex added = s.surface.add_face(vertex[t[0]], vertex[t[1]], vertex[t[2]]);
    if (added == SurfaceMesh::null_face()) {
      added = s.surface.add_face(s.surface.add_vertex(a), s.surface.add_vertex(b),
                                 s.surface.add_vertex(c));
    }
    FABKIT_ASSERT(added != SurfaceMesh::null_face(), "isolated triangle rejected");
    FABKIT_ASSERT(static_cast<std::size_t>(added.idx()) == s.input_face.size(),
                  "Surface_mesh face indices are not sequential");
    s.input_face.push_back(f);
  }
  s.index_face.assign(mesh.faces.size(), -1);
  for (std::size_t k = 0; k < s.input_face.size(); ++k) s.index_face[s.input_face[k]] = static_cast<int>(k);
  if (s.input_face.empty())
    throw InputError("spatial index: mesh has no triangle of non-zero area");
  s.tree.insert(faces(s.surface).first, faces(s.surface).second, s.surface);
  s.tree.build();
  s.tree.accelerate_distance_queries();
  s.side = std::make_unique<SideOfMesh>(s.tree);
}

SpatialIndex::~SpatialIndex() = default;
SpatialIndex::SpatialIndex(SpatialIndex&&) noexcept = default;
SpatialIndex& SpatialIndex::operator=(SpatialIndex&&) noexcept = default;

int SpatialIndex::num_faces() const { return static_cast<int>(impl_->input_face.size()); }

ClosestPoint SpatialIndex::closest_point(const Vec3& p) const {
  const auto [point, face] = impl_->tree.closest_point_and_primitive(to_cgal(p));
  ClosestPoint result;
  result.point = to_eigen(point);
  result.face = impl_->face_of(face);
  result.distance = (result.point - p).norm();
  return result;
}

ClosestPoint SpatialIndex::closest_point(const Vec3& p, const ClosestPoint& hint) const {
  const int sm_face = hint.face >= 0 && hint.face < static_cast<int>(impl_->index_face.size())
                          ? impl_->index_face[hint.face]
                          : -1;
  if (sm_face < 0) return closest_point(p);
  const auto [point, face] = impl_->tree.closest_point_and_primitive(
      to_cgal(p), std::make_pair(to_cgal(hint.point), FaceIndex(static_cast<FaceIndex::size_type>(sm_face))));
  ClosestPoint result;
  result.point = to_eigen(point);
  result.face = impl_->face_of(face);
  result.distance = (result.point - p).norm();
  return result;
}

double SpatialIndex::signed_distance(const Vec3& p) const {
  const double d = closest_point(p).distance;
  return (*impl_->side)(to_cgal(p)) == CGAL::ON_BOUNDED_SIDE ? -d : d;
}

bool SpatialIndex::contains(const Vec3& p) const {
  return (*impl_->side)(to_cgal(p)) == CGAL::ON_BOUNDED_SIDE;
}

std::optional<RayHit> SpatialIndex::ray_cast(const Vec3& origin, const Vec3& dir) const {
  const double len = dir.norm();
  if (!(len > 0.0) || !std::isfinite(len))
    throw InputError("ray_cast: direction must be a non-zero finite vector");
  const Vec3 unit = dir / len;
  const Kernel::Ray_3 ray(to_cgal(origin), Kernel::Vector_3(unit.x(), unit.y(), unit.z()));
  const auto hit = impl_->tree.first_intersection(ray);
  if (!hit) return std::nullopt;
  RayHit result;
  result.face = impl_->face_of(hit->second);
  if (const Point3* p = boost::get<Point3>(&hit->first)) {
    result.point = to_eigen(*p);
  } else if (const Kernel::Segment_3* seg = boost::get<Kernel::Segment_3>(&hit->first)) {
    // Ray lying in the triangle's plane: the first point is the segment end nearer the origin.
    const Vec3 a = to_eigen(seg->source()), b = to_eigen(seg->target());
    result.point = (a - origin).dot(unit) <= (b - origin).dot(unit) ? a : b;
  } else {
    return std::nullopt;
  }
  result.t = std::max(0.0, (result.point - origin).dot(unit));
  return result;
}

bool SpatialIndex::intersects_segment(const Vec3& a, const Vec3& b) const {
  return impl_->tree.do_intersect(Kernel::Segment_3(to_cgal(a), to_cgal(b)));
}

}  // namespace fabkit
