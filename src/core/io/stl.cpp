// STL meshes: ascii and binary (read and write).
#include "core/io/format_common.h"

#include "core/error.h"
#include "core/point_index.h"

namespace fabkit::io {

namespace {

// Corners are welded where bitwise equal (after -0 -> +0, PointIndex with tolerance 0), so the
// result is indexed.
PointIndex stl_welder(size_t expected_corners) {
  PointIndex index(0.0);
  index.reserve(expected_corners / 6 + 16);  // a closed mesh has about one vertex per 6 corners
  return index;
}

constexpr size_t kStlHeaderSize = 84;
constexpr size_t kStlTriangleSize = 50;

Mesh read_stl_binary(const std::string& path, std::string_view data) {
  const size_t size = data.size();
  if (size < kStlHeaderSize) {
    fail_byte(path, size, "truncated binary STL: the 84-byte header is incomplete");
  }
  const std::uint32_t n = load<std::uint32_t>(data.data() + 80, !kNativeLittle);
  const std::uint64_t expected = kStlHeaderSize + std::uint64_t{n} * kStlTriangleSize;
  if (size < expected) {
    fail_byte(path, size,
              "truncated binary STL: the header declares " + std::to_string(n) + " triangles (" +
                  std::to_string(expected) + " bytes), the file has " + std::to_string(size));
  }
  if (size > expected) {
    fail_byte(path, static_cast<size_t>(expected),
              std::to_string(size - expected) + " bytes after the " + std::to_string(n) +
                  " triangles the binary STL header declares");
  }
  if (n > static_cast<std::uint32_t>(std::numeric_limits<int>::max())) fail(path, "too many triangles");
  Mesh mesh;
  mesh.faces.reserve(n);
  PointIndex welder = stl_welder(size_t{n} * 3);
  for (std::uint32_t t = 0; t < n; ++t) {
    const size_t tri = kStlHeaderSize + size_t{t} * kStlTriangleSize;
    Tri face;
    for (int k = 0; k < 3; ++k) {
      const size_t at = tri + 12 + 12 * static_cast<size_t>(k);
      const float x = load<float>(data.data() + at, !kNativeLittle);
      const float y = load<float>(data.data() + at + 4, !kNativeLittle);
      const float z = load<float>(data.data() + at + 8, !kNativeLittle);
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
        fail_byte(path, at, "triangle " + std::to_string(t) + " has a non-finite vertex coordinate");
      }
      face[k] = welder.insert(Vec3(x, y, z));
    }
    mesh.faces.push_back(face);
  }
  mesh.positions = welder.points();
  require_faces(mesh, path);
  return mesh;
}

Mesh read_stl_ascii(const std::string& path, std::string_view text) {
  TextCursor in(text, path, '\0');
  Mesh mesh;
  // An ascii facet takes ~250 bytes.
  PointIndex welder = stl_welder(text.size() / 250 * 3);
  const auto expect = [&](std::string_view word) {
    const std::string_view got = in.any_token();
    if (!iequals(got, word)) {
      in.error("expected '" + std::string(word) + "', found " + (got.empty() ? "end of file" : quote(got)));
    }
  };
  std::vector<int> poly;
  bool any_solid = false;
  for (;;) {
    const std::string_view first = in.any_token();
    if (first.empty() && any_solid) break;
    if (!iequals(first, "solid")) {
      in.error("expected 'solid', found " + (first.empty() ? std::string("end of file") : quote(first)));
    }
    any_solid = true;
    in.next_line();  // the solid's name
    for (;;) {
      const std::string_view word = in.any_token();
      if (iequals(word, "endsolid")) {
        in.next_line();
        break;
      }
      if (!iequals(word, "facet")) {
        in.error("expected 'facet' or 'endsolid', found " +
                 (word.empty() ? std::string("end of file") : quote(word)));
      }
      expect("normal");
      // The normal is recomputed when needed and is not parsed: some exporters write
      // "-1.#IND00" or "nan" for degenerate facets.
      for (int k = 0; k < 3; ++k) {
        if (in.token().empty()) in.error("expected 3 normal components after 'facet normal'");
      }
      expect("outer");
      expect("loop");
      poly.clear();
      for (;;) {
        const std::string_view v = in.any_token();
        if (iequals(v, "endloop")) break;
        if (!iequals(v, "vertex")) {
          in.error("expected 'vertex' or 'endloop', found " +
                   (v.empty() ? std::string("end of file") : quote(v)));
        }
        const double x = in.read_coordinate("x coordinate");
        const double y = in.read_coordinate("y coordinate");
        const double z = in.read_coordinate("z coordinate");
        poly.push_back(welder.insert(Vec3(x, y, z)));
      }
      if (poly.size() < 3) {
        in.error("facet has " + std::to_string(poly.size()) + " vertices; at least 3 are needed");
      }
      add_fan(mesh, poly);
      expect("endfacet");
    }
  }
  mesh.positions = welder.points();
  require_faces(mesh, path);
  return mesh;
}

}  // namespace

// "solid" at the start is not enough to call a file ascii: many binary exporters begin their
// 80-byte header with it. Binary wins when its size check holds and ascii parsing fails, or when
// the start of the file holds control bytes no ascii STL contains.
Mesh read_stl(const std::string& path, std::string_view data) {
  size_t start = 0;
  while (start < data.size() && is_space(data[start])) ++start;
  const bool solid_prefix = data.size() - start >= 5 && iequals(data.substr(start, 5), "solid");
  if (!solid_prefix) return read_stl_binary(path, data);
  const bool binary_size_ok =
      data.size() >= kStlHeaderSize &&
      data.size() == kStlHeaderSize + std::uint64_t{load<std::uint32_t>(data.data() + 80, !kNativeLittle)} *
                                          kStlTriangleSize;
  if (binary_size_ok) {
    try {
      return read_stl_ascii(path, data);
    } catch (const InputError&) {
      return read_stl_binary(path, data);
    }
  }
  const size_t probe = std::min<size_t>(data.size(), 4096);
  for (size_t i = 0; i < probe; ++i) {
    const unsigned char c = static_cast<unsigned char>(data[i]);
    if (c < 32 && !is_space(static_cast<char>(c))) return read_stl_binary(path, data);
  }
  return read_stl_ascii(path, data);
}

std::string format_stl(const Mesh& mesh, bool binary) {
  OutBuffer out;
  if (binary) {
    // The 80-byte header must not start with "solid", or readers may take the file for ascii.
    char header[80] = {};
    std::snprintf(header, sizeof header, "fabkit binary STL");
    out.reserve(84 + static_cast<size_t>(mesh.num_faces()) * 50);
    out.text(std::string_view(header, sizeof header));
    out.binary_le(static_cast<std::uint32_t>(mesh.num_faces()));
    for (int f = 0; f < mesh.num_faces(); ++f) {
      const Vec3 n = face_normal(mesh, f);
      for (int k = 0; k < 3; ++k) out.binary_le(static_cast<float>(n[k]));
      for (int v : mesh.faces[f]) {
        for (int k = 0; k < 3; ++k) out.binary_le(static_cast<float>(mesh.positions[v][k]));
      }
      out.binary_le(static_cast<std::uint16_t>(0));
    }
  } else {
    out.text("solid fabkit\n");
    for (int f = 0; f < mesh.num_faces(); ++f) {
      const Vec3 n = face_normal(mesh, f);
      out.text("facet normal ");
      for (int k = 0; k < 3; ++k) {
        out.number(n[k]);
        out.chr(k < 2 ? ' ' : '\n');
      }
      out.text(" outer loop\n");
      for (int v : mesh.faces[f]) {
        out.text("  vertex ");
        for (int k = 0; k < 3; ++k) {
          out.number(mesh.positions[v][k]);
          out.chr(k < 2 ? ' ' : '\n');
        }
      }
      out.text(" endloop\nendfacet\n");
    }
    out.text("endsolid fabkit\n");
  }
  return out.data();
}

}  // namespace fabkit::io
