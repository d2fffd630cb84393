#include "joinery/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "core/error.h"
#include "core/field/cross_field.h"
#include "core/geodesic.h"
#include "core/union_find.h"
#include "joinery/field_structure.h"
#include "joinery/mate_labels.h"
#include "joinery/regularize.h"
#include "joinery/sheet_labels.h"
#include "joinery/slice_graph.h"

namespace fabkit::joinery {

Method parse_method(const std::string& text) {
  if (text == "field") return Method::kField;
  if (text == "waffle") return Method::kWaffle;
  throw InputError("--method: expected field or waffle, got \"" + text + "\"");
}

const char* method_name(Method method) { return method == Method::kWaffle ? "waffle" : "field"; }

void JoineryOptions::validate() const {
  if (!(size_mm >= 0) || !std::isfinite(size_mm)) throw InputError("--size: must be a positive length");
  if (!(thickness_mm > 0) || !std::isfinite(thickness_mm)) throw InputError("--thickness: must be positive");
  if (!(kerf_mm >= 0) || kerf_mm >= thickness_mm) throw InputError("--kerf: must lie in [0, thickness)");
  if (!(sheet_width_mm > 0 && sheet_height_mm > 0) || !std::isfinite(sheet_width_mm + sheet_height_mm))
    throw InputError("--sheet: both sides must be positive");
  if (!(spacing_mm > 0) || !std::isfinite(spacing_mm)) throw InputError("--spacing: must be positive");
  if (!(radius > 0 && radius <= 0.5)) throw InputError("--radius: must lie in (0, 0.5]");
  if (!(depth_mm >= 0) || !std::isfinite(depth_mm)) throw InputError("--depth: must be a positive length");
  if (depth_mm > 0 && !(depth_mm > thickness_mm)) throw InputError("--depth: must be larger than --thickness");
  if (!(delta_deg >= 0 && delta_deg <= 90)) throw InputError("--delta: must lie in [0, 90] degrees");
  if (method == Method::kWaffle && (!field_file.empty() || !sinks.empty() || !splits.empty()))
    throw InputError("--field, --sink and --split apply to --method field only");
}

bool plugs_onto_acyclic(const Structure& structure) {
  // Kahn's algorithm on a → b ("a plugs onto b"): acyclic iff every piece gets removed.
  const int n = static_cast<int>(structure.slices.size());
  std::vector<int> indegree(n, 0);
  std::vector<std::vector<int>> onto(n);
  for (const Joint& j : structure.joints) {
    if (j.a < 0 || j.a >= n || j.b < 0 || j.b >= n) continue;
    onto[j.a].push_back(j.b);
    ++indegree[j.b];
  }
  std::vector<int> ready;
  for (int i = 0; i < n; ++i)
    if (indegree[i] == 0) ready.push_back(i);
  int removed = 0;
  while (!ready.empty()) {
    const int v = ready.back();
    ready.pop_back();
    ++removed;
    for (int w : onto[v])
      if (--indegree[w] == 0) ready.push_back(w);
  }
  return removed == n;
}

namespace {

// The field method (§3.4–3.6): traces, sampling, optional regularization, splits, slice graph
// and order. Fills result.structure, result.order and the field stats.
void field_method(JoineryResult& result, const JoineryOptions& options, double diagonal, const StageLog& log) {
  const Mesh& mesh = result.mesh;
  const double r = result.radius_mm;
  const double thickness = options.thickness_mm;
  const double depth = options.depth_mm > 0 ? options.depth_mm : std::max(0.5 * r, 4.0 * thickness);
  if (!(depth > thickness)) throw InputError("--depth: must be larger than --thickness");
  result.depth_mm = depth;
  const Topology topology = build_topology(mesh);
  std::vector<Vec3> directions;
  if (!options.field_file.empty()) {
    directions = read_field(options.field_file, mesh);
  } else {
    log.update(0.05, "cross-field");
    directions = compute_cross_field(mesh, topology).directions;
  }
  log.update(0.2, "geodesics");
  const HeatGeodesicSolver geodesic(mesh);
  SamplingOptions so;
  so.radius_mm = r;
  so.delta_rad = options.delta_deg * std::numbers::pi / 180.0;
  so.trace.max_plane_distance_mm = 0.01 * diagonal;
  so.face_stride = std::max(1, mesh.num_faces() / 3000);
  so.rigid_substructures = options.rigid_substructures;
  log.update(0.3, "sampling");
  const auto t0 = std::chrono::steady_clock::now();
  Sampling sampling = sample_traces(mesh, topology, directions, geodesic, so);
  double mean_edge = 0.0;
  for (const auto& e : topology.edges) mean_edge += (mesh.positions[e[0]] - mesh.positions[e[1]]).norm();
  mean_edge /= std::max<size_t>(1, topology.edges.size());
  log.update(0.6, "global regularization");
  RegularizeOptions ro;
  ro.radius_mm = r;
  ro.crossing_tol_mm = std::max(mean_edge, 1e-6);
  const RegularizeResult reg =
      options.regularize ? regularize_traces(mesh, topology, sampling, ro, &geodesic) : RegularizeResult{};
  const double seconds_sampling = seconds_since(t0);
  const auto t1 = std::chrono::steady_clock::now();
  log.update(0.7, "splits and slice graph");
  FieldStructureOptions fo;
  fo.depth_mm = depth;
  fo.thickness_mm = thickness;
  fo.min_joint_mm = 0.5;  // every real crossing gets its slits (shorter ones would jam)
  fo.graph.sinks.seed = options.seed;
  for (int id : options.sinks) fo.sinks.push_back(id - 1);
  for (int id : options.splits) fo.splits.push_back(id - 1);
  FieldStructure fs = build_field_structure(mesh, topology, sampling, fo, 2.0 * mean_edge);
  const double seconds_structure = seconds_since(t1);
  if (fs.order.empty())
    throw InfeasibleError(options.input_name + ": the slice graph has a cycle: no assembly order exists");
  result.structure = std::move(fs.structure);
  result.order = fs.order;
  result.stats.slices = static_cast<int>(sampling.traces.size());
  FieldMethodStats f;
  f.candidates = sampling.candidates;
  f.traces = static_cast<int>(sampling.traces.size());
  f.stable_by_perfect_fit = sampling.stable_by_fit;
  f.stable_by_triangle = sampling.stable_by_triangle;
  f.stable_by_four_cycle = sampling.stable_by_four_cycle;
  f.regularization_moves = reg.moves;
  f.regularization_refused = reg.refused;
  f.intersection_spacing_cv_before = reg.spacing_cv_before;
  f.intersection_spacing_cv_after = reg.spacing_cv_after;
  f.perfect_fits_before = fs.perfect_fits_before;
  f.divergence_over_45_before = fs.over_45_before;
  f.improper_intersections_removed = fs.improper_removed;
  f.oblique_crossings_removed = fs.oblique_removed;
  f.double_intersections_removed = fs.double_removed;
  f.improper_intersections_left = fs.improper_left;
  f.double_intersections_left = fs.double_left;
  f.divergence_splits = fs.divergence_splits;
  f.user_splits = fs.user_splits;
  f.pieces_dropped = fs.dropped_pieces;
  f.isoperimetric_number = fs.isoperimetric_number;
  f.isoperimetric_exact = fs.isoperimetric_exact;
  f.isoperimetric_lower_bound = fs.isoperimetric_lower_bound;
  f.intersection_graph_nodes = fs.intersection_nodes;
  f.intersection_graph_arcs = fs.intersection_arcs;
  f.sinks = static_cast<int>(std::count(fs.sink.begin(), fs.sink.end(), 1));
  f.seconds_sampling = seconds_sampling;
  f.seconds_structure = seconds_structure;
  result.stats.field = f;
}

// The waffle baseline (Fig. 3.2a): x pieces stand first (slits open upwards), then the y pieces
// are lowered onto them.
void waffle_method(JoineryResult& result, const JoineryOptions& options) {
  WaffleOptions w;
  w.thickness_mm = options.thickness_mm;
  w.spacing_mm = result.radius_mm;
  w.min_joint_mm = 2.0 * options.thickness_mm;
  result.structure = explode_pieces(waffle_structure(result.mesh, w));
  for (int pass = 0; pass < 2; ++pass)
    for (Slice& sl : result.structure.slices)
      if ((std::abs(sl.plane.normal().x()) > 0.5) == (pass == 0)) {
        result.order.push_back(sl.id);
        if (pass == 1) sl.insertion = -Vec3::UnitZ();
      }
}

// What the maker does at one step (assembly.json "insertion", assembly.html).
std::string insertion_text(Method method, const Slice& slice, bool plugs_onto_any) {
  const bool waffle = method == Method::kWaffle;
  if (slice.insertion.isZero()) {
    if (waffle) return "stand it upright in place (slits open upwards)";
    return plugs_onto_any ? "place it" : "place it (the next pieces plug onto it)";
  }
  if (waffle && slice.insertion.normalized().z() < -0.9999)
    return "lower it from above onto the standing pieces (slits open downwards)";
  if (waffle && slice.insertion.normalized().z() > 0.9999)
    return "raise it from below onto the standing pieces (slits open upwards)";
  return "slide it onto the listed steps along insertion_direction";
}

}  // namespace

JoineryResult build(Mesh mesh, const JoineryOptions& options, const ProgressCallback& progress) {
  options.validate();
  StageLog log(progress);
  JoineryResult result;
  result.method = options.method;
  result.thickness_mm = options.thickness_mm;
  result.input_name = options.input_name;
  result.stats.method = options.method;
  const double thickness = options.thickness_mm;
  if (options.size_mm > 0) scale_to_size(mesh, options.size_mm);
  {
    auto stage = log.stage("validate");
    result.mesh = prepare_one_component(mesh, options.input_name, options.repair,
                                        "joinery builds one connected structure (split the model first)",
                                        &result.repair, log);
  }
  const Mesh& solid = result.mesh;

  // Pieces and joints.
  {
    auto stage = log.stage("slices");
    const BBox box = bounding_box(solid);
    const Vec3 lo = box.min, hi = box.max;
    const double diagonal = (hi - lo).norm();
    const double r = options.radius * diagonal;
    if (r < thickness * 2)
      throw InputError("--radius: slices " + std::to_string(r) + " mm apart are closer than twice the sheet thickness");
    if ((hi - lo).x() / r + (hi - lo).y() / r > 400)
      throw InputError("--radius: " + std::to_string(options.radius) + " would make more than 400 slices");
    result.radius_mm = r;
    if (options.method == Method::kWaffle) waffle_method(result, options);
    else field_method(result, options, diagonal, log);
  }
  Structure& structure = result.structure;
  std::vector<int>& order = result.order;
  if (structure.slices.empty()) throw InfeasibleError(options.input_name + ": no slice plane meets the solid");
  if (options.method == Method::kWaffle) {
    std::vector<char> seen;
    for (const Slice& sl : structure.slices) {
      if (sl.source >= static_cast<int>(seen.size())) seen.resize(sl.source + 1, 0);
      seen[sl.source] = 1;
    }
    result.stats.slices = static_cast<int>(std::count(seen.begin(), seen.end(), 1));
  }

  // Insertion directions, slit orientation and the sweep check of every insertion.
  CutApartSplit cut_apart;
  {
    auto stage = log.stage("insertions");
    result.plan = plan_insertions_reordering(structure, order, thickness, 4);
    // Pieces that their slits cut apart become one piece per part, and the insertions are planned
    // again (the parts have fewer joints, so their slits widen less).
    for (int round = 0; round < 3; ++round) {
      const CutApartSplit split = split_cut_apart_pieces(structure, order, thickness, 2 * thickness * thickness);
      if (split.split == 0) break;
      cut_apart.split += split.split;
      cut_apart.dropped += split.dropped;
      result.plan = plan_insertions_reordering(structure, order, thickness, 4);
    }
  }
  const int n_pieces = static_cast<int>(structure.slices.size());
  std::vector<int> step_of(n_pieces, 0);
  for (size_t k = 0; k < order.size(); ++k) step_of[order[k]] = static_cast<int>(k) + 1;
  UnionFind groups(n_pieces);
  for (const Joint& j : structure.joints) groups.unite(j.a, j.b);
  int components = 0;
  for (int i = 0; i < n_pieces; ++i) components += groups.find(i) == i;

  // Parts: every piece with its slits, labelled with its step number; each slit with its mate's.
  JoineryStats& stats = result.stats;
  int labelled_slits = 0;
  double cut_length = 0.0;
  SlitMargin margin;
  {
    auto stage = log.stage("parts");
    result.regions = slit_regions(structure, thickness);
    margin = slit_margin(structure, result.regions, thickness);
    result.parts.resize(n_pieces);
    for (int s = 0; s < n_pieces; ++s) {
      Part& part = result.parts[s];
      part.id = s;
      part.name = std::to_string(step_of[s]);
      part.cut = result.regions[s];
      stats.pieces_cut_apart_by_slits += region_pieces(part.cut).size() != 1;
      if (!add_label(part, part.name)) ++stats.unlabelled_parts;
      bool has_joint = false;
      labelled_slits += add_mate_labels(part, structure, s, step_of, thickness, &has_joint);
      if (!has_joint) ++stats.pieces_without_joint;
      for (const Polygon2& ring : part.cut)
        for (size_t i = 0; i < ring.size(); ++i) cut_length += (ring[(i + 1) % ring.size()] - ring[i]).norm();
      part.cut = kerf_compensate(part.cut, options.kerf_mm);
    }
  }

  // Sheets.
  result.sheet.width_mm = options.sheet_width_mm;
  result.sheet.height_mm = options.sheet_height_mm;
  result.sheet.spacing_mm = options.spacing_mm;
  {
    auto stage = log.stage("sheets");
    result.packing = pack_parts(result.parts, result.sheet);
  }

  // Assembly steps.
  for (int s : order) {
    AssemblyStep step;
    step.step = step_of[s];
    step.piece = s;
    for (const Joint& j : structure.joints) {
      if (j.a == s) step.plugs_onto.push_back(step_of[j.b]);
      if (j.a == s || j.b == s) step.mates.push_back(step_of[j.a == s ? j.b : j.a]);
    }
    step.how = insertion_text(options.method, structure.slices[s], !step.plugs_onto.empty());
    result.steps.push_back(std::move(step));
  }

  const InsertionPlan& plan = result.plan;
  stats.pieces = n_pieces;
  stats.joints = static_cast<int>(structure.joints.size());
  stats.components = components;
  stats.acyclic = plugs_onto_acyclic(structure);
  stats.blocked_insertions = plan.blocked;
  stats.collisions = static_cast<int>(plan.collisions.size());
  stats.reoriented_insertions = plan.reoriented;
  stats.reordered_insertions = plan.reordered;
  stats.clearance_cuts = plan.clearance_cuts;
  stats.min_slit_margin_mm = margin.min_margin_mm;
  stats.slits_measured = margin.slits;
  stats.widened_slits = margin.widened;
  stats.cut_apart_pieces_split = cut_apart.split;
  stats.cut_apart_parts_dropped = cut_apart.dropped;
  stats.sheets = result.packing.sheets;
  stats.sheet_usage = result.packing.usage;
  stats.cut_length_m = cut_length / 1000.0;
  stats.unlabelled_slits = static_cast<int>(2 * structure.joints.size()) - labelled_slits;
  for (const Slice& sl : structure.slices) {
    std::vector<Vec3> segs;
    for (const Joint& j : structure.joints)
      if (j.a == sl.id) segs.push_back(j.direction);
    const double d = divergence(segs);
    stats.perfect_fits_after += d <= 1e-9;
    stats.divergence_over_45_after += d > std::numbers::pi / 4 + 1e-12;
  }
  result.stages = log.times();
  return result;
}

Json JoineryStats::to_json() const {
  Json j;
  j["method"] = method_name(method);
  j["slices"] = slices;
  j["pieces"] = pieces;
  j["joints"] = joints;
  j["connected"] = connected();
  j["components"] = components;
  j["acyclic"] = acyclic;
  j["blocked_insertions"] = blocked_insertions;
  j["collisions"] = collisions;
  j["reoriented_insertions"] = reoriented_insertions;
  j["reordered_insertions"] = reordered_insertions;
  j["clearance_cuts"] = clearance_cuts;
  j["min_slit_margin_mm"] = min_slit_margin_mm;
  j["slits_measured"] = slits_measured;
  j["widened_slits"] = widened_slits;
  j["pieces_without_joint"] = pieces_without_joint;
  j["pieces_cut_apart_by_slits"] = pieces_cut_apart_by_slits;
  j["cut_apart_pieces_split"] = cut_apart_pieces_split;
  j["cut_apart_parts_dropped"] = cut_apart_parts_dropped;
  j["sheets"] = sheets;
  j["sheet_usage"] = sheet_usage;
  j["cut_length_m"] = cut_length_m;
  j["unlabelled_parts"] = unlabelled_parts;
  j["unlabelled_slits"] = unlabelled_slits;
  if (field) {
    const FieldMethodStats& f = *field;
    j["candidates"] = f.candidates;
    j["traces"] = f.traces;
    j["stable_by_perfect_fit"] = f.stable_by_perfect_fit;
    j["stable_by_triangle"] = f.stable_by_triangle;
    j["stable_by_four_cycle"] = f.stable_by_four_cycle;
    j["regularization_moves"] = f.regularization_moves;
    j["regularization_refused"] = f.regularization_refused;
    j["intersection_spacing_cv_before"] = f.intersection_spacing_cv_before;
    j["intersection_spacing_cv_after"] = f.intersection_spacing_cv_after;
    j["perfect_fits_before"] = f.perfect_fits_before;
    j["perfect_fits_after"] = perfect_fits_after;
    j["divergence_over_45_before"] = f.divergence_over_45_before;
    j["divergence_over_45_after"] = divergence_over_45_after;
    j["improper_intersections_removed"] = f.improper_intersections_removed;
    j["oblique_crossings_removed"] = f.oblique_crossings_removed;
    j["double_intersections_removed"] = f.double_intersections_removed;
    j["improper_intersections_left"] = f.improper_intersections_left;
    j["double_intersections_left"] = f.double_intersections_left;
    j["divergence_splits"] = f.divergence_splits;
    j["user_splits"] = f.user_splits;
    j["pieces_dropped"] = f.pieces_dropped;
    j["isoperimetric_number"] = f.isoperimetric_number;
    j["isoperimetric_exact"] = f.isoperimetric_exact;
    j["isoperimetric_lower_bound"] = f.isoperimetric_lower_bound;
    j["intersection_graph_nodes"] = f.intersection_graph_nodes;
    j["intersection_graph_arcs"] = f.intersection_graph_arcs;
    j["sinks"] = f.sinks;
    j["seconds_sampling"] = f.seconds_sampling;
    j["seconds_structure"] = f.seconds_structure;
  } else {
    j["perfect_fits_after"] = perfect_fits_after;
    j["divergence_over_45_after"] = divergence_over_45_after;
  }
  return j;
}

Json JoineryResult::to_json() const {
  Json j;
  j["repair"] = fabkit::to_json(repair);
  j["stats"] = stats.to_json();
  Json collisions = Json::array();
  for (const Collision& c : plan.collisions)
    collisions.push_back({{"step", c.step + 1}, {"piece", parts[c.piece].name}, {"hits", parts[c.other].name},
                          {"overlap_mm2", c.overlap_mm2}});
  j["collisions"] = collisions;
  Json blocked = Json::array();
  for (const InsertionPlan::Blocked& b : plan.blocked_pieces)
    blocked.push_back({{"step", b.step + 1},
                       {"piece", parts[b.piece].name},
                       {"reason", b.cut_apart ? "slits cut it or a piece it plugs onto apart along every direction tried"
                                              : "collides along every direction tried (collisions)"}});
  j["blocked"] = blocked;
  return j;
}

std::string JoineryResult::summary() const {
  std::string warning;
  if (stats.components != 1)
    warning += " — WARNING: " + std::to_string(stats.components) + " separate groups of pieces";
  if (plan.blocked)
    warning += " — WARNING: " + std::to_string(plan.blocked) + " insertions blocked (report.json blocked, collisions)";
  return std::to_string(stats.pieces) + " pieces from " + std::to_string(stats.slices) + " slices, " +
         std::to_string(stats.joints) + " joints on " + std::to_string(stats.sheets) + " sheet(s)" + warning;
}

}  // namespace fabkit::joinery
