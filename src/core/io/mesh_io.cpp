// Mesh readers and writers. Every reader loads the whole file with one fread and parses the
// buffer with std::from_chars: iostreams per token and std::regex are 10-50x slower, and the
// speed budget (bunny00, 75k faces: binary <= 50 ms, text <= 150 ms) does not allow them.
#include "core/io/mesh_io.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "core/error.h"

namespace fabkit {
namespace {

// ---------------------------------------------------------------------------------------------
// Errors. Messages stay on one line: anything quoted from the file is cut and sanitised.

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw InputError(path + ": " + what);
}
[[noreturn]] void fail_line(const std::string& path, size_t line, const std::string& what) {
  throw InputError(path + ": line " + std::to_string(line) + ": " + what);
}
[[noreturn]] void fail_byte(const std::string& path, size_t byte, const std::string& what) {
  throw InputError(path + ": byte " + std::to_string(byte) + ": " + what);
}

std::string quote(std::string_view s) {
  constexpr size_t kMaxQuoted = 24;
  std::string out = "'";
  for (size_t i = 0; i < s.size() && i < kMaxQuoted; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    out += (c >= 32 && c < 127) ? static_cast<char>(c) : '?';
  }
  if (s.size() > kMaxQuoted) out += "...";
  return out + "'";
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

std::string extension_of(const std::string& path) {
  return lower(std::filesystem::path(path).extension().string());
}

std::string read_whole_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) fail(path, "cannot open file (it is a folder)");
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) fail(path, "cannot open file");
  // fread straight into a buffer of the file's size; the loop still copes with a file that
  // grows while it is read, or whose size is unknown (a pipe).
  std::string data;
  const auto size = std::filesystem::file_size(path, ec);
  data.resize(ec ? size_t{1} << 16 : static_cast<size_t>(size) + 1);
  size_t used = 0;
  for (;;) {
    used += std::fread(data.data() + used, 1, data.size() - used, file);
    if (used < data.size()) break;  // end of file (or an error, checked below)
    data.resize(data.size() * 2);
  }
  data.resize(used);
  const bool read_error = std::ferror(file);
  std::fclose(file);
  if (read_error) fail(path, "cannot read file");
  if (data.empty()) fail_byte(path, 0, "file is empty");
  return data;
}

// ---------------------------------------------------------------------------------------------
// Text parsing: a cursor over the whole buffer that counts lines as it skips.

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }
bool is_space(char c) { return is_blank(c) || c == '\n'; }

class TextCursor {
 public:
  //! `comment` starts a comment running to the end of the line ('\0': none).
  TextCursor(std::string_view text, const std::string& path, char comment)
      : p_(text.data()), end_(text.data() + text.size()), path_(path), comment_(comment) {}

  size_t line() const { return line_; }
  void set_line(size_t line) { line_ = line; }
  //! Numbers may then be on a later line than the previous one (PLY ascii items may wrap).
  void set_cross_lines(bool cross) { cross_lines_ = cross; }
  size_t remaining() const { return static_cast<size_t>(end_ - p_); }

  //! Skips blanks and a comment, staying on the current line.
  void skip_blanks() {
    while (p_ < end_) {
      if (is_blank(*p_)) {
        ++p_;
      } else if (comment_ && *p_ == comment_) {
        while (p_ < end_ && *p_ != '\n') ++p_;
      } else {
        break;
      }
    }
  }
  bool at_line_end() {
    skip_blanks();
    return p_ == end_ || *p_ == '\n';
  }
  //! Moves past the rest of the current line (whatever it holds).
  void next_line() {
    const void* nl = std::memchr(p_, '\n', static_cast<size_t>(end_ - p_));
    if (nl) {
      p_ = static_cast<const char*>(nl) + 1;
      ++line_;
    } else {
      p_ = end_;
    }
  }
  //! Skips blank lines and comment lines; false at end of file.
  bool skip_empty_lines() {
    for (;;) {
      skip_blanks();
      if (p_ == end_) return false;
      if (*p_ != '\n') return true;
      ++p_;
      ++line_;
    }
  }
  //! The next whitespace-separated token on the current line (empty at line end).
  std::string_view token() {
    skip_blanks();
    const char* start = p_;
    while (p_ < end_ && !is_space(*p_) && !is_comment(*p_)) ++p_;
    return {start, static_cast<size_t>(p_ - start)};
  }
  //! The next token, crossing line ends (empty at end of file).
  std::string_view any_token() {
    if (!skip_empty_lines()) return {};
    return token();
  }

  double read_double(const char* what) {
    const char* start = begin_number(what);
    double value = 0.0;
    const char* s = skip_plus(start);
    const auto [q, ec] = std::from_chars(s, end_, value);
    if (ec == std::errc::result_out_of_range) {
      error(std::string(what) + " " + quote(token_at(start)) + " is out of range");
    }
    end_number(start, q, ec == std::errc{}, what);
    return value;
  }
  //! A coordinate: a number that must be finite.
  double read_coordinate(const char* what) {
    const char* start = p_;
    const double value = read_double(what);
    if (!std::isfinite(value)) {
      skip_blanks();
      error(std::string(what) + " is not finite: " + quote(token_at(start_of_token(start))));
    }
    return value;
  }
  long long read_int(const char* what) {
    const char* start = begin_number(what);
    long long value = 0;
    const char* s = skip_plus(start);
    const auto [q, ec] = std::from_chars(s, end_, value);
    if (ec == std::errc::result_out_of_range) {
      error(std::string(what) + " " + quote(token_at(start)) + " is out of range");
    }
    end_number(start, q, ec == std::errc{}, what);
    return value;
  }
  //! Parses an integer at the cursor that may be followed by `stop` (OBJ "7/1/3"); the cursor
  //! ends after the integer.
  long long read_int_until(char stop, const char* what) {
    const char* start = begin_number(what);
    long long value = 0;
    const char* s = skip_plus(start);
    const auto [q, ec] = std::from_chars(s, end_, value);
    const bool ok = ec == std::errc{} && (q == end_ || is_space(*q) || *q == stop || is_comment(*q));
    if (!ok) error("malformed " + std::string(what) + " " + quote(token_at(start)));
    p_ = q;
    return value;
  }
  char peek() const { return p_ < end_ ? *p_ : '\0'; }
  bool at_end_of_token() const { return p_ == end_ || is_space(*p_) || is_comment(*p_); }
  void advance() { ++p_; }

  [[noreturn]] void error(const std::string& what) const { fail_line(path_, line_, what); }

 private:
  const char* begin_number(const char* what) {
    if (cross_lines_) {
      skip_empty_lines();
    } else {
      skip_blanks();
    }
    if (p_ == end_ || *p_ == '\n') error("expected " + std::string(what) + ", found end of line");
    return p_;
  }
  void end_number(const char* start, const char* q, bool parsed, const char* what) {
    if (!parsed || (q < end_ && !is_space(*q) && !is_comment(*q))) {
      error("malformed " + std::string(what) + " " + quote(token_at(start)));
    }
    p_ = q;
  }
  // With no comment character a NUL byte is data (and then a malformed token), not a comment.
  bool is_comment(char c) const { return comment_ != '\0' && c == comment_; }
  //! Where the number starts after an optional '+' (from_chars rejects '+'; "+-1" stays bad).
  const char* skip_plus(const char* start) const {
    return (*start == '+' && start + 1 < end_ && start[1] != '-') ? start + 1 : start;
  }
  const char* start_of_token(const char* p) const {
    while (p < end_ && is_blank(*p)) ++p;
    return p;
  }
  std::string_view token_at(const char* start) const {
    const char* e = start;
    while (e < end_ && !is_space(*e)) ++e;
    return {start, static_cast<size_t>(e - start)};
  }

  const char* p_;
  const char* end_;
  const std::string& path_;
  char comment_;
  size_t line_ = 1;
  bool cross_lines_ = false;
};

// Appends polygon `poly` as a triangle fan (v0, vi, vi+1).
void add_fan(Mesh& mesh, const std::vector<int>& poly) {
  for (size_t i = 1; i + 1 < poly.size(); ++i) mesh.faces.push_back({poly[0], poly[i], poly[i + 1]});
}

// Reads the `n` vertex indices of face `f` (OFF and ascii PLY share this layout), checks them
// against `nv`, and appends the face as a fan.
void read_indexed_face(TextCursor& in, Mesh& mesh, long long f, long long n, long long nv, std::vector<int>& poly) {
  if (n < 3) in.error("face " + std::to_string(f) + " has " + std::to_string(n) + " vertices; at least 3 are needed");
  poly.clear();
  for (long long k = 0; k < n; ++k) {
    const long long v = in.read_int("vertex index");
    if (v < 0 || v >= nv) {
      in.error("face " + std::to_string(f) + ": vertex index " + std::to_string(v) + " out of range [0, " +
               std::to_string(nv) + ")");
    }
    poly.push_back(static_cast<int>(v));
  }
  add_fan(mesh, poly);
}

void require_faces(const Mesh& mesh, const std::string& path) {
  if (mesh.faces.empty()) fail(path, "no faces (a triangle mesh is expected, not a point cloud)");
}

// ---------------------------------------------------------------------------------------------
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

// ---------------------------------------------------------------------------------------------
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

// ---------------------------------------------------------------------------------------------
// Binary helpers.

template <class T>
T load(const char* p, bool swap) {
  static_assert(std::is_trivially_copyable_v<T>);
  char bytes[sizeof(T)];
  std::memcpy(bytes, p, sizeof(T));
  if (swap) std::reverse(bytes, bytes + sizeof(T));
  T v;
  std::memcpy(&v, bytes, sizeof(T));
  return v;
}

constexpr bool kNativeLittle = std::endian::native == std::endian::little;

// ---------------------------------------------------------------------------------------------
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

// ---------------------------------------------------------------------------------------------
// STL. Corners are welded by exact position so the result is indexed.

// Open-addressing hash set of vertex positions, keyed on their bit patterns (exact welding:
// two corners merge only if all three coordinates are bitwise equal, after -0 -> +0).
class Welder {
 public:
  //! A closed mesh has about one vertex per 6 corners; the table grows for triangle soups.
  explicit Welder(Mesh& mesh, size_t expected_corners) : mesh_(mesh) {
    const size_t expected_vertices = expected_corners / 6 + 16;
    size_t capacity = 1024;
    while (capacity < expected_vertices * 3) capacity *= 2;
    slots_.assign(capacity, -1);
    mesh_.positions.reserve(expected_vertices);
  }
  int add(Vec3 p) {
    p += Vec3::Zero();  // -0.0 + 0.0 == +0.0: both zeros weld
    if (mesh_.positions.size() * 2 >= slots_.size()) grow();
    const size_t mask = slots_.size() - 1;
    for (size_t i = hash(p) & mask;; i = (i + 1) & mask) {
      const int v = slots_[i];
      if (v < 0) {
        slots_[i] = static_cast<int>(mesh_.positions.size());
        mesh_.positions.push_back(p);
        return slots_[i];
      }
      const Vec3& q = mesh_.positions[v];
      if (q.x() == p.x() && q.y() == p.y() && q.z() == p.z()) return v;
    }
  }

 private:
  static size_t hash(const Vec3& p) {
    // Float-derived doubles have 29 zero low mantissa bits, so the bits need a full avalanche
    // (murmur3's fmix64) before the table mask takes the low ones.
    std::uint64_t h = std::bit_cast<std::uint64_t>(p.x());
    h = h * 0x9e3779b97f4a7c15ULL ^ std::bit_cast<std::uint64_t>(p.y());
    h = h * 0x9e3779b97f4a7c15ULL ^ std::bit_cast<std::uint64_t>(p.z());
    h ^= h >> 33;
    h *= 0xff51afd7ed558ccdULL;
    h ^= h >> 33;
    h *= 0xc4ceb9fe1a85ec53ULL;
    h ^= h >> 33;
    return static_cast<size_t>(h);
  }
  void grow() {
    std::vector<int> old(slots_.size() * 2, -1);
    old.swap(slots_);
    const size_t mask = slots_.size() - 1;
    for (int v = 0; v < static_cast<int>(mesh_.positions.size()); ++v) {
      size_t i = hash(mesh_.positions[v]) & mask;
      while (slots_[i] >= 0) i = (i + 1) & mask;
      slots_[i] = v;
    }
  }
  Mesh& mesh_;
  std::vector<int> slots_;
};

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
  Welder welder(mesh, size_t{n} * 3);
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
      face[k] = welder.add(Vec3(x, y, z));
    }
    mesh.faces.push_back(face);
  }
  require_faces(mesh, path);
  return mesh;
}

Mesh read_stl_ascii(const std::string& path, std::string_view text) {
  TextCursor in(text, path, '\0');
  Mesh mesh;
  // An ascii facet takes ~250 bytes.
  Welder welder(mesh, text.size() / 250 * 3);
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
        poly.push_back(welder.add(Vec3(x, y, z)));
      }
      if (poly.size() < 3) {
        in.error("facet has " + std::to_string(poly.size()) + " vertices; at least 3 are needed");
      }
      add_fan(mesh, poly);
      expect("endfacet");
    }
  }
  require_faces(mesh, path);
  return mesh;
}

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

// ---------------------------------------------------------------------------------------------
// Writing: the whole file is built in memory and written with one fwrite.

class OutBuffer {
 public:
  void text(std::string_view s) { data_.append(s); }
  void chr(char c) { data_.push_back(c); }
  //! Shortest representation that round-trips the double exactly.
  void number(double v) {
    char buf[32];
    const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
    data_.append(buf, end);
  }
  void number(long long v) {
    char buf[24];
    const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
    data_.append(buf, end);
  }
  void number(int v) { number(static_cast<long long>(v)); }
  template <class T>
  void binary_le(T v) {
    static_assert(std::is_trivially_copyable_v<T>);
    char bytes[sizeof(T)];
    std::memcpy(bytes, &v, sizeof(T));
    if constexpr (std::endian::native == std::endian::big) std::reverse(bytes, bytes + sizeof(T));
    data_.append(bytes, sizeof(T));
  }
  void reserve(size_t n) { data_.reserve(n); }
  const std::string& data() const { return data_; }
  //! "PREFIXx y z\n" for every position.
  void vertex_lines(std::string_view prefix, const std::vector<Vec3>& positions) {
    for (const Vec3& p : positions) {
      text(prefix);
      number(p.x());
      chr(' ');
      number(p.y());
      chr(' ');
      number(p.z());
      chr('\n');
    }
  }
  //! "PREFIXa b c\n" for every face, indices shifted by `base` (1 for OBJ).
  void face_lines(std::string_view prefix, const std::vector<Tri>& faces, int base) {
    for (const Tri& t : faces) {
      text(prefix);
      number(t[0] + base);
      chr(' ');
      number(t[1] + base);
      chr(' ');
      number(t[2] + base);
      chr('\n');
    }
  }

 private:
  std::string data_;
};

void write_file(const std::string& path, const std::string& data) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) fail(path, "cannot write file (folder missing or not writable)");
  const size_t written = std::fwrite(data.data(), 1, data.size(), file);
  const bool close_failed = std::fclose(file) != 0;
  if (written != data.size() || close_failed) fail(path, "write failed (disk full?)");
}

void check_indices(const Mesh& mesh, const std::string& path) {
  const int nv = mesh.num_vertices();
  for (int f = 0; f < mesh.num_faces(); ++f) {
    for (int v : mesh.faces[f]) {
      if (v < 0 || v >= nv) {
        fail(path, "cannot write: face " + std::to_string(f) + " has vertex index " +
                       std::to_string(v) + " out of range [0, " + std::to_string(nv) + ")");
      }
    }
  }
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

std::string format_obj(const Mesh& mesh) {
  OutBuffer out;
  out.reserve(static_cast<size_t>(mesh.num_vertices()) * 62 + static_cast<size_t>(mesh.num_faces()) * 26 + 64);
  out.text("# fabkit\n");
  out.vertex_lines("v ", mesh.positions);
  out.face_lines("f ", mesh.faces, 1);
  return out.data();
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

}  // namespace

Mesh read_mesh(const std::string& path) {
  const std::string ext = extension_of(path);
  if (ext.empty()) fail(path, "no file extension to tell the mesh format (expected .off .obj .ply .stl)");
  if (ext != ".off" && ext != ".obj" && ext != ".ply" && ext != ".stl") {
    fail(path, "unknown mesh file extension " + quote(ext) + " (expected .off .obj .ply .stl)");
  }
  const std::string data = read_whole_file(path);
  if (ext == ".off") return read_off(path, data);
  if (ext == ".obj") return read_obj(path, data);
  if (ext == ".ply") return read_ply(path, data);
  return read_stl(path, data);
}

void write_mesh(const Mesh& mesh, const std::string& path, const WriteOptions& options) {
  const std::string ext = extension_of(path);
  if (ext.empty()) fail(path, "no file extension to tell the mesh format (expected .off .obj .ply .stl .3mf .glb)");
  if (ext != ".off" && ext != ".obj" && ext != ".ply" && ext != ".stl" && ext != ".3mf" && ext != ".glb") {
    fail(path, "unknown mesh file extension " + quote(ext) + " (expected .off .obj .ply .stl .3mf .glb)");
  }
  check_indices(mesh, path);
  if (ext == ".3mf") return write_3mf(mesh, path);
  if (ext == ".glb") {
    GlbScene scene;
    scene.parts.push_back({mesh, {}, {}, {0.8f, 0.8f, 0.8f}, "mesh"});
    return write_glb(scene, path);
  }
  std::string data;
  if (ext == ".off") data = format_off(mesh);
  if (ext == ".obj") data = format_obj(mesh);
  if (ext == ".ply") data = format_ply(mesh, options.binary);
  if (ext == ".stl") data = format_stl(mesh, options.binary);
  write_file(path, data);
}

}  // namespace fabkit
