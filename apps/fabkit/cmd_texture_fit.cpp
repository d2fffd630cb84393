// `fabkit texture fit PATTERN.json (--E .. --nu .. | --C FILE) -o OUT`: a pattern's parameters fitted
// to a target elasticity (texture/fit.h): pattern.json, report.json, convergence.svg. When the
// target is not reached the same files describe the closest point, and the exit code is 3.
#include "commands.h"
#include "core/error.h"
#include "core/io/text_output.h"
#include "core/output.h"
#include "core/units.h"
#include "texture/fit.h"
#include "texture/fit_svg.h"
#include "texture/homogenize_pipeline.h"

namespace fabkit::cli {

namespace {

struct FitArgs {
  std::string input, out, youngs, target_file;
  double poisson = 0.0;
  bool poisson_given = false;
  std::string base_youngs = "200MPa";  // thesis §5.2 "Base Material"
  double base_poisson = 0.35;
  std::string cell_size, d_min;
  texture::FitOptions options;
};

int run_fit(const FitArgs& args, const GlobalOptions& global) {
  Report report("texture fit", global.argc, global.argv);
  Progress progress(global.quiet);
  texture::FitOptions o = args.options;
  o.youngs_modulus_mpa = parse_modulus_mpa(args.base_youngs, "--base-E");
  o.poisson_ratio = args.base_poisson;
  if (!args.cell_size.empty()) o.cell_size_mm = parse_length_mm(args.cell_size, "--cell-size");
  if (!args.d_min.empty()) o.d_min_mm = parse_length_mm(args.d_min, "--d-min");
  o.validate();
  const bool isotropic = !args.youngs.empty() || args.poisson_given;
  if (isotropic == !args.target_file.empty())
    throw InputError("give the target as --E and --nu, or as --C FILE, not both");
  if (isotropic && (args.youngs.empty() || !args.poisson_given)) throw InputError("--E and --nu go together");
  const texture::FitTarget target = isotropic ? texture::FitTarget::isotropic(parse_modulus_mpa(args.youngs, "--E"),
                                                                              args.poisson)
                                              : texture::read_fit_target(args.target_file);
  texture::Pattern start;
  {
    auto stage = report.stage("read", &progress);
    start = texture::read_pattern(args.input);
  }
  OutputDir dir(args.out);
  report.set_input(args.input);
  report.parameters() = {{"target", target.description},     {"target_S", texture::matrix_json(target.S)},
                         {"base_E_mpa", o.youngs_modulus_mpa}, {"base_nu", o.poisson_ratio},
                         {"d_min_mm", o.d_min_mm},             {"max_iterations", o.max_iterations},
                         {"proximity_weight", o.proximity_weight}, {"tolerance", o.tolerance}};
  texture::FitResult r;
  try {
    r = texture::fit_pattern(start, target, o, progress.callback());
  } catch (const InputError& e) {
    throw InputError(args.input + ": " + e.what());
  }
  report.add_stages(r.stages);
  Json stats = r.stats.to_json();
  stats["C"] = texture::matrix_json(r.solution.C);
  stats["S"] = texture::matrix_json(r.solution.S);
  stats["volume_fraction"] = r.solution.volume_fraction;
  report.results()["stats"] = stats;
  texture::write_pattern(dir.file("pattern.json"), r.pattern);
  write_text_file(dir.file("convergence.svg"), texture::convergence_svg(r.stats, texture::describe_compliance(target.S)));
  report.write(dir.file("report.json"));
  dir.commit();
  progress.message(r.summary() + "; wrote " + args.out + "/{pattern.json, report.json, convergence.svg}");
  if (!r.stats.reached)
    throw InfeasibleError(args.input + ": the target (" + target.description + ") is out of reach; the closest point, E " +
                          std::to_string(r.stats.final.E) + " MPa, nu " + std::to_string(r.stats.final.nu) + " (error " +
                          std::to_string(100 * r.stats.final.relative_error) + " %), is in " + args.out);
  return 0;
}

}  // namespace

void add_texture_fit_command(CLI::App& texture, const GlobalOptions& global, Action& action) {
  auto args = std::make_shared<FitArgs>();
  CLI::App* cmd = texture.add_subcommand(
      "fit", "Fit a pattern's node offsets and thicknesses to a target elasticity (thesis §5.5, Levenberg-Marquardt)");
  cmd->add_option("pattern", args->input, "Start pattern (.json)")->required();
  cmd->add_option("-o,--output", args->out, "Output folder: pattern.json, report.json, convergence.svg")->required();
  cmd->add_option("--E", args->youngs, "Target Young's modulus (e.g. 3MPa), isotropic, with --nu");
  cmd->add_option("--nu", args->poisson, "Target Poisson's ratio, with --E")->each([args](const std::string&) {
    args->poisson_given = true;
  });
  cmd->add_option("--C", args->target_file,
                  "Target stiffness: JSON with \"C\" (6x6, MPa, Voigt xx yy zz yz zx xy, engineering shear), or a "
                  "`texture homogenize` report.json");
  cmd->add_option("--base-E", args->base_youngs, "Young's modulus of the base material")->capture_default_str();
  cmd->add_option("--base-nu", args->base_poisson, "Poisson's ratio of the base material")->capture_default_str();
  cmd->add_option("--cell-size", args->cell_size, "Cell size (default: the pattern's cell_size_mm)");
  cmd->add_option("--d-min", args->d_min, "Thinnest printable bar (default 0.3mm)");
  cmd->add_option("--resolution", args->options.resolution, "Mesher grid intervals, fixed during the fit (0 = automatic)")
      ->capture_default_str();
  cmd->add_option("--max-iterations", args->options.max_iterations, "Levenberg-Marquardt iterations")
      ->capture_default_str();
  cmd->add_option("--proximity", args->options.proximity_weight, "Weight of staying near the start point")
      ->capture_default_str();
  cmd->add_option("--tolerance", args->options.tolerance, "Relative error ||S - S*|| / ||S*|| that counts as reached")
      ->capture_default_str();
  cmd->callback([args, &global, &action] { action = [args, &global] { return run_fit(*args, global); }; });
}

}  // namespace fabkit::cli
