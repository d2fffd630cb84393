// `fabkit field`: the cross-field of the geometry core as a command, so users can look at the
// field a pipeline would use (preview.glb), save it, edit it, and bring it back with --field.
#include <algorithm>
#include <cmath>
#include <map>

#include "commands.h"
#include "core/error.h"
#include "core/field/cross_field.h"
#include "core/io/mesh_io.h"
#include "core/output.h"
#include "core/repair.h"
#include "core/report.h"

namespace fabkit::cli {

namespace {

struct FieldArgs {
  std::string mesh;
  std::string out;
  std::string size;
  std::string repair = "auto";
  std::string field;
  double alignment_weight = CrossFieldOptions{}.alignment_weight;
  int max_glyphs = 20000;
};

// Cross glyphs (two short segments per face) on an even subset of faces, and a small star at each
// singularity: red for positive index, blue for negative.
void add_glyphs(GlbScene& scene, const Mesh& mesh, const CrossField& field, int max_glyphs) {
  const double h = 0.4 * mean_edge_length(mesh);
  const int stride = std::max(1, mesh.num_faces() / std::max(1, max_glyphs));
  GlbScene::Lines arms;
  arms.name = "cross field";
  arms.color = {0.1f, 0.1f, 0.1f};
  for (int f = 0; f < mesh.num_faces(); f += stride) {
    const Vec3 c = face_centroid(mesh, f);
    const Vec3 d = field.directions[f];
    const Vec3 e = face_normal(mesh, f).cross(d);
    arms.polylines.push_back({c - h * d, c + h * d});
    arms.polylines.push_back({c - h * e, c + h * e});
  }
  scene.lines.push_back(std::move(arms));
  GlbScene::Lines positive, negative;
  positive.name = "singularities +";
  positive.color = {0.9f, 0.1f, 0.1f};
  negative.name = "singularities -";
  negative.color = {0.1f, 0.2f, 0.9f};
  for (const Singularity& s : field.singularities) {
    const Vec3 p = mesh.positions[s.vertex];
    auto& set = s.index_quarters > 0 ? positive : negative;
    for (int a = 0; a < 3; ++a) {
      Vec3 d = Vec3::Zero();
      d[a] = 2.0 * h;
      set.polylines.push_back({p - d, p + d});
    }
  }
  scene.lines.push_back(std::move(positive));
  scene.lines.push_back(std::move(negative));
}

int run_field(const FieldArgs& args, const GlobalOptions& global) {
  Report report("field", global.argc, global.argv);
  Progress progress(global.quiet);
  OutputDir dir(args.out);
  const RepairMode mode = parse_repair_mode(args.repair);
  report.parameters()["alignment_weight"] = args.alignment_weight;
  report.parameters()["repair"] = args.repair;
  Mesh mesh = read_input(args.mesh, args.size, report, progress);
  RepairSummary repair;
  {
    auto stage = report.stage("validate", &progress);
    RepairOptions options;
    options.on_progress = [&progress](double f, const char* what) { progress.update(f, what); };
    mesh = prepare_input(mesh, args.mesh, mode, &repair, options);
  }
  report.results()["repair"] = to_json(repair);
  for (const std::string& a : repair.actions) progress.message("repair: " + a);
  const Topology topo = build_topology(mesh);
  CrossField field;
  {
    auto stage = report.stage("cross field", &progress);
    if (!args.field.empty()) {
      if (repair.changed())
        throw InputError(args.field + ": the mesh needed repair, so its faces no longer match this field; "
                         "repair it first (fabkit repair) and compute the field on the result");
      field.directions = read_field(args.field, mesh);
      field.singularities = cross_field_singularities(mesh, topo, field.directions);
      report.parameters()["field"] = args.field;
    } else {
      CrossFieldOptions options;
      options.alignment_weight = args.alignment_weight;
      field = compute_cross_field(mesh, topo, options);
    }
  }
  std::map<int, int> by_index;
  int sum_quarters = 0;
  for (const Singularity& s : field.singularities) {
    ++by_index[s.index_quarters];
    sum_quarters += s.index_quarters;
  }
  const MeshInfo info = repair.after.faces ? repair.after : mesh_info(mesh);
  Json counts = Json::object();
  for (const auto& [q, n] : by_index) counts[std::to_string(q) + "/4"] = n;
  report.results()["faces"] = mesh.num_faces();
  report.results()["singularities"] = field.singularities.size();
  report.results()["singularities_by_index"] = counts;
  report.results()["index_sum"] = sum_quarters / 4.0;
  report.results()["euler_characteristic"] = info.euler_characteristic;
  report.results()["poincare_hopf_holds"] = info.watertight ? Json(sum_quarters == 4 * info.euler_characteristic)
                                                            : Json(nullptr);
  {
    auto stage = report.stage("write", &progress);
    write_field(dir.file("field.txt"), field.directions);
    GlbScene scene;
    scene.parts.push_back({mesh, {}, {}, {0.85f, 0.85f, 0.8f}, "mesh"});
    add_glyphs(scene, mesh, field, args.max_glyphs);
    write_glb(scene, dir.file("preview.glb"));
    report.write(dir.file("report.json"));
  }
  dir.commit();
  progress.message(std::to_string(field.singularities.size()) + " singularities, index sum " +
                   std::to_string(sum_quarters / 4.0) + " (Euler characteristic " +
                   std::to_string(info.euler_characteristic) + "); wrote " + args.out +
                   "/{field.txt, preview.glb, report.json}");
  return 0;
}

}  // namespace

void add_field_command(CLI::App& app, const GlobalOptions& global, Action& action) {
  auto args = std::make_shared<FieldArgs>();
  CLI::App* cmd = app.add_subcommand("field", "Compute a smooth curvature-aligned cross-field and its singularities");
  cmd->add_option("mesh", args->mesh, "Input mesh")->required();
  cmd->add_option("-o,--output", args->out, "Output folder: field.txt, preview.glb, report.json")->required();
  cmd->add_option("--size", args->size, "Rescale so the largest extent is this length (e.g. 400mm)");
  cmd->add_option("--alignment-weight", args->alignment_weight, "Weight of curvature alignment vs smoothness")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--field", args->field, "Analyse this field file (face count, then x y z per face) instead");
  cmd->add_option("--repair", args->repair, "auto: repair a broken mesh; off: reject it")->capture_default_str();
  cmd->add_option("--max-glyphs", args->max_glyphs, "Cross glyphs drawn in preview.glb")->capture_default_str();
  cmd->callback([args, &global, &action] { action = [args, &global] { return run_field(*args, global); }; });
}

}  // namespace fabkit::cli
