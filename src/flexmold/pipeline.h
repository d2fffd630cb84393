// The FlexMolds pipeline as one library call (thesis chapter 4): a closed mesh becomes a
// one-piece (or few-piece) flexible mold shell to 3D-print in TPU. Steps: repair, a uniform
// simulation remesh, initial patches (VSA, Voronoi or field-aligned, flexmold/initial_layout.h)
// merged by normals (π/16, §4.4), the greedy cut removal scored by simulated extraction (§4.2.1,
// flexmold/cut_optimizer.h), the cuts projected back onto the object, and the solid with V-cuts,
// air vents and a pour hole in casting orientation (§4.3, flexmold/mold_solid.h). `fabkit
// flexmold` is this function plus flexmold/outputs.h; the Python bindings call it too.
#pragma once

#include <string>
#include <vector>

#include "core/progress.h"
#include "core/repair.h"
#include "flexmold/cut_optimizer.h"
#include "flexmold/initial_layout.h"
#include "flexmold/mold_solid.h"

namespace fabkit::flexmold {

struct FlexmoldOptions {
  double size_mm = 100;       //!< the cast's largest extent (the mesh is scaled to it); 0: as given
  double thickness_mm = 2.5;  //!< shell thickness, in [0.8, 20] mm (printable and peelable)
  double gap_mm = 0.3;        //!< cut gap at the inner surface (printing tolerance), in [0.05, thickness)
  //! The largest principal stretch the TPU shell may suffer while it is peeled off, in (1, 5].
  //! TPU of Shore 85–95A (the SLS/FDM flexible filaments) breaks at 400–600 % elongation, but its
  //! permanent set grows quickly beyond ~100 %; the simulated value is a per-triangle peak over
  //! the whole extraction, so 1.5 (50 %) leaves a wide margin to damage while still letting
  //! one-piece molds open around bunny-like shapes.
  double max_stretch = 1.5;
  //! Initial decomposition; kAuto tries VSA, then Voronoi, then field-aligned, keeping the first
  //! whose greedy removal ends in one piece, else the fewest pieces and then the shortest cut
  //! (which one gets there depends on the shape: bunny00 one piece only from VSA, eight only
  //! from Voronoi; BENCHMARKS.md 2026-12-17 07:15).
  PatchMethod patches = PatchMethod::kAuto;
  int patch_count = 0;  //!< initial patches, in [0, 2000]; 0: from the area (initial_patch_count)
  //! Simulation mesh: edges per bounding-box diagonal, in [20, 200]. 30 (edges ≈ 5 mm at 100 mm)
  //! gives the same piece counts as 40 on hand, bunny00, eight, sphere, cylinder and a torus, in
  //! about half the time (BENCHMARKS.md 2026-12-17 10:45).
  int resolution = 30;
  double shaking_angle_deg = 10;  //!< tilt allowed to drain air while casting (§4.3.1), in [0, 90)
  unsigned seed = 1;              //!< of the initial layout
  RepairMode repair = RepairMode::kAuto;
  std::string input_name = "mesh";  //!< names the input in error messages (the CLI: its path)

  //! Throws InputError, naming the option as the CLI spells it, for a value out of range.
  void validate() const;
};

//! One optimizer run of the search (report.json patch_attempts).
struct PatchAttempt {
  PatchMethod method = PatchMethod::kVsa;
  int initial_patches = 0, merged_patches = 0;
  bool initial_feasible = false;
  int simulations = 0;
  // when initial_feasible:
  int final_pieces = 0, refinements = 0;
  double cut_length_mm = 0, max_stretch = 0;
  // else:
  double initial_worst_stretch = 0;
  Json to_json() const;
};

struct FlexmoldStats {
  PatchMethod patches_method = PatchMethod::kVsa;  //!< the decomposition kept
  int patch_attempts = 0;
  int initial_patches = 0;  //!< before the π/16 merge
  int merged_patches = 0;
  int subdivided_patches = 0;
  int final_pieces = 0;
  double cut_length_mm = 0, cut_length_over_diagonal = 0;
  double max_stretch = 0;
  int air_vents = 0;
  int simulations = 0, simulations_aborted = 0, simulations_stuck = 0;  //!< of the attempt kept
  long long simulation_steps = 0;
  double simulation_vertex_steps = 0, simulation_seconds = 0;
  int removals = 0, refinements = 0;
  int simulations_all_attempts = 0;
  int kept_closed = 0, kept_stuck = 0, kept_over_stretch = 0;  //!< why the kept cuts stayed
  double repair_hausdorff_mm = 0;
  MoldStats mold;
  Json to_json() const;
};

struct FlexmoldResult {
  Mesh object;  //!< the cast object as used: scaled, repaired (the cavity)
  RepairSummary repair;
  Mesh sim;     //!< the simulation mesh
  double target_edge_mm = 0;
  std::vector<PatchAttempt> attempts;
  PatchLayout initial;         //!< the kept attempt's initial layout (after the merge)
  CutOptimizerResult cuts;     //!< the kept attempt's optimizer result (pieces, stretch, history)
  std::vector<std::vector<Vec3>> cut_lines;  //!< the kept cuts on the object (object frame)
  MoldSolid mold;              //!< the solid; mold.solid_in_casting_orientation() is mold.stl
  double max_stretch_limit = 1.5;  //!< options.max_stretch, for the preview's colour scale
  FlexmoldStats stats;
  std::vector<std::string> warnings;  //!< shortcomings the user must know about
  std::vector<StageTime> stages;

  //! report.json `results`: repair, simulation_mesh, patch_attempts, warnings, stats, cut_history.
  Json to_json() const;
  std::string summary() const;  //!< one line for the terminal, warnings included
};

//! Runs the pipeline on a mesh (any units; scaled to options.size_mm). Stages, in order:
//! validate, patches, cuts, mold. The outer surface and vents are built on a thread of their
//! own while the cuts are optimized (they depend on the object alone). Throws InputError for bad
//! options or input (several components, a broken mesh with repair off), InfeasibleError when
//! even the initial patches cannot be peeled off under max_stretch. A mold left in several pieces
//! or a cavity wall off the object is returned, with a warning.
FlexmoldResult make_mold(Mesh mesh, const FlexmoldOptions& options, const ProgressCallback& progress = {});

}  // namespace fabkit::flexmold
