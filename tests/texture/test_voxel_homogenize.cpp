#include "texture/voxel_homogenize.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "texture/elasticity.h"

namespace fabkit::texture {
namespace {

constexpr double kE = 200.0;
constexpr double kNu = 0.35;

double max_abs(const Matrix6d& c) { return c.cwiseAbs().maxCoeff(); }

VoxelGrid full_grid(int nx, int ny, int nz, const Eigen::Vector3d& size = Eigen::Vector3d::Ones()) {
  VoxelGrid g;
  g.nx = nx;
  g.ny = ny;
  g.nz = nz;
  g.cell_size_mm = size;
  g.solid.assign(static_cast<std::size_t>(nx) * ny * nz, 1);
  return g;
}

// Solid layers k < layers of an nx×ny×nz grid: a laminate normal to z.
VoxelGrid slab_z(int nx, int ny, int nz, int layers) {
  VoxelGrid g = full_grid(nx, ny, nz);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) g.solid[g.index(i, j, k)] = k < layers;
  return g;
}

// A bar along x with a side×side cross-section starting at (y, z) = (offset, offset), periodic.
VoxelGrid bar_x(int nx, int n, int side, int offset) {
  VoxelGrid g = full_grid(nx, n, n);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < nx; ++i)
        g.solid[g.index(i, j, k)] = (j - offset + n) % n < side && (k - offset + n) % n < side;
  return g;
}

// Dong et al. 2019 "grid" topology (their topology/grid.txt): the 12 edges of the unit cube.
std::vector<Segment> grid_lattice() {
  std::vector<Segment> s;
  for (int axis = 0; axis < 3; ++axis)
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b) {
        Eigen::Vector3d p = Eigen::Vector3d::Zero();
        p[(axis + 1) % 3] = a;
        p[(axis + 2) % 3] = b;
        Eigen::Vector3d q = p;
        q[axis] = 1.0;
        s.emplace_back(p, q);
      }
  return s;
}

// Body-centred cubic lattice: the 4 body diagonals of the unit cube.
std::vector<Segment> bcc_lattice() {
  std::vector<Segment> s;
  for (int c = 0; c < 4; ++c) {
    const Eigen::Vector3d p(c & 1, (c >> 1) & 1, 0.0);
    s.emplace_back(p, Eigen::Vector3d(1.0 - p[0], 1.0 - p[1], 1.0));
  }
  return s;
}

// Unit cube minus a centred spherical void of the given radius: voxel centres tested.
VoxelGrid spherical_void(int n, double radius) {
  VoxelGrid g = full_grid(n, n, n);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d p((i + 0.5) / n - 0.5, (j + 0.5) / n - 0.5, (k + 0.5) / n - 0.5);
        g.solid[g.index(i, j, k)] = p.norm() > radius;
      }
  return g;
}

void expect_cubic_spd_and_below_hashin_shtrikman(const VoxelHomogenization& r, const std::string& name) {
  const Matrix6d& c = r.stiffness;
  EXPECT_TRUE(is_symmetric_positive_definite(c)) << name;
  EXPECT_LT(cubic_symmetry_error(c), 1e-6) << name << "\n" << c;
  const ModulusEstimates m = modulus_estimates(c);
  const HashinShtrikmanBounds hs =
      hashin_shtrikman_upper_porous(bulk_modulus(kE, kNu), shear_modulus(kE, kNu), r.volume_fraction);
  // Cubic: K_V = K_R = (C11 + 2C12)/3 is the bulk modulus; for shear the largest estimate (Voigt).
  EXPECT_NEAR(m.bulk_voigt, m.bulk_reuss, 1e-9 * m.bulk_voigt) << name;
  EXPECT_LT(m.bulk_voigt, hs.bulk) << name << " f = " << r.volume_fraction;
  EXPECT_LT(m.shear_voigt, hs.shear) << name << " f = " << r.volume_fraction;
}

TEST(VoxelHomogenize, FullCellGivesTheBaseStiffness) {
  const Matrix6d c_base = isotropic_stiffness(kE, kNu);
  for (const VoxelGrid& g : {full_grid(1, 1, 1), full_grid(2, 2, 2), full_grid(5, 5, 5),
                             full_grid(3, 4, 5, Eigen::Vector3d(2.0, 1.0, 3.0))}) {
    const VoxelHomogenization r = homogenize_voxels(g);
    EXPECT_LT((r.stiffness - c_base).cwiseAbs().maxCoeff() / max_abs(c_base), 1e-9) << g.nx;
    EXPECT_DOUBLE_EQ(r.volume_fraction, 1.0);
    EXPECT_EQ(r.components, 1);
    EXPECT_EQ(r.dofs, 3 * (g.num_voxels() - 1));
  }
}

// Closed-form laminate: in-plane plane stress, free in z.
TEST(VoxelHomogenize, SlabNormalToZIsTheClosedFormLaminate) {
  const double g_base = shear_modulus(kE, kNu);
  for (double void_ratio : {0.0, 1e-9}) {
    VoxelHomogenizeOptions opt;
    opt.void_stiffness_ratio = void_ratio;
    const VoxelGrid g = slab_z(4, 3, 10, 3);
    const VoxelHomogenization r = homogenize_voxels(g, opt);
    const double f = 0.3;
    ASSERT_DOUBLE_EQ(r.volume_fraction, f);
    const Matrix6d& c = r.stiffness;
    const double c11 = f * kE / (1 - kNu * kNu);
    // Exact without ersatz material; a soft void adds O(ratio·C_base) (about 4e-9 of C11 here).
    const double tol = (void_ratio == 0.0 ? 1e-9 : 1e-7) * c11;
    EXPECT_NEAR(c(0, 0), c11, tol) << void_ratio;
    EXPECT_NEAR(c(1, 1), c11, tol);
    EXPECT_NEAR(c(0, 1), f * kNu * kE / (1 - kNu * kNu), tol);
    EXPECT_NEAR(c(5, 5), f * g_base, tol);
    // Everything else (the couplings with z and all off-diagonal shear terms) vanishes.
    Matrix6d rest = c;
    rest(0, 0) = rest(1, 1) = rest(0, 1) = rest(1, 0) = rest(5, 5) = 0.0;
    EXPECT_LT(rest.cwiseAbs().maxCoeff(), 1e-6 * c11) << void_ratio << "\n" << c;
    // Hashin–Shtrikman bounds are for isotropic composites; the laminate's orientation averages
    // (Voigt) still stay below them, and reach them as f → 0.
    const ModulusEstimates m = modulus_estimates(c);
    const HashinShtrikmanBounds hs = hashin_shtrikman_upper_porous(bulk_modulus(kE, kNu), g_base, f);
    EXPECT_LT(m.bulk_voigt, hs.bulk);
    EXPECT_LT(m.shear_voigt, hs.shear);
  }
}

TEST(VoxelHomogenize, BarAlongXCarriesOnlyAxialStiffness) {
  // The bar reaches its periodic images only along x, so it can spin about x: a zero-strain mode
  // that pinning does not remove (the regularized, refined solve handles it).
  for (int offset : {2, 5}) {  // inside the cell, and straddling the periodic boundary
    const VoxelGrid g = bar_x(3, 6, 2, offset);
    const VoxelHomogenization r = homogenize_voxels(g);
    const double f = 4.0 / 36.0;
    EXPECT_NEAR(r.volume_fraction, f, 1e-15);
    const Matrix6d& c = r.stiffness;
    EXPECT_NEAR(c(0, 0), f * kE, 1e-9 * f * kE) << offset;
    Matrix6d rest = c;
    rest(0, 0) = 0.0;
    EXPECT_LT(rest.cwiseAbs().maxCoeff(), 1e-6 * c(0, 0)) << offset << "\n" << c;
    EXPECT_LT(r.relative_residual, 1e-10);
  }
}

// Published example: Dong, Tang & Zhao 2019 (README of github.com/GuoyingDong/homogenization):
// GenerateVoxel(40, 'topology/grid.txt', 0.1); homo3D(1, 1, 1, 115.4, 79.6, voxel) gives density
// 8.5 % and C11 = 7.1876, C12 = 0.3875, C44 = 0.1489. Their strain vector is (ε11, ε22, ε33, γ12,
// γ23, γ13) with engineering shear (B rows ∂u/∂y + ∂v/∂x, CMu = diag(2,2,2,1,1,1)), so their C44 is
// our C66 = C_xyxy, the same convention as ours; the cubic tensor makes the shear order irrelevant.
TEST(VoxelHomogenize, MatchesDongEtAl2019GridLattice) {
  const VoxelGrid g = voxelize_struts(grid_lattice(), 0.1, Eigen::Vector3i(40, 40, 40));
  const YoungPoisson mat = young_poisson_from_lame(115.4, 79.6);
  VoxelHomogenizeOptions opt;
  opt.youngs_modulus = mat.youngs_modulus;
  opt.poisson_ratio = mat.poisson_ratio;
  const VoxelHomogenization r = homogenize_voxels(g, opt);
  const Matrix6d& c = r.stiffness;
  std::printf(
      "Dong grid 40^3: f = %.5f  C11 = %.6f  C12 = %.6f  C44 = %.6f  C55 = %.6f  C66 = %.6f"
      "  (dofs %d, assemble %.2f s, factor %.2f s, solve %.2f s, refinements %d)\n",
      r.volume_fraction, c(0, 0), c(0, 1), c(3, 3), c(4, 4), c(5, 5), r.dofs, r.seconds.assemble,
      r.seconds.factor, r.seconds.solve, r.refinement_steps);
  EXPECT_NEAR(r.volume_fraction, 0.085, 0.001);  // they print "8.5%"; the voxel count gives 8.55 %
  EXPECT_NEAR(c(0, 0), 7.1876, 0.005 * 7.1876);
  EXPECT_NEAR(c(0, 1), 0.3875, 0.005 * 0.3875);
  EXPECT_NEAR(c(5, 5), 0.1489, 0.005 * 0.1489);
  expect_cubic_spd_and_below_hashin_shtrikman(r, "grid 40");
}

TEST(VoxelHomogenize, CubicLatticesAreCubicPositiveDefiniteAndBelowHashinShtrikman) {
  for (double radius : {0.05, 0.1, 0.2, 0.3}) {
    const VoxelGrid g = voxelize_struts(grid_lattice(), radius, Eigen::Vector3i(16, 16, 16));
    expect_cubic_spd_and_below_hashin_shtrikman(homogenize_voxels(g), "grid r=" + std::to_string(radius));
  }
  for (double radius : {0.08, 0.15}) {
    const VoxelGrid g = voxelize_struts(bcc_lattice(), radius, Eigen::Vector3i(16, 16, 16));
    expect_cubic_spd_and_below_hashin_shtrikman(homogenize_voxels(g), "bcc r=" + std::to_string(radius));
  }
  for (double radius : {0.2, 0.45}) {
    const VoxelGrid g = spherical_void(16, radius);
    expect_cubic_spd_and_below_hashin_shtrikman(homogenize_voxels(g), "void r=" + std::to_string(radius));
  }
}

TEST(VoxelHomogenize, EnergyDensityAveragesToTheHomogenizedEnergy) {
  const VoxelGrid g = voxelize_struts(bcc_lattice(), 0.12, Eigen::Vector3i(10, 10, 10));
  const VoxelHomogenizer solver(g);
  const Matrix6d& c = solver.result().stiffness;
  Vector6d strain;
  strain << 0.01, -0.004, 0.002, 0.003, -0.001, 0.005;
  const Eigen::VectorXd w = solver.voxel_energy_density(strain);
  EXPECT_NEAR(w.mean(), 0.5 * strain.dot(c * strain), 1e-10 * strain.dot(c * strain));
  for (int e = 0; e < g.num_voxels(); ++e) {
    if (!g.solid[e]) {
      EXPECT_EQ(w[e], 0.0);
    }
  }
  const Eigen::MatrixXd chi = solver.fluctuation(strain);
  EXPECT_EQ(chi.rows(), g.num_voxels());
  EXPECT_EQ(chi.cols(), 3);
}

// C^H depends on the shape of the cell, not its size: scaling every length leaves it unchanged.
TEST(VoxelHomogenize, CellSizeScalesOut) {
  VoxelGrid g = voxelize_struts(bcc_lattice(), 0.15, Eigen::Vector3i(8, 8, 8));
  const Matrix6d c1 = homogenize_voxels(g).stiffness;
  g.cell_size_mm = Eigen::Vector3d::Constant(5.0);
  const Matrix6d c5 = homogenize_voxels(g).stiffness;
  EXPECT_LT((c5 - c1).cwiseAbs().maxCoeff(), 1e-9 * max_abs(c1));
}

TEST(VoxelHomogenize, DisconnectedAndHingedMaterialCarriesNoLoad) {
  // An island touching none of its periodic images, and two voxels meeting at one corner:
  // both are free to move rigidly, so C^H = 0, and the solve must still succeed.
  VoxelGrid island = full_grid(6, 6, 6);
  std::fill(island.solid.begin(), island.solid.end(), 0);
  for (int k = 1; k < 3; ++k)
    for (int j = 1; j < 3; ++j)
      for (int i = 1; i < 4; ++i) island.solid[island.index(i, j, k)] = 1;
  island.solid[island.index(4, 3, 3)] = 1;  // hinged to the block at node (4, 3, 3)
  const VoxelHomogenization r = homogenize_voxels(island);
  EXPECT_EQ(r.components, 1);
  EXPECT_LT(max_abs(r.stiffness), 1e-9 * kE) << r.stiffness;
}

TEST(VoxelHomogenize, EmptyCellHasZeroStiffness) {
  VoxelGrid g = full_grid(3, 3, 3);
  std::fill(g.solid.begin(), g.solid.end(), 0);
  const VoxelHomogenization r = homogenize_voxels(g);
  EXPECT_EQ(r.dofs, 0);
  EXPECT_EQ(max_abs(r.stiffness), 0.0);
}

TEST(VoxelHomogenize, VoxelizerUsesPeriodicCopies) {
  // A single strut along z at (x, y) = (0, 0): periodicity puts a quarter of it in each corner.
  const std::vector<Segment> strut{{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 1)}};
  const VoxelGrid g = voxelize_struts(strut, 0.1, Eigen::Vector3i(40, 40, 40));
  // Centres (i+½)/40 with (2i+1)² + (2j+1)² ≤ 64 per quarter: 13 voxels, 4 quarters, 40 layers.
  EXPECT_NEAR(g.solid_fraction(), 4.0 * 13.0 * 40.0 / 64000.0, 1e-15);
  EXPECT_TRUE(g.solid[g.index(0, 0, 7)]);
  EXPECT_TRUE(g.solid[g.index(39, 39, 7)]);
  EXPECT_TRUE(g.solid[g.index(39, 0, 7)]);
  EXPECT_FALSE(g.solid[g.index(20, 20, 7)]);
  // The same strut shifted by a whole cell gives the same grid.
  const std::vector<Segment> shifted{{Eigen::Vector3d(1, 2, -1), Eigen::Vector3d(1, 2, 0)}};
  EXPECT_EQ(voxelize_struts(shifted, 0.1, Eigen::Vector3i(40, 40, 40)).solid, g.solid);
}

TEST(VoxelHomogenize, RejectsBadInput) {
  VoxelGrid g = full_grid(2, 2, 2);
  g.solid.pop_back();
  EXPECT_THROW(homogenize_voxels(g), InputError);
  g = full_grid(2, 2, 2, Eigen::Vector3d(1.0, 0.0, 1.0));
  EXPECT_THROW(homogenize_voxels(g), InputError);
  VoxelHomogenizeOptions opt;
  opt.poisson_ratio = 0.5;
  EXPECT_THROW(homogenize_voxels(full_grid(2, 2, 2), opt), InputError);
  opt = {};
  opt.void_stiffness_ratio = -1.0;
  EXPECT_THROW(homogenize_voxels(full_grid(2, 2, 2), opt), InputError);
  EXPECT_THROW(voxelize_struts({}, -0.1, Eigen::Vector3i(4, 4, 4)), InputError);
  EXPECT_THROW(voxelize_struts({}, 0.1, Eigen::Vector3i(0, 4, 4)), InputError);
}

}  // namespace
}  // namespace fabkit::texture
