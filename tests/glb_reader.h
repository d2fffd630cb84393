// Reads a .glb with tinygltf's own loader (not fabkit's writer) for tests: what each node holds.
#pragma once

#include <string>
#include <vector>

namespace fabkit::testing {

struct GlbNode {
  std::string name;
  int triangles = 0;     //!< over its TRIANGLES primitives
  int line_strips = 0;   //!< LINE_STRIP primitives
  int line_points = 0;   //!< their points
  int positions = 0;     //!< POSITION entries over all primitives
  bool has_colors = false;  //!< some primitive has COLOR_0
};

struct Glb {
  bool loaded = false;
  std::string error;  //!< tinygltf's errors and warnings when not loaded
  std::vector<GlbNode> nodes;
  const GlbNode* node(const std::string& name) const;
};

Glb read_glb(const std::string& path);

}  // namespace fabkit::testing
