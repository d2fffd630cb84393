#include <unistd.h>

#include <cstdio>
#include <iostream>

#include "commands.h"
#include "core/error.h"
#include "core/io/mesh_io.h"
#include "core/repair.h"
#include "core/report.h"
#include "core/units.h"
#include "core/validate.h"

namespace fabkit::cli {

double length_option(const std::string& text, const std::string& name) {
  return parse_length_mm(text, name);
}

Mesh read_input(const std::string& path, const std::string& size, Report& report, Progress& progress) {
  report.set_input(path);
  Mesh mesh;
  {
    auto stage = report.stage("read", &progress);
    mesh = read_mesh(path);
  }
  if (!size.empty()) {
    const double mm = length_option(size, "--size");
    report.parameters()["size_mm"] = mm;
    scale_to_size(mesh, mm);
  }
  return mesh;
}

namespace {

struct InfoArgs {
  std::string mesh;
  bool json = false;
  std::string size;
  bool skip_self_intersections = false;
};

void print_human(const std::string& path, const MeshInfo& i) {
  auto yes = [](bool b) { return b ? "yes" : "no"; };
  std::printf("%s\n", path.c_str());
  std::printf("  vertices            %d\n", i.vertices);
  std::printf("  faces               %d\n", i.faces);
  std::printf("  edges               %d\n", i.edges);
  std::printf("  components          %d\n", i.components);
  std::printf("  boundary loops      %d (%d boundary edges)\n", i.boundary_loops, i.boundary_edges);
  std::printf("  non-manifold        %d edges, %d vertices\n", i.non_manifold_edges, i.non_manifold_vertices);
  std::printf("  degenerate faces    %d\n", i.degenerate_faces);
  std::printf("  self-intersections  %d face pairs\n", i.self_intersections);
  if (i.genus) std::printf("  genus               %d\n", *i.genus);
  else std::printf("  genus               n/a (non-manifold)\n");
  std::printf("  euler char.         %d\n", i.euler_characteristic);
  std::printf("  watertight          %s\n", yes(i.watertight));
  if (i.volume) std::printf("  volume              %.6g\n", *i.volume);
  std::printf("  area                %.6g\n", i.area);
  std::printf("  bbox                [%.6g %.6g %.6g] - [%.6g %.6g %.6g] (diagonal %.6g)\n", i.bbox.min.x(),
              i.bbox.min.y(), i.bbox.min.z(), i.bbox.max.x(), i.bbox.max.y(), i.bbox.max.z(), i.bbox.diagonal());
  std::printf("  clean               %s\n", yes(i.clean()));
}

int run_info(const InfoArgs& args, const GlobalOptions& global) {
  Report report("info", global.argc, global.argv);
  // info is quick: progress only on a terminal, so piped output stays just the report.
  Progress progress(global.quiet || args.json || !isatty(STDERR_FILENO));
  Mesh mesh = read_input(args.mesh, args.size, report, progress);
  MeshInfo info;
  {
    auto stage = report.stage("analyse", &progress);
    InfoOptions options;
    options.self_intersections = !args.skip_self_intersections;
    info = mesh_info(mesh, options);
  }
  report.results() = to_json(info);
  if (args.json) {
    // Mesh keys at the top level for scripts (`jq .genus`), the report metadata beside them.
    Json out = to_json(info);
    out["report"] = report.finish();
    std::cout << out.dump(2) << "\n";
  } else {
    print_human(args.mesh, info);
  }
  return 0;
}

}  // namespace

void add_info_command(CLI::App& app, const GlobalOptions& global, Action& action) {
  auto args = std::make_shared<InfoArgs>();
  CLI::App* cmd = app.add_subcommand("info", "Report counts, topology, defects, genus, volume of a mesh");
  cmd->add_option("mesh", args->mesh, "Mesh file (.off .obj .ply .stl)")->required();
  cmd->add_flag("--json", args->json, "Print a JSON report on stdout");
  cmd->add_option("--size", args->size, "Rescale so the largest extent is this length (e.g. 400mm)");
  cmd->add_flag("--no-self-intersections", args->skip_self_intersections, "Skip the self-intersection test");
  cmd->callback([args, &global, &action] { action = [args, &global] { return run_info(*args, global); }; });
}

}  // namespace fabkit::cli
