// Diagnostics checked against numbers measured independently (../shared/docs/TEST-MODELS.md:
// V/F counts from the files, genus from χ, self-intersecting pairs per CGAL) and closed forms.
#include <gtest/gtest.h>

#include "core/shapes.h"
#include "core/validate.h"
#include "testing.h"

namespace fabkit {
namespace {

TEST(MeshInfo, ProceduralShapesHaveTheirKnownGenus) {
  EXPECT_EQ(mesh_info(shapes::icosphere(2)).genus, 0);
  EXPECT_EQ(mesh_info(shapes::torus(2, 0.5, 24, 12)).genus, 1);
  for (int g = 0; g <= 4; ++g) EXPECT_EQ(mesh_info(shapes::genus_slab(g, 1)).genus, g);
  const MeshInfo tube = mesh_info(shapes::cylinder(1, 2, 12, 3, false));
  EXPECT_EQ(tube.boundary_loops, 2);
  EXPECT_EQ(tube.genus, 0);
  EXPECT_FALSE(tube.watertight);
}

TEST(MeshInfo, CleanShapeIsWatertightWithItsVolume) {
  const MeshInfo i = mesh_info(shapes::cube(2.0, 3));
  EXPECT_TRUE(i.watertight);
  EXPECT_TRUE(i.clean());
  EXPECT_EQ(i.components, 1);
  ASSERT_TRUE(i.volume.has_value());
  EXPECT_NEAR(*i.volume, 8.0, 1e-12);
  EXPECT_NEAR(i.area, 24.0, 1e-12);
}

TEST(MeshInfo, DetectsDefectsInHandMadeMeshes) {
  // Two tetrahedra sharing one vertex: a non-manifold vertex, two components.
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}};
  m.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}, {0, 4, 5}, {0, 6, 4}, {0, 5, 6}, {4, 6, 5}};
  MeshInfo i = mesh_info(m);
  EXPECT_EQ(i.components, 2);
  EXPECT_EQ(i.non_manifold_vertices, 1);
  EXPECT_FALSE(i.watertight);
  // A fin: three faces on one edge.
  Mesh fin = shapes::icosphere(0);
  fin.positions.push_back({3, 3, 3});
  const Tri first = fin.faces[0];
  fin.faces.push_back({first[0], first[1], fin.num_vertices() - 1});
  i = mesh_info(fin);
  EXPECT_EQ(i.non_manifold_edges, 1);
  // Degenerate: repeated index and collinear corners.
  Mesh deg = shapes::icosphere(0);
  deg.faces.push_back({0, 0, 1});
  deg.positions.push_back(0.5 * (deg.positions[0] + deg.positions[1]));
  deg.faces.push_back({0, 1, deg.num_vertices() - 1});
  EXPECT_EQ(mesh_info(deg).degenerate_faces, 2);
  // Flipped face: two inconsistent... three edges.
  Mesh flip = shapes::icosphere(1);
  std::swap(flip.faces[5][1], flip.faces[5][2]);
  EXPECT_EQ(mesh_info(flip).inconsistent_edges, 3);
  EXPECT_FALSE(mesh_info(flip).watertight);
}

TEST(MeshInfo, TwoInterpenetratingSpheresSelfIntersect) {
  Mesh a = shapes::icosphere(2);
  Mesh b = shapes::icosphere(2);
  transform(b, Eigen::Matrix3d::Identity(), Vec3(1.0, 0.1, 0.05));
  append(a, b);
  const MeshInfo i = mesh_info(a);
  EXPECT_GT(i.self_intersections, 0);
  EXPECT_FALSE(i.clean());
  EXPECT_EQ(mesh_info(shapes::icosphere(3)).self_intersections, 0);
}

TEST(MeshInfo, LibcgalDemoModelsMatchTheirMeasuredProperties) {
  const MeshInfo bunny = mesh_info(testing::load_model("bunny00"));
  EXPECT_EQ(bunny.vertices, 37706);
  EXPECT_EQ(bunny.faces, 75408);
  EXPECT_EQ(bunny.genus, 0);
  EXPECT_TRUE(bunny.watertight);
  EXPECT_EQ(bunny.self_intersections, 0);
  EXPECT_EQ(mesh_info(testing::load_model("knot1")).genus, 1);
  EXPECT_EQ(mesh_info(testing::load_model("eight")).genus, 2);
  EXPECT_EQ(mesh_info(testing::load_model("helmet")).genus, 3);
  EXPECT_EQ(mesh_info(testing::load_model("cow")).self_intersections, 101);
  const MeshInfo lion = mesh_info(testing::load_model("lion"));
  EXPECT_EQ(lion.boundary_edges, 205);
  EXPECT_GT(lion.boundary_loops, 1);
  EXPECT_EQ(mesh_info(testing::load_model("head")).boundary_edges, 58);
}

}  // namespace
}  // namespace fabkit
