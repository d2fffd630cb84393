// `fabkit texture homogenize CELL -o OUT`: C^H of a periodic tet cell (.msh, .mesh) or of a
// pattern / .wire meshed here (texture/homogenize_pipeline.h), in report.json.
#include "commands.h"
#include "core/error.h"
#include "core/output.h"
#include "texture/homogenize_pipeline.h"
#include "texture/tet_mesh.h"
#include "texture_args.h"

namespace fabkit::cli {

namespace {

struct HomogenizeArgs {
  std::string input, out;
  std::string youngs = "200MPa";  // thesis §5.2 "Base Material"
  double poisson = 0.35;
  CellSourceArgs cell;
};

int run_homogenize(const HomogenizeArgs& args, const GlobalOptions& global) {
  Report report("texture homogenize", global.argc, global.argv);
  Progress progress(global.quiet);
  const bool source = texture::is_cell_source(args.input);
  if (!source && args.cell.any_given())
    throw InputError(args.input +
                     ": --cell-size, --thickness, --d-min and --resolution are only for pattern (.json) and .wire "
                     "inputs");
  OutputDir dir(args.out);
  texture::HomogenizeOptions o;
  o.youngs_modulus_mpa = parse_modulus_mpa(args.youngs, "--E");
  o.poisson_ratio = args.poisson;
  o.validate();
  report.parameters() = {{"E_mpa", o.youngs_modulus_mpa}, {"nu", o.poisson_ratio}};
  report.set_input(args.input);
  texture::HomogenizeResult r;
  if (source) {
    o.source = args.cell.options();
    texture::CellSource cell;
    {
      auto stage = report.stage("read", &progress);
      cell = texture::read_cell_source(args.input, o.source);
    }
    record_cell_source(report.parameters(), cell, o.source);
    report.parameters()["solver"] = "cubic (O_h-symmetric octant)";
    r = texture::homogenize(cell, o, progress.callback());
  } else {
    texture::TetMesh mesh;
    {
      auto stage = report.stage("read", &progress);
      mesh = texture::read_tet_mesh(args.input);
    }
    r = texture::homogenize(mesh, args.input, o, progress.callback());
  }
  report.add_stages(r.stages);
  report.results()["stats"] = r.stats.to_json();
  report.write(dir.file("report.json"));
  dir.commit();
  progress.message(r.summary() + "; wrote " + args.out + "/report.json");
  return 0;
}

}  // namespace

void add_texture_homogenize_command(CLI::App& texture, const GlobalOptions& global, Action& action) {
  auto args = std::make_shared<HomogenizeArgs>();
  CLI::App* cmd = texture.add_subcommand(
      "homogenize",
      "Homogenized elasticity of a periodic tet cell (.msh Gmsh 2.2, .mesh Medit) or of a pattern (.json) or "
      ".wire meshed here, quadratic tets");
  cmd->add_option("cell", args->input,
                  "Periodic linear tet mesh of the cell's material (its bbox is the cell), or a pattern (.json) "
                  "or .wire to inflate and mesh")
      ->required();
  cmd->add_option("-o,--output", args->out, "Output folder: report.json")->required();
  cmd->add_option("--E", args->youngs, "Young's modulus of the base material (e.g. 200MPa)")->capture_default_str();
  cmd->add_option("--nu", args->poisson, "Poisson's ratio of the base material")->capture_default_str();
  add_cell_source_options(*cmd, args->cell);
  cmd->callback([args, &global, &action] { action = [args, &global] { return run_homogenize(*args, global); }; });
}

}  // namespace fabkit::cli
