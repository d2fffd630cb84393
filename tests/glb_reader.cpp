#include "glb_reader.h"

#include <tiny_gltf.h>

namespace fabkit::testing {

const GlbNode* Glb::node(const std::string& name) const {
  for (const GlbNode& n : nodes)
    if (n.name == name) return &n;
  return nullptr;
}

Glb read_glb(const std::string& path) {
  Glb out;
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string error, warning;
  out.loaded = loader.LoadBinaryFromFile(&model, &error, &warning, path);
  out.error = error + warning;
  if (!out.loaded) return out;
  for (const tinygltf::Node& node : model.nodes) {
    GlbNode n;
    n.name = node.name;
    if (node.mesh >= 0) {
      for (const tinygltf::Primitive& p : model.meshes[node.mesh].primitives) {
        const auto pos = p.attributes.find("POSITION");
        const int count = pos == p.attributes.end() ? 0 : static_cast<int>(model.accessors[pos->second].count);
        n.positions += count;
        n.has_colors = n.has_colors || p.attributes.count("COLOR_0") > 0;
        if (p.mode == TINYGLTF_MODE_TRIANGLES)
          n.triangles += (p.indices >= 0 ? static_cast<int>(model.accessors[p.indices].count) : count) / 3;
        if (p.mode == TINYGLTF_MODE_LINE_STRIP) {
          ++n.line_strips;
          n.line_points += count;
        }
      }
    }
    out.nodes.push_back(n);
  }
  return out;
}

}  // namespace fabkit::testing
