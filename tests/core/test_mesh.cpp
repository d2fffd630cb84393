#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "core/error.h"
#include "core/mesh.h"
#include "core/output.h"
#include "core/report.h"
#include "core/shapes.h"
#include "core/units.h"
#include "testing.h"

namespace fabkit {
namespace {

int euler_characteristic(const Mesh& m) {
  const Topology t = build_topology(m);
  return m.num_vertices() - t.num_edges() + m.num_faces();
}

TEST(Topology, ClosedShapesHaveTwoFacesPerEdgeAndTheRightEulerCharacteristic) {
  struct Case {
    Mesh mesh;
    int chi;
  };
  const Case cases[] = {{shapes::icosphere(2), 2}, {shapes::torus(2, 0.5, 24, 12), 0},
                        {shapes::cube(1.0, 3), 2}, {shapes::cylinder(1, 2, 16, 4), 2},
                        {shapes::genus_slab(0, 2), 2}, {shapes::genus_slab(3, 2), -4}};
  for (const Case& c : cases) {
    const Topology t = build_topology(c.mesh);
    for (int e = 0; e < t.num_edges(); ++e) ASSERT_EQ(t.edge_valence(e), 2);
    EXPECT_EQ(euler_characteristic(c.mesh), c.chi);
  }
}

TEST(Topology, NeighborIsSymmetricAndSharesTheEdge) {
  const Mesh m = shapes::icosphere(1);
  const Topology t = build_topology(m);
  for (int f = 0; f < m.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int g = t.neighbor(f, k);
      ASSERT_GE(g, 0);
      bool back = false;
      for (int j = 0; j < 3; ++j) back |= t.neighbor(g, j) == f;
      EXPECT_TRUE(back);
    }
  }
}

TEST(Topology, OpenCylinderHasBoundaryEdges) {
  const Mesh m = shapes::cylinder(1, 1, 10, 3, false);
  const Topology t = build_topology(m);
  int boundary = 0;
  for (int e = 0; e < t.num_edges(); ++e) boundary += t.is_boundary_edge(e);
  EXPECT_EQ(boundary, 20);
}

TEST(Mesh, VolumeAndAreaOfShapesMatchClosedForms) {
  const Mesh cube = shapes::cube(2.0, 2);
  EXPECT_NEAR(signed_volume(cube), 8.0, 1e-12);
  // An inscribed polyhedron converges to the sphere from below.
  const Mesh sphere = shapes::icosphere(5, 1.0);
  const double v = signed_volume(sphere);
  EXPECT_LT(v, 4.0 / 3.0 * std::numbers::pi);
  EXPECT_GT(v, 0.998 * 4.0 / 3.0 * std::numbers::pi);
  // genus_slab(g) is 3 x (2g+1) voxels minus g holes.
  EXPECT_NEAR(signed_volume(shapes::genus_slab(2, 1)), 3.0 * 5 - 2, 1e-12);
}

TEST(Mesh, ScaleToSizeMakesTheLargestExtentExact) {
  Mesh m = shapes::torus(2, 0.5, 16, 8);
  scale_to_size(m, 400.0);
  EXPECT_NEAR(bounding_box(m).extent().maxCoeff(), 400.0, 1e-9);
  Mesh point;
  point.positions = {Vec3(1, 1, 1), Vec3(1, 1, 1), Vec3(1, 1, 1)};
  point.faces = {{0, 1, 2}};
  EXPECT_THROW(scale_to_size(point, 10.0), InputError);
}

TEST(Mesh, RemoveUnreferencedVertices) {
  Mesh m = shapes::icosphere(0);
  m.positions.insert(m.positions.begin(), Vec3(9, 9, 9));
  for (Tri& t : m.faces)
    for (int& v : t) ++v;
  remove_unreferenced_vertices(m);
  EXPECT_EQ(m.num_vertices(), 12);
  EXPECT_EQ(build_topology(m).num_edges(), 30);
}

// A mesh listed in a shuffled order (vertices permuted, faces permuted and rotated) becomes the
// same mesh, element for element, and keeps its geometry (volume) and orientation.
TEST(Mesh, CanonicalizeUndoesAnyReordering) {
  const Mesh sphere = shapes::icosphere(2, 10);
  Mesh shuffled;
  const int n = sphere.num_vertices();
  std::vector<int> perm(n);
  for (int i = 0; i < n; ++i) perm[i] = (7 * i + 3) % n;  // 7 is coprime with 162
  ASSERT_EQ(n % 7 == 0, false);
  shuffled.positions.resize(n);
  for (int i = 0; i < n; ++i) shuffled.positions[perm[i]] = sphere.positions[i];
  for (int f = sphere.num_faces() - 1; f >= 0; --f) {
    Tri t = sphere.faces[f];
    for (int& v : t) v = perm[v];
    std::rotate(t.begin(), t.begin() + f % 3, t.end());
    shuffled.faces.push_back(t);
  }
  ASSERT_NE(shuffled.positions, sphere.positions);
  Mesh a = sphere, b = shuffled;
  canonicalize(a);
  canonicalize(b);
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.faces, b.faces);
  EXPECT_NEAR(signed_volume(a), signed_volume(sphere), 1e-9 * signed_volume(sphere));
  EXPECT_TRUE(std::is_sorted(a.faces.begin(), a.faces.end()));
  for (const Tri& t : a.faces) EXPECT_LT(t[0], std::min(t[1], t[2]));
}

TEST(Units, LengthsWithUnits) {
  EXPECT_DOUBLE_EQ(parse_length_mm("400mm"), 400.0);
  EXPECT_DOUBLE_EQ(parse_length_mm("40cm"), 400.0);
  EXPECT_DOUBLE_EQ(parse_length_mm("0.4m"), 400.0);
  EXPECT_DOUBLE_EQ(parse_length_mm("3"), 3.0);
  EXPECT_DOUBLE_EQ(parse_length_mm("1in"), 25.4);
  for (const char* bad : {"", "mm", "-3mm", "0", "3 mm", "3km", "nan", "inf", "1e999m"})
    EXPECT_THROW(parse_length_mm(bad, "--size"), InputError) << bad;
}

TEST(Units, ModuliWithUnits) {
  EXPECT_DOUBLE_EQ(parse_modulus_mpa("200MPa"), 200.0);
  EXPECT_DOUBLE_EQ(parse_modulus_mpa("0.2GPa"), 200.0);
  EXPECT_DOUBLE_EQ(parse_modulus_mpa("200"), 200.0);
  EXPECT_DOUBLE_EQ(parse_modulus_mpa("1500kPa"), 1.5);
  for (const char* bad : {"", "MPa", "-1MPa", "3 MPa", "3psi"}) EXPECT_THROW(parse_modulus_mpa(bad, "--E"), InputError) << bad;
}

TEST(Report, Sha256MatchesFips180Vectors) {
  EXPECT_EQ(sha256(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Report, WritesStagesAndResults) {
  const std::string dir = testing::temp_dir();
  const char* argv[] = {"fabkit", "info", "x.off"};
  Report report("info", 3, argv);
  { auto s = report.stage("work"); }
  report.results()["answer"] = 42;
  report.write(dir + "/report.json");
  std::ifstream in(dir + "/report.json");
  const Json j = Json::parse(in);
  EXPECT_EQ(j["results"]["answer"], 42);
  EXPECT_EQ(j["stages"][0]["name"], "work");
  EXPECT_EQ(j["command_line"][2], "x.off");
  EXPECT_GT(j["peak_memory_mib"].get<double>(), 0.0);
}

TEST(Output, FolderAppearsOnlyOnCommit) {
  namespace fs = std::filesystem;
  const std::string dir = testing::temp_dir();
  {
    OutputDir out(dir + "/result");
    std::ofstream(out.file("a/b.txt")) << "x";
    EXPECT_FALSE(fs::exists(dir + "/result"));
  }
  EXPECT_TRUE(fs::is_empty(dir));  // abandoned: nothing left behind
  {
    OutputDir out(dir + "/result");
    std::ofstream(out.file("b.txt")) << "y";
    out.commit();
  }
  EXPECT_TRUE(fs::exists(dir + "/result/b.txt"));
  EXPECT_THROW(OutputDir(dir + "/missing/sub"), InputError);
  EXPECT_THROW(OutputFile(dir + "/missing/x.off"), InputError);
}

}  // namespace
}  // namespace fabkit
