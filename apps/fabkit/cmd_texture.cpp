// `fabkit texture ...` (elastic textures, thesis chapter 5): the command group and `enumerate`
// (texture/enumerate_pipeline.h); `tile` and `homogenize` have files of their own.
#include "commands.h"
#include "core/output.h"
#include "texture/enumerate_pipeline.h"

namespace fabkit::cli {

namespace {

struct EnumerateArgs {
  std::string out;
  bool wires = false;
};

int run_enumerate(const EnumerateArgs& args, const GlobalOptions& global) {
  Report report("texture enumerate", global.argc, global.argv);
  Progress progress(global.quiet);
  OutputDir dir(args.out);
  const texture::EnumerateOptions options;
  report.parameters() = {{"max_edges", options.max_edges},
                         {"max_valence", options.max_valence},
                         {"intersection_tolerance", options.intersection_tolerance},
                         {"wires", args.wires}};
  const texture::EnumerateResult r = texture::enumerate(options, progress.callback());
  report.add_stages(r.stages);
  report.results()["stats"] = r.stats.to_json();
  {
    auto stage = report.stage("write", &progress);
    write_enumerate_outputs(r, args.wires, dir, progress.callback());
  }
  report.write(dir.file("report.json"));
  dir.commit();
  progress.message(r.summary() + "; wrote " + args.out + "/{topologies.json, report.json" +
                   (args.wires ? ", wires/" : "") + "}");
  return 0;
}

void add_enumerate_command(CLI::App& texture, const GlobalOptions& global, Action& action) {
  auto args = std::make_shared<EnumerateArgs>();
  CLI::App* cmd = texture.add_subcommand(
      "enumerate", "Enumerate the pattern topologies of thesis §5.3 (stage counts, families, printability)");
  cmd->add_option("-o,--output", args->out, "Output folder: topologies.json, report.json [, wires/NNNN.wire]")
      ->required();
  cmd->add_flag("--wires", args->wires, "Also write every topology as wires/NNNN.wire (full cell, default nodes)");
  cmd->callback([args, &global, &action] { action = [args, &global] { return run_enumerate(*args, global); }; });
}

}  // namespace

void add_texture_command(CLI::App& app, const GlobalOptions& global, Action& action) {
  CLI::App* texture = app.add_subcommand("texture", "Elastic textures: printable periodic microstructures (chapter 5)");
  texture->require_subcommand(1);
  add_enumerate_command(*texture, global, action);
  add_texture_homogenize_command(*texture, global, action);
  add_texture_tile_command(*texture, global, action);
  add_texture_fit_command(*texture, global, action);
  add_texture_library_commands(*texture, global, action);
}

}  // namespace fabkit::cli
