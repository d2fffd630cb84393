// `fabkit texture ...` subcommands (elastic textures, thesis chapter 5).
//   enumerate -o OUT [--wires]   pattern topologies of §5.3 with the count after every filter
#include <cstdio>

#include "commands.h"
#include "core/error.h"
#include "core/output.h"
#include "core/report.h"
#include "texture/enumerate.h"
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

}  // namespace

void add_texture_command(CLI::App& app, const GlobalOptions& global, Action& action) {
  CLI::App* texture =
      app.add_subcommand("texture", "Elastic textures: printable periodic microstructures (chapter 5)");
  texture->require_subcommand(1);
  add_enumerate_command(*texture, global, action);
}

}  // namespace fabkit::cli
