// The mesh-joinery pipeline as one library call (thesis chapter 3): a closed mesh becomes
// interlocking flat pieces on laser-cutter sheets with an assembly order. `--method field`
// (default) traces the mesh's cross-field (§3.4), samples under the distribution and stability
// constraints, builds ribbons, splits improper and double intersections and high divergence and
// orders the assembly (§3.5–3.6); `--method waffle` is the axis-aligned baseline (Fig. 3.2a).
// Both then share insertion planning with the sweep check, the split of pieces their slits cut
// apart, the step and mate labels, kerf compensation and the sheet packing. `fabkit joinery` is
// this function plus joinery/outputs.h; the Python bindings call it too.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/progress.h"
#include "core/repair.h"
#include "joinery/assembly.h"
#include "joinery/sheets.h"
#include "joinery/slices.h"

namespace fabkit::joinery {

enum class Method { kField, kWaffle };
//! "field" / "waffle"; InputError otherwise.
Method parse_method(const std::string& text);
const char* method_name(Method method);

struct JoineryOptions {
  Method method = Method::kField;
  double size_mm = 400;         //!< the mesh is scaled so its largest extent is this; 0: as given
  double thickness_mm = 3;      //!< sheet thickness τ, > 0
  double kerf_mm = 0.15;        //!< laser kerf, in [0, thickness); outlines grow by half of it
  double sheet_width_mm = 600;  //!< sheet size, > 0
  double sheet_height_mm = 400;
  double spacing_mm = 3;        //!< least distance between parts on a sheet, > 0
  //! Slice spacing r as a fraction of the bounding-box diagonal, in (0, 0.5]: traces and their
  //! intersections stay r apart (§3.4.2); waffle slices are r apart.
  double radius = 0.05;
  double depth_mm = 0;          //!< ribbon depth (field method), > thickness; 0: max(r/2, 4τ)
  double delta_deg = 10;        //!< perfect-fit tolerance δ of the stability constraint (§3.4.2)
  std::uint64_t seed = 1;       //!< of the sink-set search (§3.5.1)
  RepairMode repair = RepairMode::kAuto;
  //! A cross-field file as written by `fabkit field` (one direction per face of the mesh as
  //! repaired) instead of computing one (field method).
  std::string field_file;
  //! Global regularization of §3.4.5. Off by default: on hand it evens the intersection spacing
  //! (CV 0.391 → 0.354) but the structure built from the moved traces has 3 pieces over 45° of
  //! divergence instead of 1, and 3 blocked insertions (BENCHMARKS.md, 2026-12-12 15:38).
  bool regularize = false;
  //! Also accept slices locked in triangles or four-cycles of non-parallel joints (§3.4.3): on
  //! hand 33 slices / 51 pieces, 3 over 45°, 2 blocked (same section), so off by default.
  bool rigid_substructures = false;
  std::vector<int> sinks;   //!< 1-based slice numbers (assembly.json "slice") that must be sinks (§3.7)
  std::vector<int> splits;  //!< 1-based slice numbers to split once more (§3.7)
  std::string input_name = "mesh";  //!< names the input in error messages (the CLI: its path)

  //! Throws InputError, naming the option as the CLI spells it, for a value out of range.
  void validate() const;
};

//! What the field method's sampling and splits did (report.json stats; see the README).
struct FieldMethodStats {
  int candidates = 0, traces = 0;
  int stable_by_perfect_fit = 0, stable_by_triangle = 0, stable_by_four_cycle = 0;
  int regularization_moves = 0, regularization_refused = 0;
  double intersection_spacing_cv_before = 0, intersection_spacing_cv_after = 0;
  int perfect_fits_before = 0, divergence_over_45_before = 0;
  int improper_intersections_removed = 0, oblique_crossings_removed = 0, double_intersections_removed = 0;
  int improper_intersections_left = 0, double_intersections_left = 0;
  int divergence_splits = 0, user_splits = 0, pieces_dropped = 0;
  double isoperimetric_number = 0;
  bool isoperimetric_exact = false;
  double isoperimetric_lower_bound = 0;
  int intersection_graph_nodes = 0, intersection_graph_arcs = 0;
  int sinks = 0;
  double seconds_sampling = 0, seconds_structure = 0;
};

struct JoineryStats {
  Method method = Method::kField;
  int slices = 0;  //!< traced (or waffle) slices the pieces come from
  int pieces = 0;
  int joints = 0;
  int components = 0;     //!< groups of pieces joined to each other (1: connected)
  bool acyclic = false;   //!< the "plugs onto" graph of the final pieces has no cycle
  int blocked_insertions = 0, collisions = 0, reoriented_insertions = 0, reordered_insertions = 0;
  int clearance_cuts = 0;
  double min_slit_margin_mm = 0;
  int slits_measured = 0, widened_slits = 0;
  int pieces_without_joint = 0, pieces_cut_apart_by_slits = 0;
  int cut_apart_pieces_split = 0, cut_apart_parts_dropped = 0;
  int sheets = 0;
  double sheet_usage = 0;
  double cut_length_m = 0;  //!< nominal outlines, before kerf compensation
  int unlabelled_parts = 0, unlabelled_slits = 0;
  //! Over the pieces as cut (after the splits of pieces cut apart by their slits): Λ = 0, Λ > 45°.
  int perfect_fits_after = 0, divergence_over_45_after = 0;
  std::optional<FieldMethodStats> field;  //!< the field method only

  bool connected() const { return components == 1; }
  Json to_json() const;
};

//! One assembly step (assembly.json).
struct AssemblyStep {
  int step = 0;    //!< 1-based
  int piece = 0;   //!< index into structure.slices / parts
  std::string how; //!< what the maker does
  std::vector<int> plugs_onto;  //!< earlier steps it plugs onto
  std::vector<int> mates;       //!< steps of every piece it is joined to
};

struct JoineryResult {
  Mesh mesh;              //!< the input as used: scaled, repaired
  RepairSummary repair;
  double thickness_mm = 0;  //!< τ, as in the options
  double radius_mm = 0;   //!< r
  double depth_mm = 0;    //!< ribbon depth (field method; 0 for waffle)
  Structure structure;    //!< the final pieces (index = id), their planes, joints and insertions
  std::vector<int> order; //!< assembly order of piece ids
  InsertionPlan plan;
  std::vector<Polygons2> regions;  //!< each piece's nominal outline with its slits (plane frame)
  std::vector<Part> parts;         //!< as cut: labelled and kerf-compensated
  SheetOptions sheet;
  Packing packing;
  std::vector<AssemblyStep> steps;  //!< in assembly order
  JoineryStats stats;
  std::vector<StageTime> stages;
  Method method = Method::kField;
  std::string input_name;  //!< options.input_name

  //! report.json `results`: repair, stats, collisions, blocked.
  Json to_json() const;
  //! One line for the terminal: counts and warnings.
  std::string summary() const;
};

//! Runs the pipeline on a mesh (any units; scaled to options.size_mm). Stages, in order:
//! validate (repair or refuse, one component), slices, insertions, parts, sheets. Throws
//! InputError for bad options or input (several components, a part larger than the sheet, a
//! radius that would make more than 400 slices, ...), InfeasibleError when the slice graph has no
//! order, a --split is impossible or no slice meets the solid.
JoineryResult build(Mesh mesh, const JoineryOptions& options, const ProgressCallback& progress = {});

//! Whether the graph "piece a plugs onto piece b" of the joints has no directed cycle.
bool plugs_onto_acyclic(const Structure& structure);

}  // namespace fabkit::joinery
