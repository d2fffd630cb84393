#include "core/io/format_common.h"

#include <cstdio>
#include <filesystem>

#include "core/error.h"

namespace fabkit::io {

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

}  // namespace fabkit::io

namespace fabkit {

std::string file_extension(const std::string& path) { return io::lower(std::filesystem::path(path).extension().string()); }

}  // namespace fabkit

namespace fabkit::io {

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

}  // namespace fabkit::io
