// Field-aligned slice sampling (thesis §3.4.2–3.4.4): a greedy choice of traces under the
// distribution constraints (intersections more than r apart; traces more than r apart except near
// their intersections; distances geodesic on the surface) and the stability constraint (a slice
// is stable if it is the first, or meets a stable slice in a perfect fit: plane angle within
// [π/2 − δ, π/2 + δ], or is locked in a triangle or four-cycle of slices whose intersection lines
// are pairwise non-parallel, by more than δ). Candidates are two traces per face (every `face_stride`-th face), longest
// first; each pass adds every candidate that is valid at its turn, until a pass adds none.
#pragma once

#include <numbers>
#include <vector>

#include "core/geodesic.h"
#include "joinery/traces.h"

namespace fabkit::joinery {

struct SamplingOptions {
  double radius_mm = 20.0;                         //!< r of the distribution constraints
  double delta_rad = 10.0 * std::numbers::pi / 180;  //!< perfect-fit tolerance δ
  TraceOptions trace;                              //!< tracing of the candidates
  int face_stride = 1;                             //!< candidates from every k-th face
  int max_slices = 400;
  //! Also stable: locked in a triangle or four-cycle of non-parallel intersections (§3.4.3).
  bool rigid_substructures = false;
};

struct TraceIntersection {
  int a = 0, b = 0;  //!< indices into Sampling::traces
  Vec3 point;        //!< on the surface, on both traces
  double angle_rad = 0.0;  //!< between the planes, in [0, π/2]
};

struct Sampling {
  std::vector<Trace> traces;  //!< selected, in the order they were placed
  std::vector<TraceIntersection> intersections;
  int candidates = 0;
  //! How the traces after the first were stable (§3.4.3): perfect fit, triangle, four-cycle.
  int stable_by_fit = 0, stable_by_triangle = 0, stable_by_four_cycle = 0;
};

//! Points where trace a's curve crosses trace b's (a's curve crossing b's plane within `tol` mm
//! of b's curve).
std::vector<Vec3> trace_crossings(const Trace& a, const Trace& b, double tol);

//! The greedy sampling. `geodesic` must be built on `mesh`. Throws InputError for a radius that is
//! not positive.
Sampling sample_traces(const Mesh& mesh, const Topology& topology, const std::vector<Vec3>& field,
                       const HeatGeodesicSolver& geodesic, const SamplingOptions& options);

}  // namespace fabkit::joinery
