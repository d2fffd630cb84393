// Refinement study (slow): C^H of three example patterns changes by less than 1 %
// (Frobenius norm) between the default mesh and one twice as fine, and the volume fraction
// by less than 0.3 %.
#include <gtest/gtest.h>

#include <cstdio>

#include "texture/cell_mesh.h"
#include "texture/pattern.h"
#include "texture/tet_homogenize.h"
#include "testing.h"

namespace fabkit::texture {
namespace {

class Refinement : public ::testing::TestWithParam<const char*> {};

TEST_P(Refinement, DefaultMeshIsWithinOnePercentOfTwiceFiner) {
  const Pattern p = read_pattern(std::string(FABKIT_SOURCE_DIR) + "/examples/patterns/" + GetParam() + ".json");
  const WireNetwork w = expand_pattern(p);
  const CellMesh coarse = mesh_cell(w);
  CellMeshOptions fine_options;
  fine_options.resolution = 2 * coarse.resolution;
  const CellMesh fine = mesh_cell(w, fine_options);
  TetHomogenizationOptions o;
  o.cell_max = Vec3::Constant(coarse.cell_size_mm);
  const Matrix6d c0 = homogenize_cubic_cell(coarse.tets, o).stiffness;
  const Matrix6d c1 = homogenize_cubic_cell(fine.tets, o).stiffness;
  const double change = (c0 - c1).norm() / c1.norm();
  std::printf("%s: resolution %d (%zu tets) vs %d (%zu tets): |dC|/|C| = %.3f %%, C11 %.4f / %.4f, C12 %.4f / %.4f, "
              "C44 %.4f / %.4f\n",
              GetParam(), coarse.resolution, coarse.tets.tets.size(), fine.resolution, fine.tets.tets.size(),
              100 * change, c0(0, 0), c1(0, 0), c0(0, 1), c1(0, 1), c0(3, 3), c1(3, 3));
  EXPECT_LT(change, 0.01);
  EXPECT_NEAR(coarse.volume_fraction, fine.volume_fraction, 0.003 * fine.volume_fraction);
}

INSTANTIATE_TEST_SUITE_P(ExamplePatterns, Refinement, ::testing::Values("cross", "bcc", "bccz"));

}  // namespace
}  // namespace fabkit::texture
