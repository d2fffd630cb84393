#include "flexmold/pipeline.h"

#include <cmath>
#include <cstdio>
#include <future>
#include <limits>

#include "core/error.h"
#include "core/spatial.h"
#include "flexmold/remesh.h"

namespace fabkit::flexmold {

void FlexmoldOptions::validate() const {
  if (!(size_mm >= 0) || !std::isfinite(size_mm)) throw InputError("--size: must be a positive length");
  if (!(thickness_mm >= 0.8 && thickness_mm <= 20.0)) {
    char text[160];
    std::snprintf(text, sizeof text, "--thickness: %g mm is outside [0.8 mm, 20 mm] (a printable, peelable shell)",
                  thickness_mm);
    throw InputError(text);
  }
  if (!(gap_mm >= 0.05 && gap_mm < thickness_mm)) throw InputError("--gap: must lie in [0.05mm, thickness)");
  if (!(max_stretch > 1.0 && max_stretch <= 5.0)) throw InputError("--max-stretch: must lie in (1, 5]");
  if (!(shaking_angle_deg >= 0 && shaking_angle_deg < 90)) throw InputError("--shaking-angle: must lie in [0, 90)");
  if (patch_count < 0 || patch_count > 2000) throw InputError("--patch-count: must lie in [0, 2000]");
  if (resolution < 20 || resolution > 200) throw InputError("--resolution: must lie in [20, 200]");
}

namespace {

PatchAttempt attempt_row(PatchMethod method, const InitialLayout& initial, const CutOptimizerResult& r) {
  PatchAttempt a;
  a.method = method;
  a.initial_patches = initial.before_merge;
  a.merged_patches = initial.layout.patches;
  a.initial_feasible = r.initial_feasible;
  a.simulations = r.simulations;
  if (r.initial_feasible) {
    a.final_pieces = r.pieces.patches;
    a.refinements = r.refinements;
    a.cut_length_mm = cut_length(r.cuts, r.kept);
    a.max_stretch = r.max_stretch;
  } else {
    a.initial_worst_stretch = r.initial_worst_stretch;
  }
  return a;
}

// The kept cut polylines on the object's surface: the simulation mesh lies on it up to the
// remesh error, so every vertex is projected back.
std::vector<std::vector<Vec3>> project_cuts(const Mesh& object, const Mesh& sim, const CutOptimizerResult& r,
                                            double* length_mm) {
  std::vector<std::vector<Vec3>> lines;
  *length_mm = 0.0;
  const SpatialIndex index(object);
  for (size_t k = 0; k < r.cuts.polylines.size(); ++k) {
    if (!r.kept[k]) continue;
    std::vector<Vec3> line;
    for (int v : r.cuts.polylines[k].vertices) line.push_back(index.closest_point(sim.positions[v]).point);
    *length_mm += r.cuts.polylines[k].length_mm;
    lines.push_back(std::move(line));
  }
  return lines;
}

}  // namespace

FlexmoldResult make_mold(Mesh mesh, const FlexmoldOptions& options, const ProgressCallback& progress) {
  options.validate();
  StageLog log(progress);
  FlexmoldResult result;
  result.max_stretch_limit = options.max_stretch;
  if (options.size_mm > 0) scale_to_size(mesh, options.size_mm);
  {
    auto stage = log.stage("validate");
    result.object = prepare_one_component(mesh, options.input_name, options.repair,
                                          "a one-piece mold needs one closed surface (split the model first)",
                                          &result.repair, log);
  }
  const Mesh& object = result.object;
  const double diagonal = bounding_box(object).diagonal();

  // Simulation mesh.
  double area = 0.0;
  {
    auto stage = log.stage("patches");
    log.update(0.0, "simulation mesh");
    result.target_edge_mm = diagonal / options.resolution;
    result.sim = remesh_uniform(object, result.target_edge_mm);
    for (const Tri& f : result.sim.faces)
      area += 0.5 * (result.sim.positions[f[1]] - result.sim.positions[f[0]])
                        .cross(result.sim.positions[f[2]] - result.sim.positions[f[0]])
                        .norm();
  }
  const Mesh& sim = result.sim;
  const Topology topology = build_topology(sim);

  // The mold's outer surface and vents depend on the object alone: built on a thread of their
  // own while the cuts are optimized (the simulations leave part of the two cores idle).
  MoldOptions mold_options;
  mold_options.thickness_mm = options.thickness_mm;
  mold_options.cut_gap_mm = options.gap_mm;
  mold_options.vents.shaking_angle_deg = options.shaking_angle_deg;
  std::future<MoldSolid> mold_base =
      std::async(std::launch::async, [&object, mold_options] { return build_mold_base(object, mold_options); });

  // Greedy cut removal by simulated extraction, over the decompositions in turn (auto).
  const std::vector<PatchMethod> methods =
      options.patches == PatchMethod::kAuto
          ? std::vector<PatchMethod>{PatchMethod::kVsa, PatchMethod::kVoronoi, PatchMethod::kField}
          : std::vector<PatchMethod>{options.patches};
  const CastObject cast(sim);
  CutOptimizerResult& best = result.cuts;
  int initial_patches = 0;
  PatchMethod method_used = methods.front();
  int all_simulations = 0;  // over every attempt; stats.simulations counts the one kept
  {
    auto stage = log.stage("cuts");
    CutOptimizerOptions o;
    o.max_stretch = options.max_stretch;
    // A greedy run that ends in several pieces goes on with its kept cuts split into segments of
    // D/10, then D/20, so that part of a border can go and the rest stay as a slit (armadillo:
    // 2 pieces → 1). With several methods only the best attempt is refined, after the others:
    // on ChineseDragon-10kv refining all three attempts took 255 s of 270.
    const double segment_mm = diagonal / 10.0;
    o.segment_length_mm = methods.size() == 1 ? segment_mm : 0.0;
    o.on_progress = log.detail_callback();
    bool found = false;
    double least_worst = std::numeric_limits<double>::infinity();
    // Fewer pieces, then a shorter cut.
    const auto better = [&](const CutOptimizerResult& r) {
      return !found || r.pieces.patches < best.pieces.patches ||
             (r.pieces.patches == best.pieces.patches && cut_length(r.cuts, r.kept) < cut_length(best.cuts, best.kept));
    };
    InitialLayout kept_initial;
    for (const PatchMethod method : methods) {
      const int count = options.patch_count > 0 ? options.patch_count : initial_patch_count(method, area, diagonal);
      log.update(0.3, std::string("initial patches (") + patch_method_name(method) + ")");
      InitialLayout initial = initial_layout(sim, topology, method, count, options.seed);
      CutOptimizerResult r = optimize_cuts(cast, sim, topology, initial.layout, o);
      result.attempts.push_back(attempt_row(method, initial, r));
      all_simulations += r.simulations;
      if (!r.initial_feasible) {
        least_worst = std::min(least_worst, r.initial_worst_stretch);
        continue;
      }
      if (better(r)) {
        best = std::move(r);
        kept_initial = std::move(initial);
        method_used = method;
        found = true;
      }
      if (best.pieces.patches == 1) break;
    }
    if (found && best.pieces.patches > 1 && o.segment_length_mm == 0.0) {
      o.segment_length_mm = segment_mm;
      CutOptimizerResult r = optimize_cuts(cast, sim, topology, kept_initial.layout, o);
      result.attempts.push_back(attempt_row(method_used, kept_initial, r));
      all_simulations += r.simulations;
      if (better(r)) best = std::move(r);
    }
    if (!found)
      throw InfeasibleError(options.input_name + ": even the initial patches cannot be peeled off under --max-stretch " +
                            std::to_string(options.max_stretch) + " (smallest max stretch reached " +
                            std::to_string(least_worst) + ")");
    result.initial = std::move(kept_initial.layout);
    initial_patches = kept_initial.before_merge;
  }

  double cut_length_mm = 0.0;
  result.cut_lines = project_cuts(object, sim, best, &cut_length_mm);
  {
    auto stage = log.stage("mold");
    result.mold = build_mold_solid(object, result.cut_lines, mold_options, mold_base.get());
  }

  FlexmoldStats& s = result.stats;
  s.patches_method = method_used;
  s.patch_attempts = static_cast<int>(result.attempts.size());
  s.initial_patches = initial_patches;
  s.merged_patches = result.initial.patches;
  s.subdivided_patches = static_cast<int>(best.subdivided.size());
  s.final_pieces = best.pieces.patches;
  s.cut_length_mm = cut_length_mm;
  s.cut_length_over_diagonal = cut_length_mm / diagonal;
  s.max_stretch = best.max_stretch;
  s.air_vents = result.mold.stats.air_vents;
  s.simulations = best.simulations;
  s.simulations_aborted = best.simulations_aborted;
  s.simulations_stuck = best.simulations_stuck;
  s.simulation_steps = best.simulation_steps;
  s.simulation_vertex_steps = best.simulation_vertex_steps;
  s.simulation_seconds = best.simulation_seconds;
  s.removals = best.removals;
  s.refinements = best.refinements;
  s.simulations_all_attempts = all_simulations;
  s.kept_closed = best.kept_closed;
  s.kept_stuck = best.kept_stuck;
  s.kept_over_stretch = best.kept_over_stretch;
  s.repair_hausdorff_mm = result.repair.hausdorff_mm;
  s.mold = result.mold.stats;

  if (best.pieces.patches > 1)
    result.warnings.push_back(std::to_string(best.pieces.patches) + " pieces: removing any of the " +
                              std::to_string(best.kept_closed + best.kept_stuck + best.kept_over_stretch) +
                              " remaining cuts leaves a piece above --max-stretch (" +
                              std::to_string(best.kept_over_stretch) + "), stuck (" + std::to_string(best.kept_stuck) +
                              ") or closed (" + std::to_string(best.kept_closed) + ")");
  if (result.mold.stats.inner_surface_hausdorff_mm > 0.05) {
    // Where, in the frame of mold.stl and cuts.obj (casting orientation), so it can be inspected.
    const Vec3 at = result.mold.casting_rotation * result.mold.stats.hausdorff_at;
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "the cavity wall departs up to %.2f mm from the object away from the cuts, at "
                  "(%.1f, %.1f, %.1f) mm in mold.stl",
                  result.mold.stats.inner_surface_hausdorff_mm, at.x(), at.y(), at.z());
    result.warnings.push_back(buf);
  }
  result.stages = log.times();
  return result;
}

Json PatchAttempt::to_json() const {
  Json row = {{"patches", patch_method_name(method)},
              {"initial_patches", initial_patches},
              {"merged_patches", merged_patches},
              {"initial_feasible", initial_feasible},
              {"simulations", simulations}};
  if (initial_feasible) {
    row["final_pieces"] = final_pieces;
    row["refinements"] = refinements;
    row["cut_length_mm"] = cut_length_mm;
    row["max_stretch"] = max_stretch;
  } else {
    row["initial_worst_stretch"] = initial_worst_stretch;
  }
  return row;
}

Json FlexmoldStats::to_json() const {
  Json j;
  j["patches_method"] = patch_method_name(patches_method);
  j["patch_attempts"] = patch_attempts;
  j["initial_patches"] = initial_patches;
  j["merged_patches"] = merged_patches;
  j["subdivided_patches"] = subdivided_patches;
  j["final_pieces"] = final_pieces;
  j["cut_length_mm"] = cut_length_mm;
  j["cut_length_over_diagonal"] = cut_length_over_diagonal;
  j["max_stretch"] = max_stretch;
  j["air_vents"] = air_vents;
  j["simulations"] = simulations;
  j["simulations_aborted"] = simulations_aborted;
  j["simulations_stuck"] = simulations_stuck;
  j["simulation_steps"] = simulation_steps;
  j["simulation_vertex_steps"] = simulation_vertex_steps;
  j["simulation_seconds"] = simulation_seconds;
  j["removals"] = removals;
  j["refinements"] = refinements;
  j["simulations_all_attempts"] = simulations_all_attempts;
  j["kept_cuts"] = {{"closed_piece", kept_closed}, {"stuck", kept_stuck}, {"over_max_stretch", kept_over_stretch}};
  j["cast_volume_ml"] = mold.cast_volume_ml;
  j["mold_volume_ml"] = mold.mold_volume_ml;
  j["inner_surface_hausdorff_mm"] = mold.inner_surface_hausdorff_mm;
  j["dropped_fragments"] = mold.dropped_fragments;
  j["flat_cut_pieces"] = mold.flat_cut_pieces;
  j["boolean_retries"] = mold.boolean_retries;
  j["blind_cut_sections"] = mold.blind_cut_sections;
  j["slab_cut_sections"] = mold.slab_cut_sections;
  j["mold_seconds"] = {{"offset", mold.seconds_offset},
                       {"vents", mold.seconds_vents},
                       {"prisms", mold.seconds_prisms},
                       {"booleans", mold.seconds_booleans},
                       {"check", mold.seconds_check}};
  j["repair_hausdorff_mm"] = repair_hausdorff_mm;
  return j;
}

Json FlexmoldResult::to_json() const {
  Json j;
  j["repair"] = fabkit::to_json(repair);
  j["simulation_mesh"] = {{"vertices", sim.num_vertices()}, {"faces", sim.num_faces()}, {"target_edge_mm", target_edge_mm}};
  Json rows = Json::array();
  for (const PatchAttempt& a : attempts) rows.push_back(a.to_json());
  j["patch_attempts"] = rows;
  j["warnings"] = warnings;
  j["stats"] = stats.to_json();
  Json history = Json::array();
  for (const auto& h : cuts.history) history.push_back({{"removals", h[0]}, {"cut_length_mm", h[1]}, {"max_stretch", h[2]}});
  j["cut_history"] = history;
  return j;
}

std::string FlexmoldResult::summary() const {
  std::string warning;
  for (const std::string& w : warnings) warning += " — WARNING: " + w;
  return std::to_string(stats.final_pieces) + " piece(s), cut " + std::to_string(std::lround(stats.cut_length_mm)) +
         " mm, max stretch " + std::to_string(stats.max_stretch) + ", " + std::to_string(stats.air_vents) + " vent(s)" +
         warning;
}

}  // namespace fabkit::flexmold
