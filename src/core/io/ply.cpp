// PLY meshes: ascii, binary little- and big-endian (read and write).
#include "core/io/format_common.h"

namespace fabkit::io {

namespace {

// PLY: header, then elements in header order (ascii, binary_little_endian, binary_big_endian).

enum class PlyType : std::uint8_t { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

size_t ply_size(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
    case PlyType::kUint8: return 1;
    case PlyType::kInt16:
    case PlyType::kUint16: return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32: return 4;
    case PlyType::kFloat64: return 8;
  }
  return 0;
}
bool ply_is_integer(PlyType t) { return t != PlyType::kFloat32 && t != PlyType::kFloat64; }

bool parse_ply_type(std::string_view s, PlyType& t) {
  static constexpr std::pair<std::string_view, PlyType> kNames[] = {
      {"char", PlyType::kInt8},     {"int8", PlyType::kInt8},       {"uchar", PlyType::kUint8},
      {"uint8", PlyType::kUint8},   {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUint16}, {"uint16", PlyType::kUint16},   {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},   {"uint", PlyType::kUint32},     {"uint32", PlyType::kUint32},
      {"float", PlyType::kFloat32}, {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64}};
  for (const auto& [name, type] : kNames) {
    if (s == name) {
      t = type;
      return true;
    }
  }
  return false;
}

double load_ply_real(const char* p, PlyType t, bool swap) {
  switch (t) {
    case PlyType::kInt8: return load<std::int8_t>(p, swap);
    case PlyType::kUint8: return load<std::uint8_t>(p, swap);
    case PlyType::kInt16: return load<std::int16_t>(p, swap);
    case PlyType::kUint16: return load<std::uint16_t>(p, swap);
    case PlyType::kInt32: return load<std::int32_t>(p, swap);
    case PlyType::kUint32: return load<std::uint32_t>(p, swap);
    case PlyType::kFloat32: return load<float>(p, swap);
    case PlyType::kFloat64: return load<double>(p, swap);
  }
  return 0.0;
}
// Only called for integer types (checked when the header is parsed).
long long load_ply_int(const char* p, PlyType t, bool swap) {
  switch (t) {
    case PlyType::kInt8: return load<std::int8_t>(p, swap);
    case PlyType::kUint8: return load<std::uint8_t>(p, swap);
    case PlyType::kInt16: return load<std::int16_t>(p, swap);
    case PlyType::kUint16: return load<std::uint16_t>(p, swap);
    case PlyType::kInt32: return load<std::int32_t>(p, swap);
    case PlyType::kUint32: return load<std::uint32_t>(p, swap);
    default: return 0;
  }
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;  // of the values (list items for a list)
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;
  int role = -1;  // vertex: 0/1/2 for x/y/z; face: 3 for the index list; -1: skipped
};
constexpr int kRoleIndices = 3;

struct PlyElement {
  std::string name;
  long long count = 0;
  std::vector<PlyProperty> properties;
  size_t line = 0;  // header line, for messages
  //! Bytes one binary item takes at least (list counts, but no list items).
  size_t min_binary_size() const {
    size_t n = 0;
    for (const PlyProperty& p : properties) n += p.is_list ? ply_size(p.count_type) : ply_size(p.type);
    return n;
  }
};

enum class PlyFormat { kAscii, kBinaryLittle, kBinaryBig };

struct PlyHeader {
  PlyFormat format = PlyFormat::kAscii;
  std::vector<PlyElement> elements;
  int vertex_element = -1;
  int face_element = -1;
  size_t data_offset = 0;  // first byte after "end_header\n"
  size_t data_line = 0;    // line number of the first ascii data line
};

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> words;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_blank(line[i])) ++i;
    const size_t start = i;
    while (i < line.size() && !is_blank(line[i])) ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

PlyHeader parse_ply_header(const std::string& path, std::string_view data) {
  PlyHeader header;
  size_t pos = 0;
  size_t line_no = 0;
  bool have_format = false;
  for (;;) {
    const size_t nl = data.find('\n', pos);
    ++line_no;
    if (nl == std::string_view::npos) fail_line(path, line_no, "file ends before 'end_header'");
    std::string_view line = data.substr(pos, nl - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = nl + 1;
    if (line_no == 1) {
      if (line != "ply") fail_line(path, 1, "not a PLY file: expected 'ply', found " + quote(line));
      continue;
    }
    const std::vector<std::string_view> w = split_words(line);
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
    const auto bad = [&](const std::string& what) { fail_line(path, line_no, what); };
    if (w[0] == "end_header") break;
    if (w[0] == "format") {
      if (w.size() != 3) bad("expected 'format <ascii|binary_little_endian|binary_big_endian> 1.0'");
      if (w[1] == "ascii") header.format = PlyFormat::kAscii;
      else if (w[1] == "binary_little_endian") header.format = PlyFormat::kBinaryLittle;
      else if (w[1] == "binary_big_endian") header.format = PlyFormat::kBinaryBig;
      else bad("unknown PLY format " + quote(w[1]));
      have_format = true;
    } else if (w[0] == "element") {
      if (w.size() != 3) bad("expected 'element <name> <count>'");
      PlyElement e;
      e.name = std::string(w[1]);
      e.line = line_no;
      const auto [q, ec] = std::from_chars(w[2].data(), w[2].data() + w[2].size(), e.count);
      if (ec != std::errc{} || q != w[2].data() + w[2].size() || e.count < 0) {
        bad("malformed element count " + quote(w[2]));
      }
      if (e.name == "vertex") {
        if (header.vertex_element >= 0) bad("second 'vertex' element");
        header.vertex_element = static_cast<int>(header.elements.size());
      } else if (e.name == "face") {
        if (header.face_element >= 0) bad("second 'face' element");
        header.face_element = static_cast<int>(header.elements.size());
      }
      header.elements.push_back(std::move(e));
    } else if (w[0] == "property") {
      if (header.elements.empty()) bad("'property' before any 'element'");
      PlyProperty prop;
      if (w.size() >= 2 && w[1] == "list") {
        if (w.size() != 5) bad("expected 'property list <count type> <item type> <name>'");
        if (!parse_ply_type(w[2], prop.count_type)) bad("unknown PLY type " + quote(w[2]));
        if (!parse_ply_type(w[3], prop.type)) bad("unknown PLY type " + quote(w[3]));
        if (!ply_is_integer(prop.count_type)) bad("list count type must be an integer type");
        prop.is_list = true;
        prop.name = std::string(w[4]);
      } else {
        if (w.size() != 3) bad("expected 'property <type> <name>'");
        if (!parse_ply_type(w[1], prop.type)) bad("unknown PLY type " + quote(w[1]));
        prop.name = std::string(w[2]);
      }
      const int element = static_cast<int>(header.elements.size()) - 1;
      if (element == header.vertex_element) {
        const int axis = prop.name == "x" ? 0 : prop.name == "y" ? 1 : prop.name == "z" ? 2 : -1;
        if (axis >= 0) {
          if (prop.is_list) bad("vertex property '" + prop.name + "' must not be a list");
          prop.role = axis;
        }
      } else if (element == header.face_element &&
                 (prop.name == "vertex_indices" || prop.name == "vertex_index")) {
        if (!prop.is_list) bad("face property '" + prop.name + "' must be a list");
        if (!ply_is_integer(prop.type)) bad("face vertex indices must have an integer type");
        prop.role = kRoleIndices;
      }
      header.elements.back().properties.push_back(std::move(prop));
    } else {
      bad("unknown PLY header keyword " + quote(w[0]));
    }
  }
  if (!have_format) fail_line(path, line_no, "PLY header has no 'format' line");
  if (header.vertex_element < 0) fail_line(path, line_no, "PLY header has no 'vertex' element");
  const PlyElement& ve = header.elements[header.vertex_element];
  for (int axis = 0; axis < 3; ++axis) {
    const bool found = std::any_of(ve.properties.begin(), ve.properties.end(),
                                   [&](const PlyProperty& p) { return p.role == axis; });
    if (!found) fail_line(path, ve.line, std::string("vertex element has no '") + "xyz"[axis] + "' property");
  }
  if (header.face_element >= 0) {
    const PlyElement& fe = header.elements[header.face_element];
    const int n = static_cast<int>(std::count_if(fe.properties.begin(), fe.properties.end(),
                                                 [](const PlyProperty& p) { return p.role == kRoleIndices; }));
    if (n != 1) fail_line(path, fe.line, "face element needs exactly one 'vertex_indices' list property");
  }
  if (ve.count > std::numeric_limits<int>::max()) {
    fail_line(path, ve.line, std::to_string(ve.count) + " vertices are more than fabkit supports (" +
                                 std::to_string(std::numeric_limits<int>::max()) + ")");
  }
  header.data_offset = pos;
  header.data_line = line_no + 1;
  return header;
}

// Binary PLY body. Sizes are checked before every read, so truncation names the byte where the
// data runs out.
void read_ply_binary(const std::string& path, std::string_view data, const PlyHeader& header, Mesh& mesh) {
  const bool swap = (header.format == PlyFormat::kBinaryLittle) != kNativeLittle;
  const char* base = data.data();
  size_t pos = header.data_offset;
  const size_t size = data.size();
  const long long nv = header.vertex_element >= 0 ? header.elements[header.vertex_element].count : 0;
  std::vector<int> poly;
  for (size_t ei = 0; ei < header.elements.size(); ++ei) {
    const PlyElement& e = header.elements[ei];
    const bool is_vertex = static_cast<int>(ei) == header.vertex_element;
    const bool is_face = static_cast<int>(ei) == header.face_element;
    const size_t min_size = e.min_binary_size();
    if (min_size == 0) continue;
    // Before reserving anything: can the rest of the file hold this many items at all?
    if (static_cast<unsigned long long>(e.count) > (size - pos) / min_size) {
      fail_byte(path, size,
                "file truncated: element '" + e.name + "' declares " + std::to_string(e.count) +
                    " items of at least " + std::to_string(min_size) + " bytes, but only " +
                    std::to_string(size - pos) + " bytes follow byte " + std::to_string(pos));
    }
    if (is_vertex) mesh.positions.reserve(static_cast<size_t>(e.count));
    if (is_face) mesh.faces.reserve(static_cast<size_t>(e.count));
    const auto truncated = [&](long long item) {
      fail_byte(path, size,
                "file truncated inside " + e.name + " " + std::to_string(item) + " of " +
                    std::to_string(e.count));
    };
    for (long long item = 0; item < e.count; ++item) {
      Vec3 p = Vec3::Zero();
      const size_t item_start = pos;
      for (const PlyProperty& prop : e.properties) {
        if (!prop.is_list) {
          const size_t n = ply_size(prop.type);
          if (size - pos < n) truncated(item);
          if (prop.role >= 0 && is_vertex) p[prop.role] = load_ply_real(base + pos, prop.type, swap);
          pos += n;
          continue;
        }
        const size_t cn = ply_size(prop.count_type);
        if (size - pos < cn) truncated(item);
        const long long count = load_ply_int(base + pos, prop.count_type, swap);
        if (count < 0) fail_byte(path, pos, e.name + " " + std::to_string(item) + ": negative list length");
        pos += cn;
        const size_t n = ply_size(prop.type);
        if (static_cast<unsigned long long>(count) > (size - pos) / n) truncated(item);
        if (is_face && prop.role == kRoleIndices) {
          if (count < 3) {
            fail_byte(path, pos - cn,
                      "face " + std::to_string(item) + " has " + std::to_string(count) +
                          " vertices; at least 3 are needed");
          }
          poly.clear();
          for (long long k = 0; k < count; ++k) {
            const long long v = load_ply_int(base + pos, prop.type, swap);
            if (v < 0 || v >= nv) {
              fail_byte(path, pos,
                        "face " + std::to_string(item) + ": vertex index " + std::to_string(v) +
                            " out of range [0, " + std::to_string(nv) + ")");
            }
            poly.push_back(static_cast<int>(v));
            pos += n;
          }
          add_fan(mesh, poly);
        } else {
          pos += static_cast<size_t>(count) * n;
        }
      }
      if (is_vertex) {
        if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) {
          fail_byte(path, item_start, "vertex " + std::to_string(item) + " has a non-finite coordinate");
        }
        mesh.positions.push_back(p);
      }
    }
  }
  if (pos != size) {
    fail_byte(path, pos,
              std::to_string(size - pos) + " bytes of data after the elements the header declares");
  }
}

void read_ply_ascii(const std::string& path, std::string_view data, const PlyHeader& header, Mesh& mesh) {
  TextCursor in(data.substr(header.data_offset), path, '\0');
  in.set_line(header.data_line);
  in.set_cross_lines(true);
  const long long nv = header.vertex_element >= 0 ? header.elements[header.vertex_element].count : 0;
  std::vector<int> poly;
  for (size_t ei = 0; ei < header.elements.size(); ++ei) {
    const PlyElement& e = header.elements[ei];
    const bool is_vertex = static_cast<int>(ei) == header.vertex_element;
    const bool is_face = static_cast<int>(ei) == header.face_element;
    if (e.properties.empty()) continue;
    // Every value takes at least two bytes (a digit and a separator).
    if (static_cast<unsigned long long>(e.count) > in.remaining() / (2 * e.properties.size()) + 1) {
      in.error("element '" + e.name + "' declares " + std::to_string(e.count) +
               " items, more than the remaining " + std::to_string(in.remaining()) + " bytes can hold");
    }
    if (is_vertex) mesh.positions.reserve(static_cast<size_t>(e.count));
    if (is_face) mesh.faces.reserve(static_cast<size_t>(e.count));
    for (long long item = 0; item < e.count; ++item) {
      if (!in.skip_empty_lines()) {
        in.error("file ends after " + std::to_string(item) + " of the " + std::to_string(e.count) +
                 " '" + e.name + "' items the header declares");
      }
      Vec3 p = Vec3::Zero();
      for (const PlyProperty& prop : e.properties) {
        if (!prop.is_list) {
          static constexpr const char* kAxis[] = {"x coordinate", "y coordinate", "z coordinate"};
          if (is_vertex && prop.role >= 0) {
            p[prop.role] = in.read_coordinate(kAxis[prop.role]);
          } else {
            in.read_double(prop.name.c_str());  // skipped; any number will do, whatever its type
          }
          continue;
        }
        const long long count = in.read_int("list length");
        if (count < 0) in.error("negative list length");
        if (is_face && prop.role == kRoleIndices) {
          read_indexed_face(in, mesh, item, count, nv, poly);
        } else {
          for (long long k = 0; k < count; ++k) in.read_double(prop.name.c_str());
        }
      }
      if (is_vertex) mesh.positions.push_back(p);
      // Items are one per line in every writer we know; values may still wrap, so no next_line.
    }
  }
  if (in.skip_empty_lines()) in.error("unexpected data after the elements the header declares");
}

}  // namespace

Mesh read_ply(const std::string& path, std::string_view data) {
  const PlyHeader header = parse_ply_header(path, data);
  Mesh mesh;
  if (header.format == PlyFormat::kAscii) {
    read_ply_ascii(path, data, header, mesh);
  } else {
    read_ply_binary(path, data, header, mesh);
  }
  require_faces(mesh, path);
  return mesh;
}

std::string format_ply(const Mesh& mesh, bool binary) {
  OutBuffer out;
  out.text("ply\n");
  out.text(binary ? "format binary_little_endian 1.0\n" : "format ascii 1.0\n");
  out.text("comment written by fabkit\n");
  out.text("element vertex ");
  out.number(mesh.num_vertices());
  // Binary stores float32 (what most PLY consumers expect); ascii keeps full double precision.
  out.text(binary ? "\nproperty float x\nproperty float y\nproperty float z\n"
                  : "\nproperty double x\nproperty double y\nproperty double z\n");
  out.text("element face ");
  out.number(mesh.num_faces());
  out.text("\nproperty list uchar int vertex_indices\nend_header\n");
  if (binary) {
    out.reserve(out.data().size() + static_cast<size_t>(mesh.num_vertices()) * 12 +
                static_cast<size_t>(mesh.num_faces()) * 13);
    for (const Vec3& p : mesh.positions) {
      out.binary_le(static_cast<float>(p.x()));
      out.binary_le(static_cast<float>(p.y()));
      out.binary_le(static_cast<float>(p.z()));
    }
    for (const Tri& t : mesh.faces) {
      out.binary_le(static_cast<std::uint8_t>(3));
      out.binary_le(static_cast<std::int32_t>(t[0]));
      out.binary_le(static_cast<std::int32_t>(t[1]));
      out.binary_le(static_cast<std::int32_t>(t[2]));
    }
  } else {
    out.vertex_lines("", mesh.positions);
    out.face_lines("3 ", mesh.faces, 0);
  }
  return out.data();
}

}  // namespace fabkit::io
