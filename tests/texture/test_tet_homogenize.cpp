// Quadratic-tet periodic homogenization against closed-form results: a full cell is the base
// material, laminates and bars follow the rule of mixtures exactly (their cell solutions are
// piecewise linear, which P2 elements represent exactly).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "core/error.h"
#include "testing.h"
#include "texture/tet_homogenize.h"

namespace fabkit::texture {
namespace {

constexpr double kE = 200.0, kNu = 0.35;

std::vector<std::uint8_t> grid(int nx, int ny, int nz, auto&& solid) {
  std::vector<std::uint8_t> g(static_cast<std::size_t>(nx) * ny * nz);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) g[(static_cast<std::size_t>(k) * ny + j) * nx + i] = solid(i, j, k) ? 1 : 0;
  return g;
}

TetHomogenizationOptions unit_cell() {
  TetHomogenizationOptions o;
  o.cell_min = Vec3::Zero();
  o.cell_max = Vec3::Ones();
  return o;
}

TEST(TetHomogenize, FullCellIsTheBaseMaterial) {
  const TetMesh m = voxel_tet_mesh(grid(2, 2, 2, [](int, int, int) { return true; }), 2, 2, 2, 1.0);
  const auto r = homogenize_tets(m);
  const double lambda = kE * kNu / ((1 + kNu) * (1 - 2 * kNu)), mu = kE / (2 * (1 + kNu));
  Matrix6d expected = Matrix6d::Zero();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) expected(i, j) = lambda;
    expected(i, i) = lambda + 2 * mu;
    expected(i + 3, i + 3) = mu;
  }
  EXPECT_LE((r.stiffness - expected).norm() / expected.norm(), 1e-9);
  EXPECT_NEAR(r.volume_fraction, 1.0, 1e-12);
}

TEST(TetHomogenize, LaminateNormalToZFollowsTheClosedForm) {
  // Solid layers k = 1, 2 of 4: fraction f = 1/2, free in z (not touching the z faces).
  const TetMesh m = voxel_tet_mesh(grid(2, 2, 4, [](int, int, int k) { return k == 1 || k == 2; }), 2, 2, 4, 1.0);
  const auto r = homogenize_tets(m, unit_cell());
  const double f = 0.5, g = kE / (2 * (1 + kNu));
  const Matrix6d& c = r.stiffness;
  const double c11 = f * kE / (1 - kNu * kNu);
  EXPECT_NEAR(c(0, 0), c11, 1e-6 * c11);
  EXPECT_NEAR(c(1, 1), c11, 1e-6 * c11);
  EXPECT_NEAR(c(0, 1), f * kNu * kE / (1 - kNu * kNu), 1e-6 * c11);
  EXPECT_NEAR(c(5, 5), f * g, 1e-6 * c11);
  for (int i = 0; i < 6; ++i) {
    for (int z : {2, 3, 4}) EXPECT_NEAR(c(i, z), 0.0, 1e-6 * c11) << i << "," << z;
  }
  EXPECT_NEAR(r.volume_fraction, f, 1e-12);
}

TEST(TetHomogenize, BarAlongXOnlyCarriesAxialLoad) {
  const TetMesh m =
      voxel_tet_mesh(grid(1, 4, 4, [](int, int j, int k) { return j >= 1 && j <= 2 && k >= 1 && k <= 2; }), 1, 4, 4, 1.0);
  const auto r = homogenize_tets(m, unit_cell());
  const double f = 0.25;
  EXPECT_NEAR(r.stiffness(0, 0), f * kE, 1e-6 * f * kE);
  Matrix6d rest = r.stiffness;
  rest(0, 0) = 0.0;
  EXPECT_LE(rest.cwiseAbs().maxCoeff(), 1e-6 * f * kE);
}

TEST(TetHomogenize, CubicLatticeIsCubicSymmetricPositiveDefiniteAndBelowHashinShtrikman) {
  // Three orthogonal bars through the centre of a 5^3 grid.
  auto cross = [](int i, int j, int k) {
    const int c = (i == 2) + (j == 2) + (k == 2);
    return c >= 2;
  };
  const TetMesh m = voxel_tet_mesh(grid(5, 5, 5, cross), 5, 5, 5, 1.0);
  const auto r = homogenize_tets(m);
  const Matrix6d& c = r.stiffness;
  const double s = c(0, 0);
  for (int i = 1; i < 3; ++i) EXPECT_NEAR(c(i, i), s, 1e-6 * s);
  EXPECT_NEAR(c(0, 2), c(0, 1), 1e-6 * s);
  EXPECT_NEAR(c(1, 2), c(0, 1), 1e-6 * s);
  EXPECT_NEAR(c(4, 4), c(3, 3), 1e-6 * s);
  EXPECT_NEAR(c(5, 5), c(3, 3), 1e-6 * s);
  for (int i = 0; i < 6; ++i) {
    for (int j = 3; j < 6; ++j) {
      if (i != j) {
        EXPECT_NEAR(c(i, j), 0.0, 1e-6 * s);
      }
    }
  }
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Matrix6d>(c).eigenvalues().minCoeff(), 0.0);
  // Hashin–Shtrikman upper bounds for a porous solid (void second phase), Hashin & Shtrikman 1963.
  const double f = r.volume_fraction;
  const double k0 = kE / (3 * (1 - 2 * kNu)), g0 = kE / (2 * (1 + kNu));
  const double k_hs = f * k0 * 4 * g0 / (4 * g0 + 3 * k0 * (1 - f));
  const double g_hs = f * g0 * (9 * k0 + 8 * g0) / (9 * k0 + 8 * g0 + 6 * (1 - f) * (k0 + 2 * g0));
  const double k_eff = (c(0, 0) + 2 * c(0, 1)) / 3.0;  // cubic: bulk modulus
  const double g_voigt = ((c(0, 0) - c(0, 1)) / 2.0 * 2 + 3 * c(3, 3)) / 5.0;
  EXPECT_LT(k_eff, k_hs);
  EXPECT_LT(g_voigt, g_hs);
  EXPECT_NEAR(f, (3 * 5 - 2) / 125.0, 1e-12);
}

TEST(TetHomogenize, GmshFilesFromDiskGiveTheSameTensor) {
  auto bar = [](int i, int j, int k) { return (j == 1 && k == 1) || (i == 1 && k == 1); };
  const TetMesh m = voxel_tet_mesh(grid(3, 3, 3, bar), 3, 3, 3, 5.0);
  const std::string dir = fabkit::testing::temp_dir();
  write_msh(m, dir + "/cell.msh");
  // Binary Gmsh 2.2 written by hand, as Gmsh lays it out.
  {
    std::ofstream out(dir + "/cell_bin.msh", std::ios::binary);
    out << "$MeshFormat\n2.2 1 8\n";
    const int one = 1;
    out.write(reinterpret_cast<const char*>(&one), 4);
    out << "\n$EndMeshFormat\n$Nodes\n" << m.nodes.size() << "\n";
    for (std::size_t i = 0; i < m.nodes.size(); ++i) {
      const int id = static_cast<int>(i) + 1;
      out.write(reinterpret_cast<const char*>(&id), 4);
      out.write(reinterpret_cast<const char*>(m.nodes[i].data()), 24);
    }
    out << "\n$EndNodes\n$Elements\n" << m.tets.size() << "\n";
    const int header[3] = {4, static_cast<int>(m.tets.size()), 2};
    out.write(reinterpret_cast<const char*>(header), 12);
    for (std::size_t t = 0; t < m.tets.size(); ++t) {
      const int row[7] = {static_cast<int>(t) + 1, 1, 1, m.tets[t][0] + 1, m.tets[t][1] + 1, m.tets[t][2] + 1,
                          m.tets[t][3] + 1};
      out.write(reinterpret_cast<const char*>(row), 28);
    }
    out << "\n$EndElements\n";
  }
  // Medit .mesh.
  {
    std::ofstream out(dir + "/cell.mesh");
    out.precision(17);
    out << "MeshVersionFormatted 2\nDimension 3\nVertices\n" << m.nodes.size() << "\n";
    for (const Vec3& p : m.nodes) out << p.x() << " " << p.y() << " " << p.z() << " 0\n";
    out << "Tetrahedra\n" << m.tets.size() << "\n";
    for (const auto& t : m.tets) out << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << " " << t[3] + 1 << " 0\n";
    out << "End\n";
  }
  TetHomogenizationOptions o;
  o.cell_min = Vec3::Zero();
  o.cell_max = Vec3::Constant(5.0);
  const Matrix6d direct = homogenize_tets(m, o).stiffness;
  for (const char* name : {"/cell.msh", "/cell_bin.msh", "/cell.mesh"}) {
    const TetMesh read = read_tet_mesh(dir + name);
    EXPECT_EQ(read.tets.size(), m.tets.size()) << name;
    EXPECT_LE((homogenize_tets(read, o).stiffness - direct).norm(), 1e-9 * direct.norm()) << name;
  }
}

TEST(TetHomogenize, IterativeSolverMatchesTheDirectOne) {
  // A cubic cross on 8^3 voxels (~3k tets, ~14k dofs): small enough to factor, big enough that
  // the two-level preconditioner has a real coarse space.
  auto cross = [](int i, int j, int k) {
    auto in = [](int a) { return a >= 3 && a < 5; };
    return in(i) + in(j) + in(k) >= 2;
  };
  const TetMesh m = voxel_tet_mesh(grid(8, 8, 8, cross), 8, 8, 8, 1.0);
  TetHomogenizationOptions o;
  o.solver = TetSolver::kDirect;
  const auto direct = homogenize_tets(m, o);
  o.solver = TetSolver::kIterative;
  const auto iterative = homogenize_tets(m, o);
  EXPECT_FALSE(direct.iterative);
  EXPECT_EQ(direct.iterations, 0);
  EXPECT_TRUE(iterative.iterative);
  EXPECT_GT(iterative.iterations, 0);
  EXPECT_LT(iterative.iterations, 300);
  EXPECT_LE((iterative.stiffness - direct.stiffness).norm(), 1e-7 * direct.stiffness.norm());
  EXPECT_EQ(iterative.dofs, direct.dofs);
  // kAuto picks the iterative solver above direct_max_dofs.
  o.solver = TetSolver::kAuto;
  o.direct_max_dofs = 1000;
  const auto automatic = homogenize_tets(m, o);
  EXPECT_TRUE(automatic.iterative);
  EXPECT_LE((automatic.stiffness - direct.stiffness).norm(), 1e-7 * direct.stiffness.norm());
}

TEST(TetHomogenize, IterativeSolverRejectsDisconnectedCells) {
  auto two = [](int, int j, int k) { return (j == 0 && k == 0) || (j == 2 && k == 2); };
  const TetMesh apart = voxel_tet_mesh(grid(2, 4, 4, two), 2, 4, 4, 1.0);
  TetHomogenizationOptions o = unit_cell();
  o.solver = TetSolver::kIterative;
  EXPECT_THROW(homogenize_tets(apart, o), InputError);
}

TEST(TetHomogenize, RejectsNonPeriodicAndDisconnectedCells) {
  // Material touching x = 0 but not x = 1: opposite faces do not match.
  const TetMesh half = voxel_tet_mesh(grid(2, 1, 1, [](int i, int, int) { return i == 0; }), 2, 1, 1, 1.0);
  EXPECT_THROW(homogenize_tets(half, unit_cell()), InputError);
  // Two bars that never meet: the stiffness is singular.
  auto two = [](int, int j, int k) { return (j == 0 && k == 0) || (j == 2 && k == 2); };
  const TetMesh apart = voxel_tet_mesh(grid(1, 4, 4, two), 1, 4, 4, 1.0);
  EXPECT_THROW(homogenize_tets(apart, unit_cell()), InputError);
  const std::string dir = fabkit::testing::temp_dir();
  std::ofstream(dir + "/bad.msh") << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";
  EXPECT_THROW(read_tet_mesh(dir + "/bad.msh"), InputError);
  std::ofstream(dir + "/trunc.mesh") << "MeshVersionFormatted 2\nDimension 3\nVertices\n4\n0 0 0 0\n";
  EXPECT_THROW(read_tet_mesh(dir + "/trunc.mesh"), InputError);
}

}  // namespace
}  // namespace fabkit::texture

#include "texture/voxel_homogenize.h"

namespace fabkit::texture {
namespace {

// The two homogenizers share no code beyond the sparse solver: on the same piecewise-constant
// geometry, P2 tets on a coarse grid and trilinear hexahedra on finer grids must approach one
// limit. Geometry: three orthogonal bars of width 1/3 of the cell (a cubic cross).
TEST(TetHomogenize, AgreesWithTheIndependentVoxelSolverAsItRefines) {
  auto cross = [](int n) {
    return [n](int i, int j, int k) {
      auto in = [n](int a) { return a >= n / 3 && a < 2 * n / 3; };
      return in(i) + in(j) + in(k) >= 2;
    };
  };
  const TetMesh tets = voxel_tet_mesh(grid(6, 6, 6, cross(6)), 6, 6, 6, 1.0);
  const Matrix6d c_tet = homogenize_tets(tets).stiffness;
  // Seen when written (MPa): tet n=3 C11 26.03 C44 2.139, n=6 25.68 / 2.015; voxel n=6 27.28 /
  // 2.724, n=12 26.28 / 2.251, n=24 25.80 / 2.064 -- both conforming, both converge from above.
  double previous_gap = 1e300;
  for (int n : {6, 12, 24}) {
    VoxelGrid g;
    g.nx = g.ny = g.nz = n;
    g.solid = grid(n, n, n, cross(n));
    VoxelHomogenizeOptions o;
    o.youngs_modulus = kE;
    o.poisson_ratio = kNu;
    const Matrix6d c_vox = homogenize_voxels(g, o).stiffness;
    const double gap = std::abs(c_vox(0, 0) - c_tet(0, 0)) / c_tet(0, 0) +
                       std::abs(c_vox(3, 3) - c_tet(3, 3)) / c_tet(3, 3);
    EXPECT_LT(gap, previous_gap) << "n = " << n;  // the voxel solver closes in on the tet result
    previous_gap = gap;
  }
  EXPECT_LT(previous_gap, 0.03);
}

}  // namespace
}  // namespace fabkit::texture
