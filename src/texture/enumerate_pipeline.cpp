#include "texture/enumerate_pipeline.h"

#include <cstdio>

#include "core/io/text_output.h"
#include "texture/wire_io.h"

namespace fabkit::texture {

EnumerateResult enumerate(const EnumerateOptions& options, const ProgressCallback& progress) {
  StageLog log(progress);
  EnumerateResult result;
  {
    auto stage = log.stage("enumerate");
    EnumerateOptions o = options;
    if (!o.progress) o.progress = log.fraction_callback();
    result.enumeration = enumerate_topologies(o);
  }
  for (const EnumeratedTopology& t : result.enumeration.topologies) result.printable_at_default += t.printable_at_default;
  result.stages = log.times();
  return result;
}

Json EnumerateResult::stats_json() const {
  const Enumeration& e = enumeration;
  Json stats;
  stats["candidates"] = e.candidates;
  Json stages = Json::array();
  for (const StageCount& s : e.stages) stages.push_back({{"filter", s.filter}, {"count", s.count}});
  stats["stages"] = stages;
  stats["topologies"] = e.topologies.size();
  stats["printable_at_default"] = printable_at_default;
  Json families = Json::array();
  for (const InterfaceFamily& f : e.families)
    families.push_back({{"id", f.id}, {"key", f.interface.key()}, {"size", f.members.size()}});
  stats["families"] = families;
  stats["enumeration_seconds"] = e.seconds;
  return stats;
}

std::string EnumerateResult::summary() const {
  const Enumeration& e = enumeration;
  std::string counts;
  for (const StageCount& s : e.stages) counts += " -> " + std::to_string(s.count);
  return std::to_string(e.candidates) + " candidates" + counts + " topologies (" +
         std::to_string(printable_at_default) + " printable at default positions, " +
         std::to_string(e.families.size()) + " interface families)";
}

void write_enumerate_outputs(const EnumerateResult& result, bool wires, const OutputDir& dir,
                             const ProgressCallback& progress) {
  const Enumeration& e = result.enumeration;
  write_text_file(dir.file("topologies.json"), topologies_json(e));
  if (!wires) return;
  StageLog log(progress);
  for (size_t i = 0; i < e.topologies.size(); ++i) {
    const EnumeratedTopology& t = e.topologies[i];
    char name[32];
    std::snprintf(name, sizeof name, "wires/%04d.wire", t.id);
    write_wire(dir.file(name), expand_pattern(Pattern::from_topology(t.edges)));
    log.update(static_cast<double>(i + 1) / static_cast<double>(e.topologies.size()));
  }
}

}  // namespace fabkit::texture
