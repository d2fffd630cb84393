// Repair: the results must be clean by the independent checks of mesh_info (closed, manifold, no
// self-intersections per CGAL's exact predicates) and stay within 0.5 % of the bbox diagonal.
#include <gtest/gtest.h>

#include "core/error.h"
#include "core/repair.h"
#include "core/shapes.h"
#include "testing.h"

namespace fabkit {
namespace {

void expect_repaired(const std::string& name) {
  const Mesh input = testing::load_model(name);
  const double diagonal = bounding_box(input).diagonal();
  const RepairResult r = repair_mesh(input);
  const MeshInfo after = mesh_info(r.mesh);
  EXPECT_TRUE(after.watertight) << name;
  EXPECT_EQ(after.non_manifold_edges, 0) << name;
  EXPECT_EQ(after.non_manifold_vertices, 0) << name;
  EXPECT_EQ(after.self_intersections, 0) << name;
  EXPECT_EQ(after.degenerate_faces, 0) << name;
  ASSERT_TRUE(after.volume.has_value());
  EXPECT_GT(*after.volume, 0.0) << name << " must face outward";
  // Every point of the input stays within 0.5 % of the diagonal of the result (measured here with
  // other samples than the ones repair reported).
  // Buried input surface (the result's material on both sides of it, probed 0.1 % of the
  // diagonal away) is skipped; it exists only where the input self-intersects.
  const double h = one_sided_hausdorff(input, r.mesh, 100000, 0.001 * diagonal);
  EXPECT_LE(h, 0.005 * diagonal) << name;
  if (r.summary.holes_filled == 0) {
    EXPECT_LE(one_sided_hausdorff(r.mesh, input, 100000), 0.005 * diagonal) << name;
  }
  EXPECT_LE(r.summary.hausdorff_mm, 0.005 * diagonal) << name;
  EXPECT_TRUE(r.summary.changed()) << name;
}

TEST(Repair, CowLosesItsSelfIntersections) { expect_repaired("cow"); }
TEST(Repair, LionIsClosed) { expect_repaired("lion"); }
TEST(Repair, HeadIsClosed) { expect_repaired("head"); }

TEST(Repair, CleanMeshIsLeftAlone) {
  const Mesh m = shapes::icosphere(2);
  RepairSummary summary;
  const Mesh out = prepare_input(m, "sphere.off", RepairMode::kAuto, &summary);
  EXPECT_FALSE(summary.changed());
  EXPECT_EQ(out.faces, m.faces);
}

TEST(Repair, OffModeRejectsABrokenMeshNamingTheCounts) {
  Mesh open = shapes::icosphere(1);
  open.faces.pop_back();
  try {
    prepare_input(open, "open.off", RepairMode::kOff);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("open.off"), std::string::npos);
    EXPECT_NE(what.find("3 boundary edges"), std::string::npos);
    EXPECT_EQ(what.find('\n'), std::string::npos);
  }
}

TEST(Repair, FillsAHoleAndRemovesDebrisAndFlipsInsideOut) {
  Mesh m = shapes::icosphere(3);
  m.faces.erase(m.faces.begin() + 10);
  for (Tri& t : m.faces) std::swap(t[1], t[2]);  // inside out
  Mesh crumb = shapes::icosphere(0, 0.001);
  transform(crumb, Eigen::Matrix3d::Identity(), Vec3(3, 0, 0));
  append(m, crumb);
  const RepairResult r = repair_mesh(m);
  EXPECT_EQ(r.summary.holes_filled, 1);
  EXPECT_EQ(r.summary.removed_components, 1);
  EXPECT_TRUE(mesh_info(r.mesh).clean());
  EXPECT_GT(signed_volume(r.mesh), 0.0);
}

}  // namespace
}  // namespace fabkit
