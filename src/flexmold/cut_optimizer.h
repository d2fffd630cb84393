// Greedy bottom-up cut optimization of a FlexMold (thesis §4.2.1 "Greedy Optimization",
// "Mailboxing", "Early abort of evaluation", "Initial Patch Decomposition"; Fig. 4.5, 4.20).
//
// Start from a dense cut layout — the borders of small patches that are each extractable on their
// own — and remove one border polyline χ at a time: always the one whose removal leaves the piece
// it touches extractable with the least max principal stretch (shell_sim.h), until every removal
// would exceed the stretch limit or make a piece impossible to extract. Removing χ merges the two
// pieces on its sides, or, when both sides are already one piece, closes that slit. A kept
// polyline with one piece on both sides stays as a slit: the piece is simulated cut open along it.
//
// The heap of candidate removals is kept lazily, as in the thesis:
//  - mailboxing: after a removal, the candidates touching the changed piece keep their old score
//    and are only marked stale; a stale candidate is re-evaluated when it reaches the top (scores
//    mostly grow as pieces merge, so the old score serves as a lower bound), whatever its old
//    score, so a removal once infeasible is tried again after its pieces changed;
//  - early abort: a simulation stops once its stretch exceeds the abort_percentile quantile of the
//    heap's exact scores; the candidate keeps the stretch reached as a lower bound and is
//    simulated without early abort when it reaches the top (up to max_stretch: beyond it a
//    candidate is infeasible whatever its exact score).
// The loop stops when every candidate left is known infeasible for the current pieces (stuck, a
// closed piece, or above max_stretch), or after max_removals. Once only candidates that were
// infeasible before their piece changed are left, they are re-evaluated nearest to the last
// removal first (its effect is mostly local), not by their old scores.
//
// Refinement (beyond the thesis, whose polylines are whole patch borders): when the loop ends in
// more than one piece and segment_length_mm > 0, the kept polylines are split into segments
// (split_polylines) and the loop goes on; removing one segment joins two pieces through it and
// leaves the rest of that border as slits (Fig. 4.12–4.13). Measured: the 12-patch cube of
// test_cut_optimizer 2 pieces → 1, armadillo 2 → 1, ChineseDragon-10kv 2 → 1.
// Candidates at the top of the heap that need a simulation are evaluated in rounds of up to
// `batch` at once, on `threads` threads. Which candidates form a round, and every abort threshold,
// depend only on the heap, never on the threads, so the result is the same for any thread count.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "flexmold/patches.h"
#include "flexmold/shell_sim.h"

namespace fabkit::flexmold {

struct CutOptimizerOptions {
  //! The largest principal stretch a piece may suffer during its extraction (> 1; the caller
  //! decides the default).
  double max_stretch = 1.4;
  int threads = 2;  //!< simulations run in parallel (std::thread, one simulator each), ≥ 1
  //! Early-abort threshold = this quantile of the heap's exact scores (the stale and aborted
  //! entries' keys are out of date or bounds), in [0, 1] (thesis: 30 %). Used once the heap holds
  //! ≥ 10 exact scores (before, simulations abort only above max_stretch), never lowered during
  //! the run, never above max_stretch. 1 = no early abort below max_stretch.
  double abort_percentile = 0.3;
  //! Simulation settings; abort_stretch is set by the optimizer. BLAS runs single-threaded
  //! during optimize_cuts (core/sparse.h ScopedBlasThreads).
  ShellSimOptions sim;
  int max_removals = -1;  //!< -1: until no removal stays under max_stretch
  //! Candidate simulations per round (≥ 1). Results depend on it (a round may re-evaluate more
  //! stale candidates than strictly needed), never on `threads`; best ≥ threads. Measured with 2
  //! threads on hand: batch 4 took 17.6 M vertex-steps of simulation, batch 2 12.2 M (40 → 24 s).
  int batch = 2;
  //! When the greedy loop ends with more than one piece, the kept polylines longer than this are
  //! split into segments (split_polylines) and the loop goes on, so that part of a border can go
  //! and the rest stay as a slit; up to refine_rounds times, halving the length each time, until
  //! one piece is left. 0: never.
  double segment_length_mm = 0.0;
  int refine_rounds = 2;
  //! Called on the calling thread: fraction in [0, 1] (approximate: removals are bounded by the
  //! polyline count, seldom reached), and what is happening.
  std::function<void(double fraction, const std::string& what)> on_progress;
};

struct CutOptimizerResult {
  PatchLayout patches;  //!< the initial layout after the subdivisions (see `subdivided`)
  //! border_polylines of `patches`, split by the refinements: the polylines `kept` refers to
  CutLayout cuts;
  std::vector<char> kept;  //!< per polyline of `cuts`: 1 = still cut (a seam or a slit)
  PatchLayout pieces;      //!< final mold pieces, pieces_from_cuts(topology, cuts, kept)
  double max_stretch = 1.0;  //!< of the final layout: max over its pieces' simulations
  //! #F: per mesh face, its max stretch in the final simulation of its piece.
  std::vector<double> face_max_stretch;
  int simulations = 0;          //!< extraction simulations run, initial patch checks included
  //! Of which stopped early (kAborted): above the dynamic threshold, or above max_stretch.
  int simulations_aborted = 0;
  int simulations_stuck = 0;    //!< of which ran out of steps (kStuck)
  long long simulation_steps = 0;        //!< steps over all simulations
  double simulation_vertex_steps = 0.0;  //!< Σ steps × piece vertices (cost measure)
  double simulation_seconds = 0.0;       //!< Σ wall time of the simulations (over threads)
  int removals = 0;             //!< polylines removed
  int refinements = 0;          //!< rounds that split the kept polylines (segment_length_mm)
  //! Why the kept polylines stayed (greedy loop only): removing it leaves a piece with no border
  //! (closed), one no simulation could take off (stuck), or one above max_stretch.
  int kept_closed = 0, kept_stuck = 0, kept_over_stretch = 0;
  //! {removals, cut length (mm), max stretch of the layout}: history[0] is the initial layout,
  //! then one row after each removal (the curve of Fig. 4.20). Cut length never increases.
  std::vector<std::array<double, 3>> history;
  //! Every initial patch (after the subdivisions) extractable under max_stretch. When false, the
  //! greedy loop did not run: kept is all 1, pieces = patches, and the caller reports
  //! initial_worst_stretch (the CLI exits 3).
  bool initial_feasible = true;
  double initial_worst_stretch = 1.0;  //!< max over the initial patches' simulations (not aborted)
  //! Ids (in the layout of the round) of the patches that were subdivided because they were not
  //! extractable under max_stretch, in order; a part that fails again is listed again.
  std::vector<int> subdivided;
};

//! Greedy bottom-up cut removal (thesis §4.2.1). `object` is the cast object built on `mesh`,
//! `topology` = build_topology(mesh), `initial` a layout whose patches are each edge-connected
//! (as all of patches.h returns). First every initial patch is simulated alone; one that is stuck
//! or stretches more than max_stretch is split into 2, then 3, then 4 parts (subdivide_patch,
//! Voronoi) over up to three rounds. Then polylines are removed greedily (see the file comment).
//! Deterministic: the same input gives the same result, whatever `threads`.
//! Throws InputError for options out of range or a layout that does not match the mesh or has a
//! patch in several parts.
CutOptimizerResult optimize_cuts(const CastObject& object, const Mesh& mesh, const Topology& topology,
                                 const PatchLayout& initial, const CutOptimizerOptions& options);

}  // namespace fabkit::flexmold
