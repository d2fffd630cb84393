#include <gtest/gtest.h>
#include <tiny_gltf.h>
#include <zip.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/io/mesh_io.h"
#include "core/shapes.h"
#include "testing.h"

namespace fabkit {
namespace {

std::string write_file(const std::string& name, const std::string& content) {
  static const std::string dir = testing::temp_dir();
  const std::string path = dir + "/" + name;
  std::ofstream(path, std::ios::binary) << content;
  return path;
}

// Little helper to hand-assemble binary PLY/STL content.
class Bytes {
 public:
  explicit Bytes(bool big_endian = false) : big_(big_endian) {}
  Bytes& text(const std::string& s) {
    data_ += s;
    return *this;
  }
  template <class T>
  Bytes& put(T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big_ == (std::endian::native == std::endian::little)) std::reverse(b, b + sizeof(T));
    data_.append(b, sizeof(T));
    return *this;
  }
  const std::string& str() const { return data_; }

 private:
  bool big_;
  std::string data_;
};

// Reads `path` expecting an InputError; returns its message after checking it is one line and
// names the file.
std::string read_error(const std::string& path) {
  try {
    read_mesh(path);
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    return what;
  } catch (const std::exception& e) {
    ADD_FAILURE() << path << ": expected InputError, got " << e.what();
    return {};
  }
  ADD_FAILURE() << path << ": expected InputError, but the file was read";
  return {};
}

#define EXPECT_READ_ERROR(path, fragment)                                 \
  do {                                                                    \
    const std::string message_ = read_error(path);                        \
    EXPECT_NE(message_.find(fragment), std::string::npos) << message_;    \
  } while (false)

// Same faces in the same order, corner positions within `tol` (vertex order may differ, as
// STL readers re-index by welding).
void expect_same_geometry(const Mesh& expected, const Mesh& actual, double tol) {
  ASSERT_EQ(expected.num_faces(), actual.num_faces());
  ASSERT_EQ(expected.num_vertices(), actual.num_vertices());
  double worst = 0.0;
  for (int f = 0; f < expected.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const Vec3& a = expected.positions[expected.faces[f][k]];
      const Vec3& b = actual.positions[actual.faces[f][k]];
      worst = std::max(worst, (a - b).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LE(worst, tol);
}

struct RoundTrip {
  const char* file;
  bool binary;
  double tol;  // 0: exact (text formats print the shortest round-trip repr)
};

class IoRoundTrip : public ::testing::TestWithParam<RoundTrip> {};

TEST_P(IoRoundTrip, PreservesCountsAndPositions) {
  const RoundTrip& rt = GetParam();
  // Scaled and shifted so coordinates are not float-representable.
  Mesh shape = shapes::icosphere(3, 12.345);
  for (Vec3& p : shape.positions) p += Vec3(100.1, -3.3, 0.7);
  const std::string path = testing::temp_dir() + "/" + rt.file;
  write_mesh(shape, path, {.binary = rt.binary});
  const Mesh back = read_mesh(path);
  expect_same_geometry(shape, back, rt.tol);
  if (rt.tol == 0.0 && std::string(rt.file).find(".stl") == std::string::npos) {
    EXPECT_EQ(shape.positions, back.positions);  // indexed formats keep the vertex order
    EXPECT_EQ(shape.faces, back.faces);
  }
}

constexpr double kFloatTol = 1e-5;  // |x| < 120: float spacing there is ~8e-6
INSTANTIATE_TEST_SUITE_P(Formats, IoRoundTrip,
                         ::testing::Values(RoundTrip{"a.off", true, 0.0}, RoundTrip{"a.obj", true, 0.0},
                                           RoundTrip{"a.ply", true, kFloatTol},
                                           RoundTrip{"a.ply", false, 0.0},
                                           RoundTrip{"a.stl", true, kFloatTol},
                                           RoundTrip{"a.stl", false, 0.0},
                                           RoundTrip{"UPPER.OFF", true, 0.0},
                                           RoundTrip{"upper.Ply", true, kFloatTol}));

TEST(ReadMesh, Bunny00) {
  const Mesh mesh = testing::load_model("bunny00");
  EXPECT_EQ(mesh.num_vertices(), 37706);
  EXPECT_EQ(mesh.num_faces(), 75408);
}

// --- semantics of hand-written files ---------------------------------------------------------

TEST(ReadObj, QuadNegativeIndicesAndIgnoredStatements) {
  const std::string path = write_file("quad.obj",
                                      "# comment\nmtllib x.mtl\no thing\ng group\ns off\n"
                                      "v 0 0 0\nv 1 0 0\r\nv 1 1 0 0.5 0.5 0.5\nv 0 1 0\n"
                                      "vt 0 0\nvn 0 0 1\nusemtl red\n"
                                      "f -4/1/1 -3/1/1 -2/1/1 -1/1/1   # quad\n"
                                      "f 1//1 2//1 3//1\nf 1/1 3/1 4/1\nl 1 2\n");
  const Mesh mesh = read_mesh(path);
  ASSERT_EQ(mesh.num_vertices(), 4);
  ASSERT_EQ(mesh.num_faces(), 4);
  EXPECT_EQ(mesh.faces[0], (Tri{0, 1, 2}));
  EXPECT_EQ(mesh.faces[1], (Tri{0, 2, 3}));
  EXPECT_EQ(mesh.faces[2], (Tri{0, 1, 2}));
  EXPECT_EQ(mesh.faces[3], (Tri{0, 2, 3}));
  EXPECT_EQ(mesh.positions[2], Vec3(1, 1, 0));
}

TEST(ReadOff, CountsOnKeywordLineCommentsColorsAndPolygons) {
  const std::string path = write_file("coff.off",
                                      "# leading comment\n\nCOFF 5 2 0\n"
                                      "0 0 0 255 0 0 255\n1 0 0 0 255 0 255  # colour\n"
                                      "1 1 0 0 0 255 255\n0 1 0 1 1 1 1\r\n+2.5e-1 -1E2 3 0 0 0 1\n\n"
                                      "4 0 1 2 3 0.5 0.5 0.5\n3 1 2 4\n");
  const Mesh mesh = read_mesh(path);
  ASSERT_EQ(mesh.num_vertices(), 5);
  ASSERT_EQ(mesh.num_faces(), 3);
  EXPECT_EQ(mesh.faces[0], (Tri{0, 1, 2}));
  EXPECT_EQ(mesh.faces[1], (Tri{0, 2, 3}));
  EXPECT_EQ(mesh.faces[2], (Tri{1, 2, 4}));
  EXPECT_EQ(mesh.positions[4], Vec3(0.25, -100.0, 3.0));
}

TEST(ReadOff, NoffKeywordAloneOnItsLine) {
  const std::string path = write_file("noff.off", "NOFF\n3 1\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n");
  const Mesh mesh = read_mesh(path);
  EXPECT_EQ(mesh.num_vertices(), 3);
  EXPECT_EQ(mesh.num_faces(), 1);
}

TEST(ReadPly, AsciiWithExtraPropertiesAndElements) {
  const std::string path = write_file("extra.ply",
                                      "ply\r\nformat ascii 1.0\r\ncomment hi\r\n"
                                      "element vertex 4\r\nproperty float nx\r\nproperty double x\r\n"
                                      "property uchar red\r\nproperty float y\r\nproperty int z\r\n"
                                      "property list uchar float tex\r\n"
                                      "element edge 1\r\nproperty list uchar int vertex_indices\r\n"
                                      "element face 2\r\nproperty int label\r\n"
                                      "property list uchar int vertex_index\r\nproperty uchar red\r\n"
                                      "end_header\r\n"
                                      "9 0 255 0 -1 2 0.5 0.5\r\n9 1 255 0 -1 0\r\n9 1 255 1.5 -1 1 7\r\n"
                                      "9 0 255 1 -1 0\r\n"
                                      "2 0 1\r\n"
                                      "7 4 0 1 2 3 255\r\n8 3 0 2 3\r\n3\r\n");
  // The last "3" belongs to face 1's red: values may wrap lines.
  const Mesh mesh = read_mesh(path);
  ASSERT_EQ(mesh.num_vertices(), 4);
  ASSERT_EQ(mesh.num_faces(), 3);
  EXPECT_EQ(mesh.positions[2], Vec3(1.0, 1.5, -1.0));
  EXPECT_EQ(mesh.faces[1], (Tri{0, 2, 3}));
  EXPECT_EQ(mesh.faces[2], (Tri{0, 2, 3}));
}

TEST(ReadPly, BinaryBigEndianMixedTypes) {
  Bytes b(/*big_endian=*/true);
  b.text("ply\nformat binary_big_endian 1.0\nelement material 1\nproperty uchar a\n"
         "element vertex 3\nproperty double x\nproperty uchar flag\nproperty float y\n"
         "property short z\nproperty list uchar int skip\n"
         "element face 1\nproperty list ushort uint vertex_indices\nproperty float q\nend_header\n");
  b.put<std::uint8_t>(7);
  const double xs[] = {0.1, 2.0, -3.5};
  const float ys[] = {1.5f, -2.25f, 0.0f};
  const std::int16_t zs[] = {-7, 300, 0};
  for (int i = 0; i < 3; ++i) {
    b.put(xs[i]).put<std::uint8_t>(1).put(ys[i]).put(zs[i]).put<std::uint8_t>(2).put<std::int32_t>(0).put<std::int32_t>(0);
  }
  b.put<std::uint16_t>(3).put<std::uint32_t>(2).put<std::uint32_t>(0).put<std::uint32_t>(1).put(1.0f);
  const Mesh mesh = read_mesh(write_file("be.ply", b.str()));
  ASSERT_EQ(mesh.num_vertices(), 3);
  ASSERT_EQ(mesh.num_faces(), 1);
  EXPECT_EQ(mesh.positions[0], Vec3(0.1, 1.5, -7.0));
  EXPECT_EQ(mesh.positions[1], Vec3(2.0, -2.25, 300.0));
  EXPECT_EQ(mesh.faces[0], (Tri{2, 0, 1}));
}

TEST(ReadPly, BinaryLittleEndianFaceBeforeVertex) {
  Bytes b;
  b.text("ply\nformat binary_little_endian 1.0\nelement face 1\nproperty list char short vertex_index\n"
         "element vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n");
  b.put<std::int8_t>(3).put<std::int16_t>(0).put<std::int16_t>(1).put<std::int16_t>(2);
  for (float v : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) b.put(v);
  const Mesh mesh = read_mesh(write_file("face_first.ply", b.str()));
  EXPECT_EQ(mesh.num_vertices(), 3);
  EXPECT_EQ(mesh.num_faces(), 1);
  EXPECT_EQ(mesh.positions[1], Vec3(1, 0, 0));
}

Bytes binary_stl(const std::string& header, const std::vector<std::array<float, 9>>& tris) {
  Bytes b;
  std::string h = header;
  h.resize(80, ' ');
  b.text(h).put<std::uint32_t>(static_cast<std::uint32_t>(tris.size()));
  for (const auto& t : tris) {
    b.put(0.f).put(0.f).put(1.f);
    for (float v : t) b.put(v);
    b.put<std::uint16_t>(0);
  }
  return b;
}

TEST(ReadStl, BinaryWhoseHeaderStartsWithSolidIsWelded) {
  const Bytes b = binary_stl("solid exported by a careless tool",
                             {{0, 0, 0, 1, 0, 0, 0, 1, 0}, {1, 0, 0, 1, 1, 0, 0, 1, 0}});
  const Mesh mesh = read_mesh(write_file("solid_binary.stl", b.str()));
  EXPECT_EQ(mesh.num_vertices(), 4);
  ASSERT_EQ(mesh.num_faces(), 2);
  EXPECT_EQ(mesh.faces[0], (Tri{0, 1, 2}));
  EXPECT_EQ(mesh.faces[1], (Tri{1, 3, 2}));
}

TEST(ReadStl, WeldsNegativeAndPositiveZero) {
  const Bytes b = binary_stl("zeros", {{0, 0, 0, 1, 0, 0, 0, 1, 0}, {-0.f, -0.f, -0.f, 0, 1, 0, 1, 0, 0}});
  EXPECT_EQ(read_mesh(write_file("zeros.stl", b.str())).num_vertices(), 3);
}

TEST(ReadStl, AsciiWithTwoSolidsAndUppercaseKeywords) {
  const std::string one =
      "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 1 0\n endloop\nendfacet\n";
  const std::string path = write_file("two.stl", "solid a\n" + one + "endsolid a\nSOLID b\n" +
                                                     "FACET NORMAL 0 0 1\nOUTER LOOP\nVERTEX 1 0 0\n"
                                                     "VERTEX 1 1 0\nVERTEX 0 1 0\nENDLOOP\nENDFACET\n"
                                                     "ENDSOLID b\n");
  const Mesh mesh = read_mesh(path);
  EXPECT_EQ(mesh.num_vertices(), 4);
  EXPECT_EQ(mesh.num_faces(), 2);
}

// --- bad input ---------------------------------------------------------------------------------

TEST(ReadErrors, FileLevel) {
  const std::string dir = testing::temp_dir();
  EXPECT_READ_ERROR(dir + "/missing.off", "cannot open file");
  EXPECT_READ_ERROR(dir, "no file extension");
  for (const char* ext : {".off", ".obj", ".ply", ".stl"}) {
    EXPECT_READ_ERROR(write_file(std::string("empty") + ext, ""), "file is empty");
  }
  EXPECT_READ_ERROR(write_file("mesh.xyz", "OFF\n"), "unknown mesh file extension");
  EXPECT_READ_ERROR(write_file("noext", "OFF\n"), "no file extension");
  std::filesystem::create_directory(dir + "/folder.off");
  EXPECT_READ_ERROR(dir + "/folder.off", "cannot open file (it is a folder)");
  EXPECT_READ_ERROR(write_file("points.off", "OFF\n1 0 0\n0 0 0\n"), "no faces");
}

TEST(ReadErrors, Off) {
  const std::string tri = "0 0 0\n1 0 0\n0 1 0\n";
  EXPECT_READ_ERROR(write_file("magic.off", "ply\n3 1 0\n" + tri + "3 0 1 2\n"), "line 1: expected the OFF");
  EXPECT_READ_ERROR(write_file("comments.off", "# only\n\n"), "no OFF header");
  EXPECT_READ_ERROR(write_file("nan.off", "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n"),
                    "line 4: x coordinate is not finite");
  EXPECT_READ_ERROR(write_file("inf.off", "OFF\n3 1 0\n0 0 0\n1 -inf 0\n0 1 0\n3 0 1 2\n"), "line 4");
  EXPECT_READ_ERROR(write_file("range.off", "OFF\n3 1 0\n" + tri + "3 0 1 3\n"), "line 6: face 0: vertex index 3 out of range");
  EXPECT_READ_ERROR(write_file("neg.off", "OFF\n3 1 0\n" + tri + "3 0 -1 2\n"), "out of range");
  EXPECT_READ_ERROR(write_file("two.off", "OFF\n3 1 0\n" + tri + "2 0 1\n"), "at least 3");
  EXPECT_READ_ERROR(write_file("number.off", "OFF\n3 1 0\n0 0 0\n1 0.5.5 0\n0 1 0\n3 0 1 2\n"),
                    "line 4: malformed y coordinate '0.5.5'");
  EXPECT_READ_ERROR(write_file("short_line.off", "OFF\n3 1 0\n0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
                    "line 3: expected z coordinate");
  EXPECT_READ_ERROR(write_file("count.off", "OFF\n3 1 0\n" + tri + "3 0 1 x\n"), "malformed vertex index");
  // Long lines, so the counts pass the plausibility check against the file size.
  const std::string long_tri = "0.0000000 0.0000000 0.00000000\n1.0000000 0.00000000 0.0000000\n0 1 0\n";
  EXPECT_READ_ERROR(write_file("few_v.off", "OFF\n4 1 0\n" + long_tri), "line 6: file ends after 3 of the 4 vertices");
  EXPECT_READ_ERROR(write_file("few_f.off", "OFF\n3 2 0\n" + long_tri + "3 0 1 2\n"),
                    "file ends after 1 of the 2 faces");
  EXPECT_READ_ERROR(write_file("few.off", "OFF\n4 1 0\n" + tri + "3 0 1 2\n"), "line 2: header declares 4 vertices and 1 faces");
  EXPECT_READ_ERROR(write_file("more.off", "OFF\n3 1 0\n" + tri + "3 0 1 2\n3 0 2 1\n"),
                    "line 7: unexpected data after");
  EXPECT_READ_ERROR(write_file("huge.off", "OFF\n4000000000 1 0\n" + tri + "3 0 1 2\n"), "line 2: header declares");
  EXPECT_READ_ERROR(write_file("big.off", "OFF\n2000000000 2000000000 0\n" + tri + "3 0 1 2\n"), "more than the remaining");
  EXPECT_READ_ERROR(write_file("bin.off", "OFF BINARY\n"), "binary OFF");
}

TEST(ReadErrors, Obj) {
  const std::string v = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  EXPECT_READ_ERROR(write_file("zero.obj", v + "f 0 1 2\n"), "line 4: vertex index 0 is invalid");
  EXPECT_READ_ERROR(write_file("range.obj", v + "f 1 2 4\nf 1 2 3\n"), "line 4: vertex index 4 out of range");
  EXPECT_READ_ERROR(write_file("rel.obj", v + "f -1 -2 -4\n"), "points before the first vertex");
  EXPECT_READ_ERROR(write_file("two.obj", v + "f 1 2\n"), "line 4: face has 2 vertices");
  EXPECT_READ_ERROR(write_file("nan.obj", "v 0 0 0\nv 1 NaN 0\nv 0 1 0\nf 1 2 3\n"), "line 2: y coordinate is not finite");
  EXPECT_READ_ERROR(write_file("num.obj", "v 0 0 0\nv 1 0 0\nv 0 1 x\nf 1 2 3\n"), "line 3: malformed z coordinate 'x'");
  EXPECT_READ_ERROR(write_file("idx.obj", v + "f 1 2 3x\n"), "line 4: malformed face vertex index");
  EXPECT_READ_ERROR(write_file("bin.obj", std::string("v 0 0 0\n\0\x01\x02", 11)), "byte 8: NUL byte");
  EXPECT_READ_ERROR(write_file("nofaces.obj", v), "no faces");
}

std::string ply_header(const std::string& format, long long nv, long long nf) {
  return "ply\nformat " + format + " 1.0\nelement vertex " + std::to_string(nv) +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face " + std::to_string(nf) +
         "\nproperty list uchar int vertex_indices\nend_header\n";
}

Bytes binary_ply_triangle(float x0 = 0.f) {
  Bytes b;
  b.text(ply_header("binary_little_endian", 3, 1));
  for (float v : {x0, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) b.put(v);
  b.put<std::uint8_t>(3).put<std::int32_t>(0).put<std::int32_t>(1).put<std::int32_t>(2);
  return b;
}

TEST(ReadErrors, Ply) {
  const std::string good = binary_ply_triangle().str();
  ASSERT_EQ(read_mesh(write_file("good.ply", good)).num_faces(), 1);
  const size_t data_start = ply_header("binary_little_endian", 3, 1).size();
  EXPECT_READ_ERROR(write_file("magic.ply", "plx\n" + good.substr(4)), "line 1: not a PLY file");
  EXPECT_READ_ERROR(write_file("format.ply", "ply\nformat binary_middle_endian 1.0\n"), "line 2: unknown PLY format");
  EXPECT_READ_ERROR(write_file("noend.ply", "ply\nformat ascii 1.0\nelement vertex 1\n"), "before 'end_header'");
  EXPECT_READ_ERROR(write_file("type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n"),
                    "line 4: unknown PLY type 'quad'");
  EXPECT_READ_ERROR(write_file("noz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                                          "property float y\nend_header\n0 0\n"),
                    "line 3: vertex element has no 'z' property");
  // Truncated inside the vertex data, inside the face list, and an absurd count in the header.
  EXPECT_READ_ERROR(write_file("trunc_v.ply", good.substr(0, data_start + 20)), "byte " + std::to_string(data_start + 20));
  EXPECT_READ_ERROR(write_file("trunc_f.ply", good.substr(0, good.size() - 2)), "truncated");
  EXPECT_READ_ERROR(write_file("huge.ply", ply_header("binary_little_endian", 4000000000LL, 1)),
                    "line 3: 4000000000 vertices");
  EXPECT_READ_ERROR(write_file("big.ply", ply_header("binary_little_endian", 2000000000LL, 1) + good.substr(data_start)),
                    "file truncated: element 'vertex' declares 2000000000 items");
  EXPECT_READ_ERROR(write_file("extra.ply", good + "xx"), "2 bytes of data after");
  EXPECT_READ_ERROR(write_file("nan.ply", binary_ply_triangle(std::numeric_limits<float>::quiet_NaN()).str()),
                    "byte " + std::to_string(data_start) + ": vertex 0 has a non-finite coordinate");
  std::string bad_index = good;
  bad_index[bad_index.size() - 4] = 9;  // last index 2 -> 9
  EXPECT_READ_ERROR(write_file("range.ply", bad_index), "vertex index 9 out of range");
  std::string two = good;
  two[good.size() - 13] = 2;  // list count 3 -> 2
  EXPECT_READ_ERROR(write_file("two.ply", two), "at least 3");

  const std::string ascii_head = ply_header("ascii", 3, 1);
  EXPECT_READ_ERROR(write_file("a_few.ply", ascii_head + "0 0 0\n1 0 0\n"), "file ends after 2 of the 3 'vertex'");
  EXPECT_READ_ERROR(write_file("a_more.ply", ascii_head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 2\n"),
                    "line 14: unexpected data after");
  EXPECT_READ_ERROR(write_file("a_num.ply", ascii_head + "0 0 0\n1 0 0e\n0 1 0\n3 0 1 2\n"),
                    "line 11: malformed z coordinate '0e'");
  EXPECT_READ_ERROR(write_file("a_inf.ply", ascii_head + "0 0 0\n1 0 0\n0 inf 0\n3 0 1 2\n"), "line 12: y coordinate is not finite");
  EXPECT_READ_ERROR(write_file("a_range.ply", ascii_head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n"), "line 13: face 0: vertex index -1");
  EXPECT_READ_ERROR(write_file("a_huge.ply", ply_header("ascii", 3, 3000000000LL) + "0 0 0\n1 0 0\n0 1 0\n"), "declares 3000000000 items");
}

TEST(ReadErrors, Stl) {
  const std::string good = binary_stl("fabkit", {{0, 0, 0, 1, 0, 0, 0, 1, 0}, {1, 0, 0, 1, 1, 0, 0, 1, 0}}).str();
  EXPECT_READ_ERROR(write_file("short.stl", good.substr(0, 50)), "byte 50: truncated binary STL: the 84-byte header");
  EXPECT_READ_ERROR(write_file("trunc.stl", good.substr(0, 84 + 60)),
                    "byte 144: truncated binary STL: the header declares 2 triangles (184 bytes)");
  EXPECT_READ_ERROR(write_file("long.stl", good + "x"), "byte 184: 1 bytes after the 2 triangles");
  std::string huge = good;
  const std::uint32_t n = 4000000000u;
  std::memcpy(huge.data() + 80, &n, 4);
  EXPECT_READ_ERROR(write_file("huge.stl", huge), "declares 4000000000 triangles");
  // A binary STL whose header starts with "solid" and whose size is wrong is still binary.
  const std::string solid_binary =
      binary_stl("solid liar", {{0, 0, 0, 1, 0, 0, 0, 1, 0}, {1, 0, 0, 1, 1, 0, 0, 1, 0}}).str();
  EXPECT_READ_ERROR(write_file("solid_trunc.stl", solid_binary.substr(0, 150)), "byte 150: truncated binary STL");
  const std::string nan_stl =
      binary_stl("x", {{0, 0, 0, 1, 0, 0, 0, std::numeric_limits<float>::infinity(), 0}}).str();
  EXPECT_READ_ERROR(write_file("nan.stl", nan_stl), "byte 120: triangle 0 has a non-finite");

  const std::string head = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n";
  EXPECT_READ_ERROR(write_file("a_nan.stl", head + "vertex 0 nan 0\nendloop\nendfacet\nendsolid t\n"),
                    "line 6: y coordinate is not finite");
  EXPECT_READ_ERROR(write_file("a_two.stl", head + "endloop\nendfacet\nendsolid t\n"), "line 6: facet has 2 vertices");
  EXPECT_READ_ERROR(write_file("a_trunc.stl", head), "expected 'vertex' or 'endloop', found end of file");
  EXPECT_READ_ERROR(write_file("a_word.stl", head + "vertex 0 1 0\nendloop\nendfacet\nendsolid t\njunk\n"),
                    "line 10: expected 'solid', found 'junk'");
  EXPECT_READ_ERROR(write_file("a_num.stl", head + "vertex 0 1 1,5\nendloop\nendfacet\nendsolid t\n"),
                    "line 6: malformed z coordinate '1,5'");
  EXPECT_READ_ERROR(write_file("a_empty.stl", "solid nothing\nendsolid nothing\n"), "no faces");
}

// No input may crash or hang the readers: every prefix of valid files must either read or throw
// InputError.
TEST(ReadErrors, EveryPrefixOfSmallFilesFailsCleanly) {
  const Mesh shape = shapes::icosphere(0);
  const std::string dir = testing::temp_dir();
  for (const char* name : {"p.off", "p.obj", "p.ply", "p.stl"}) {
    for (const bool binary : {true, false}) {
      const std::string path = dir + "/" + name;
      write_mesh(shape, path, {.binary = binary});
      std::ifstream in(path, std::ios::binary);
      const std::string full((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      for (size_t n = 0; n < full.size(); n += std::max<size_t>(1, full.size() / 97)) {
        // A new file per prefix: truncating an existing file is slow on some file systems.
        const std::string cut_path =
            dir + "/cut" + std::to_string(n) + (binary ? "b_" : "a_") + name;
        std::ofstream(cut_path, std::ios::binary) << full.substr(0, n);
        try {
          const Mesh m = read_mesh(cut_path);
          EXPECT_LE(m.num_faces(), shape.num_faces());  // e.g. OBJ cut after a complete line
        } catch (const InputError&) {
        }
      }
    }
  }
}

// --- writing -----------------------------------------------------------------------------------

TEST(WriteMesh, UnwritablePathAndUnknownExtension) {
  const Mesh shape = shapes::icosphere(1);
  const std::string dir = testing::temp_dir() + "/no_such_folder";
  for (const char* ext : {".off", ".obj", ".ply", ".stl", ".3mf", ".glb"}) {
    const std::string path = dir + "/x" + ext;
    try {
      write_mesh(shape, path);
      ADD_FAILURE() << path << " was written";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()), path + ": cannot write file (folder missing or not writable)");
    }
  }
  EXPECT_THROW(write_mesh(shape, testing::temp_dir() + "/x.dae"), InputError);
  Mesh broken = shape;
  broken.faces[3][1] = 1000;
  EXPECT_THROW(write_mesh(broken, testing::temp_dir() + "/broken.stl"), InputError);
}

std::string zip_entry(const std::string& path, const std::string& entry) {
  int error = 0;
  zip_t* archive = zip_open(path.c_str(), ZIP_RDONLY, &error);
  if (!archive) return {};
  std::string content;
  zip_stat_t st;
  if (zip_stat(archive, entry.c_str(), 0, &st) == 0) {
    if (zip_file_t* file = zip_fopen(archive, entry.c_str(), 0)) {
      content.resize(st.size);
      content.resize(static_cast<size_t>(std::max<zip_int64_t>(0, zip_fread(file, content.data(), st.size))));
      zip_fclose(file);
    }
  }
  zip_close(archive);
  return content;
}

size_t count_of(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(Write3mf, ZipHoldsModelWithAllVerticesInMillimetres) {
  const Mesh shape = shapes::icosphere(2, 10.0);
  const std::string path = testing::temp_dir() + "/sphere.3mf";
  write_mesh(shape, path);
  const std::string model = zip_entry(path, "3D/3dmodel.model");
  ASSERT_FALSE(model.empty()) << "no 3D/3dmodel.model in " << path;
  EXPECT_EQ(count_of(model, "<vertex "), static_cast<size_t>(shape.num_vertices()));
  EXPECT_EQ(count_of(model, "<triangle "), static_cast<size_t>(shape.num_faces()));
  EXPECT_NE(model.find("unit=\"millimeter\""), std::string::npos);
  EXPECT_EQ(count_of(model, "<item "), 1u);

  Mesh degenerate = shape;
  degenerate.faces[5][2] = degenerate.faces[5][0];
  const std::string bad = testing::temp_dir() + "/degenerate.3mf";
  EXPECT_THROW(write_mesh(degenerate, bad), InputError);
  EXPECT_FALSE(std::filesystem::exists(bad));
}

// The same mesh written twice gives the same bytes (lib3mf would draw random UUIDs), and a
// different mesh gets different UUIDs; the UUIDs keep RFC 4122's layout.
TEST(Write3mf, SameMeshSameBytes) {
  const Mesh shape = shapes::icosphere(2, 10.0);
  const std::string a = testing::temp_dir() + "/same_a.3mf", b = testing::temp_dir() + "/same_b.3mf";
  write_mesh(shape, a);
  write_mesh(shape, b);
  auto bytes = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(bytes(a), bytes(b));
  Mesh other = shape;
  other.positions[0].x() += 0.5;
  const std::string c = testing::temp_dir() + "/same_c.3mf";
  write_mesh(other, c);
  auto uuid = [](const std::string& model) {
    const std::size_t at = model.find("<object ");
    const std::size_t u = model.find("UUID=\"", at);
    return model.substr(u + 6, 36);
  };
  const std::string ua = uuid(zip_entry(a, "3D/3dmodel.model"));
  const std::string uc = uuid(zip_entry(c, "3D/3dmodel.model"));
  EXPECT_NE(ua, uc);
  for (const std::string& u : {ua, uc}) {
    ASSERT_EQ(u.size(), 36u);
    EXPECT_EQ(u[8], '-');
    EXPECT_EQ(u[14], '8') << u;  // version 8
    EXPECT_NE(std::string("89ab").find(u[19]), std::string::npos) << u;  // variant 10
  }
}

TEST(WriteGlb, PartsWithColoursAndLinesParseBack) {
  GlbScene scene;
  const Mesh sphere = shapes::icosphere(1);
  scene.parts.resize(3);
  scene.parts[0].mesh = sphere;
  scene.parts[0].face_colors.assign(sphere.faces.size(), Eigen::Vector3f(1, 0, 0));
  scene.parts[0].name = "flat";
  scene.parts[1].mesh = sphere;
  scene.parts[1].vertex_colors.assign(sphere.positions.size(), Eigen::Vector3f(0, 1, 0));
  scene.parts[1].name = "smooth";
  scene.parts[2].mesh = sphere;
  scene.parts[2].color = Eigen::Vector3f(0.2f, 0.3f, 0.4f);
  scene.parts[2].name = "plain";
  GlbScene::Lines lines;
  lines.polylines = {{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0)}, {Vec3(0, 0, 1), Vec3(0, 0, 2)}};
  lines.name = "cuts";
  scene.lines = {lines};
  const std::string path = testing::temp_dir() + "/scene.glb";
  write_glb(scene, path);

  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&model, &err, &warn, path)) << err;
  ASSERT_EQ(model.meshes.size(), 4u);
  ASSERT_EQ(model.nodes.size(), 4u);
  const auto count = [&](const tinygltf::Primitive& p, const char* attribute) {
    return model.accessors[p.attributes.at(attribute)].count;
  };
  const size_t nf = sphere.faces.size(), nv = sphere.positions.size();
  const tinygltf::Primitive& f = model.meshes[0].primitives[0];
  EXPECT_EQ(count(f, "POSITION"), 3 * nf);
  EXPECT_EQ(count(f, "COLOR_0"), 3 * nf);
  EXPECT_EQ(count(f, "NORMAL"), 3 * nf);
  const tinygltf::Primitive& s = model.meshes[1].primitives[0];
  EXPECT_EQ(count(s, "POSITION"), nv);
  EXPECT_EQ(count(s, "COLOR_0"), nv);
  EXPECT_EQ(model.accessors[s.indices].count, 3 * nf);
  const tinygltf::Primitive& p = model.meshes[2].primitives[0];
  EXPECT_EQ(p.attributes.count("COLOR_0"), 0u);
  EXPECT_NEAR(model.materials[p.material].pbrMetallicRoughness.baseColorFactor[2], 0.4, 1e-6);
  const tinygltf::Accessor& pos = model.accessors[p.attributes.at("POSITION")];
  ASSERT_EQ(pos.minValues.size(), 3u);
  EXPECT_NEAR(pos.maxValues[0], 1.0, 1e-6);
  ASSERT_EQ(model.meshes[3].primitives.size(), 2u);
  EXPECT_EQ(model.meshes[3].primitives[0].mode, TINYGLTF_MODE_LINE_STRIP);
  EXPECT_EQ(count(model.meshes[3].primitives[0], "POSITION"), 3u);
  EXPECT_EQ(model.meshes[3].name, "cuts");

  // write_mesh to .glb: one plain part.
  const std::string single = testing::temp_dir() + "/one.glb";
  write_mesh(sphere, single);
  tinygltf::Model one;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&one, &err, &warn, single)) << err;
  ASSERT_EQ(one.meshes.size(), 1u);
  EXPECT_EQ(one.accessors[one.meshes[0].primitives[0].indices].count, 3 * nf);

  GlbScene wrong;
  wrong.parts.resize(1);
  wrong.parts[0].mesh = sphere;
  wrong.parts[0].face_colors = {Eigen::Vector3f(1, 0, 0)};  // one colour for 80 faces
  EXPECT_THROW(write_glb(wrong, testing::temp_dir() + "/wrong.glb"), InputError);

  // An empty scene is still a valid file.
  const std::string empty = testing::temp_dir() + "/empty.glb";
  write_glb(GlbScene{}, empty);
  tinygltf::Model none;
  EXPECT_TRUE(loader.LoadBinaryFromFile(&none, &err, &warn, empty)) << err;
}

}  // namespace
}  // namespace fabkit
