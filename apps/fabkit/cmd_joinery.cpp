// `fabkit joinery MESH -o OUT`: a mesh becomes interlocking flat pieces on laser-cutter sheets
// with an assembly order (thesis chapter 3): the field-aligned method (§3.4–3.6, default) or the
// axis-aligned baseline (`--method waffle`, thesis Fig. 3.2a), through the same insertion
// planning, slit, label, kerf, sheet and output code. Every piece is one assembly step.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "commands.h"
#include "core/error.h"
#include "core/io/mesh_io.h"
#include "core/output.h"
#include "core/repair.h"
#include "core/units.h"
#include "core/validate.h"
#include "core/field/cross_field.h"
#include "core/geodesic.h"
#include "joinery/assembly.h"
#include "joinery/assembly_html.h"
#include "joinery/field_structure.h"
#include "joinery/regularize.h"
#include "joinery/sheets.h"
#include "joinery/slices.h"

namespace fabkit::cli {

namespace {

struct JoineryArgs {
  std::string mesh;
  std::string out;
  std::string size = "400mm";
  std::string thickness = "3mm";
  std::string kerf = "0.15mm";
  std::string sheet = "600x400mm";
  std::string spacing = "3mm";
  double radius = 0.05;
  std::string depth;  // default: half the sampling radius, at least 4 thicknesses
  double delta_deg = 10.0;
  std::uint64_t seed = 1;
  std::string method = "field";
  std::string repair = "auto";
  std::string field;                 // user cross-field file (fabkit field output)
  // Global regularization (§3.4.5): off by default — on hand it evens the intersection spacing
  // (CV 0.39 → 0.35) but the structure built from the moved traces came out worse (issue 4 note).
  std::string regularize = "off";
  // Also accept slices locked in triangles / four-cycles (§3.4.3): more slices, but on hand more
  // of them end over 45° of divergence (issue 4 note), so off by default.
  bool rigid = false;
  std::vector<int> sinks, splits;    // 1-based slice numbers (assembly.json "slice")
};

// "600x400mm" → {600, 400} (unit applies to both).
std::array<double, 2> parse_sheet(const std::string& text) {
  const auto x = text.find('x');
  if (x == std::string::npos || x == 0) throw InputError("--sheet: expected WxH with a unit, e.g. 600x400mm");
  std::string w = text.substr(0, x), h = text.substr(x + 1);
  std::string unit;
  while (!h.empty() && std::isalpha(static_cast<unsigned char>(h.back()))) {
    unit.insert(unit.begin(), h.back());
    h.pop_back();
  }
  if (unit.empty()) unit = "mm";
  const double wm = length_option(w + unit, "--sheet"), hm = length_option(h + unit, "--sheet");
  if (!(wm > 0 && hm > 0)) throw InputError("--sheet: both sides must be positive");
  return {wm, hm};
}

Json vec_json(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

int run_joinery(const JoineryArgs& args, const GlobalOptions& global) {
  using namespace joinery;
  Report report("joinery", global.argc, global.argv);
  Progress progress(global.quiet);
  OutputDir dir(args.out);
  const double thickness = length_option(args.thickness, "--thickness");
  const double kerf = length_option(args.kerf, "--kerf");
  const double part_spacing = length_option(args.spacing, "--spacing");
  const auto sheet_size = parse_sheet(args.sheet);
  if (!(thickness > 0)) throw InputError("--thickness: must be positive");
  if (!(kerf >= 0) || kerf >= thickness) throw InputError("--kerf: must lie in [0, thickness)");
  if (!(args.radius > 0 && args.radius <= 0.5)) throw InputError("--radius: must lie in (0, 0.5]");
  const RepairMode mode = parse_repair_mode(args.repair);
  for (const auto& [k, v] : std::initializer_list<std::pair<const char*, Json>>{
           {"method", args.method}, {"size", args.size}, {"thickness_mm", thickness}, {"kerf_mm", kerf},
           {"sheet_mm", {sheet_size[0], sheet_size[1]}}, {"spacing_mm", part_spacing}, {"radius", args.radius},
           {"repair", args.repair}})
    report.parameters()[k] = v;

  RepairSummary repair;
  Mesh mesh = prepare_one_component(read_input(args.mesh, args.size, report, progress), args.mesh, mode,
                                    "joinery builds one connected structure (split the model first)", report,
                                    progress, repair);

  // Pieces and joints.
  Structure structure;
  std::vector<int> order;  // assembly order of piece ids
  Json method_stats;
  int n_sources = 0;
  {
    auto stage = report.stage("slices", &progress);
    Vec3 lo = mesh.positions[0], hi = lo;
    for (const Vec3& p : mesh.positions) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const double diagonal = (hi - lo).norm();
    const double r = args.radius * diagonal;
    if (r < thickness * 2)
      throw InputError("--radius: slices " + std::to_string(r) + " mm apart are closer than twice the sheet thickness");
    if ((hi - lo).x() / r + (hi - lo).y() / r > 400)
      throw InputError("--radius: " + std::to_string(args.radius) + " would make more than 400 slices");
    report.parameters()["radius_mm"] = r;
    if (args.method == "waffle") {
      if (!args.field.empty() || !args.sinks.empty() || !args.splits.empty())
        throw InputError("--field, --sink and --split apply to --method field only");
      WaffleOptions w;
      w.thickness_mm = thickness;
      w.spacing_mm = r;
      w.min_joint_mm = 2.0 * thickness;
      structure = explode_pieces(waffle_structure(mesh, w));
      // The x pieces stand first (slits open upwards), then the y pieces are lowered onto them.
      for (int pass = 0; pass < 2; ++pass)
        for (Slice& sl : structure.slices)
          if ((std::abs(sl.plane.normal().x()) > 0.5) == (pass == 0)) {
            order.push_back(sl.id);
            if (pass == 1) sl.insertion = -Vec3::UnitZ();
          }
    } else {
      const double depth = args.depth.empty() ? std::max(0.5 * r, 4.0 * thickness) : length_option(args.depth, "--depth");
      if (!(depth > thickness)) throw InputError("--depth: must be larger than --thickness");
      report.parameters()["depth_mm"] = depth;
      const Topology topology = build_topology(mesh);
      std::vector<Vec3> directions;
      if (!args.field.empty()) {
        directions = read_field(args.field, mesh);
        report.parameters()["field"] = args.field;
      } else {
        progress.update(0.05, "cross-field");
        directions = compute_cross_field(mesh, topology).directions;
      }
      progress.update(0.2, "geodesics");
      const HeatGeodesicSolver geodesic(mesh);
      SamplingOptions so;
      so.radius_mm = r;
      so.delta_rad = args.delta_deg * 3.14159265358979323846 / 180.0;
      so.trace.max_plane_distance_mm = 0.01 * diagonal;
      so.face_stride = std::max(1, mesh.num_faces() / 3000);
      so.rigid_substructures = args.rigid;
      progress.update(0.3, "sampling");
      const auto t0 = std::chrono::steady_clock::now();
      Sampling sampling = sample_traces(mesh, topology, directions, geodesic, so);
      double mean_edge = 0.0;
      for (const auto& e : topology.edges) mean_edge += (mesh.positions[e[0]] - mesh.positions[e[1]]).norm();
      mean_edge /= std::max<size_t>(1, topology.edges.size());
      progress.update(0.6, "global regularization");
      RegularizeOptions ro;
      ro.radius_mm = r;
      ro.crossing_tol_mm = std::max(mean_edge, 1e-6);
      const RegularizeResult reg =
          args.regularize == "on" ? regularize_traces(mesh, topology, sampling, ro, &geodesic) : RegularizeResult{};
      const auto t1 = std::chrono::steady_clock::now();
      progress.update(0.7, "splits and slice graph");
      FieldStructureOptions fo;
      fo.depth_mm = depth;
      fo.thickness_mm = thickness;
      fo.min_joint_mm = 0.5;  // every real crossing gets its slits (shorter ones would jam)
      fo.graph.sinks.seed = args.seed;
      for (int id : args.sinks) fo.sinks.push_back(id - 1);
      for (int id : args.splits) fo.splits.push_back(id - 1);
      FieldStructure fs = build_field_structure(mesh, topology, sampling, fo, 2.0 * mean_edge);
      const auto t2 = std::chrono::steady_clock::now();
      if (fs.order.empty()) throw InfeasibleError(args.mesh + ": the slice graph has a cycle: no assembly order exists");
      structure = std::move(fs.structure);
      order = fs.order;
      n_sources = static_cast<int>(sampling.traces.size());
      const auto seconds = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
      method_stats = {{"candidates", sampling.candidates},
                      {"traces", sampling.traces.size()},
                      {"stable_by_perfect_fit", sampling.stable_by_fit},
                      {"stable_by_triangle", sampling.stable_by_triangle},
                      {"stable_by_four_cycle", sampling.stable_by_four_cycle},
                      {"regularization_moves", reg.moves},
                      {"regularization_refused", reg.refused},
                      {"intersection_spacing_cv_before", reg.spacing_cv_before},
                      {"intersection_spacing_cv_after", reg.spacing_cv_after},
                      {"perfect_fits_before", fs.perfect_fits_before},
                      {"perfect_fits_after", fs.perfect_fits_after},
                      {"divergence_over_45_before", fs.over_45_before},
                      {"divergence_over_45_after", fs.over_45_after},
                      {"improper_intersections_removed", fs.improper_removed},
                      {"oblique_crossings_removed", fs.oblique_removed},
                      {"double_intersections_removed", fs.double_removed},
                      {"improper_intersections_left", fs.improper_left},
                      {"double_intersections_left", fs.double_left},
                      {"divergence_splits", fs.divergence_splits},
                      {"user_splits", fs.user_splits},
                      {"pieces_dropped", fs.dropped_pieces},
                      {"isoperimetric_number", fs.isoperimetric_number},
                      {"isoperimetric_exact", fs.isoperimetric_exact},
                      {"isoperimetric_lower_bound", fs.isoperimetric_lower_bound},
                      {"intersection_graph_nodes", fs.intersection_nodes},
                      {"intersection_graph_arcs", fs.intersection_arcs},
                      {"sinks", std::count(fs.sink.begin(), fs.sink.end(), 1)},
                      {"seconds_sampling", seconds(t0, t1)},
                      {"seconds_structure", seconds(t1, t2)}};
    }
  }
  if (structure.slices.empty()) throw InfeasibleError(args.mesh + ": no slice plane meets the solid");
  if (args.method == "waffle") {
    std::vector<char> seen;
    for (const Slice& sl : structure.slices) {
      if (sl.source >= static_cast<int>(seen.size())) seen.resize(sl.source + 1, 0);
      seen[sl.source] = 1;
    }
    n_sources = static_cast<int>(std::count(seen.begin(), seen.end(), 1));
  }

  // Insertion directions, slit orientation and the sweep check of every insertion.
  InsertionPlan plan;
  CutApartSplit cut_apart;
  {
    auto stage = report.stage("insertions", &progress);
    plan = plan_insertions_reordering(structure, order, thickness, 4);
    // Pieces that their slits cut apart become one piece per part, and the insertions are planned
    // again (the parts have fewer joints, so their slits widen less).
    for (int round = 0; round < 3; ++round) {
      const CutApartSplit split = split_cut_apart_pieces(structure, order, thickness, 2 * thickness * thickness);
      if (split.split == 0) break;
      cut_apart.split += split.split;
      cut_apart.dropped += split.dropped;
      plan = plan_insertions_reordering(structure, order, thickness, 4);
    }
  }
  const int n_pieces = static_cast<int>(structure.slices.size());
  std::vector<int> step_of(n_pieces, 0);
  for (size_t k = 0; k < order.size(); ++k) step_of[order[k]] = static_cast<int>(k) + 1;
  // Connectivity of the pieces (joints join them).
  std::vector<int> comp(n_pieces);
  std::iota(comp.begin(), comp.end(), 0);
  const auto find = [&comp](int x) {
    while (comp[x] != x) x = comp[x] = comp[comp[x]];
    return x;
  };
  for (const Joint& j : structure.joints) comp[find(j.a)] = find(j.b);
  int components = 0;
  for (int i = 0; i < n_pieces; ++i) components += find(i) == i;

  // Parts: every piece with its slits, labelled with its step number; each slit with its mate's.
  std::vector<Part> parts(n_pieces);
  std::vector<Polygons2> regions;
  int unlabelled = 0, labelled_slits = 0, floating_pieces = 0, broken_pieces = 0;
  double cut_length = 0.0;
  SlitMargin margin;
  {
    auto stage = report.stage("parts", &progress);
    regions = slit_regions(structure, thickness);
    margin = slit_margin(structure, regions, thickness);
    for (int s = 0; s < n_pieces; ++s) {
      Part& part = parts[s];
      part.id = s;
      part.name = std::to_string(step_of[s]);
      part.cut = regions[s];
      broken_pieces += region_pieces(part.cut).size() != 1;
      if (!add_label(part, part.name)) ++unlabelled;
      bool has_joint = false;
      const Slice& slice = structure.slices[s];
      // Mate numbers beside the closed end of each slit.
      for (const Joint& j : structure.joints) {
        if (j.a != s && j.b != s) continue;
        has_joint = true;
        const Vec2 m = slice.plane.to_2d(j.middle());
        const double sign = j.a == s ? 1.0 : -1.0;
        const Vec2 dir = sign * Vec2(j.direction.dot(slice.plane.u), j.direction.dot(slice.plane.v)).normalized();
        const Vec2 side(-dir.y(), dir.x());
        const std::string text = std::to_string(step_of[j.a == s ? j.b : j.a]);
        bool placed = false;
        // Text along the slit (up = away from it) beside its closed end on either side, or on
        // its axis behind the closed end; smaller if it does not fit.
        const double w = 0.5 * slit_width(j.angle_rad, thickness) + 1.0;
        for (double h = std::min(4.0, std::max(2.0, 0.3 * j.length())); h >= 1.5 && !placed; h *= 0.75) {
          const Vec2 extent = text_extent(text, h);
          const Vec2 candidates[] = {m + w * side, m - (w + extent.y()) * side,
                                     m - extent.x() * dir + w * side, m - extent.x() * dir - (w + extent.y()) * side,
                                     m - (extent.x() + 1.0) * dir - 0.5 * extent.y() * side};
          for (const Vec2& origin : candidates) {
            Polygons2 box = {{origin, origin + extent.x() * dir, origin + extent.x() * dir + extent.y() * side,
                              origin + extent.y() * side}};
            if (signed_area(box) < 0) std::reverse(box[0].begin(), box[0].end());
            if (std::abs(signed_area(polygon_difference(box, part.cut))) > 1e-6) continue;
            for (auto& stroke : stroke_text(text, h, origin, std::atan2(dir.y(), dir.x())))
              part.engrave.push_back(std::move(stroke));
            placed = true;
            break;
          }
        }
        if (placed) ++labelled_slits;
      }
      if (!has_joint) ++floating_pieces;
      for (const Polygon2& ring : part.cut)
        for (size_t i = 0; i < ring.size(); ++i) cut_length += (ring[(i + 1) % ring.size()] - ring[i]).norm();
      part.cut = kerf_compensate(part.cut, kerf);
    }
  }

  // Sheets.
  SheetOptions sheet;
  sheet.width_mm = sheet_size[0];
  sheet.height_mm = sheet_size[1];
  sheet.spacing_mm = part_spacing;
  Packing packing;
  {
    auto stage = report.stage("sheets", &progress);
    packing = pack_parts(parts, sheet);
    for (int k = 0; k < packing.sheets; ++k) {
      char name[64];
      std::snprintf(name, sizeof name, "sheets/sheet-%02d", k + 1);
      write_sheet_svg(dir.file(std::string(name) + ".svg"), parts, packing, k, sheet);
      write_sheet_dxf(dir.file(std::string(name) + ".dxf"), parts, packing, k, sheet);
    }
  }

  // Assembly and preview.
  {
    auto stage = report.stage("write", &progress);
    const auto colour = [n_pieces](int s) {
      const float hue = static_cast<float>(s) / static_cast<float>(std::max(1, n_pieces));
      return std::array<float, 3>{0.5f + 0.5f * std::cos(6.2832f * hue), 0.5f + 0.5f * std::cos(6.2832f * (hue + 0.33f)),
                                  0.5f + 0.5f * std::cos(6.2832f * (hue + 0.67f))};
    };
    Json steps = Json::array();
    std::vector<AssemblyPieceView> views(n_pieces);
    std::vector<AssemblyStepView> step_views;
    for (int s = 0; s < n_pieces; ++s)
      views[s] = {structure.slices[s].plane, regions[s], parts[s].name, packing.placements[s].sheet + 1, colour(s)};
    for (int s : order) {
      const Slice& slice = structure.slices[s];
      Json mate_steps = Json::array(), onto = Json::array();
      AssemblyStepView view;
      view.piece = s;
      view.direction = slice.insertion;
      for (const Joint& j : structure.joints) {
        if (j.a == s) {
          onto.push_back(step_of[j.b]);
          view.onto.push_back(parts[j.b].name);
        }
        if (j.a == s || j.b == s) mate_steps.push_back(step_of[j.a == s ? j.b : j.a]);
      }
      std::string how;
      if (slice.insertion.isZero())
        how = onto.empty() ? "place it (the next pieces plug onto it)" : "place it";
      else if (args.method == "waffle" && slice.insertion.normalized().z() < -0.9999)
        how = "lower it from above onto the standing pieces (slits open downwards)";
      else if (args.method == "waffle" && slice.insertion.normalized().z() > 0.9999)
        how = "raise it from below onto the standing pieces (slits open upwards)";
      else
        how = "slide it onto the listed steps along insertion_direction";
      if (args.method == "waffle" && slice.insertion.isZero()) how = "stand it upright in place (slits open upwards)";
      view.note = how;
      step_views.push_back(view);
      steps.push_back({{"step", step_of[s]},
                       {"piece", parts[s].name},
                       {"slice", slice.source + 1},
                       {"sheet", packing.placements[s].sheet + 1},
                       {"plane_origin_mm", vec_json(slice.plane.origin)},
                       {"plane_normal", vec_json(slice.plane.normal())},
                       {"insertion", how},
                       {"insertion_direction", vec_json(slice.insertion)},
                       {"plugs_onto", onto},
                       {"mates", mate_steps}});
    }
    Json assembly = {{"method", args.method}, {"steps", steps}};
    {
      const std::string text = assembly.dump(2);
      std::FILE* f = std::fopen(dir.file("assembly.json").c_str(), "wb");
      if (!f || std::fwrite(text.data(), 1, text.size(), f) != text.size() || std::fclose(f) != 0)
        throw InputError(dir.file("assembly.json") + ": cannot write");
    }
    write_assembly_html(dir.file("assembly.html"), views, step_views,
                        "fabkit joinery: " + args.mesh + " (" + args.method + ")");
    // structure.glb: the input in grey and every piece's outline at ±τ/2 in its colour.
    GlbScene scene;
    scene.parts.push_back({mesh, {}, {}, {0.85f, 0.85f, 0.85f}, "input"});
    for (int s = 0; s < n_pieces; ++s) {
      GlbScene::Lines lines;
      const auto c = colour(s);
      lines.color = {c[0], c[1], c[2]};
      const Slice& slice = structure.slices[s];
      for (double side : {-0.5, 0.5})
        for (const Polygon2& ring : regions[s]) {
          std::vector<Vec3> loop;
          for (const Vec2& p : ring) loop.push_back(slice.plane.to_3d(p) + side * thickness * slice.plane.normal());
          if (!loop.empty()) loop.push_back(loop.front());
          lines.polylines.push_back(std::move(loop));
        }
      scene.lines.push_back(std::move(lines));
    }
    write_glb(scene, dir.file("structure.glb"));
  }

  Json stats;
  stats["method"] = args.method;
  stats["slices"] = n_sources;
  stats["pieces"] = n_pieces;
  stats["joints"] = structure.joints.size();
  stats["connected"] = components == 1;
  stats["components"] = components;
  stats["acyclic"] = true;  // an order exists (checked above for the field method)
  stats["blocked_insertions"] = plan.blocked;
  stats["collisions"] = plan.collisions.size();
  stats["reoriented_insertions"] = plan.reoriented;
  stats["reordered_insertions"] = plan.reordered;
  stats["clearance_cuts"] = plan.clearance_cuts;
  stats["min_slit_margin_mm"] = margin.min_margin_mm;
  stats["slits_measured"] = margin.slits;
  stats["widened_slits"] = margin.widened;
  stats["pieces_without_joint"] = floating_pieces;
  stats["pieces_cut_apart_by_slits"] = broken_pieces;
  stats["cut_apart_pieces_split"] = cut_apart.split;
  stats["cut_apart_parts_dropped"] = cut_apart.dropped;
  stats["sheets"] = packing.sheets;
  stats["sheet_usage"] = packing.usage;
  stats["cut_length_m"] = cut_length / 1000.0;
  stats["unlabelled_parts"] = unlabelled;
  stats["unlabelled_slits"] = static_cast<int>(2 * structure.joints.size()) - labelled_slits;
  {
    int fits = 0, over = 0;
    for (const Slice& sl : structure.slices) {
      std::vector<Vec3> segs;
      for (const Joint& j : structure.joints)
        if (j.a == sl.id) segs.push_back(j.direction);
      const double d = divergence(segs);
      fits += d <= 1e-9;
      over += d > 3.14159265358979323846 / 4 + 1e-12;
    }
    for (const auto& [k, v] : method_stats.items()) stats[k] = v;
    // Over the pieces as cut (after the splits of pieces cut apart by their slits).
    stats["perfect_fits_after"] = fits;
    stats["divergence_over_45_after"] = over;
  }
  report.results()["stats"] = stats;
  Json collisions = Json::array();
  for (const Collision& c : plan.collisions)
    collisions.push_back({{"step", c.step + 1}, {"piece", parts[c.piece].name}, {"hits", parts[c.other].name},
                          {"overlap_mm2", c.overlap_mm2}});
  report.results()["collisions"] = collisions;
  Json blocked = Json::array();
  for (const InsertionPlan::Blocked& b : plan.blocked_pieces)
    blocked.push_back({{"step", b.step + 1},
                       {"piece", parts[b.piece].name},
                       {"reason", b.cut_apart ? "slits cut it or a piece it plugs onto apart along every direction tried"
                                              : "collides along every direction tried (collisions)"}});
  report.results()["blocked"] = blocked;
  report.write(dir.file("report.json"));
  dir.commit();
  std::string warning;
  if (components != 1) warning += " — WARNING: " + std::to_string(components) + " separate groups of pieces";
  if (plan.blocked) warning += " — WARNING: " + std::to_string(plan.blocked) + " insertions blocked (report.json blocked, collisions)";
  progress.message(std::to_string(n_pieces) + " pieces from " + std::to_string(n_sources) + " slices, " +
                   std::to_string(structure.joints.size()) + " joints on " + std::to_string(packing.sheets) +
                   " sheet(s)" + warning + "; wrote " + args.out +
                   "/{sheets/, assembly.json, assembly.html, structure.glb, report.json}");
  return 0;
}

}  // namespace

void add_joinery_command(CLI::App& app, const GlobalOptions& global, Action& action) {
  auto args = std::make_shared<JoineryArgs>();
  CLI::App* cmd = app.add_subcommand("joinery", "Interlocking flat slices for a laser cutter, with assembly order (chapter 3)");
  cmd->add_option("mesh", args->mesh, "Input mesh (.off .obj .ply .stl)")->required();
  cmd->add_option("-o,--output", args->out, "Output folder: sheets/, assembly.json, structure.glb, report.json")
      ->required();
  cmd->add_option("--size", args->size, "Largest extent of the finished object")->capture_default_str();
  cmd->add_option("--thickness", args->thickness, "Sheet thickness")->capture_default_str();
  cmd->add_option("--kerf", args->kerf, "Laser kerf (cut paths are compensated by half of it)")->capture_default_str();
  cmd->add_option("--sheet", args->sheet, "Sheet size WxH")->capture_default_str();
  cmd->add_option("--spacing", args->spacing, "Least distance between parts on a sheet")->capture_default_str();
  cmd->add_option("--radius", args->radius, "Slice spacing as a fraction of the bounding-box diagonal")
      ->capture_default_str();
  cmd->add_option("--depth", args->depth, "Ribbon depth into the volume (field method; default max(r/2, 4τ))");
  cmd->add_option("--delta", args->delta_deg, "Perfect-fit tolerance δ in degrees")->capture_default_str();
  cmd->add_option("--seed", args->seed, "Seed of the sink-set search")->capture_default_str();
  cmd->add_option("--method", args->method,
                  "field: ribbons along the cross-field (thesis §3.4-3.6); waffle: axis-aligned slices (Fig. 3.2a)")
      ->check(CLI::IsMember({"field", "waffle"}))
      ->capture_default_str();
  cmd->add_option("--repair", args->repair, "auto: repair broken input; off: refuse it")->capture_default_str();
  cmd->add_option("--regularize", args->regularize, "Global regularization of the traces (thesis §3.4.5)")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  cmd->add_flag("--rigid-substructures", args->rigid,
               "Also accept slices locked in triangles or four-cycles of non-parallel joints (thesis §3.4.3)");
  cmd->add_option("--field", args->field, "Cross-field file (as written by `fabkit field`) instead of computing one");
  cmd->add_option("--sink", args->sinks, "Slices (numbers as in assembly.json \"slice\") that must be sinks")
      ->delimiter(',');
  cmd->add_option("--split", args->splits, "Slices to split once more (assembly.json \"slice\")")->delimiter(',');
  cmd->callback([args, &global, &action] { action = [args, &global] { return run_joinery(*args, global); }; });
}

}  // namespace fabkit::cli
