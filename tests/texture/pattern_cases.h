// Patterns the shape-derivative tests share: the examples and enumerated topologies with free
// offsets.
#pragma once

#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "testing.h"
#include "texture/enumerate.h"
#include "texture/pattern.h"

namespace fabkit::texture {

inline Pattern example(const char* name) {
  return read_pattern(std::string(FABKIT_SOURCE_DIR) + "/examples/patterns/" + name + ".json");
}

// The first enumerated topology (id order), printable at its default offsets, whose node kinds
// satisfy `wanted`; bars 1 mm thick (the automatic mesh resolution is then 20: fast enough here).
template <class Wanted>
Pattern first_enumerated(Wanted wanted) {
  static const Enumeration all = enumerate_topologies();
  for (const EnumeratedTopology& t : all.topologies) {
    std::set<NodeKind> kinds;
    for (int n : t.node_orbits) kinds.insert(base_nodes()[n].kind);
    if (t.printable_at_default && wanted(kinds)) return Pattern::from_topology(t.edges, ThicknessOn::kNodes, 1.0);
  }
  throw std::runtime_error("no such enumerated topology");
}

struct Case {
  const char* name;
  Pattern pattern;
};

inline std::vector<Case> velocity_cases() {
  return {{"cross", example("cross")},
          {"edge nodes", first_enumerated([](const auto& k) { return k.count(NodeKind::kEdge) > 0; })},
          {"face or interior nodes", first_enumerated([](const auto& k) {
             return k.count(NodeKind::kFace) + k.count(NodeKind::kInterior) > 0;
           })}};
}

}  // namespace fabkit::texture
