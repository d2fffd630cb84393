#include "flexmold/cast_object.h"

#include <cmath>

#include "core/error.h"
#include "core/pseudonormals.h"
#include "core/spatial.h"
#include "core/validate.h"

namespace fabkit::flexmold {

struct CastObject::Impl {
  Mesh mesh;
  SpatialIndex index;
  Topology topology;
  Pseudonormals normals;  // for the inside test
  OrientedBox box;
  double diagonal = 0.0;
  explicit Impl(const Mesh& m) : mesh(m), index(m), topology(build_topology(m)), normals(mesh, topology) {}
};

CastObject::CastObject(const Mesh& object) {
  if (object.empty()) throw InputError("CastObject: the object mesh has no faces");
  impl_ = std::make_unique<Impl>(object);
  Impl& s = *impl_;
  require_watertight(object, "CastObject: the object");
  if (!(signed_volume(object) > 0.0))
    throw InputError("CastObject: the object is oriented inward (negative volume); repair it first");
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
  // The side from the angle-weighted pseudonormal of the closest feature (core/pseudonormals.h).
  const Vec3& pseudo = s.normals.at(cp.face, cp.point);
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
