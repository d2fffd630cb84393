// Wavefront OBJ meshes (read and write).
#include "core/io/format_common.h"

namespace fabkit::io {

// OBJ: "v x y z [w|r g b]" and "f" with i, i/j, i/j/k, i//k (negative = relative to the last
// vertex read). Every other statement is ignored.
Mesh read_obj(const std::string& path, std::string_view text) {
  // A binary file with an .obj name would otherwise parse to "no faces"; say what it is.
  const size_t probe = std::min<size_t>(text.size(), 1 << 16);
  if (const void* nul = std::memchr(text.data(), '\0', probe)) {
    fail_byte(path, static_cast<size_t>(static_cast<const char*>(nul) - text.data()),
              "NUL byte in a text OBJ file (is it binary?)");
  }
  TextCursor in(text, path, '#');
  Mesh mesh;
  // Rough reserve: the average OBJ line is ~30 bytes and meshes have about 2 faces per vertex.
  mesh.positions.reserve(text.size() / 90);
  mesh.faces.reserve(text.size() / 45);
  std::vector<int> poly;
  // Positive indices are checked once all vertices are known (a few writers emit faces first).
  long long max_index = 0;
  size_t max_index_line = 0;
  while (in.skip_empty_lines()) {
    const std::string_view keyword = in.token();
    if (keyword == "v") {
      const double x = in.read_coordinate("x coordinate");
      const double y = in.read_coordinate("y coordinate");
      const double z = in.read_coordinate("z coordinate");
      mesh.positions.emplace_back(x, y, z);
    } else if (keyword == "f") {
      poly.clear();
      while (!in.at_line_end()) {
        long long v = in.read_int_until('/', "face vertex index");
        // Texture and normal indices ("/j", "/j/k", "//k") are skipped unparsed.
        while (!in.at_end_of_token()) in.advance();
        const long long nv = static_cast<long long>(mesh.positions.size());
        if (v == 0) in.error("vertex index 0 is invalid (OBJ indices start at 1)");
        if (v < 0) {
          if (nv + v < 0) {
            in.error("relative vertex index " + std::to_string(v) + " points before the first vertex (" +
                     std::to_string(nv) + " read so far)");
          }
          v = nv + v;
        } else {
          if (v > max_index) {
            max_index = v;
            max_index_line = in.line();
          }
          v -= 1;
        }
        if (v > std::numeric_limits<int>::max()) in.error("vertex index out of range");
        poly.push_back(static_cast<int>(v));
      }
      if (poly.size() < 3) {
        in.error("face has " + std::to_string(poly.size()) + " vertices; at least 3 are needed");
      }
      add_fan(mesh, poly);
    }
    in.next_line();
  }
  if (max_index > static_cast<long long>(mesh.positions.size())) {
    fail_line(path, max_index_line,
              "vertex index " + std::to_string(max_index) + " out of range (file has " +
                  std::to_string(mesh.positions.size()) + " vertices)");
  }
  require_faces(mesh, path);
  return mesh;
}

std::string format_obj(const Mesh& mesh) {
  OutBuffer out;
  out.reserve(static_cast<size_t>(mesh.num_vertices()) * 62 + static_cast<size_t>(mesh.num_faces()) * 26 + 64);
  out.text("# fabkit\n");
  out.vertex_lines("v ", mesh.positions);
  out.face_lines("f ", mesh.faces, 1);
  return out.data();
}

}  // namespace fabkit::io
