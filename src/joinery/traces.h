// Planar traces along a cross-field (thesis §3.4.1): the candidates the field-aligned sampler
// chooses slices from.
//
// From a start face, a streamline of the cross-field is traced both ways (per face the field's
// arm closest to the transported previous direction, unfolded across each edge). A plane through
// the start point is fitted to the streamline's points as they come (least squares; it starts as
// the plane of the start direction and the face normal, so the slice stands on the surface along
// the field). Tracing stops where a new point would put some point farther than
// max_plane_distance_mm from the refitted plane, where it hits a boundary, or where it comes back to
// its start (a closed trace). The trace itself is the plane–mesh intersection between the
// streamline's two ends: the arc of the section loop through the start face.
#pragma once

#include <vector>

#include "core/mesh.h"
#include "core/slicing.h"
#include "joinery/slices.h"

namespace fabkit::joinery {

struct TraceOptions {
  double max_plane_distance_mm = 2.0;  //!< streamline–plane distance where tracing stops
  int max_faces = 100000;              //!< faces crossed per direction before giving up
};

struct Trace {
  int start_face = -1;
  Vec3 start_point = Vec3::Zero();
  Vec3 direction = Vec3::Zero();  //!< the field arm it started along (unit, tangent)
  SlicePlane plane;               //!< through start_point, fitted to the streamline
  //! The plane–mesh arc between the streamline's ends (points only: curve.faces is filled
  //! for closed traces, empty for open arcs).
  Polyline3 curve;
  bool closed = false;            //!< the streamline came back to its start: curve is a whole loop
  double length = 0.0;            //!< of curve, mm
};

//! Traces from the centroid of `face` along arm `arm` (0: directions[face], 1: its quarter turn).
//! `directions` is a cross-field (#F unit tangents, any arm per face). Throws InputError for a face
//! or arm out of range.
Trace trace_from_face(const Mesh& mesh, const Topology& topology, const std::vector<Vec3>& directions, int face,
                      int arm, const TraceOptions& options = {});

}  // namespace fabkit::joinery
