// `fabkit field MESH -o OUT`: parses the options, runs compute_field (core/field/field_pipeline.h)
// and writes field.txt, preview.glb and report.json.
#include "commands.h"
#include "core/field/field_pipeline.h"
#include "core/output.h"

namespace fabkit::cli {

namespace {

struct FieldArgs {
  std::string mesh, out, size;
  std::string repair = "auto";
  int max_glyphs = 20000;
  FieldPipelineOptions options;
};

int run_field(const FieldArgs& args, const GlobalOptions& global) {
  Report report("field", global.argc, global.argv);
  Progress progress(global.quiet);
  OutputDir dir(args.out);
  FieldPipelineOptions o = args.options;
  o.repair = parse_repair_mode(args.repair);
  o.input_name = args.mesh;
  report.parameters()["alignment_weight"] = o.field.alignment_weight;
  report.parameters()["repair"] = args.repair;
  const FieldResult r = compute_field(read_input(args.mesh, args.size, report, progress), o, progress.callback());
  if (!o.field_file.empty()) report.parameters()["field"] = o.field_file;
  report.add_stages(r.stages);
  report.results() = r.to_json();
  {
    auto stage = report.stage("write", &progress);
    write_field(dir.file("field.txt"), r.field.directions);
    write_glb(field_preview(r, args.max_glyphs), dir.file("preview.glb"));
    report.write(dir.file("report.json"));
  }
  dir.commit();
  progress.message(r.summary() + "; wrote " + args.out + "/{field.txt, preview.glb, report.json}");
  return 0;
}

}  // namespace

void add_field_command(CLI::App& app, const GlobalOptions& global, Action& action) {
  auto args = std::make_shared<FieldArgs>();
  CLI::App* cmd = app.add_subcommand("field", "Compute a smooth curvature-aligned cross-field and its singularities");
  cmd->add_option("mesh", args->mesh, "Input mesh")->required();
  cmd->add_option("-o,--output", args->out, "Output folder: field.txt, preview.glb, report.json")->required();
  cmd->add_option("--size", args->size, "Rescale so the largest extent is this length (e.g. 400mm)");
  cmd->add_option("--alignment-weight", args->options.field.alignment_weight,
                  "Weight of curvature alignment vs smoothness")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--field", args->options.field_file,
                  "Analyse this field file (face count, then x y z per face) instead");
  cmd->add_option("--repair", args->repair, "auto: repair a broken mesh; off: reject it")->capture_default_str();
  cmd->add_option("--max-glyphs", args->max_glyphs, "Cross glyphs drawn in preview.glb")->capture_default_str();
  cmd->callback([args, &global, &action] { action = [args, &global] { return run_field(*args, global); }; });
}

}  // namespace fabkit::cli
