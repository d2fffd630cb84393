// `fabkit flexmold MESH -o OUT`: parses the options, runs flexmold::make_mold
// (flexmold/pipeline.h) and writes its files (flexmold/outputs.h) and report.json.
#include "commands.h"
#include "core/output.h"
#include "flexmold/outputs.h"
#include "flexmold/pipeline.h"

namespace fabkit::cli {

namespace {

struct FlexmoldArgs {
  std::string mesh, out;
  std::string size = "100mm", thickness = "2.5mm", gap = "0.3mm", patches = "auto", repair = "auto";
  flexmold::FlexmoldOptions options;  // the plain numbers
};

int run_flexmold(const FlexmoldArgs& args, const GlobalOptions& global) {
  Report report("flexmold", global.argc, global.argv);
  Progress progress(global.quiet);
  OutputDir dir(args.out);
  flexmold::FlexmoldOptions o = args.options;
  o.size_mm = length_option(args.size, "--size");
  o.thickness_mm = length_option(args.thickness, "--thickness");
  o.gap_mm = length_option(args.gap, "--gap");
  o.patches = flexmold::parse_patch_method(args.patches);
  o.repair = parse_repair_mode(args.repair);
  o.input_name = args.mesh;
  o.validate();
  report.parameters() = {{"size", args.size},
                         {"thickness_mm", o.thickness_mm},
                         {"gap_mm", o.gap_mm},
                         {"max_stretch", o.max_stretch},
                         {"patches", args.patches},
                         {"resolution", o.resolution},
                         {"shaking_angle_deg", o.shaking_angle_deg},
                         {"seed", o.seed},
                         {"repair", args.repair},
                         {"size_mm", o.size_mm}};
  const flexmold::FlexmoldResult r = flexmold::make_mold(read_input(args.mesh, "", report, progress), o, progress.callback());
  report.add_stages(r.stages);
  {
    auto stage = report.stage("write", &progress);
    write_flexmold_outputs(r, dir);
  }
  report.results() = r.to_json();
  report.write(dir.file("report.json"));
  dir.commit();
  progress.message(r.summary() + "; wrote " + args.out + "/{" + flexmold::kFlexmoldOutputs + ", report.json}");
  return 0;
}

}  // namespace

void add_flexmold_command(CLI::App& app, const GlobalOptions& global, Action& action) {
  auto args = std::make_shared<FlexmoldArgs>();
  flexmold::FlexmoldOptions& o = args->options;
  CLI::App* cmd = app.add_subcommand("flexmold", "One-piece flexible mold with cuts placed by simulated extraction (chapter 4)");
  cmd->add_option("mesh", args->mesh, "Input mesh (.off .obj .ply .stl), closed")->required();
  cmd->add_option("-o,--output", args->out, "Output folder: mold.stl, mold.3mf, cuts.obj, preview.glb, report.json")
      ->required();
  cmd->add_option("--size", args->size, "Largest extent of the cast")->capture_default_str();
  cmd->add_option("--thickness", args->thickness, "Mold shell thickness")->capture_default_str();
  cmd->add_option("--gap", args->gap, "Cut gap at the inner surface (printing tolerance)")->capture_default_str();
  cmd->add_option("--max-stretch", o.max_stretch, "Largest principal stretch allowed while peeling (TPU)")
      ->capture_default_str();
  cmd->add_option("--patches", args->patches, "Initial decomposition (auto: vsa, then voronoi, then field until one piece)")
      ->check(CLI::IsMember({"auto", "vsa", "voronoi", "field"}))
      ->capture_default_str();
  cmd->add_option("--resolution", o.resolution, "Simulation mesh: edges per bounding-box diagonal")->capture_default_str();
  cmd->add_option("--patch-count", o.patch_count, "Initial patches (0: from the area)")->capture_default_str();
  cmd->add_option("--shaking-angle", o.shaking_angle_deg, "Tilt (degrees) allowed to drain air while casting")
      ->capture_default_str();
  cmd->add_option("--seed", o.seed, "Seed of the initial layout")->capture_default_str();
  cmd->add_option("--repair", args->repair, "auto: repair broken input; off: refuse it")->capture_default_str();
  cmd->callback([args, &global, &action] { action = [args, &global] { return run_flexmold(*args, global); }; });
}

}  // namespace fabkit::cli
