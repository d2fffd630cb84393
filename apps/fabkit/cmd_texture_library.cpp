// `fabkit texture library build -o LIB` (texture/library.h: the material library of thesis §5.3,
// sharded with --shard K/N) and `fabkit texture lookup [LIB] --E .. --nu .. -o OUT` (the
// library's nearest entry, fitted to the exact target unless --no-fit).
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "commands.h"
#include "core/error.h"
#include "core/io/text_output.h"
#include "core/output.h"
#include "core/shards.h"
#include "core/units.h"
#include "texture/fit.h"
#include "texture/homogenize_pipeline.h"
#include "texture/library.h"

namespace fabkit::cli {

namespace {

struct MaterialArgs {
  std::string base_youngs = "200MPa";  // thesis §5.2 "Base Material"
  double base_poisson = 0.35;
  std::string cell_size = "5mm", d_min = "0.3mm";
};

struct BuildArgs {
  std::string out, shard, topologies;
  MaterialArgs material;
  std::vector<int> grid;
  texture::LibraryOptions options;
};

std::vector<int> parse_ids(const std::string& text) {
  std::vector<int> ids;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto dash = item.find('-');
    try {
      if (dash == std::string::npos) {
        ids.push_back(std::stoi(item));
      } else {
        const int a = std::stoi(item.substr(0, dash)), b = std::stoi(item.substr(dash + 1));
        if (b < a || b - a > 100000) throw std::invalid_argument("range");
        for (int i = a; i <= b; ++i) ids.push_back(i);
      }
    } catch (const std::exception&) {
      throw InputError("--topologies '" + text + "': expected ids and ranges such as 1,5,10-20");
    }
  }
  return ids;
}

int run_build(const BuildArgs& args, const GlobalOptions& global) {
  Report report("texture library build", global.argc, global.argv);
  Progress progress(global.quiet);
  texture::LibraryOptions o = args.options;
  o.material.youngs_modulus_mpa = parse_modulus_mpa(args.material.base_youngs, "--base-E");
  o.material.poisson_ratio = args.material.base_poisson;
  o.material.cell_size_mm = parse_length_mm(args.material.cell_size, "--cell-size");
  o.material.d_min_mm = parse_length_mm(args.material.d_min, "--d-min");
  if (!args.topologies.empty()) o.topologies = parse_ids(args.topologies);
  if (!args.grid.empty()) {
    if (args.grid.size() != 2) throw InputError("--grid: expected two numbers, E steps and nu steps");
    o.grid_log_e = args.grid[0];
    o.grid_nu = args.grid[1];
  }
  o.validate();
  std::optional<ShardSpec> shard;
  if (!args.shard.empty()) shard = parse_shard(args.shard, "--shard");
  report.parameters() = o.to_json();
  const texture::LibraryBuildResult r = texture::build_library(args.out, o, shard, progress.callback());
  report.add_stages(r.stages);
  if (!r.library) {
    progress.message(r.summary());
    return 0;
  }
  report.results()["stats"] = r.library->stats.to_json();
  texture::write_library(*r.library, o, args.out);
  report.write((std::filesystem::path(args.out) / "report.json").string());
  progress.message(r.summary() + "; wrote " + args.out + "/{library.json, coverage.svg, report.json}");
  return 0;
}

struct LookupArgs {
  std::string library, out, youngs;
  double poisson = 0;
  bool no_fit = false;
  int max_iterations = 20;
  int coarse_resolution = 0;
  int seeds = 3;
};


int run_lookup(const LookupArgs& args, const GlobalOptions& global) {
  Report report("texture lookup", global.argc, global.argv);
  Progress progress(global.quiet);
  std::string path = args.library.empty() ? texture::default_library_path() : args.library;
  if (std::filesystem::is_directory(path)) path = (std::filesystem::path(path) / "library.json").string();
  const double E = parse_modulus_mpa(args.youngs, "--E");
  if (!(args.poisson > -1 && args.poisson < 0.5)) throw InputError("--nu must lie in (-1, 0.5)");
  texture::Library lib;
  {
    auto stage = report.stage("read", &progress);
    lib = texture::read_library(path);
  }
  texture::LookupOptions lo;
  lo.fit = !args.no_fit;
  lo.max_iterations = args.max_iterations;
  lo.coarse_resolution = args.coarse_resolution;
  lo.seeds = args.seeds;
  OutputDir dir(args.out);  // before the fit: an unwritable OUT is refused at once
  const texture::LookupPatternResult r = texture::lookup_pattern(lib, path, E, args.poisson, lo, progress.callback());
  report.set_input(path);
  report.parameters() = {{"E", E}, {"nu", args.poisson}, {"fit", lo.fit}, {"max_iterations", lo.max_iterations}};
  report.add_stages(r.stages);
  report.results()["stats"] = r.to_json(lib);
  texture::write_pattern(dir.file("pattern.json"), r.pattern);
  report.write(dir.file("report.json"));
  dir.commit();
  progress.message(r.summary(lib) + "; wrote " + args.out + "/{pattern.json, report.json}");
  if (!r.reached)
    throw InfeasibleError(path + ": the fit from the nearest entry did not reach the target; its closest point is in " +
                          args.out);
  return 0;
}

void add_material_options(CLI::App* cmd, MaterialArgs& m) {
  cmd->add_option("--base-E", m.base_youngs, "Young's modulus of the base material")->capture_default_str();
  cmd->add_option("--base-nu", m.base_poisson, "Poisson's ratio of the base material")->capture_default_str();
  cmd->add_option("--cell-size", m.cell_size, "Cell size")->capture_default_str();
  cmd->add_option("--d-min", m.d_min, "Thinnest printable bar")->capture_default_str();
}

}  // namespace

void add_texture_library_commands(CLI::App& texture, const GlobalOptions& global, Action& action) {
  CLI::App* library = texture.add_subcommand("library", "The material library of patterns (thesis §5.3)");
  library->require_subcommand(1);
  auto b = std::make_shared<BuildArgs>();
  CLI::App* build = library->add_subcommand(
      "build", "Sweep, filter, choose a family and a covering set, and fit a lookup map (thesis §5.3 steps 1-5)");
  build->add_option("-o,--output", b->out, "Library folder: library.json, coverage.svg, report.json, shards/")
      ->required();
  build->add_option("--shard", b->shard, "Run only shard K of N of the first unfinished stage (array jobs)");
  build->add_option("--shards", b->options.shards, "Shards per stage for local runs")->capture_default_str();
  build->add_option("--threads", b->options.threads, "Local worker threads (0: all cores)")->capture_default_str();
  build->add_option("--topologies", b->topologies, "Topology ids to sweep, e.g. 1-50,77 (default: all)");
  build->add_option("--variants", b->options.coarse.variants, "Coarse-sweep variants per topology")->capture_default_str();
  build->add_option("--fine-variants", b->options.fine.variants, "Fine-sweep variants per topology")
      ->capture_default_str();
  build->add_option("--extreme-variants", b->options.extreme_variants,
                    "Fine-sweep variants per topology with every bar thick, and as many with every bar at --d-min (0: off)")
      ->capture_default_str();
  build->add_option("--sweep-resolution", b->options.coarse.resolution, "Mesher resolution of the coarse sweep")
      ->capture_default_str();
  build->add_option("--fine-resolution", b->options.fine.resolution, "Mesher resolution of the fine sweep")
      ->capture_default_str();
  build->add_option("--family", b->options.family, "Interface family to use (-1: the largest coverage)")
      ->capture_default_str();
  build->add_option("--max-topologies", b->options.max_topologies, "Size of the covering set at most")
      ->capture_default_str();
  build->add_option("--grid", b->grid, "Targets of the lookup map: E steps, nu steps (e.g. --grid 12 8)")
      ->expected(2);
  build->add_option("--seeds", b->options.seeds_per_target, "Fits tried per target at most")->capture_default_str();
  build->add_option("--frontier-rounds", b->options.frontier_rounds,
                    "Rounds growing the map into grid cells next to its entries")
      ->capture_default_str();
  build->add_option("--max-iterations", b->options.fit_max_iterations, "Levenberg-Marquardt iterations per fit")
      ->capture_default_str();
  build->add_option("--fit-resolution", b->options.fit_max_resolution, "Mesher resolution of the fits at most")
      ->capture_default_str();
  build->add_option("--resolution", b->options.resolution,
                    "Mesher resolution of the entries and of lookups' fits (0: automatic)")
      ->capture_default_str();
  add_material_options(build, b->material);
  build->callback([b, &global, &action] { action = [b, &global] { return run_build(*b, global); }; });

  auto l = std::make_shared<LookupArgs>();
  CLI::App* look = texture.add_subcommand(
      "lookup", "The library's pattern for an isotropic (E, nu): the nearest entry, fitted to the target");
  look->add_option("library", l->library, "Library folder or library.json (default: the shipped library)");
  look->add_option("-o,--output", l->out, "Output folder: pattern.json, report.json")->required();
  look->add_option("--E", l->youngs, "Target Young's modulus (e.g. 3MPa)")->required();
  look->add_option("--nu", l->poisson, "Target Poisson's ratio")->required();
  look->add_flag("--no-fit", l->no_fit, "Return the nearest entry as it is");
  look->add_option("--max-iterations", l->max_iterations, "Levenberg-Marquardt iterations")->capture_default_str();
  look->add_option("--seeds", l->seeds, "Entries tried as the start, nearest first (within 1.5 grid steps)")
      ->capture_default_str();
  look->add_option("--fit-resolution", l->coarse_resolution,
                   "Mesher resolution of the fit at most, checked at the library's resolution (0: the library's)")
      ->capture_default_str();
  look->callback([l, &global, &action] { action = [l, &global] { return run_lookup(*l, global); }; });
}

}  // namespace fabkit::cli
