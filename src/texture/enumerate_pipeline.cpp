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
  const Enumeration& e = result.enumeration;
  EnumerateStats& st = result.stats;
  st.candidates = e.candidates;
  st.stages = e.stages;
  st.topologies = static_cast<int>(e.topologies.size());
  for (const EnumeratedTopology& t : e.topologies) st.printable_at_default += t.printable_at_default;
  for (const InterfaceFamily& f : e.families)
    st.families.push_back({f.id, f.interface.key(), static_cast<int>(f.members.size())});
  st.enumeration_seconds = e.seconds;
  result.stages = log.times();
  return result;
}

Json EnumerateStats::to_json() const {
  Json stats;
  stats["candidates"] = candidates;
  Json counts = Json::array();
  for (const StageCount& s : stages) counts.push_back({{"filter", s.filter}, {"count", s.count}});
  stats["stages"] = counts;
  stats["topologies"] = topologies;
  stats["printable_at_default"] = printable_at_default;
  Json fams = Json::array();
  for (const Family& f : families) fams.push_back({{"id", f.id}, {"key", f.key}, {"size", f.size}});
  stats["families"] = fams;
  stats["enumeration_seconds"] = enumeration_seconds;
  return stats;
}

std::string EnumerateResult::summary() const {
  const Enumeration& e = enumeration;
  std::string counts;
  for (const StageCount& s : e.stages) counts += " -> " + std::to_string(s.count);
  return std::to_string(e.candidates) + " candidates" + counts + " topologies (" +
         std::to_string(stats.printable_at_default) + " printable at default positions, " +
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
