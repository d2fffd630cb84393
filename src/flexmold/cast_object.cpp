#include "flexmold/cast_object.h"

#include <cmath>

#include "core/error.h"
#include "core/spatial.h"
#include "core/validate.h"

namespace fabkit::flexmold {

struct CastObject::Impl {
  Mesh mesh;
  SpatialIndex index;
  Topology topology;
  std::vector<Vec3> face_normal, edge_normal, vertex_normal;  // pseudo-normals
  OrientedBox box;
  double diagonal = 0.0;
  explicit Impl(const Mesh& m) : mesh(m), index(m), topology(build_topology(m)) {}
};

CastObject::CastObject(const Mesh& object) {
  if (object.empty()) throw InputError("CastObject: the object mesh has no faces");
  impl_ = std::make_unique<Impl>(object);
  Impl& s = *impl_;
  const Topology& t = s.topology;
  require_watertight(object, "CastObject: the object");
  if (!(signed_volume(object) > 0.0))
    throw InputError("CastObject: the object is oriented inward (negative volume); repair it first");
  // Angle-weighted vertex and edge pseudo-normals (Bærentzen & Aanæs 2005, "Signed distance
  // computation using the angle weighted pseudonormal"): the sign of n·(p − c) at the closest point
  // c is the inside/outside sign for a closed manifold mesh, wherever on a face c lies.
  s.face_normal.resize(object.num_faces());
  s.edge_normal.assign(t.num_edges(), Vec3::Zero());
  s.vertex_normal.assign(object.num_vertices(), Vec3::Zero());
  for (int f = 0; f < object.num_faces(); ++f) {
    const Vec3 n = face_normal(object, f);
    s.face_normal[f] = n;
    for (int k = 0; k < 3; ++k) {
      s.edge_normal[t.face_edges[f][k]] += n;
      const Vec3& p = object.positions[object.faces[f][k]];
      const Vec3 e1 = object.positions[object.faces[f][(k + 1) % 3]] - p;
      const Vec3 e2 = object.positions[object.faces[f][(k + 2) % 3]] - p;
      const double angle = std::atan2(e1.cross(e2).norm(), e1.dot(e2));
      s.vertex_normal[object.faces[f][k]] += angle * n;
    }
  }
  for (Vec3& n : s.edge_normal) n.normalize();
  for (Vec3& n : s.vertex_normal) n.normalize();
  s.box = oriented_bounding_box(object);
  s.diagonal = fabkit::bounding_box(object).diagonal();
}

CastObject::~CastObject() = default;
CastObject::CastObject(CastObject&&) noexcept = default;
CastObject& CastObject::operator=(CastObject&&) noexcept = default;

const Mesh& CastObject::mesh() const { return impl_->mesh; }
double CastObject::diagonal() const { return impl_->diagonal; }
const OrientedBox& CastObject::bounding_box() const { return impl_->box; }

CastObject::Sample CastObject::sample(const Vec3& p) const { return sample(p, Sample{}); }

CastObject::Sample CastObject::sample(const Vec3& p, const Sample& hint) const {
  const Impl& s = *impl_;
  const ClosestPoint cp =
      hint.face >= 0 ? s.index.closest_point(p, ClosestPoint{hint.closest, hint.face, 0.0}) : s.index.closest_point(p);
  const Tri& tri = s.mesh.faces[cp.face];
  // Barycentric coordinates of the closest point (Ericson, Real-Time Collision Detection §3.4).
  const Vec3 a = s.mesh.positions[tri[0]], e0 = s.mesh.positions[tri[1]] - a,
             e1 = s.mesh.positions[tri[2]] - a, w = cp.point - a;
  const double d00 = e0.dot(e0), d01 = e0.dot(e1), d11 = e1.dot(e1), d20 = w.dot(e0), d21 = w.dot(e1);
  const double den = d00 * d11 - d01 * d01;
  double bary[3] = {1.0, 0.0, 0.0};
  if (den > 0.0) {
    bary[1] = (d11 * d20 - d01 * d21) / den;
    bary[2] = (d00 * d21 - d01 * d20) / den;
    bary[0] = 1.0 - bary[1] - bary[2];
  }
  constexpr double kTol = 1e-7;
  int zeros = 0, zero = -1, nonzero = -1;
  for (int k = 0; k < 3; ++k) {
    if (bary[k] < kTol) {
      ++zeros;
      zero = k;
    } else {
      nonzero = k;
    }
  }
  Vec3 pseudo;
  if (zeros >= 2) {
    pseudo = s.vertex_normal[tri[nonzero]];
  } else if (zeros == 1) {
    pseudo = s.edge_normal[s.topology.face_edges[cp.face][(zero + 1) % 3]];
  } else {
    pseudo = s.face_normal[cp.face];
  }
  Sample out;
  out.closest = cp.point;
  out.face = cp.face;
  const Vec3 diff = p - cp.point;
  const bool inside = pseudo.dot(diff) < 0.0;
  out.signed_distance = inside ? -cp.distance : cp.distance;
  out.normal = cp.distance > 1e-12 * s.diagonal ? Vec3((inside ? -diff : diff) / cp.distance) : pseudo;
  return out;
}

}  // namespace fabkit::flexmold
