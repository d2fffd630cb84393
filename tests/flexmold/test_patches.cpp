// Initial patch layouts and the cut layout (flexmold/patches.h, thesis §4.2.1, §4.4), checked
// against closed forms: the cube's six sides and twelve edges, a capped cylinder's two rims, the
// twelve near-equal Voronoi cells of a sphere, and piece counts that follow from which cube
// edges are still cut; field-aligned cells whose borders follow the cross-field more than the
// Voronoi cells' do (angles measured here). Partition invariants (every face assigned, every
// patch edge-connected, every border edge on exactly one polyline) are checked by code written
// apart from the module.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <set>

#include "core/error.h"
#include "core/field/cross_field.h"
#include "core/geodesic.h"
#include "core/shapes.h"
#include "flexmold/patches.h"
#include "testing.h"

namespace fabkit::flexmold {
namespace {


double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Index 0..5 of the axis direction (+x, -x, +y, -y, +z, -z) a unit normal is closest to.
int axis_side(const Vec3& n) {
  int axis = 0;
  n.cwiseAbs().maxCoeff(&axis);
  return 2 * axis + (n[axis] < 0 ? 1 : 0);
}

// The cube's sides as a layout, from the face normals (independent of the module).
PatchLayout cube_sides(const Mesh& cube) {
  PatchLayout layout{std::vector<int>(cube.num_faces()), 6};
  for (int f = 0; f < cube.num_faces(); ++f) layout.face_patch[f] = axis_side(face_normal(cube, f));
  return layout;
}

// Every face has an id in range, every id is used, and every patch is one edge-connected set
// (own flood fill over Topology::neighbor, not the module's).
void expect_valid_layout(const Mesh& mesh, const Topology& topology, const PatchLayout& layout) {
  ASSERT_EQ(static_cast<int>(layout.face_patch.size()), mesh.num_faces());
  ASSERT_GE(layout.patches, 1);
  std::vector<int> faces_of(layout.patches, 0);
  for (int p : layout.face_patch) {
    ASSERT_GE(p, 0);
    ASSERT_LT(p, layout.patches);
    ++faces_of[p];
  }
  std::vector<char> seen(mesh.num_faces(), 0);
  std::vector<char> patch_started(layout.patches, 0);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    if (seen[f]) continue;
    const int p = layout.face_patch[f];
    EXPECT_FALSE(patch_started[p]) << "patch " << p << " has a second component at face " << f;
    patch_started[p] = 1;
    std::vector<int> stack{f};
    seen[f] = 1;
    while (!stack.empty()) {
      const int g = stack.back();
      stack.pop_back();
      for (int k = 0; k < 3; ++k) {
        const int h = topology.neighbor(g, k);
        if (h >= 0 && !seen[h] && layout.face_patch[h] == p) {
          seen[h] = 1;
          stack.push_back(h);
        }
      }
    }
  }
  for (int p = 0; p < layout.patches; ++p) EXPECT_GT(faces_of[p], 0) << "patch " << p << " is empty";
}

// Every border edge (manifold, two patches) is on exactly one polyline and no other edge is;
// chains are consistent with their edges; both sides carry the polyline's patch pair; ends are
// corners; lengths are the sums of the edge lengths.
void expect_valid_cuts(const Mesh& mesh, const Topology& topology, const PatchLayout& layout,
                       const CutLayout& cuts) {
  ASSERT_EQ(static_cast<int>(cuts.edge_polyline.size()), topology.num_edges());
  std::vector<int> owner(topology.num_edges(), -1);
  const std::set<int> corners(cuts.corners.begin(), cuts.corners.end());
  for (size_t i = 0; i < cuts.polylines.size(); ++i) {
    const Polyline& line = cuts.polylines[i];
    ASSERT_EQ(line.vertices.size(), line.edges.size() + 1);
    EXPECT_LT(line.patches[0], line.patches[1]);
    double length = 0.0;
    for (size_t j = 0; j < line.edges.size(); ++j) {
      const int e = line.edges[j];
      EXPECT_EQ(owner[e], -1) << "edge " << e << " on two polylines";
      owner[e] = static_cast<int>(i);
      const std::set<int> ends{topology.edges[e][0], topology.edges[e][1]};
      EXPECT_EQ(ends, (std::set<int>{line.vertices[j], line.vertices[j + 1]}));
      ASSERT_EQ(topology.edge_valence(e), 2);
      const int o = topology.edge_face_offsets[e];
      const std::set<int> sides{layout.face_patch[topology.edge_face_list[o]],
                                layout.face_patch[topology.edge_face_list[o + 1]]};
      EXPECT_EQ(sides, (std::set<int>{line.patches[0], line.patches[1]}));
      length += (mesh.positions[line.vertices[j + 1]] - mesh.positions[line.vertices[j]]).norm();
    }
    EXPECT_NEAR(line.length_mm, length, 1e-9 * (1 + length));
    EXPECT_TRUE(corners.count(line.vertices.front()));
    EXPECT_TRUE(corners.count(line.vertices.back()));
    if (line.closed) {
      EXPECT_EQ(line.vertices.front(), line.vertices.back());
    }
  }
  for (int e = 0; e < topology.num_edges(); ++e) {
    bool border = false;
    if (topology.edge_valence(e) == 2) {
      const int o = topology.edge_face_offsets[e];
      border =
          layout.face_patch[topology.edge_face_list[o]] != layout.face_patch[topology.edge_face_list[o + 1]];
    }
    EXPECT_EQ(owner[e] >= 0, border) << "edge " << e;
    EXPECT_EQ(cuts.edge_polyline[e], owner[e]) << "edge " << e;
  }
}

// Two layouts are the same partition up to renaming.
bool same_partition(const PatchLayout& a, const PatchLayout& b) {
  if (a.patches != b.patches || a.face_patch.size() != b.face_patch.size()) return false;
  std::map<int, int> ab, ba;
  for (size_t f = 0; f < a.face_patch.size(); ++f) {
    const auto [i, fresh_a] = ab.emplace(a.face_patch[f], b.face_patch[f]);
    const auto [j, fresh_b] = ba.emplace(b.face_patch[f], a.face_patch[f]);
    if (i->second != b.face_patch[f] || j->second != a.face_patch[f]) return false;
  }
  return true;
}

TEST(Vsa, CubeWithSixProxiesGivesItsSixSides) {
  const double size = 2.0;
  for (const int n : {2, 4, 8}) {
    for (const VsaSeeding seeding : {VsaSeeding::kHierarchical, VsaSeeding::kIncremental}) {
      SCOPED_TRACE("cube n = " + std::to_string(n) +
                   (seeding == VsaSeeding::kHierarchical ? ", hierarchical" : ", incremental"));
      const Mesh cube = shapes::cube(size, n);
      const Topology topology = build_topology(cube);
      VsaOptions options;
      options.proxies = 6;
      options.seeding = seeding;
      const PatchLayout layout = vsa_patches(cube, options);
      ASSERT_EQ(layout.patches, 6);
      expect_valid_layout(cube, topology, layout);
      // Each patch is one side: all its faces have the same axis normal, the six patches have
      // the six axis directions, and each has the side's area.
      std::vector<int> side_of(6, -1);
      for (int f = 0; f < cube.num_faces(); ++f) {
        const int side = axis_side(face_normal(cube, f));
        int& s = side_of[layout.face_patch[f]];
        if (s < 0) s = side;
        EXPECT_EQ(s, side) << "patch " << layout.face_patch[f] << " spans two sides";
      }
      EXPECT_EQ(std::set<int>(side_of.begin(), side_of.end()).size(), 6u);
      for (double a : patch_areas(cube, layout)) EXPECT_NEAR(a, size * size, 1e-12);
      for (const Vec3& normal : patch_normals(cube, layout))
        EXPECT_NEAR(normal.cwiseAbs().maxCoeff(), 1.0, 1e-12);
    }
  }
}

TEST(Vsa, TorusPatchesAreConnected) {
  const Mesh torus = shapes::torus(2.0, 0.7, 48, 24);
  VsaOptions options;
  options.proxies = 16;
  const PatchLayout layout = vsa_patches(torus, options);
  EXPECT_EQ(layout.patches, 16);
  expect_valid_layout(torus, build_topology(torus), layout);
}

TEST(Vsa, RejectsOptionsOutOfRange) {
  const Mesh cube = shapes::cube(1.0, 1);  // 12 faces: CGAL accepts fewer than 4 proxies
  VsaOptions options;
  EXPECT_THROW(vsa_patches(cube, options), InputError);  // neither criterion
  options.proxies = 4;
  EXPECT_THROW(vsa_patches(cube, options), InputError);
  options.proxies = 0;
  options.min_error_drop = 1.0;
  EXPECT_THROW(vsa_patches(cube, options), InputError);
  options.min_error_drop = 0.1;
  EXPECT_NO_THROW(vsa_patches(cube, options));
}

TEST(Merge, SingleFacePatchesOfACubeMergeIntoItsSides) {
  const Mesh cube = shapes::cube(1.0, 8);
  const Topology topology = build_topology(cube);
  PatchLayout fine{std::vector<int>(cube.num_faces()), cube.num_faces()};
  for (int f = 0; f < cube.num_faces(); ++f) fine.face_patch[f] = f;
  const PatchLayout merged = merge_by_normals(cube, topology, fine);
  // Inside a side the normals differ by 0, across a cube edge by π/2 > π/16.
  EXPECT_TRUE(same_partition(merged, cube_sides(cube)));
}

TEST(Merge, VoronoiPatchesOfACubeMergePerSide) {
  const Mesh cube = shapes::cube(1.0, 12);
  const Topology topology = build_topology(cube);
  VoronoiOptions options;
  options.patches = 60;
  const PatchLayout cells = voronoi_patches(cube, options);
  expect_valid_layout(cube, topology, cells);
  const PatchLayout merged = merge_by_normals(cube, topology, cells);
  expect_valid_layout(cube, topology, merged);
  // A Voronoi cell on one side has that side's normal exactly; a cell across a cube edge has a
  // blend that may stay apart from both sides (it differs from each by up to π/4), so the merged
  // count is 6 plus at most the number of such cells. Cells of one side all end in one patch,
  // cells of different sides never do.
  const PatchLayout sides = cube_sides(cube);
  std::vector<std::set<int>> cell_sides(cells.patches);
  for (int f = 0; f < cube.num_faces(); ++f) cell_sides[cells.face_patch[f]].insert(sides.face_patch[f]);
  int straddling = 0;
  std::vector<std::set<int>> merged_of_side(6);
  for (int f = 0; f < cube.num_faces(); ++f) {
    const int c = cells.face_patch[f];
    if (cell_sides[c].size() == 1) merged_of_side[*cell_sides[c].begin()].insert(merged.face_patch[f]);
  }
  for (const auto& s : cell_sides) straddling += s.size() > 1;
  std::set<int> side_patches;
  for (int s = 0; s < 6; ++s) {
    EXPECT_EQ(merged_of_side[s].size(), 1u) << "side " << s;
    side_patches.insert(merged_of_side[s].begin(), merged_of_side[s].end());
  }
  EXPECT_EQ(side_patches.size(), 6u);
  EXPECT_GE(merged.patches, 6);
  EXPECT_LE(merged.patches, 6 + straddling);
  std::printf("cube 12x12: %d Voronoi cells (%d across an edge) -> %d merged patches\n", cells.patches,
              straddling, merged.patches);
}

TEST(Voronoi, SphereCellsAreConnectedAndOfNearlyEqualArea) {
  const Mesh sphere = shapes::icosphere(4);
  const Topology topology = build_topology(sphere);
  VoronoiOptions options;
  options.patches = 12;
  const PatchLayout layout = voronoi_patches(sphere, options);
  ASSERT_EQ(layout.patches, 12);
  expect_valid_layout(sphere, topology, layout);
  const std::vector<double> area = patch_areas(sphere, layout);
  const auto [lo, hi] = std::minmax_element(area.begin(), area.end());
  EXPECT_LT(*hi / *lo, 2.5);
  std::printf("icosphere(4), 12 cells: area max/min = %.3f\n", *hi / *lo);
  // Neighbouring cells' normals are about 63° apart (icosahedron vertices), far above π/16.
  EXPECT_EQ(merge_by_normals(sphere, topology, layout).patches, 12);
  // Same seed, same layout (ARCHITECTURE: same input + seed ⇒ identical output).
  EXPECT_EQ(voronoi_patches(sphere, options).face_patch, layout.face_patch);
}

TEST(Voronoi, EveryComponentGetsSeeds) {
  // Two disjoint spheres: the farthest point from seeds on one is on the other (+inf distance).
  Mesh two = shapes::icosphere(3);
  Mesh other = shapes::icosphere(3);
  transform(other, Eigen::Matrix3d::Identity(), Vec3(5, 0, 0));
  append(two, other);
  VoronoiOptions options;
  options.patches = 8;
  const PatchLayout layout = voronoi_patches(two, options);
  EXPECT_EQ(layout.patches, 8);
  expect_valid_layout(two, build_topology(two), layout);
  std::set<int> first, second;
  for (int f = 0; f < two.num_faces(); ++f)
    (f < two.num_faces() / 2 ? first : second).insert(layout.face_patch[f]);
  EXPECT_EQ(first.size() + second.size(), 8u);  // no patch on both spheres
  // After one seed per sphere, the antipode of a lone seed (π away) beats any point of a sphere
  // with two seeds, so each sphere gets at least two.
  EXPECT_GE(first.size(), 2u);
  EXPECT_GE(second.size(), 2u);
}

TEST(Voronoi, RejectsPatchCountsOutOfRange) {
  const Mesh sphere = shapes::icosphere(1);
  VoronoiOptions options;
  options.patches = 0;
  EXPECT_THROW(voronoi_patches(sphere, options), InputError);
  options.patches = sphere.num_faces() + 1;
  EXPECT_THROW(voronoi_patches(sphere, options), InputError);
}

TEST(Subdivide, SplitsOnePatchAndLeavesTheOthers) {
  const Mesh sphere = shapes::icosphere(4);
  const Topology topology = build_topology(sphere);
  VoronoiOptions options;
  options.patches = 12;
  const PatchLayout layout = voronoi_patches(sphere, options);
  VoronoiOptions parts;
  parts.patches = 3;
  const int patch = 5;
  const PatchLayout split = subdivide_patch(sphere, layout, patch, parts);
  ASSERT_EQ(split.patches, layout.patches + 2);
  expect_valid_layout(sphere, topology, split);
  for (int f = 0; f < sphere.num_faces(); ++f) {
    if (layout.face_patch[f] == patch) {
      const int q = split.face_patch[f];
      EXPECT_TRUE(q == patch || q >= layout.patches) << "face " << f;
    } else {
      EXPECT_EQ(split.face_patch[f], layout.face_patch[f]) << "face " << f;
    }
  }
  const std::vector<double> before = patch_areas(sphere, layout), after = patch_areas(sphere, split);
  EXPECT_NEAR(after[patch] + after[12] + after[13], before[patch], 1e-12);
  parts.patches = 1;
  EXPECT_THROW(subdivide_patch(sphere, layout, patch, parts), InputError);
  parts.patches = 2;
  EXPECT_THROW(subdivide_patch(sphere, layout, 12, parts), InputError);
}

TEST(Connected, StrayComponentsAndUnassignedFacesAreAbsorbed) {
  const Mesh sphere = shapes::icosphere(3);
  const Topology topology = build_topology(sphere);
  PatchLayout scattered{std::vector<int>(sphere.num_faces()), 5};
  for (int f = 0; f < sphere.num_faces(); ++f) scattered.face_patch[f] = f % 7 < 5 ? f % 7 : -1;
  const PatchLayout fixed = make_patches_connected(sphere, topology, scattered);
  expect_valid_layout(sphere, topology, fixed);
  EXPECT_LE(fixed.patches, 5);
  for (int c : patch_components(topology, fixed)) EXPECT_EQ(c, 1);
  // Nothing assigned at all: the closed sphere becomes one patch.
  PatchLayout none{std::vector<int>(sphere.num_faces(), -1), 0};
  EXPECT_EQ(make_patches_connected(sphere, topology, none).patches, 1);
}

// A capped cylinder's three patches from the face normals: top 0, bottom 1, wall 2.
PatchLayout caps_and_wall(const Mesh& cylinder) {
  PatchLayout layout{std::vector<int>(cylinder.num_faces()), 3};
  for (int f = 0; f < cylinder.num_faces(); ++f) {
    const double nz = face_normal(cylinder, f).z();
    layout.face_patch[f] = nz > 0.5 ? 0 : nz < -0.5 ? 1 : 2;
  }
  return layout;
}

TEST(Cuts, CubeSidesHaveTwelveEdgePolylinesAndEightCorners) {
  const double size = 2.0;
  const int n = 4;
  const Mesh cube = shapes::cube(size, n);
  const Topology topology = build_topology(cube);
  const PatchLayout sides = cube_sides(cube);
  const CutLayout cuts = border_polylines(cube, topology, sides);
  expect_valid_cuts(cube, topology, sides, cuts);
  ASSERT_EQ(cuts.polylines.size(), 12u);
  std::set<std::array<int, 2>> pairs;
  for (const Polyline& line : cuts.polylines) {
    EXPECT_NEAR(line.length_mm, size, 1e-12);
    EXPECT_EQ(static_cast<int>(line.edges.size()), n);
    EXPECT_FALSE(line.closed);
    EXPECT_NE(line.patches[0] / 2, line.patches[1] / 2) << "opposite sides never touch";
    pairs.insert(line.patches);
  }
  EXPECT_EQ(pairs.size(), 12u);
  ASSERT_EQ(cuts.corners.size(), 8u);
  for (int v : cuts.corners)
    for (int k = 0; k < 3; ++k) {
      const double x = cube.positions[v][k];
      EXPECT_TRUE(std::abs(x) < 1e-12 || std::abs(x - size) < 1e-12) << "corner " << v;
    }
}

TEST(Cuts, PiecesFollowTheKeptCubeEdges) {
  const double size = 2.0;
  const Mesh cube = shapes::cube(size, 3);
  const Topology topology = build_topology(cube);
  const PatchLayout sides = cube_sides(cube);
  const CutLayout cuts = border_polylines(cube, topology, sides);
  ASSERT_EQ(cuts.polylines.size(), 12u);
  std::vector<char> kept(12, 1);
  // All edges cut: the pieces are the sides.
  EXPECT_TRUE(same_partition(pieces_from_cuts(topology, cuts, kept), sides));
  EXPECT_NEAR(cut_length(cuts, kept), 12 * size, 1e-12);
  // One edge closed: its two sides become one piece, every other side stays cut all round.
  kept[0] = 0;
  EXPECT_EQ(pieces_from_cuts(topology, cuts, kept).patches, 5);
  EXPECT_NEAR(cut_length(cuts, kept), 11 * size, 1e-12);
  // The four edges of the top closed: top + four walls in one piece, the bottom in another; the
  // four vertical edges remain as slits (the same piece on both sides).
  const int top = 4;  // +z
  std::fill(kept.begin(), kept.end(), 1);
  for (size_t i = 0; i < 12; ++i)
    if (cuts.polylines[i].patches[0] == top || cuts.polylines[i].patches[1] == top) kept[i] = 0;
  const PatchLayout pieces = pieces_from_cuts(topology, cuts, kept);
  EXPECT_EQ(pieces.patches, 2);
  EXPECT_NEAR(cut_length(cuts, kept), 8 * size, 1e-12);
  int slits = 0;
  for (size_t i = 0; i < 12; ++i) {
    if (!kept[i]) continue;
    const int e = cuts.polylines[i].edges[0];
    const int o = topology.edge_face_offsets[e];
    slits +=
        pieces.face_patch[topology.edge_face_list[o]] == pieces.face_patch[topology.edge_face_list[o + 1]];
  }
  EXPECT_EQ(slits, 4);
  // Nothing cut: the closed connected surface is one piece.
  std::fill(kept.begin(), kept.end(), 0);
  EXPECT_EQ(pieces_from_cuts(topology, cuts, kept).patches, 1);
  EXPECT_EQ(cut_length(cuts, kept), 0.0);
  kept.pop_back();
  EXPECT_THROW(pieces_from_cuts(topology, cuts, kept), InputError);
  EXPECT_THROW(cut_length(cuts, kept), InputError);
}

TEST(Cuts, CylinderCapsGiveTwoClosedLoops) {
  const int around = 16;
  const double radius = 1.5;
  const Mesh cylinder = shapes::cylinder(radius, 2.0, around, 4);
  const Topology topology = build_topology(cylinder);
  const PatchLayout layout = caps_and_wall(cylinder);
  const CutLayout cuts = border_polylines(cylinder, topology, layout);
  expect_valid_cuts(cylinder, topology, layout, cuts);
  ASSERT_EQ(cuts.polylines.size(), 2u);
  EXPECT_EQ(cuts.corners.size(), 2u);  // one start vertex per loop
  const double rim = around * 2 * radius * std::sin(std::numbers::pi / around);
  for (const Polyline& line : cuts.polylines) {
    EXPECT_TRUE(line.closed);
    EXPECT_EQ(static_cast<int>(line.edges.size()), around);
    EXPECT_NEAR(line.length_mm, rim, 1e-12);
    EXPECT_EQ(line.patches[1], 2);
  }
  EXPECT_EQ(pieces_from_cuts(topology, cuts, {1, 1}).patches, 3);
  EXPECT_EQ(pieces_from_cuts(topology, cuts, {1, 0}).patches, 2);
}

TEST(Cuts, SplitPolylinesCutsTheSelectedOnesIntoEqualSegments) {
  // Cube of side 2 with 6 edges per side: each edge polyline has 6 edges of 1/3.
  const double size = 2.0;
  const Mesh cube = shapes::cube(size, 6);
  const Topology topology = build_topology(cube);
  const PatchLayout sides = cube_sides(cube);
  const CutLayout cuts = border_polylines(cube, topology, sides);
  ASSERT_EQ(cuts.polylines.size(), 12u);
  std::vector<char> select(12, 0);
  select[3] = select[7] = 1;
  std::vector<int> origin;
  // 0.7: ceil(2 / 0.7) = 3 parts of 2 edges (length 2/3) each.
  const CutLayout split = split_polylines(cube, cuts, select, 0.7, origin);
  expect_valid_cuts(cube, topology, sides, split);
  ASSERT_EQ(split.polylines.size(), 12u + 2 * 2);
  ASSERT_EQ(origin.size(), split.polylines.size());
  EXPECT_TRUE(std::is_sorted(origin.begin(), origin.end()));
  EXPECT_EQ(split.corners.size(), 8u + 2 * 2);
  for (size_t j = 0; j < split.polylines.size(); ++j) {
    const Polyline& seg = split.polylines[j];
    EXPECT_EQ(seg.patches, cuts.polylines[origin[j]].patches);
    EXPECT_NEAR(seg.length_mm, select[origin[j]] ? size / 3 : size, 1e-12);
  }
  // The segments of a polyline chain in its order and cover it.
  std::vector<int> chain;
  for (size_t j = 0; j < split.polylines.size(); ++j)
    if (origin[j] == 3) {
      if (chain.empty()) {
        chain.push_back(split.polylines[j].vertices.front());
      } else {
        EXPECT_EQ(chain.back(), split.polylines[j].vertices.front());
      }
      chain.insert(chain.end(), split.polylines[j].vertices.begin() + 1, split.polylines[j].vertices.end());
    }
  EXPECT_EQ(chain, cuts.polylines[3].vertices);
  // The pieces depend on the kept edges only: keeping every segment changes nothing.
  std::vector<char> kept(split.polylines.size(), 1);
  EXPECT_TRUE(same_partition(pieces_from_cuts(topology, split, kept), sides));
  EXPECT_NEAR(cut_length(split, kept), 12 * size, 1e-12);
  // Longer than every polyline, or more parts than edges: at most one part per edge.
  EXPECT_EQ(split_polylines(cube, cuts, select, 5.0, origin).polylines.size(), 12u);
  EXPECT_EQ(split_polylines(cube, cuts, select, 0.01, origin).polylines.size(), 12u + 2 * 5);
  EXPECT_THROW(split_polylines(cube, cuts, select, 0.0, origin), InputError);
  select.pop_back();
  EXPECT_THROW(split_polylines(cube, cuts, select, 1.0, origin), InputError);
}

TEST(Cuts, SplitPolylinesOpensAClosedLoop) {
  const int around = 16;
  const Mesh cylinder = shapes::cylinder(1.5, 2.0, around, 4);
  const Topology topology = build_topology(cylinder);
  const PatchLayout layout = caps_and_wall(cylinder);
  const CutLayout cuts = border_polylines(cylinder, topology, layout);
  ASSERT_EQ(cuts.polylines.size(), 2u);
  std::vector<int> origin;
  // Shorter than the limit, a loop still becomes two open segments of 8 edges.
  const CutLayout split = split_polylines(cylinder, cuts, {1, 0}, 100.0, origin);
  expect_valid_cuts(cylinder, topology, layout, split);
  ASSERT_EQ(split.polylines.size(), 3u);
  EXPECT_EQ(origin, (std::vector<int>{0, 0, 1}));
  for (int j : {0, 1}) {
    EXPECT_FALSE(split.polylines[j].closed);
    EXPECT_EQ(split.polylines[j].edges.size(), 8u);
  }
  EXPECT_TRUE(split.polylines[2].closed);
  EXPECT_EQ(pieces_from_cuts(topology, split, {1, 1, 1}).patches, 3);
  // Removing one half of the rim joins the cap to the wall; the other half stays as a slit.
  EXPECT_EQ(pieces_from_cuts(topology, split, {0, 1, 1}).patches, 2);
}

TEST(Hand, BothDecompositionsCoverTheModelWithConnectedPatches) {
  const Mesh hand = testing::load_model_scaled("hand", 200.0);
  const Topology topology = build_topology(hand);
  const int count = 40;

  auto start = std::chrono::steady_clock::now();
  VsaOptions vsa;
  vsa.proxies = count;
  const PatchLayout by_vsa = vsa_patches(hand, vsa);
  const double vsa_s = seconds_since(start);
  start = std::chrono::steady_clock::now();
  VoronoiOptions voronoi;
  voronoi.patches = count;
  const PatchLayout by_voronoi = voronoi_patches(hand, voronoi);
  const double voronoi_s = seconds_since(start);

  for (const PatchLayout* layout : {&by_vsa, &by_voronoi}) {
    SCOPED_TRACE(layout == &by_vsa ? "VSA" : "Voronoi");
    expect_valid_layout(hand, topology, *layout);
    EXPECT_LE(layout->patches, count);
    EXPECT_GE(layout->patches, count / 2);
    start = std::chrono::steady_clock::now();
    const PatchLayout merged = merge_by_normals(hand, topology, *layout);
    const double merge_s = seconds_since(start);
    expect_valid_layout(hand, topology, merged);
    EXPECT_LE(merged.patches, layout->patches);
    start = std::chrono::steady_clock::now();
    const CutLayout cuts = border_polylines(hand, topology, merged);
    const double cuts_s = seconds_since(start);
    expect_valid_cuts(hand, topology, merged, cuts);
    const std::vector<char> all(cuts.polylines.size(), 1);
    EXPECT_TRUE(same_partition(pieces_from_cuts(topology, cuts, all), merged));
    std::printf(
        "hand (%d faces) %s: %d patches in %.3f s, merged (π/16) to %d in %.4f s, %zu polylines "
        "(%.0f mm of cut) in %.4f s\n",
        hand.num_faces(), layout == &by_vsa ? "VSA" : "Voronoi", layout->patches,
        layout == &by_vsa ? vsa_s : voronoi_s, merged.patches, merge_s, cuts.polylines.size(),
        cut_length(cuts, all), cuts_s);
  }
}

// Length-weighted fraction of the patch borders that run within 22.5° of an arm of the cross-field.
// A border is a staircase of mesh edges, each up to ~30° off its course, so its course is taken
// from chords over 6 edges of each border polyline (every 3 edges), projected into the plane of
// a face at the chord's middle vertex and compared with that face's cross. Directions spread
// evenly would give 0.5: the arms are 90° apart.
double border_alignment(const Mesh& mesh, const Topology& topology, const PatchLayout& layout,
                        const std::vector<Vec3>& directions) {
  const CutLayout cuts = border_polylines(mesh, topology, layout);
  double aligned = 0.0, total = 0.0;
  for (const Polyline& line : cuts.polylines) {
    const std::vector<int>& v = line.vertices;
    for (size_t i = 0; i + 6 < v.size(); i += 3) {
      const int mid = v[i + 3];
      const int f = topology.vertex_face_list[topology.vertex_face_offsets[mid]];
      const Vec3 n = face_normal(mesh, f), u = directions[f].normalized(), w = n.cross(u);
      Vec3 d = mesh.positions[v[i + 6]] - mesh.positions[v[i]];
      d -= d.dot(n) * n;
      const double angle = std::atan2(std::abs(d.dot(w)), std::abs(d.dot(u)));  // in [0, π/2]
      const double off = std::min(angle, std::numbers::pi / 2 - angle);
      total += d.norm();
      if (off <= std::numbers::pi / 8) aligned += d.norm();
    }
  }
  return aligned / total;
}

// Borders of the field-aligned cells run along the cross-field more often than those of the
// geodesic Voronoi cells (hexagon-like, so about a third of their course within 22.5° of an arm).
// Measured: torus (principal directions along its parallels and meridians) 0.51 vs 0.36, hand
// 0.50 vs 0.39.
void expect_borders_follow_the_field(const Mesh& mesh, int patches) {
  const Topology topology = build_topology(mesh);
  const CrossField field = compute_cross_field(mesh, topology);
  const HeatGeodesicSolver geodesic(mesh);
  VoronoiOptions o;
  o.patches = patches;
  const auto start = std::chrono::steady_clock::now();
  const PatchLayout by_field = field_patches(mesh, topology, geodesic, field.directions, o);
  const double field_s = seconds_since(start);
  expect_valid_layout(mesh, topology, by_field);
  EXPECT_LE(by_field.patches, o.patches);
  EXPECT_GE(by_field.patches, o.patches / 2);
  const double along_field = border_alignment(mesh, topology, by_field, field.directions);
  const double along_voronoi =
      border_alignment(mesh, topology, voronoi_patches(mesh, topology, geodesic, o), field.directions);
  std::printf("%d faces: %d field patches in %.3f s; borders within 22.5° of the field: %.2f (Voronoi %.2f)\n",
              mesh.num_faces(), by_field.patches, field_s, along_field, along_voronoi);
  EXPECT_GT(along_field, along_voronoi + 0.08);
  EXPECT_GT(along_field, 0.45);
}

TEST(Field, BordersFollowTheCrossFieldOnATorus) { expect_borders_follow_the_field(shapes::torus(30, 12, 96, 48), 24); }

TEST(Field, BordersFollowTheCrossFieldOnHand) {
  expect_borders_follow_the_field(testing::load_model_scaled("hand", 200.0), 40);
}

TEST(Field, RejectsBadDirectionsAndCounts) {
  const Mesh sphere = shapes::icosphere(2, 50.0);
  const Topology topology = build_topology(sphere);
  const HeatGeodesicSolver geodesic(sphere);
  VoronoiOptions o;
  EXPECT_THROW(field_patches(sphere, topology, geodesic, std::vector<Vec3>(3, Vec3::UnitX()), o), InputError);
  const std::vector<Vec3> directions(sphere.num_faces(), Vec3::UnitX());
  o.patches = 0;
  EXPECT_THROW(field_patches(sphere, topology, geodesic, directions, o), InputError);
  o.patches = sphere.num_faces() + 1;
  EXPECT_THROW(field_patches(sphere, topology, geodesic, directions, o), InputError);
}

}  // namespace
}  // namespace fabkit::flexmold
