// The rigid object a FlexMold piece is peeled off in the extraction simulation (thesis §4.2.1):
// closest points, the signed distance by angle-weighted pseudonormals and the oriented bounding
// box that the piece must leave.
#pragma once

#include <memory>

#include "core/mesh.h"
#include "core/oriented_box.h"

namespace fabkit::flexmold {

//! The rigid cast object: spatial index, pseudo-normals (for the inside test) and oriented
//! bounding box. Build once, share between many simulations (const and thread-safe).
class CastObject {
 public:
  //! The mesh must be closed and manifold, every edge shared by exactly two faces, oriented
  //! outward (as after core/repair). Throws InputError otherwise or for a mesh without area.
  explicit CastObject(const Mesh& object);
  ~CastObject();
  CastObject(CastObject&&) noexcept;
  CastObject& operator=(CastObject&&) noexcept;

  const Mesh& mesh() const;
  double diagonal() const;                  //!< bounding-box diagonal D (mm)
  const OrientedBox& bounding_box() const;  //!< the box whose leaving means "extracted"

  struct Sample {
    double signed_distance = 0.0;  //!< mm, negative inside
    Vec3 closest = Vec3::Zero();   //!< nearest surface point
    Vec3 normal = Vec3::Zero();    //!< unit outward direction at `closest` (−∇ of the inward distance)
    int face = -1;                 //!< face of `closest`
  };
  //! Closest point, signed distance (sign by angle-weighted pseudo-normals, Bærentzen & Aanæs
  //! 2005) and outward direction: (p − closest)/|p − closest| outside, the opposite inside, the
  //! pseudo-normal on the surface.
  Sample sample(const Vec3& p) const;
  //! The same, the search started from an earlier sample near p (same result, faster).
  Sample sample(const Vec3& p, const Sample& hint) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fabkit::flexmold
