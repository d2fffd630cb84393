// `fabkit flexmold MESH -o OUT`: a closed mesh becomes a one-piece flexible mold to 3D-print in
// TPU (thesis chapter 4): a uniform simulation mesh, an initial patch layout (VSA or geodesic
// Voronoi) merged by normals (π/16), the greedy removal of cut polylines scored by simulated
// extraction (§4.2.1), the solid shell with V-shaped cuts, air vents and a pour hole in casting
// orientation (§4.3), and the outputs: mold.stl, mold.3mf, cuts.obj, preview.glb, report.json.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <future>
#include <limits>
#include <numeric>

#include "commands.h"
#include "core/error.h"
#include "core/field/cross_field.h"
#include "core/geodesic.h"
#include "core/io/mesh_io.h"
#include "core/output.h"
#include "core/repair.h"
#include "core/spatial.h"
#include "core/units.h"
#include "core/validate.h"
#include "flexmold/cut_optimizer.h"
#include "flexmold/mold_solid.h"
#include "flexmold/patches.h"
#include "flexmold/remesh.h"
#include "flexmold/shell_sim.h"

namespace fabkit::cli {

namespace {

constexpr double kPi = 3.14159265358979323846;

struct FlexmoldArgs {
  std::string mesh;
  std::string out;
  std::string size = "100mm";
  std::string thickness = "2.5mm";
  std::string gap = "0.3mm";
  // The largest principal stretch the TPU shell may suffer while it is peeled off. TPU of Shore
  // 85–95A (the SLS/FDM flexible filaments) breaks at 400–600 % elongation, but its permanent set
  // grows quickly beyond ~100 %; the simulated value is a per-triangle peak over the whole
  // extraction, so 1.5 (50 %) leaves a wide margin to damage while still letting one-piece
  // molds open around bunny-like shapes.
  double max_stretch = 1.5;
  std::string patches = "auto";
  int patch_count = 0;  // 0: from the surface area
  // Simulation mesh: edges per bounding-box diagonal. 30 (edges ≈ 5 mm at 100 mm) gives the same
  // piece counts as 40 on hand, bunny00, eight, sphere, cylinder and a torus, in about half the
  // time (BENCHMARKS.md 2026-12-17 10:30).
  int resolution = 30;
  double shaking_angle_deg = 10.0;
  unsigned seed = 1;
  std::string repair = "auto";
};

Eigen::Vector3f heat(double t) {  // 0 → blue, 0.5 → green, 1 → red
  t = std::clamp(t, 0.0, 1.0);
  return {static_cast<float>(std::clamp(2 * t - 0.5, 0.0, 1.0)), static_cast<float>(1 - std::abs(2 * t - 1)),
          static_cast<float>(std::clamp(1.5 - 2 * t, 0.0, 1.0))};
}

int run_flexmold(const FlexmoldArgs& args, const GlobalOptions& global) {
  using namespace flexmold;
  Report report("flexmold", global.argc, global.argv);
  Progress progress(global.quiet);
  OutputDir dir(args.out);
  const double thickness = length_option(args.thickness, "--thickness");
  const double gap = length_option(args.gap, "--gap");
  if (!(thickness >= 0.8 && thickness <= 20.0))
    throw InputError("--thickness: " + args.thickness + " is outside [0.8mm, 20mm] (a printable, peelable shell)");
  if (!(gap >= 0.05 && gap < thickness)) throw InputError("--gap: must lie in [0.05mm, thickness)");
  if (!(args.max_stretch > 1.0 && args.max_stretch <= 5.0)) throw InputError("--max-stretch: must lie in (1, 5]");
  if (!(args.shaking_angle_deg >= 0 && args.shaking_angle_deg < 90)) throw InputError("--shaking-angle: must lie in [0, 90)");
  if (args.patch_count < 0 || args.patch_count > 2000) throw InputError("--patch-count: must lie in [0, 2000]");
  if (args.resolution < 20 || args.resolution > 200) throw InputError("--resolution: must lie in [20, 200]");
  const RepairMode mode = parse_repair_mode(args.repair);
  for (const auto& [k, v] : std::initializer_list<std::pair<const char*, Json>>{
           {"size", args.size}, {"thickness_mm", thickness}, {"gap_mm", gap}, {"max_stretch", args.max_stretch},
           {"patches", args.patches}, {"resolution", args.resolution}, {"shaking_angle_deg", args.shaking_angle_deg}, {"seed", args.seed},
           {"repair", args.repair}})
    report.parameters()[k] = v;

  const Mesh input = read_input(args.mesh, args.size, report, progress);
  RepairSummary repair;
  const Mesh object = prepare_one_component(input, args.mesh, mode,
                                            "a one-piece mold needs one closed surface (split the model first)",
                                            report, progress, repair);
  const BBox box = bounding_box(object);
  const Vec3 lo = box.min, hi = box.max;
  const double diagonal = (hi - lo).norm();

  // Simulation mesh and initial patches. `--patches auto` tries the decompositions in turn (VSA,
  // then Voronoi, then field-aligned), keeping the first whose greedy removal ends in one piece,
  // else the one with the fewest pieces and then the shortest cut: which one gets there depends
  // on the shape (BENCHMARKS.md 2026-12-17: bunny00 one piece only from VSA, eight only from
  // Voronoi), and an attempt that ends in one piece stops the search.
  const std::vector<std::string> methods =
      args.patches == "auto" ? std::vector<std::string>{"vsa", "voronoi", "field"} : std::vector<std::string>{args.patches};
  Mesh sim;
  double area = 0.0;
  {
    auto stage = report.stage("patches", &progress);
    progress.update(0.0, "simulation mesh");
    sim = remesh_uniform(object, diagonal / args.resolution);
    for (const Tri& f : sim.faces)
      area += 0.5 * (sim.positions[f[1]] - sim.positions[f[0]]).cross(sim.positions[f[2]] - sim.positions[f[0]]).norm();
  }
  report.results()["simulation_mesh"] = {{"vertices", sim.num_vertices()}, {"faces", sim.num_faces()},
                                         {"target_edge_mm", diagonal / args.resolution}};
  const Topology topology = build_topology(sim);
  // The initial layout of one method, and its patch count before the π/16 merge (§4.4).
  const auto initial_layout = [&](const std::string& method, int* before_merge) {
    // About one patch per disk of radius D/7 for VSA, D/8.5 for the Voronoi cells: sphere 16 and
    // 24, hand 16 and 24 patches. The thesis starts finer (Table 4.1: bunny 138 patches); on
    // hand, 65 Voronoi patches (D/14) took 108 s to end in 2 pieces, 24 patches 91 s to end in
    // one, 12 patches 33 s in 2; VSA with 16 ends in one in 60 s, Voronoi with 16 in 2
    // (BENCHMARKS.md, FlexMolds).
    const double radius = diagonal / (method == "vsa" ? 7.0 : 8.5);
    const int count = args.patch_count > 0
                          ? args.patch_count
                          : std::clamp(static_cast<int>(std::lround(area / (kPi * radius * radius))), 8, 200);
    progress.update(0.3, ("initial patches (" + method + ")").c_str());
    PatchLayout layout;
    if (method == "vsa") {
      VsaOptions o;
      o.proxies = count;
      o.seed = args.seed;
      layout = vsa_patches(sim, o);
    } else if (method == "field") {
      // Cells grown under the L∞ metric of the surface's cross-field (curvature-aligned, as the
      // quad layout of thesis §4.2.1 / Fig. 4.7).
      VoronoiOptions o;
      o.patches = count;
      o.seed = args.seed;
      const CrossField field = compute_cross_field(sim, topology);
      const HeatGeodesicSolver geodesic(sim);
      layout = field_patches(sim, topology, geodesic, field.directions, o);
    } else {
      VoronoiOptions o;
      o.patches = count;
      o.seed = args.seed;
      layout = voronoi_patches(sim, o);
    }
    *before_merge = layout.patches;
    return merge_by_normals(sim, topology, layout, kPi / 16);
  };

  // The mold's outer surface and vents depend on the object alone: built on a thread of their
  // own while the cuts are optimized (the simulations leave part of the two cores idle).
  MoldOptions mold_options;
  mold_options.thickness_mm = thickness;
  mold_options.cut_gap_mm = gap;
  mold_options.vents.shaking_angle_deg = args.shaking_angle_deg;
  std::future<MoldSolid> mold_base =
      std::async(std::launch::async, [&object, mold_options] { return build_mold_base(object, mold_options); });

  // Greedy cut removal by simulated extraction.
  const CastObject cast(sim);
  CutOptimizerResult best;
  PatchLayout initial;
  int initial_patches = 0;
  std::string method_used;
  CutLayout cuts;
  Json attempts = Json::array();
  int all_simulations = 0;  // over every attempt; stats.simulations counts the one kept
  {
    auto stage = report.stage("cuts", &progress);
    CutOptimizerOptions o;
    o.max_stretch = args.max_stretch;
    // A greedy run that ends in several pieces goes on with its kept cuts split into segments of
    // D/10, then D/20, so that part of a border can go and the rest stay as a slit (armadillo:
    // 2 pieces → 1). With several methods only the best attempt is refined, after the others:
    // on ChineseDragon-10kv refining all three attempts took 255 s of 270.
    const double segment_mm = diagonal / 10.0;
    o.segment_length_mm = methods.size() == 1 ? segment_mm : 0.0;
    o.on_progress = [&progress](double f, const std::string& what) { progress.update(f, what.c_str()); };
    // One row of patch_attempts per optimizer run; its simulations join the total.
    const auto record = [&](const std::string& method, int before_merge, int merged, const CutOptimizerResult& r) {
      all_simulations += r.simulations;
      Json row = {{"patches", method},
                  {"initial_patches", before_merge},
                  {"merged_patches", merged},
                  {"initial_feasible", r.initial_feasible},
                  {"simulations", r.simulations}};
      if (r.initial_feasible) {
        row["final_pieces"] = r.pieces.patches;
        row["refinements"] = r.refinements;
        row["cut_length_mm"] = cut_length(r.cuts, r.kept);
        row["max_stretch"] = r.max_stretch;
      } else {
        row["initial_worst_stretch"] = r.initial_worst_stretch;
      }
      attempts.push_back(std::move(row));
    };
    bool found = false;
    double least_worst = std::numeric_limits<double>::infinity();
    // Fewer pieces, then a shorter cut.
    const auto better = [&](const CutOptimizerResult& r) {
      return !found || r.pieces.patches < best.pieces.patches ||
             (r.pieces.patches == best.pieces.patches && cut_length(r.cuts, r.kept) < cut_length(best.cuts, best.kept));
    };
    for (const std::string& method : methods) {
      int before_merge = 0;
      PatchLayout layout = initial_layout(method, &before_merge);
      CutOptimizerResult result = optimize_cuts(cast, sim, topology, layout, o);
      record(method, before_merge, layout.patches, result);
      if (!result.initial_feasible) {
        least_worst = std::min(least_worst, result.initial_worst_stretch);
        continue;
      }
      if (better(result)) {
        best = std::move(result);
        initial = std::move(layout);
        initial_patches = before_merge;
        method_used = method;
        found = true;
      }
      if (best.pieces.patches == 1) break;
    }
    if (found && best.pieces.patches > 1 && o.segment_length_mm == 0.0) {
      o.segment_length_mm = segment_mm;
      CutOptimizerResult result = optimize_cuts(cast, sim, topology, initial, o);
      record(method_used, initial_patches, initial.patches, result);
      if (better(result)) best = std::move(result);
    }
    if (!found)
      throw InfeasibleError(args.mesh + ": even the initial patches cannot be peeled off under --max-stretch " +
                            std::to_string(args.max_stretch) + " (smallest max stretch reached " +
                            std::to_string(least_worst) + ")");
    cuts = best.cuts;
  }
  report.results()["patch_attempts"] = attempts;

  // Cut polylines on the object's surface (the sim mesh lies on it up to the remesh error:
  // project back).
  std::vector<std::vector<Vec3>> cut_lines;
  double cut_length_mm = 0.0;
  {
    const SpatialIndex index(object);
    for (size_t k = 0; k < cuts.polylines.size(); ++k) {
      if (!best.kept[k]) continue;
      std::vector<Vec3> line;
      for (int v : cuts.polylines[k].vertices) line.push_back(index.closest_point(sim.positions[v]).point);
      cut_length_mm += cuts.polylines[k].length_mm;
      cut_lines.push_back(std::move(line));
    }
  }

  MoldSolid mold;
  {
    auto stage = report.stage("mold", &progress);
    mold = build_mold_solid(object, cut_lines, mold_options, mold_base.get());
  }

  {
    auto stage = report.stage("write", &progress);
    const Mesh casting = mold.solid_in_casting_orientation();
    write_mesh(casting, dir.file("mold.stl"));
    write_3mf(casting, dir.file("mold.3mf"));
    // cuts.obj: the kept cut polylines (on the object, casting orientation), as OBJ lines.
    {
      std::string text = "# fabkit flexmold cut polylines (mm, casting orientation)\n";
      int base = 1;
      for (const auto& line : cut_lines) {
        for (const Vec3& p : line) {
          const Vec3 q = mold.casting_rotation * p;
          char buf[96];
          std::snprintf(buf, sizeof buf, "v %.6f %.6f %.6f\n", q.x(), q.y(), q.z());
          text += buf;
        }
        text += "l";
        for (size_t i = 0; i < line.size(); ++i) text += " " + std::to_string(base + static_cast<int>(i));
        text += "\n";
        base += static_cast<int>(line.size());
      }
      std::FILE* f = std::fopen(dir.file("cuts.obj").c_str(), "wb");
      if (!f || std::fwrite(text.data(), 1, text.size(), f) != text.size() || std::fclose(f) != 0)
        throw InputError(dir.file("cuts.obj") + ": cannot write");
    }
    // preview.glb: the simulation surface coloured by final piece, a copy as the stretch heat map
    // (blue 1 → red at --max-stretch), the cut lines, and the mold shell.
    GlbScene scene;
    GlbScene::Part pieces{sim, {}, {}, {0.8f, 0.8f, 0.8f}, "pieces"};
    for (int f = 0; f < sim.num_faces(); ++f) {
      const float hue = static_cast<float>(best.pieces.face_patch[f] % 12) / 12.0f;
      pieces.face_colors.push_back({0.5f + 0.5f * std::cos(6.2832f * hue), 0.5f + 0.5f * std::cos(6.2832f * (hue + 0.33f)),
                                    0.5f + 0.5f * std::cos(6.2832f * (hue + 0.67f))});
    }
    scene.parts.push_back(std::move(pieces));
    Mesh shifted = sim;
    for (Vec3& p : shifted.positions) p.x() += 1.2 * (hi - lo).x();
    GlbScene::Part stretch{shifted, {}, {}, {0.8f, 0.8f, 0.8f}, "max stretch"};
    for (int f = 0; f < sim.num_faces(); ++f)
      stretch.face_colors.push_back(heat((best.face_max_stretch[f] - 1.0) / (args.max_stretch - 1.0)));
    scene.parts.push_back(std::move(stretch));
    GlbScene::Lines lines;
    lines.polylines = cut_lines;
    lines.name = "cuts";
    scene.lines.push_back(std::move(lines));
    write_glb(scene, dir.file("preview.glb"));
  }

  Json stats;
  stats["patches_method"] = method_used;
  stats["patch_attempts"] = attempts.size();
  stats["initial_patches"] = initial_patches;
  stats["merged_patches"] = initial.patches;
  stats["subdivided_patches"] = best.subdivided.size();
  stats["final_pieces"] = best.pieces.patches;
  stats["cut_length_mm"] = cut_length_mm;
  stats["cut_length_over_diagonal"] = cut_length_mm / diagonal;
  stats["max_stretch"] = best.max_stretch;
  stats["air_vents"] = mold.stats.air_vents;
  stats["simulations"] = best.simulations;
  stats["simulations_aborted"] = best.simulations_aborted;
  stats["simulations_stuck"] = best.simulations_stuck;
  stats["simulation_steps"] = best.simulation_steps;
  stats["simulation_vertex_steps"] = best.simulation_vertex_steps;
  stats["simulation_seconds"] = best.simulation_seconds;
  stats["removals"] = best.removals;
  stats["refinements"] = best.refinements;
  stats["simulations_all_attempts"] = all_simulations;
  stats["kept_cuts"] = {{"closed_piece", best.kept_closed}, {"stuck", best.kept_stuck},
                        {"over_max_stretch", best.kept_over_stretch}};
  stats["cast_volume_ml"] = mold.stats.cast_volume_ml;
  stats["mold_volume_ml"] = mold.stats.mold_volume_ml;
  stats["inner_surface_hausdorff_mm"] = mold.stats.inner_surface_hausdorff_mm;
  stats["dropped_fragments"] = mold.stats.dropped_fragments;
  stats["flat_cut_pieces"] = mold.stats.flat_cut_pieces;
  stats["boolean_retries"] = mold.stats.boolean_retries;
  stats["blind_cut_sections"] = mold.stats.blind_cut_sections;
  stats["slab_cut_sections"] = mold.stats.slab_cut_sections;
  stats["mold_seconds"] = {{"offset", mold.stats.seconds_offset},     {"vents", mold.stats.seconds_vents},
                           {"prisms", mold.stats.seconds_prisms},     {"booleans", mold.stats.seconds_booleans},
                           {"check", mold.stats.seconds_check}};
  stats["repair_hausdorff_mm"] = repair.hausdorff_mm;
  Json history = Json::array();
  for (const auto& h : best.history) history.push_back({{"removals", h[0]}, {"cut_length_mm", h[1]}, {"max_stretch", h[2]}});
  // Shortcomings the user must know about: on stderr and in report.json `warnings`.
  Json warnings = Json::array();
  if (best.pieces.patches > 1)
    warnings.push_back(std::to_string(best.pieces.patches) + " pieces: removing any of the " +
                       std::to_string(best.kept_closed + best.kept_stuck + best.kept_over_stretch) +
                       " remaining cuts leaves a piece above --max-stretch (" + std::to_string(best.kept_over_stretch) +
                       "), stuck (" + std::to_string(best.kept_stuck) + ") or closed (" + std::to_string(best.kept_closed) + ")");
  if (mold.stats.inner_surface_hausdorff_mm > 0.05) {
    // Where, in the frame of mold.stl and cuts.obj (casting orientation), so it can be inspected.
    const Vec3 at = mold.casting_rotation * mold.stats.hausdorff_at;
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "the cavity wall departs up to %.2f mm from the object away from the cuts, at "
                  "(%.1f, %.1f, %.1f) mm in mold.stl",
                  mold.stats.inner_surface_hausdorff_mm, at.x(), at.y(), at.z());
    warnings.push_back(std::string(buf));
  }
  report.results()["warnings"] = warnings;
  report.results()["stats"] = stats;
  report.results()["cut_history"] = history;
  report.write(dir.file("report.json"));
  dir.commit();
  std::string warning;
  for (const auto& w : warnings) warning += " — WARNING: " + w.get<std::string>();
  progress.message(std::to_string(best.pieces.patches) + " piece(s), cut " + std::to_string(std::lround(cut_length_mm)) +
                   " mm, max stretch " + std::to_string(best.max_stretch) + ", " + std::to_string(mold.stats.air_vents) +
                   " vent(s)" + warning + "; wrote " + args.out + "/{mold.stl, mold.3mf, cuts.obj, preview.glb, report.json}");
  return 0;
}

}  // namespace

void add_flexmold_command(CLI::App& app, const GlobalOptions& global, Action& action) {
  auto args = std::make_shared<FlexmoldArgs>();
  CLI::App* cmd = app.add_subcommand("flexmold", "One-piece flexible mold with cuts placed by simulated extraction (chapter 4)");
  cmd->add_option("mesh", args->mesh, "Input mesh (.off .obj .ply .stl), closed")->required();
  cmd->add_option("-o,--output", args->out, "Output folder: mold.stl, mold.3mf, cuts.obj, preview.glb, report.json")
      ->required();
  cmd->add_option("--size", args->size, "Largest extent of the cast")->capture_default_str();
  cmd->add_option("--thickness", args->thickness, "Mold shell thickness")->capture_default_str();
  cmd->add_option("--gap", args->gap, "Cut gap at the inner surface (printing tolerance)")->capture_default_str();
  cmd->add_option("--max-stretch", args->max_stretch, "Largest principal stretch allowed while peeling (TPU)")
      ->capture_default_str();
  cmd->add_option("--patches", args->patches, "Initial decomposition (auto: vsa, then voronoi, then field until one piece)")
      ->check(CLI::IsMember({"auto", "vsa", "voronoi", "field"}))
      ->capture_default_str();
  cmd->add_option("--resolution", args->resolution, "Simulation mesh: edges per bounding-box diagonal")
      ->capture_default_str();
  cmd->add_option("--patch-count", args->patch_count, "Initial patches (0: from the area)")->capture_default_str();
  cmd->add_option("--shaking-angle", args->shaking_angle_deg, "Tilt (degrees) allowed to drain air while casting")
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "Seed of the initial layout")->capture_default_str();
  cmd->add_option("--repair", args->repair, "auto: repair broken input; off: refuse it")->capture_default_str();
  cmd->callback([args, &global, &action] { action = [args, &global] { return run_flexmold(*args, global); }; });
}

}  // namespace fabkit::cli
