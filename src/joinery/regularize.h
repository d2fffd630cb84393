// Global regularization of a sampled trace set (thesis §3.4.5): every intersection has an optimal
// position — the one minimizing the squared distances to its neighbours along the other trace
// (the neighbouring intersections or the trace's ends), i.e. their midpoint — and each trace is
// moved a little towards the optimal positions of the intersections on it; a move is kept only
// if the distribution and stability constraints still hold. Repeated until the moves are small.
//
// Moves here are translations of a trace's plane along its normal: plane angles, hence the
// perfect fits and stability (§3.4.3), are unchanged by construction as long as the same pairs of
// traces still cross. The distribution constraints are checked with Euclidean distances first,
// which are never larger than geodesic ones (a move that passes is valid under the geodesic rule
// too), and where that fails with the heat-method geodesic distance.
#pragma once

#include "joinery/sampling.h"

namespace fabkit::joinery {

struct RegularizeOptions {
  double radius_mm = 20.0;   //!< r of the distribution constraints
  double step = 0.5;         //!< fraction of the optimal displacement applied per pass
  double stop_mm = 0.25;     //!< stop when no trace moves farther than this
  int max_passes = 8;
  double crossing_tol_mm = 1.0;  //!< trace_crossings tolerance
};

struct RegularizeResult {
  int passes = 0;
  int moves = 0;                  //!< trace moves kept
  int refused = 0;                //!< moves refused by the constraints
  //! Coefficient of variation (std / mean) of the distances between consecutive intersections
  //! along the traces, before and after: the spacing regularity the step improves.
  double spacing_cv_before = 0.0, spacing_cv_after = 0.0;
};

//! The plane–mesh arc for `plane` that replaces `trace` (same extent): the section loop passing
//! nearest the old start point, whole if the old trace was closed and the loop is, else the arc
//! between the points nearest the old ends that passes nearest the old start. Empty curve if the
//! plane misses the mesh there.
Trace retrace(const Mesh& mesh, const Topology& topology, const Trace& trace, const SlicePlane& plane);

//! Regularizes `sampling` in place (traces and intersections). With `geodesic` (built on `mesh`),
//! moves the Euclidean test refuses are decided by geodesic distance, as in sampling.
RegularizeResult regularize_traces(const Mesh& mesh, const Topology& topology, Sampling& sampling,
                                   const RegularizeOptions& options, const HeatGeodesicSolver* geodesic = nullptr);

//! Distances between consecutive intersections along every trace (the quantity the
//! regularization evens out), for `tol` as in trace_crossings.
std::vector<double> intersection_spacings(const std::vector<Trace>& traces, double tol);

}  // namespace fabkit::joinery
