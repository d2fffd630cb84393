// The simulation mesh (flexmold/remesh.h): CGAL isotropic remeshing that keeps real sharp
// features (a cube's edges) and drops sharp polylines too short to matter at the target size,
// which otherwise leave slivers (measured on armadillo: 120 faces under 10°), and removes the
// caps and needles left where a kept feature turns too fast for the target edge (the dragon).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <utility>

#include "core/mesh.h"
#include "core/repair.h"
#include "core/shapes.h"
#include "flexmold/remesh.h"
#include "testing.h"

namespace fabkit::flexmold {
namespace {

double face_min_angle_deg(const Mesh& m, const Tri& f) {
  double worst = 180;
  for (int k = 0; k < 3; ++k) {
    const Vec3 a = m.positions[f[k]], b = m.positions[f[(k + 1) % 3]], c = m.positions[f[(k + 2) % 3]];
    const double cosine = (b - a).normalized().dot((c - a).normalized());
    worst = std::min(worst, std::acos(std::clamp(cosine, -1.0, 1.0)) * 180 / std::numbers::pi);
  }
  return worst;
}

// Faces with an angle under 10°, and the smallest angle of the mesh (degrees).
std::pair<int, double> angle_quality(const Mesh& m) {
  int slivers = 0;
  double worst = 180;
  for (const Tri& f : m.faces) {
    const double angle = face_min_angle_deg(m, f);
    slivers += angle < 10.0;
    worst = std::min(worst, angle);
  }
  return {slivers, worst};
}

TEST(Remesh, KeepsTheEdgesAndCornersOfACube) {
  const Mesh cube = shapes::cube(40.0, 4);
  const Mesh out = remesh_uniform(cube, 5.0);
  EXPECT_GT(out.num_faces(), cube.num_faces());
  for (const Vec3& corner : {Vec3(0, 0, 0), Vec3(40, 0, 0), Vec3(0, 40, 0), Vec3(0, 0, 40), Vec3(40, 40, 0),
                             Vec3(40, 0, 40), Vec3(0, 40, 40), Vec3(40, 40, 40)}) {
    double nearest = 1e9;
    for (const Vec3& p : out.positions) nearest = std::min(nearest, (p - corner).norm());
    EXPECT_LT(nearest, 1e-6) << corner.transpose();
  }
  // Every vertex stays on the cube's surface: one coordinate at 0 or 40.
  for (const Vec3& p : out.positions) {
    double off = 1e9;
    for (int k = 0; k < 3; ++k) off = std::min({off, std::abs(p[k]), std::abs(p[k] - 40.0)});
    EXPECT_LT(off, 1e-6) << p.transpose();
  }
}

TEST(Remesh, ArmadillosShortCreasesLeaveNoSlivers) {
  // armadillo (52k faces, scanned) at 100 mm and the flexmold default D/30: its 125 sharp edges
  // lie in short runs. Kept as constraints they left 120 faces with an angle under 10°, on
  // which the simulated stretch blew up (29–70) so that no initial patch came off.
  const Mesh armadillo = testing::load_model_scaled("armadillo", 100.0);
  const Mesh out = remesh_uniform(armadillo, bounding_box(armadillo).diagonal() / 30.0);
  const auto [slivers, worst] = angle_quality(out);
  EXPECT_EQ(slivers, 0);
  EXPECT_GT(worst, 5.0);
}

TEST(Remesh, DragonsThinPartsLeaveNoCapsOrNeedles) {
  // ChineseDragon-10kv (repaired, at 100 mm and D/30): the remeshing left 9 faces under 10° (caps
  // up to 177°), all on its 30 kept sharp edges where the surface turns faster than the target
  // edge. Its worst initial patch came off only at stretch 3.2, so the whole mold ended in exit 3.
  const Mesh dragon = repair_mesh(testing::load_model_scaled("ChineseDragon-10kv", 100.0)).mesh;
  const double diagonal = bounding_box(dragon).diagonal();
  const Mesh out = remesh_uniform(dragon, diagonal / 30.0);
  const auto [slivers, worst] = angle_quality(out);
  EXPECT_EQ(slivers, 0);
  EXPECT_GT(worst, 5.0);
  // The flips and collapses do not pull the mesh off the surface: at D/30 (≈ 5 mm edges) the
  // remeshing already departs from the thin tips by up to 2.6 mm without them (2.4 with them).
  const double off = one_sided_hausdorff(out, dragon, 20000);
  std::printf("dragon D/30: %d faces, min angle %.1f°, %.3f mm from the surface\n", out.num_faces(), worst, off);
  EXPECT_LT(off, 0.6 * diagonal / 30.0);
}

}  // namespace
}  // namespace fabkit::flexmold
