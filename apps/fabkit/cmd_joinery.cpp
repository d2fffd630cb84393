// `fabkit joinery MESH -o OUT`: parses the options, runs joinery::build (joinery/pipeline.h) and
// writes its files (joinery/outputs.h) and report.json.
#include <cctype>

#include "commands.h"
#include "core/error.h"
#include "core/output.h"
#include "joinery/outputs.h"
#include "joinery/pipeline.h"

namespace fabkit::cli {

namespace {

struct JoineryArgs {
  std::string mesh, out;
  std::string size = "400mm", thickness = "3mm", kerf = "0.15mm", sheet = "600x400mm", spacing = "3mm";
  std::string depth;  // default: half the sampling radius, at least 4 thicknesses
  std::string method = "field", repair = "auto", regularize = "off";
  joinery::JoineryOptions options;  // the plain numbers, flags and lists
};

// "600x400mm" → {600, 400} (unit applies to both).
std::array<double, 2> parse_sheet(const std::string& text) {
  const auto x = text.find('x');
  if (x == std::string::npos || x == 0) throw InputError("--sheet: expected WxH with a unit, e.g. 600x400mm");
  std::string w = text.substr(0, x), h = text.substr(x + 1);
  std::string unit;
  while (!h.empty() && std::isalpha(static_cast<unsigned char>(h.back()))) {
    unit.insert(unit.begin(), h.back());
    h.pop_back();
  }
  if (unit.empty()) unit = "mm";
  return {length_option(w + unit, "--sheet"), length_option(h + unit, "--sheet")};
}

int run_joinery(const JoineryArgs& args, const GlobalOptions& global) {
  Report report("joinery", global.argc, global.argv);
  Progress progress(global.quiet);
  OutputDir dir(args.out);
  joinery::JoineryOptions o = args.options;
  o.method = joinery::parse_method(args.method);
  o.size_mm = length_option(args.size, "--size");
  o.thickness_mm = length_option(args.thickness, "--thickness");
  o.kerf_mm = length_option(args.kerf, "--kerf");
  o.spacing_mm = length_option(args.spacing, "--spacing");
  const auto sheet = parse_sheet(args.sheet);
  o.sheet_width_mm = sheet[0];
  o.sheet_height_mm = sheet[1];
  o.depth_mm = args.depth.empty() ? 0.0 : length_option(args.depth, "--depth");
  o.repair = parse_repair_mode(args.repair);
  o.regularize = args.regularize == "on";
  o.input_name = args.mesh;
  o.validate();
  report.parameters() = {{"method", args.method},        {"size", args.size},       {"thickness_mm", o.thickness_mm},
                         {"kerf_mm", o.kerf_mm},         {"sheet_mm", sheet},       {"spacing_mm", o.spacing_mm},
                         {"radius", o.radius},           {"repair", args.repair},   {"size_mm", o.size_mm}};
  const joinery::JoineryResult r = joinery::build(read_input(args.mesh, "", report, progress), o, progress.callback());
  report.parameters()["radius_mm"] = r.radius_mm;
  if (o.method == joinery::Method::kField) report.parameters()["depth_mm"] = r.depth_mm;
  if (!o.field_file.empty()) report.parameters()["field"] = o.field_file;
  report.add_stages(r.stages);
  {
    auto stage = report.stage("write", &progress);
    write_joinery_outputs(r, dir);
  }
  report.results() = r.to_json();
  report.write(dir.file("report.json"));
  dir.commit();
  progress.message(r.summary() + "; wrote " + args.out + "/{" + joinery::kJoineryOutputs + ", report.json}");
  return 0;
}

}  // namespace

void add_joinery_command(CLI::App& app, const GlobalOptions& global, Action& action) {
  auto args = std::make_shared<JoineryArgs>();
  joinery::JoineryOptions& o = args->options;
  CLI::App* cmd = app.add_subcommand("joinery", "Interlocking flat slices for a laser cutter, with assembly order (chapter 3)");
  cmd->add_option("mesh", args->mesh, "Input mesh (.off .obj .ply .stl)")->required();
  cmd->add_option("-o,--output", args->out, "Output folder: sheets/, assembly.json, structure.glb, report.json")
      ->required();
  cmd->add_option("--size", args->size, "Largest extent of the finished object")->capture_default_str();
  cmd->add_option("--thickness", args->thickness, "Sheet thickness")->capture_default_str();
  cmd->add_option("--kerf", args->kerf, "Laser kerf (cut paths are compensated by half of it)")->capture_default_str();
  cmd->add_option("--sheet", args->sheet, "Sheet size WxH")->capture_default_str();
  cmd->add_option("--spacing", args->spacing, "Least distance between parts on a sheet")->capture_default_str();
  cmd->add_option("--radius", o.radius, "Slice spacing as a fraction of the bounding-box diagonal")
      ->capture_default_str();
  cmd->add_option("--depth", args->depth, "Ribbon depth into the volume (field method; default max(r/2, 4τ))");
  cmd->add_option("--delta", o.delta_deg, "Perfect-fit tolerance δ in degrees")->capture_default_str();
  cmd->add_option("--seed", o.seed, "Seed of the sink-set search")->capture_default_str();
  cmd->add_option("--method", args->method,
                  "field: ribbons along the cross-field (thesis §3.4-3.6); waffle: axis-aligned slices (Fig. 3.2a)")
      ->check(CLI::IsMember({"field", "waffle"}))
      ->capture_default_str();
  cmd->add_option("--repair", args->repair, "auto: repair broken input; off: refuse it")->capture_default_str();
  cmd->add_option("--regularize", args->regularize, "Global regularization of the traces (thesis §3.4.5)")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  cmd->add_flag("--rigid-substructures", o.rigid_substructures,
                "Also accept slices locked in triangles or four-cycles of non-parallel joints (thesis §3.4.3)");
  cmd->add_option("--field", o.field_file, "Cross-field file (as written by `fabkit field`) instead of computing one");
  cmd->add_option("--sink", o.sinks, "Slices (numbers as in assembly.json \"slice\") that must be sinks")
      ->delimiter(',');
  cmd->add_option("--split", o.splits, "Slices to split once more (assembly.json \"slice\")")->delimiter(',');
  cmd->callback([args, &global, &action] { action = [args, &global] { return run_joinery(*args, global); }; });
}

}  // namespace fabkit::cli
