// `fabkit texture ...` subcommands (elastic textures, thesis chapter 5).
//   enumerate -o OUT [--wires]   pattern topologies of §5.3 with the count after every filter
//   homogenize MESH -o OUT       C^H of a periodic tet cell made by any tool (.msh, .mesh), §5.4
#include <cstdio>

#include "commands.h"
#include "core/error.h"
#include "core/output.h"
#include "core/report.h"
#include "core/units.h"
#include "texture/elasticity.h"
#include "texture/enumerate.h"
#include "texture/tet_homogenize.h"
#include "texture/pattern.h"
#include "texture/wire_io.h"

namespace fabkit::cli {

namespace {

struct EnumerateArgs {
  std::string out;
  bool wires = false;
};

std::string wire_name(int id) {
  char name[32];
  std::snprintf(name, sizeof name, "wires/%04d.wire", id);
  return name;
}

int run_enumerate(const EnumerateArgs& args, const GlobalOptions& global) {
  using namespace texture;
  Report report("texture enumerate", global.argc, global.argv);
  Progress progress(global.quiet);
  OutputDir dir(args.out);
  EnumerateOptions options;
  report.parameters()["max_edges"] = options.max_edges;
  report.parameters()["max_valence"] = options.max_valence;
  report.parameters()["intersection_tolerance"] = options.intersection_tolerance;
  report.parameters()["wires"] = args.wires;
  Enumeration e;
  {
    auto stage = report.stage("enumerate", &progress);
    options.progress = [&progress](double f) { progress.update(f); };
    e = enumerate_topologies(options);
  }
  Json stats;
  stats["candidates"] = e.candidates;
  Json stages = Json::array();
  for (const StageCount& s : e.stages) stages.push_back({{"filter", s.filter}, {"count", s.count}});
  stats["stages"] = stages;
  stats["topologies"] = e.topologies.size();
  int printable = 0;
  for (const EnumeratedTopology& t : e.topologies) printable += t.printable_at_default;
  stats["printable_at_default"] = printable;
  Json families = Json::array();
  for (const InterfaceFamily& f : e.families)
    families.push_back({{"id", f.id}, {"key", f.interface.key()}, {"size", f.members.size()}});
  stats["families"] = families;
  stats["enumeration_seconds"] = e.seconds;
  report.results()["stats"] = stats;
  {
    auto stage = report.stage("write", &progress);
    {
      std::FILE* f = std::fopen(dir.file("topologies.json").c_str(), "wb");
      const std::string text = topologies_json(e);
      if (!f || std::fwrite(text.data(), 1, text.size(), f) != text.size() || std::fclose(f) != 0)
        throw InputError(dir.file("topologies.json") + ": cannot write");
    }
    if (args.wires)
      for (size_t i = 0; i < e.topologies.size(); ++i) {
        const EnumeratedTopology& t = e.topologies[i];
        write_wire(dir.file(wire_name(t.id)), expand_pattern(Pattern::from_topology(t.edges)));
        progress.update(static_cast<double>(i + 1) / static_cast<double>(e.topologies.size()));
      }
  }
  report.write(dir.file("report.json"));
  dir.commit();
  std::string counts;
  for (const StageCount& s : e.stages) counts += " -> " + std::to_string(s.count);
  progress.message(std::to_string(e.candidates) + " candidates" + counts + " topologies (" +
                   std::to_string(printable) + " printable at default positions, " +
                   std::to_string(e.families.size()) + " interface families); wrote " + args.out +
                   "/{topologies.json, report.json" + (args.wires ? ", wires/" : "") + "}");
  return 0;
}

void add_enumerate_command(CLI::App& texture, const GlobalOptions& global, Action& action) {
  auto args = std::make_shared<EnumerateArgs>();
  CLI::App* cmd = texture.add_subcommand(
      "enumerate", "Enumerate the pattern topologies of thesis §5.3 (stage counts, families, printability)");
  cmd->add_option("-o,--output", args->out, "Output folder: topologies.json, report.json [, wires/NNNN.wire]")
      ->required();
  cmd->add_flag("--wires", args->wires,
                "Also write every topology as wires/NNNN.wire (full cell, default nodes)");
  cmd->callback(
      [args, &global, &action] { action = [args, &global] { return run_enumerate(*args, global); }; });
}

struct HomogenizeArgs {
  std::string input;
  std::string out;
  std::string youngs = "200MPa";  // thesis §5.2 "Base Material"
  double poisson = 0.35;
};

Json matrix_json(const texture::Matrix6d& m) {
  Json rows = Json::array();
  for (int i = 0; i < 6; ++i) {
    Json row = Json::array();
    for (int j = 0; j < 6; ++j) row.push_back(m(i, j));
    rows.push_back(row);
  }
  return rows;
}

int run_homogenize(const HomogenizeArgs& args, const GlobalOptions& global) {
  using namespace texture;
  Report report("texture homogenize", global.argc, global.argv);
  Progress progress(global.quiet);
  OutputDir dir(args.out);
  TetHomogenizationOptions options;
  options.youngs_modulus_mpa = parse_modulus_mpa(args.youngs, "--E");
  options.poisson_ratio = args.poisson;
  if (!(args.poisson > -1.0 && args.poisson < 0.5)) throw InputError("--nu: must lie in (-1, 0.5)");
  report.parameters()["E_mpa"] = options.youngs_modulus_mpa;
  report.parameters()["nu"] = options.poisson_ratio;
  report.set_input(args.input);
  TetMesh mesh;
  {
    auto stage = report.stage("read", &progress);
    mesh = read_tet_mesh(args.input);
  }
  TetHomogenizationResult r;
  {
    auto stage = report.stage("homogenize", &progress);
    try {
      r = homogenize_tets(mesh, options);
    } catch (const InputError& e) {
      throw InputError(args.input + ": " + e.what());
    }
  }
  const Matrix6d s = compliance(r.stiffness);
  const EngineeringConstants ec = engineering_constants(s);
  Json stats;
  stats["convention"] = "Voigt order xx, yy, zz, yz, zx, xy with engineering shear strains; C44 = C_yzyz; MPa";
  stats["C"] = matrix_json(r.stiffness);
  stats["S"] = matrix_json(s);
  stats["E"] = {ec.youngs_modulus.x(), ec.youngs_modulus.y(), ec.youngs_modulus.z()};
  // nu per axis pair: nu_xy, nu_yz, nu_zx with nu_ij = -S_ij / S_ii.
  stats["nu"] = {ec.poisson_ratio(0, 1), ec.poisson_ratio(1, 2), ec.poisson_ratio(2, 0)};
  stats["G"] = {ec.shear_modulus.x(), ec.shear_modulus.y(), ec.shear_modulus.z()};  // G_yz, G_zx, G_xy
  stats["anisotropy"] = cubic_anisotropy(r.stiffness);  // A = 2(1+nu)G/E, eq. 5.2
  stats["volume_fraction"] = r.volume_fraction;
  stats["tets"] = r.tets;
  stats["dofs"] = r.dofs;
  stats["seconds"] = {{"setup", r.seconds_setup}, {"factor", r.seconds_factor}, {"solve", r.seconds_solve}};
  report.results()["stats"] = stats;
  report.write(dir.file("report.json"));
  dir.commit();
  progress.message("volume fraction " + std::to_string(r.volume_fraction) + ", E_x " +
                   std::to_string(ec.youngs_modulus.x()) + " MPa, nu_xy " + std::to_string(ec.poisson_ratio(0, 1)) +
                   ", G_yz " + std::to_string(ec.shear_modulus.x()) + " MPa (" + std::to_string(r.tets) +
                   " tets, " + std::to_string(r.dofs) + " dofs); wrote " + args.out + "/report.json");
  return 0;
}

void add_homogenize_command(CLI::App& texture, const GlobalOptions& global, Action& action) {
  auto args = std::make_shared<HomogenizeArgs>();
  CLI::App* cmd = texture.add_subcommand(
      "homogenize", "Homogenized elasticity of a periodic tet cell (.msh Gmsh 2.2, .mesh Medit), quadratic tets");
  cmd->add_option("mesh", args->input, "Periodic linear tet mesh of the cell's material; its bbox is the cell")
      ->required();
  cmd->add_option("-o,--output", args->out, "Output folder: report.json")->required();
  cmd->add_option("--E", args->youngs, "Young's modulus of the base material (e.g. 200MPa)")->capture_default_str();
  cmd->add_option("--nu", args->poisson, "Poisson's ratio of the base material")->capture_default_str();
  cmd->callback(
      [args, &global, &action] { action = [args, &global] { return run_homogenize(*args, global); }; });
}

}  // namespace

void add_texture_command(CLI::App& app, const GlobalOptions& global, Action& action) {
  CLI::App* texture =
      app.add_subcommand("texture", "Elastic textures: printable periodic microstructures (chapter 5)");
  texture->require_subcommand(1);
  add_enumerate_command(*texture, global, action);
  add_homogenize_command(*texture, global, action);
}

}  // namespace fabkit::cli
