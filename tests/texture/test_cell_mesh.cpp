// Cell inflation and periodic meshing (texture/cell_mesh.h) and the symmetry-reduced solver:
// closed-form volumes, exact symmetry and periodicity of the mesh, closed manifold surfaces on
// the enumerated topologies, tiling, connectivity, and the octant solver against the full one.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <set>

#include "core/error.h"
#include "core/validate.h"
#include "texture/cell_checks.h"
#include "texture/cell_mesh.h"
#include "texture/tiling.h"
#include "texture/elasticity.h"
#include "texture/enumerate.h"
#include "texture/tet_homogenize.h"

namespace fabkit::texture {
namespace {


Pattern pattern(std::vector<BaseEdge> edges, double thickness_mm) {
  return Pattern::from_topology(std::move(edges), ThicknessOn::kNodes, thickness_mm);
}

CellMesh mesh(const Pattern& p, int resolution, bool volume_correction = true) {
  CellMeshOptions o;
  o.resolution = resolution;
  o.volume_correction = volume_correction;
  return mesh_cell(expand_pattern(p), o);
}

TetHomogenizationOptions cell_options(const CellMesh& c) {
  TetHomogenizationOptions o;
  o.cell_max = Vec3::Constant(c.cell_size_mm);
  return o;
}

TEST(CellMesh, RoundConeDistanceMatchesClosedForms) {
  const Strut cylinder{Vec3(0, 0, 0), Vec3(1, 0, 0), 0.2, 0.2};
  EXPECT_NEAR(round_cone_distance(Vec3(0.5, 0.5, 0), cylinder), 0.3, 1e-15);
  EXPECT_NEAR(round_cone_distance(Vec3(0.5, 0, 0), cylinder), -0.2, 1e-15);
  EXPECT_NEAR(round_cone_distance(Vec3(-1, 0, 0), cylinder), 0.8, 1e-15);  // beyond the cap
  // Cone: spheres r = 0.3 at 0 and 0.1 at (1, 0, 0); the tangent makes sin α = 0.2 with the axis.
  const Strut cone{Vec3(0, 0, 0), Vec3(1, 0, 0), 0.3, 0.1};
  const double sa = 0.2, ca = std::sqrt(1 - sa * sa);
  // A point on the outward normal through the tangent point of sphere a, at distance 0.5.
  const Vec3 touch = 0.3 * Vec3(sa, ca, 0);
  EXPECT_NEAR(round_cone_distance(touch + 0.5 * Vec3(sa, ca, 0), cone), 0.5, 1e-14);
  EXPECT_NEAR(round_cone_distance(Vec3(1.5, 0, 0), cone), 0.4, 1e-14);
  // One sphere inside the other: the bigger one.
  const Strut nested{Vec3(0, 0, 0), Vec3(0.1, 0, 0), 0.5, 0.2};
  EXPECT_NEAR(round_cone_distance(Vec3(0, 1, 0), nested), 0.5, 1e-15);
}

TEST(CellMesh, CrossVolumeConvergesToTheTricylinderUnion) {
  // Three orthogonal bars of radius r through the centre of the cell [−1, 1]³, clipped to it:
  // 3 cylinders − 3 bicylinders (16/3 r³) + the tricylinder (8 (2 − √2) r³), Steinmetz solids.
  const double r = 0.2;  // 1 mm bars in a 5 mm cell
  const double exact = (3 * std::numbers::pi * r * r * 2 - 16 * r * r * r + 8 * (2 - std::sqrt(2.0)) * r * r * r) / 8.0;
  double previous = 1.0;
  for (int n : {12, 24, 48}) {
    const CellMesh c = mesh(pattern({{0, 1}}, 1.0), n, false);
    const double error = std::abs(c.volume_fraction - exact) / exact;
    EXPECT_LT(error, previous / 3) << n;  // second order: ÷4 per halving of h
    previous = error;
  }
  EXPECT_LT(previous, 0.005);
  // The volume correction (Richardson estimate from n and 2n, then an offset surface) is
  // closer at n = 16 than the plain mesh at n = 48.
  for (int n : {12, 16, 24}) {
    const CellMesh c = mesh(pattern({{0, 1}}, 1.0), n);
    EXPECT_LT(std::abs(c.volume_fraction - exact) / exact, 0.003) << n;
    EXPECT_NEAR(c.volume_fraction, c.volume_estimate_fraction, 1e-4 * exact) << n;
    EXPECT_GT(c.offset_mm, 0.0);
  }
}

TEST(CellMesh, MeshIsClosedExactlySymmetricAndPeriodic) {
  for (const Pattern& p : {pattern({{0, 1}}, 1.0), pattern({{0, 3}}, 1.0), pattern({{1, 14}, {3, 14}}, 0.8)}) {
    const CellMesh c = mesh(p, 16);
    const double s = c.cell_size_mm;
    const SurfaceCheck check = check_surface(c.surface);
    EXPECT_TRUE(check.closed);
    EXPECT_TRUE(check.manifold);
    EXPECT_NEAR(check.volume, c.volume_mm3, 1e-9 * c.volume_mm3);
    for (int t = 0; t < static_cast<int>(c.tets.tets.size()); ++t) ASSERT_GT(tet_volume(c.tets, t), 0.0);
    EXPECT_GT(c.min_dihedral_deg, 1.0);
    // Node set invariant under x ↔ y (bit for bit) and x ↦ s − x (to rounding of the mm scale).
    PointIndex nodes(1e-12 * s);
    for (const Vec3& q : c.tets.nodes) nodes.insert(q);
    int missing = 0;
    for (const Vec3& q : c.tets.nodes) {
      missing += nodes.find(Vec3(q.y(), q.x(), q.z())) < 0;
      missing += nodes.find(Vec3(s - q.x(), q.y(), q.z())) < 0;
    }
    EXPECT_EQ(missing, 0);
    // Opposite faces: the boundary triangles on x = 0 and x = s are the same (y, z) triangles.
    for (int a = 0; a < 3; ++a) {
      std::multiset<std::array<double, 6>> lo, hi;
      for (const Tri& f : c.surface.faces) {
        bool at_lo = true, at_hi = true;
        for (int v : f) {
          at_lo = at_lo && c.surface.positions[v][a] == 0.0;
          at_hi = at_hi && c.surface.positions[v][a] == s;
        }
        if (!at_lo && !at_hi) continue;
        std::array<std::array<double, 2>, 3> corners;
        for (int k = 0; k < 3; ++k)
          corners[k] = {c.surface.positions[f[k]][(a + 1) % 3], c.surface.positions[f[k]][(a + 2) % 3]};
        std::sort(corners.begin(), corners.end());
        const std::array<double, 6> key{corners[0][0], corners[0][1], corners[1][0],
                                        corners[1][1], corners[2][0], corners[2][1]};
        (at_lo ? lo : hi).insert(key);
      }
      EXPECT_FALSE(lo.empty());
      EXPECT_EQ(lo, hi) << "axis " << a;
    }
  }
}

TEST(CellMesh, EnumeratedTopologiesGiveClosedManifoldConnectedCells) {
  // Every 12th of the 1 205 topologies at default positions, 0.8 mm bars, a coarse grid (the
  // hardest case for the surface: features of a few grid cells).
  const Enumeration e = enumerate_topologies();
  ASSERT_EQ(e.topologies.size(), 1205u);  // the count of the thesis authors' enumerator (§5.3)
  double min_dihedral = 180.0;
  for (size_t i = 0; i < e.topologies.size(); i += 12) {
    const CellMesh c = mesh(pattern(e.topologies[i].edges, 0.8), 12);
    const SurfaceCheck check = check_surface(c.surface);
    EXPECT_TRUE(check.closed && check.manifold) << "topology " << e.topologies[i].id << ": " << check.boundary_edges
                                                << " boundary, " << check.non_manifold_edges << " non-manifold edges, "
                                                << check.non_manifold_vertices << " non-manifold vertices";
    EXPECT_NEAR(check.volume, c.volume_mm3, 1e-9 * c.volume_mm3);
    min_dihedral = std::min(min_dihedral, c.min_dihedral_deg);
  }
  // At this under-resolved grid (about one spacing per bar radius) a few cells need a snap undone
  // where the surface pinched, and the cuts next to that vertex leave slivers (measured 0.29°);
  // the default resolution (spacing ≤ radius / 2) stays above 10° (next test).
  std::printf("smallest dihedral angle over every 12th topology: %.2f degrees\n", min_dihedral);
  EXPECT_GT(min_dihedral, 0.1);
}

TEST(CellMesh, TilesOfThreePatternsAreClosedManifoldAndFreeOfSelfIntersections) {
  // cross, bcc and bcc + cell edges (examples/patterns/) at their default resolutions.
  for (const Pattern& p : {pattern({{0, 1}}, 1.0), pattern({{0, 3}}, 1.0), pattern({{0, 3}, {2, 3}}, 0.8)}) {
    const CellMesh c = mesh_cell(expand_pattern(p));
    EXPECT_GT(c.min_dihedral_deg, 10.0);
    EXPECT_LT(c.max_dihedral_deg, 150.0);
    const Mesh block = tile_surface(c, 3, 2, 1);
    const SurfaceCheck check = check_surface(block);
    EXPECT_TRUE(check.closed);
    EXPECT_TRUE(check.manifold);
    EXPECT_NEAR(check.volume, 6 * c.volume_mm3, 1e-9 * c.volume_mm3);
    EXPECT_LT(block.faces.size(), 6 * c.surface.faces.size());
    // Exact predicates (CGAL), independent of the mesher.
    const MeshInfo info = mesh_info(block);
    EXPECT_EQ(info.self_intersections, 0);
    EXPECT_EQ(info.components, 1);
    EXPECT_TRUE(info.watertight);
  }
}

TEST(CellMesh, ConnectivityOfTheTiling) {
  const TilingConnectivity cross = material_connectivity(mesh(pattern({{0, 1}}, 1.0), 12));
  EXPECT_TRUE(cross.connected());
  EXPECT_EQ(cross.rank, 3);
  EXPECT_EQ(cross.index, 1);
  // A star around the cell centre (V0–E0 stops halfway to the faces): one floating piece per cell.
  const TilingConnectivity star = material_connectivity(mesh(pattern({{0, 4}}, 0.5), 16));
  EXPECT_EQ(star.pieces, 1);
  EXPECT_EQ(star.rank, 0);
  EXPECT_FALSE(star.connected());
  EXPECT_NE(star.describe().find("floating"), std::string::npos);
  // Bars along the cell edges only (V2–V3): a simple cubic grid, connected.
  EXPECT_TRUE(material_connectivity(mesh(pattern({{2, 3}}, 0.8), 12)).connected());
}

TEST(CellMesh, ThickFaceBarsEncloseTheCellCentre) {
  // Bars V1–V2, V1–V3, V2–V3 lie in the cell faces; at 1.5 mm they close every face.
  const CellMesh closed = mesh(pattern({{1, 2}, {1, 3}, {2, 3}}, 1.5), 16);
  EXPECT_EQ(closed.enclosed_voids, 1);
  EXPECT_EQ(mesh(pattern({{1, 2}, {1, 3}, {2, 3}}, 0.6), 16).enclosed_voids, 0);
  EXPECT_EQ(mesh(pattern({{0, 1}}, 1.0), 16).enclosed_voids, 0);
}

TEST(CellMesh, GapsBetweenThinBarsAreNotVoids) {
  // The triangle E1-E2-E4 of 0.3 mm bars: where its mirror images meet on the cube's diagonals,
  // the round cones leave points a few µm from every bar that no path of empty space joins to
  // the rest (a pocket, about 0.02 mm across here), far below CellMeshOptions::min_void_mm. The
  // cell is printable at every resolution; the face bars of 1.5 mm enclose the cell centre at
  // every resolution (the void grid does not follow the mesh's).
  Pattern tri = pattern({{find_base_node("E1"), find_base_node("E2")},
                         {find_base_node("E1"), find_base_node("E4")},
                         {find_base_node("E2"), find_base_node("E4")}},
                        0.3);
  tri.set_parameters({0.5, 0.8, 0.5, 0.3, 0.3, 0.3});
  for (int resolution : {12, 16, 24}) {
    EXPECT_EQ(mesh(tri, resolution).enclosed_voids, 0) << resolution;
    EXPECT_EQ(mesh(pattern({{1, 2}, {1, 3}, {2, 3}}, 1.5), resolution).enclosed_voids, 1) << resolution;
  }
  // Counted as voids once pockets that narrow count (the void grid is then 0.025 mm fine).
  CellMeshOptions o;
  o.resolution = 16;
  o.min_void_mm = 0.01;
  const CellMesh strict = mesh_cell(expand_pattern(tri), o);
  EXPECT_GT(strict.enclosed_voids, 0);
}

TEST(CellMesh, RejectsAsymmetricNetworks) {
  WireNetwork w;
  w.positions = {Vec3(-1, 0, 0), Vec3(1, 0, 0)};
  w.edges = {{0, 1}};
  w.thickness_mm = {1.0, 1.0};
  EXPECT_THROW(mesh_cell(w), InputError);
}

TEST(CubicHomogenize, OctantSolverEqualsTheFullPeriodicSolver) {
  for (const auto& [p, n] : {std::pair{pattern({{0, 1}}, 1.0), 12}, std::pair{pattern({{1, 14}, {3, 14}}, 0.8), 8}}) {
    const CellMesh c = mesh(p, n);
    // The full solve to a residual of 1e-10 (the default 1e-6 leaves C^H within ~1e-8).
    TetHomogenizationOptions tight = cell_options(c);
    tight.iterative_tolerance = 1e-10;
    const auto full = homogenize_tets(c.tets, tight);
    const auto octant = homogenize_cubic_cell(c.tets, cell_options(c));
    EXPECT_LE((full.stiffness - octant.stiffness).norm(), 1e-9 * full.stiffness.norm());
    EXPECT_NEAR(full.volume_fraction, octant.volume_fraction, 1e-12);
    EXPECT_NEAR(octant.volume_fraction, c.volume_fraction, 1e-12);
    EXPECT_LT(octant.dofs * 4, full.dofs);
  }
}

TEST(CubicHomogenize, IterativeOctantSolverEqualsTheDirectOne) {
  // The two-level conjugate gradients with the mirror conditions as constrained components give
  // the direct factorizations' C^H and octant fields (the fields the shape derivative reads).
  for (const auto& [p, n] : {std::pair{pattern({{0, 1}}, 1.0), 12}, std::pair{pattern({{1, 14}, {3, 14}}, 0.8), 8}}) {
    const CellMesh c = mesh(p, n);
    TetHomogenizationOptions o = cell_options(c);
    o.solver = TetSolver::kDirect;
    CubicCellFields direct_fields, iterative_fields;
    const auto direct = homogenize_cubic_cell(c.tets, o, &direct_fields);
    o.solver = TetSolver::kIterative;
    o.iterative_tolerance = 1e-10;
    const auto iterative = homogenize_cubic_cell(c.tets, o, &iterative_fields);
    EXPECT_FALSE(direct.iterative);
    EXPECT_TRUE(iterative.iterative);
    // The ε_yy, ε_zz fields below come from the ε_xx one by the swaps; the direct ones are solved.
    EXPECT_TRUE(iterative.fields_by_symmetry);
    EXPECT_FALSE(direct.fields_by_symmetry);
    EXPECT_GT(iterative.iterations, 0);
    EXPECT_EQ(iterative.dofs, direct.dofs);
    EXPECT_LE((iterative.stiffness - direct.stiffness).norm(), 1e-9 * direct.stiffness.norm());
    ASSERT_EQ(iterative_fields.chi.rows(), direct_fields.chi.rows());
    ASSERT_EQ(iterative_fields.chi.cols(), 4);
    for (int j = 0; j < 4; ++j)
      EXPECT_LE((iterative_fields.chi.col(j) - direct_fields.chi.col(j)).norm(), 1e-7 * direct_fields.chi.col(j).norm()) << j;
    // kAuto picks it above direct_max_dofs; the default tolerance keeps C^H to ~1e-8.
    o = cell_options(c);
    o.direct_max_dofs = 1000;
    const auto automatic = homogenize_cubic_cell(c.tets, o);
    EXPECT_TRUE(automatic.iterative);
    EXPECT_LE((automatic.stiffness - direct.stiffness).norm(), 1e-7 * direct.stiffness.norm());
  }
}

TEST(CubicHomogenize, PatternsArePositiveDefiniteAndBelowHashinShtrikman) {
  const double e = 200, nu = 0.35;
  const double k0 = e / (3 * (1 - 2 * nu)), g0 = e / (2 * (1 + nu));
  for (const Pattern& p : {pattern({{0, 1}}, 1.0), pattern({{0, 3}}, 1.0), pattern({{1, 14}, {3, 14}}, 0.8)}) {
    const CellMesh c = mesh(p, 12);
    const auto r = homogenize_cubic_cell(c.tets, cell_options(c));
    const Matrix6d& ch = r.stiffness;
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Matrix6d>(ch).eigenvalues().minCoeff(), 0.0);
    const auto hs = hashin_shtrikman_upper_porous(k0, g0, r.volume_fraction);
    EXPECT_LT((ch(0, 0) + 2 * ch(0, 1)) / 3.0, hs.bulk);
    EXPECT_LT((ch(0, 0) - ch(0, 1) + 3 * ch(3, 3)) / 5.0, hs.shear);
  }
}

TEST(CubicHomogenize, RejectsCellsWithoutTheCubeSymmetry) {
  // A bar along x only.
  std::vector<std::uint8_t> solid(4 * 4 * 4, 0);
  for (int i = 0; i < 4; ++i) solid[(1 * 4 + 1) * 4 + i] = solid[(1 * 4 + 2) * 4 + i] = solid[(2 * 4 + 1) * 4 + i] =
                                  solid[(2 * 4 + 2) * 4 + i] = 1;
  EXPECT_THROW(homogenize_cubic_cell(voxel_tet_mesh(solid, 4, 4, 4, 1.0)), InputError);
}

}  // namespace
}  // namespace fabkit::texture
