// What the mesh format readers and writers share (internal to src/core/io): one-line errors that
// name the file and the line or byte, a text cursor over the whole buffer, little helpers for
// binary data, and the in-memory output buffer. One file per format: off.cpp, obj.cpp, ply.cpp,
// stl.cpp; mesh_io.cpp dispatches on the extension.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <vector>

#include "core/io/mesh_io.h"
#include "core/mesh.h"

namespace fabkit::io {

// ---------------------------------------------------------------------------------------------
// Errors. Messages stay on one line: anything quoted from the file is cut and sanitised.

[[noreturn]] void fail(const std::string& path, const std::string& what);
[[noreturn]] void fail_line(const std::string& path, size_t line, const std::string& what);
[[noreturn]] void fail_byte(const std::string& path, size_t byte, const std::string& what);
std::string quote(std::string_view s);
std::string lower(std::string_view s);
bool iequals(std::string_view a, std::string_view b);
std::string read_whole_file(const std::string& path);

// ---------------------------------------------------------------------------------------------
// Text parsing: a cursor over the whole buffer that counts lines as it skips.

inline bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }
inline bool is_space(char c) { return is_blank(c) || c == '\n'; }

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
void add_fan(Mesh& mesh, const std::vector<int>& poly);
// Reads the `n` vertex indices of face `f` (OFF and ascii PLY share this layout), checks them
// against `nv`, and appends the face as a fan.
void read_indexed_face(TextCursor& in, Mesh& mesh, long long f, long long n, long long nv, std::vector<int>& poly);
void require_faces(const Mesh& mesh, const std::string& path);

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

void write_file(const std::string& path, const std::string& data);
void check_indices(const Mesh& mesh, const std::string& path);

// The formats: a reader of the whole file's bytes and a writer to a string, per format.
Mesh read_off(const std::string& path, std::string_view text);
std::string format_off(const Mesh& mesh);
Mesh read_obj(const std::string& path, std::string_view text);
std::string format_obj(const Mesh& mesh);
Mesh read_ply(const std::string& path, std::string_view data);
std::string format_ply(const Mesh& mesh, bool binary);
Mesh read_stl(const std::string& path, std::string_view data);
std::string format_stl(const Mesh& mesh, bool binary);

}  // namespace fabkit::io
