#include <cstdio>
#include <filesystem>
#include <iostream>

#include "commands.h"
#include "core/io/mesh_io.h"
#include "core/output.h"
#include "core/repair.h"
#include "core/report.h"

namespace fabkit::cli {

namespace {

struct RepairArgs {
  std::string mesh;
  std::string out;
  std::string size;
};

bool has_mesh_extension(const std::string& path) {
  const std::string ext = file_extension(path);
  return ext == ".off" || ext == ".obj" || ext == ".ply" || ext == ".stl" || ext == ".3mf" || ext == ".glb";
}

int run_repair(const RepairArgs& args, const GlobalOptions& global) {
  Report report("repair", global.argc, global.argv);
  Progress progress(global.quiet);
  // Validate the destination before any work, so a typo fails in milliseconds.
  const bool single_file = has_mesh_extension(args.out);
  std::unique_ptr<OutputFile> out_file;
  std::unique_ptr<OutputDir> out_dir;
  if (single_file) out_file = std::make_unique<OutputFile>(args.out);
  else out_dir = std::make_unique<OutputDir>(args.out);

  Mesh mesh = read_input(args.mesh, args.size, report, progress);
  RepairResult result;
  {
    auto stage = report.stage("repair", &progress);
    RepairOptions options;
    options.on_progress = [&progress](double f, const char* what) { progress.update(f, what); };
    result = repair_mesh(mesh, options);
  }
  report.results() = to_json(result.summary);
  const RepairSummary& s = result.summary;
  if (!global.quiet) {
    if (!s.changed()) progress.message("mesh was already clean; written unchanged");
    for (const std::string& a : s.actions) progress.message(a);
    char line[200];
    std::snprintf(line, sizeof line,
                  "input surface moved at most %.4g (%.3f %% of the bbox diagonal); symmetric Hausdorff %.4g",
                  s.hausdorff_mm, 100.0 * s.hausdorff_over_diagonal, s.hausdorff_symmetric_mm);
    progress.message(line);
  }
  {
    auto stage = report.stage("write", &progress);
    if (single_file) {
      write_mesh(result.mesh, out_file->temp_path());
      out_file->commit();
    } else {
      write_mesh(result.mesh, out_dir->file("repaired.off"));
      GlbScene scene;
      scene.parts.push_back({result.mesh, {}, {}, {0.75f, 0.75f, 0.8f}, "repaired"});
      write_glb(scene, out_dir->file("preview.glb"));
    }
  }
  if (!single_file) {
    report.write(out_dir->file("report.json"));
    out_dir->commit();
  }
  return 0;
}

}  // namespace

void add_repair_command(CLI::App& app, const GlobalOptions& global, Action& action) {
  auto args = std::make_shared<RepairArgs>();
  CLI::App* cmd = app.add_subcommand(
      "repair", "Make a mesh closed, manifold and free of self-intersections (reports the Hausdorff distance)");
  cmd->add_option("mesh", args->mesh, "Input mesh (.off .obj .ply .stl)")->required();
  cmd->add_option("-o,--output", args->out,
                  "Output mesh file (by extension), or a folder for repaired.off + preview.glb + report.json")
      ->required();
  cmd->add_option("--size", args->size, "Rescale so the largest extent is this length (e.g. 100mm)");
  cmd->callback([args, &global, &action] { action = [args, &global] { return run_repair(*args, global); }; });
}

}  // namespace fabkit::cli
