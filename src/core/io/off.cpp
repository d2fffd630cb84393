// OFF meshes (read and write).
#include "core/io/format_common.h"

namespace fabkit::io {

// OFF: [ST][C][N]OFF keyword, "V F E" counts (on the keyword's line or the next), V vertex lines
// and F face lines. Extra values on a line (normals, colours, texture coordinates) are ignored,
// which is how the COFF/NOFF/STOFF variants and per-face colours are tolerated.
Mesh read_off(const std::string& path, std::string_view text) {
  TextCursor in(text, path, '#');
  if (!in.skip_empty_lines()) in.error("no OFF header (file holds only comments or blanks)");
  const std::string_view keyword = in.token();
  std::string_view rest = keyword;
  if (rest.starts_with("ST")) rest.remove_prefix(2);
  if (rest.starts_with("C")) rest.remove_prefix(1);
  if (rest.starts_with("N")) rest.remove_prefix(1);
  if (rest.starts_with("4") || rest.starts_with("n")) in.error("4D/nD OFF variants are not supported");
  if (rest != "OFF") in.error("expected the OFF header keyword, found " + quote(keyword));
  if (!in.at_line_end()) {
    const char c = in.peek();
    if (!(c >= '0' && c <= '9') && c != '+') {
      const std::string_view word = in.token();
      if (iequals(word, "BINARY")) in.error("binary OFF is not supported; convert it to ascii OFF");
      in.error("unexpected " + quote(word) + " after the OFF keyword");
    }
  } else {
    in.next_line();
    if (!in.skip_empty_lines()) in.error("file ends before the vertex/face counts");
  }
  const long long nv = in.read_int("vertex count");
  const long long nf = in.read_int("face count");
  if (!in.at_line_end()) in.read_int("edge count");  // unused; some writers omit it
  if (!in.at_line_end()) in.error("unexpected " + quote(in.token()) + " after the counts");
  if (nv < 0 || nf < 0) in.error("negative vertex or face count");
  // Guard the reserve below against absurd counts: a vertex line takes >= 6 bytes ("0 0 0\n"),
  // a face line >= 8 ("3 0 1 2\n"), minus one newline for the last line of the file.
  const size_t remaining = in.remaining();
  if (nv > std::numeric_limits<int>::max() || nf > std::numeric_limits<int>::max() ||
      static_cast<unsigned long long>(nv * 6 + nf * 8) > remaining + 1) {
    in.error("header declares " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
             " faces, more than the remaining " + std::to_string(remaining) + " bytes can hold");
  }
  in.next_line();

  Mesh mesh;
  mesh.positions.reserve(static_cast<size_t>(nv));
  mesh.faces.reserve(static_cast<size_t>(nf));
  for (long long i = 0; i < nv; ++i) {
    if (!in.skip_empty_lines()) {
      in.error("file ends after " + std::to_string(i) + " of the " + std::to_string(nv) +
               " vertices the header declares");
    }
    const double x = in.read_coordinate("x coordinate");
    const double y = in.read_coordinate("y coordinate");
    const double z = in.read_coordinate("z coordinate");
    mesh.positions.emplace_back(x, y, z);
    in.next_line();
  }
  std::vector<int> poly;
  for (long long f = 0; f < nf; ++f) {
    if (!in.skip_empty_lines()) {
      in.error("file ends after " + std::to_string(f) + " of the " + std::to_string(nf) +
               " faces the header declares");
    }
    const long long n = in.read_int("face vertex count");
    read_indexed_face(in, mesh, f, n, nv, poly);
    in.next_line();  // per-face colour, if any
  }
  if (in.skip_empty_lines()) {
    in.error("unexpected data after the " + std::to_string(nv) + " vertices and " +
             std::to_string(nf) + " faces the header declares");
  }
  require_faces(mesh, path);
  return mesh;
}

std::string format_off(const Mesh& mesh) {
  OutBuffer out;
  out.reserve(static_cast<size_t>(mesh.num_vertices()) * 60 + static_cast<size_t>(mesh.num_faces()) * 24 + 64);
  out.text("OFF\n");
  out.number(mesh.num_vertices());
  out.chr(' ');
  out.number(mesh.num_faces());
  out.text(" 0\n");
  out.vertex_lines("", mesh.positions);
  out.face_lines("3 ", mesh.faces, 0);
  return out.data();
}

}  // namespace fabkit::io
