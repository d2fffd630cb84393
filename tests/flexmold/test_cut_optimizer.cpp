// Greedy cut optimizer of FlexMolds (flexmold/cut_optimizer.h, thesis §4.2.1). Checked by
// invariants computed apart from the module — every final piece, with the slits found from the
// kept polylines' faces, is simulated again on its own and must come off under the limit with the
// stretch the optimizer recorded; the pieces are the ones the kept cuts leave; the history's cut
// length never grows — and by the expectations of the thesis's Fig. 4.21: a sphere and a capped
// cylinder end as one piece with a short cut, and on a cube the cuts that stay run along its
// edges. Plus the initial-patch check (subdivision of a patch that is not extractable),
// determinism whatever the thread count, and early abort being exercised.
//
// Built twice: test_cut_optimizer (label fast) and, with FABKIT_SLOW_TESTS, test_cut_optimizer_slow
// (label slow: more patches, a real model, timings printed).
#include "flexmold/cut_optimizer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>

#include "core/error.h"
#include "core/shapes.h"
#include "testing.h"

namespace fabkit::flexmold {
namespace {

constexpr double kMaxStretch = 1.4;

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

struct Case {
  Mesh mesh;
  Topology topology;
  std::unique_ptr<CastObject> object;
  PatchLayout initial;
};

Case make_case(Mesh mesh, PatchLayout initial) {
  Case c;
  c.mesh = std::move(mesh);
  c.topology = build_topology(c.mesh);
  c.object = std::make_unique<CastObject>(c.mesh);
  c.initial = std::move(initial);
  return c;
}

Case voronoi_case(Mesh mesh, int patches) {
  VoronoiOptions vo;
  vo.patches = patches;
  PatchLayout layout = voronoi_patches(mesh, vo);
  return make_case(std::move(mesh), std::move(layout));
}

// The cube's six sides (from the face normals), each split in two: 12 patches whose borders are
// the cube's edges and one line across every side.
[[maybe_unused]] Case cube_case() {
  Mesh cube = shapes::cube(40.0, 8);
  PatchLayout layout{std::vector<int>(cube.num_faces()), 6};
  for (int f = 0; f < cube.num_faces(); ++f) {
    const Vec3 n = face_normal(cube, f);
    int axis = 0;
    n.cwiseAbs().maxCoeff(&axis);
    layout.face_patch[f] = 2 * axis + (n[axis] < 0 ? 1 : 0);
  }
  VoronoiOptions vo;
  vo.patches = 2;
  for (int p = 0; p < 6; ++p) layout = subdivide_patch(cube, layout, p, vo);
  return make_case(std::move(cube), std::move(layout));
}

CutOptimizerResult optimize(const Case& c, const CutOptimizerOptions& options) {
  return optimize_cuts(*c.object, c.mesh, c.topology, c.initial, options);
}

CutOptimizerOptions default_options() {
  CutOptimizerOptions o;
  o.max_stretch = kMaxStretch;
  return o;
}

// Does the polyline run along an edge of the cube [0, 40]³ (two coordinates at 0 or 40)?
[[maybe_unused]] bool on_cube_edge(const Mesh& cube, const Polyline& line) {
  for (int v : line.vertices) {
    int extreme = 0;
    for (int k = 0; k < 3; ++k)
      extreme += std::abs(cube.positions[v][k]) < 1e-9 || std::abs(cube.positions[v][k] - 40.0) < 1e-9;
    if (extreme < 2) return false;
  }
  return true;
}

void print_result(const char* name, const Case& c, const CutOptimizerResult& r, double seconds) {
  std::printf(
      "%s: %d patches (%zu subdivided), %zu polylines, %d removals -> %d piece(s), cut %.1f -> %.1f mm, "
      "max stretch %.4f (initial worst %.4f), %d simulations (%d aborted early), %.1f s\n",
      name, r.patches.patches, r.subdivided.size(), r.cuts.polylines.size(), r.removals, r.pieces.patches,
      r.history.front()[1], r.history.back()[1], r.max_stretch, r.initial_worst_stretch, r.simulations,
      r.simulations_aborted, seconds);
  if (std::count(r.kept.begin(), r.kept.end(), 1) > 40) return;
  for (std::size_t i = 0; i < r.kept.size(); ++i) {
    if (!r.kept[i]) continue;
    const Polyline& line = r.cuts.polylines[i];
    const Vec3 a = c.mesh.positions[line.vertices.front()], b = c.mesh.positions[line.vertices.back()];
    const int fa = c.topology.edge_face_list[c.topology.edge_face_offsets[line.edges[0]]];
    const int fb = c.topology.edge_face_list[c.topology.edge_face_offsets[line.edges[0]] + 1];
    std::printf("  kept %2zu: %5.1f mm (%6.1f %6.1f %6.1f) -> (%6.1f %6.1f %6.1f) %s\n", i, line.length_mm, a.x(),
                a.y(), a.z(), b.x(), b.y(), b.z(),
                r.pieces.face_patch[fa] == r.pieces.face_patch[fb] ? "slit" : "seam");
  }
}

// Invariants of any result, computed apart from the optimizer's own bookkeeping.
void expect_consistent(const Case& c, const CutOptimizerResult& r, const CutOptimizerOptions& options) {
  const int polylines = static_cast<int>(r.cuts.polylines.size());
  ASSERT_EQ(static_cast<int>(r.kept.size()), polylines);
  const CutLayout borders = border_polylines(c.mesh, c.topology, r.patches);
  if (r.refinements == 0) {
    ASSERT_EQ(static_cast<int>(borders.polylines.size()), polylines);
    EXPECT_EQ(borders.edge_polyline, r.cuts.edge_polyline);
  } else {
    // Split polylines: the same border edges, each polyline a chain of them with one patch pair.
    ASSERT_GT(polylines, static_cast<int>(borders.polylines.size()));
    for (int e = 0; e < c.topology.num_edges(); ++e) {
      ASSERT_EQ(r.cuts.edge_polyline[e] >= 0, borders.edge_polyline[e] >= 0) << "edge " << e;
      if (borders.edge_polyline[e] >= 0) {
        EXPECT_EQ(r.cuts.polylines[r.cuts.edge_polyline[e]].patches,
                  borders.polylines[borders.edge_polyline[e]].patches);
      }
    }
    for (const Polyline& line : r.cuts.polylines) {
      ASSERT_EQ(line.vertices.size(), line.edges.size() + 1);
      for (std::size_t j = 0; j < line.edges.size(); ++j) {
        const auto& ends = c.topology.edges[line.edges[j]];
        EXPECT_TRUE((ends[0] == line.vertices[j] && ends[1] == line.vertices[j + 1]) ||
                    (ends[1] == line.vertices[j] && ends[0] == line.vertices[j + 1]));
      }
    }
  }
  const CutLayout& cuts = r.cuts;
  EXPECT_EQ(polylines - static_cast<int>(std::count(r.kept.begin(), r.kept.end(), 1)), r.removals);
  const PatchLayout pieces = pieces_from_cuts(c.topology, cuts, r.kept);
  EXPECT_EQ(pieces.face_patch, r.pieces.face_patch);
  // History: one row per removal after the initial one, cut length never growing, ending at the
  // final layout.
  ASSERT_EQ(static_cast<int>(r.history.size()), r.removals + 1);
  for (std::size_t k = 0; k < r.history.size(); ++k) {
    EXPECT_EQ(r.history[k][0], static_cast<double>(k));
    if (k > 0) {
      EXPECT_LT(r.history[k][1], r.history[k - 1][1]);
    }
  }
  EXPECT_NEAR(r.history.back()[1], cut_length(cuts, r.kept), 1e-9);
  EXPECT_NEAR(r.history.front()[1], cut_length(cuts, std::vector<char>(polylines, 1)), 1e-9);
  EXPECT_EQ(r.history.back()[2], r.max_stretch);
  ASSERT_EQ(static_cast<int>(r.face_max_stretch.size()), c.mesh.num_faces());
  // Every piece on its own, cut open along its slits (kept polylines whose edges have the piece on
  // both sides), comes off under the limit with the stretch the optimizer reports.
  double worst = 1.0;
  for (int p = 0; p < r.pieces.patches; ++p) {
    std::vector<int> faces;
    for (int f = 0; f < c.mesh.num_faces(); ++f)
      if (r.pieces.face_patch[f] == p) faces.push_back(f);
    std::vector<std::array<int, 2>> slits;
    for (int e = 0; e < c.topology.num_edges(); ++e) {
      const int line = cuts.edge_polyline[e];
      if (line < 0 || !r.kept[line]) continue;
      const int o = c.topology.edge_face_offsets[e];
      if (r.pieces.face_patch[c.topology.edge_face_list[o]] == p &&
          r.pieces.face_patch[c.topology.edge_face_list[o + 1]] == p)
        slits.push_back(c.topology.edges[e]);
    }
    const ExtractionResult sim = simulate_extraction(*c.object, faces, options.sim, slits);
    EXPECT_EQ(sim.status, ExtractionStatus::kExtracted) << "piece " << p;
    EXPECT_LE(sim.max_stretch, options.max_stretch) << "piece " << p;
    double reported = 1.0;
    for (std::size_t i = 0; i < faces.size(); ++i) {
      reported = std::max(reported, r.face_max_stretch[faces[i]]);
      EXPECT_NEAR(r.face_max_stretch[faces[i]], sim.face_max_stretch[i], 1e-9) << "piece " << p;
    }
    EXPECT_NEAR(reported, sim.max_stretch, 1e-9) << "piece " << p;
    worst = std::max(worst, sim.max_stretch);
  }
  EXPECT_NEAR(r.max_stretch, worst, 1e-9);
}

#ifndef FABKIT_SLOW_TESTS

TEST(CutOptimizer, SphereEndsAsOnePieceWithAShortCut) {
  // Fig. 4.21: a sphere's mold is one piece opened by a short cut.
  const Case c = voronoi_case(shapes::icosphere(3, 20.0), 8);
  const CutOptimizerOptions options = default_options();
  const auto t0 = std::chrono::steady_clock::now();
  const CutOptimizerResult r = optimize(c, options);
  print_result("sphere", c, r, seconds_since(t0));
  EXPECT_TRUE(r.initial_feasible);
  EXPECT_TRUE(r.subdivided.empty());
  EXPECT_EQ(r.pieces.patches, 1);
  EXPECT_GT(r.history.back()[1], 0.0);  // a closed piece cannot come off
  EXPECT_LT(r.history.back()[1], 0.4 * r.history.front()[1]);
  EXPECT_GT(r.simulations_aborted, 0);  // early abort is exercised
  expect_consistent(c, r, options);
}

TEST(CutOptimizer, CappedCylinderEndsAsOnePiece) {
  const Case c = voronoi_case(shapes::cylinder(15.0, 40.0, 32, 10), 10);
  const CutOptimizerOptions options = default_options();
  const auto t0 = std::chrono::steady_clock::now();
  const CutOptimizerResult r = optimize(c, options);
  print_result("capped cylinder", c, r, seconds_since(t0));
  EXPECT_TRUE(r.initial_feasible);
  EXPECT_EQ(r.pieces.patches, 1);
  EXPECT_LT(r.history.back()[1], 0.5 * r.history.front()[1]);
  expect_consistent(c, r, options);
}

TEST(CutOptimizer, CubeKeepsItsCutsOnTheEdges) {
  // Fig. 4.21: on a cube, the cuts (and slits) that stay are on its edges; the lines across its
  // flat sides cost nothing to close.
  const Case c = cube_case();
  const CutOptimizerOptions options = default_options();
  const auto t0 = std::chrono::steady_clock::now();
  const CutOptimizerResult r = optimize(c, options);
  print_result("cube", c, r, seconds_since(t0));
  double on_edges = 0.0, across = 0.0, initial_on_edges = 0.0;
  for (std::size_t i = 0; i < r.kept.size(); ++i) {
    const Polyline& line = r.cuts.polylines[i];
    const bool edge = on_cube_edge(c.mesh, line);
    if (edge) initial_on_edges += line.length_mm;
    if (r.kept[i]) (edge ? on_edges : across) += line.length_mm;
  }
  std::printf("cube: kept %.1f mm on edges, %.1f mm across sides (initially %.1f of %.1f mm on edges)\n", on_edges,
              across, initial_on_edges, r.history.front()[1]);
  EXPECT_TRUE(r.initial_feasible);
  EXPECT_LT(initial_on_edges, 0.7 * r.history.front()[1]);
  EXPECT_GT(on_edges, 0.0);
  EXPECT_EQ(across, 0.0);
  EXPECT_LE(r.pieces.patches, 2);
  expect_consistent(c, r, options);
}

TEST(CutOptimizer, SplitCutsLetTheCubeComeOffInFewerPieces) {
  // The greedy loop alone leaves the cube in pieces whose merge would stretch too much; with its
  // kept cuts split into segments (CutOptimizerOptions::segment_length_mm) part of a border can
  // go and the rest stay as a slit. Fig. 4.21: the cube comes off in one piece, slit at its edges.
  const Case c = cube_case();
  CutOptimizerOptions options = default_options();
  const CutOptimizerResult plain = optimize(c, options);
  options.segment_length_mm = 20.0;
  const auto t0 = std::chrono::steady_clock::now();
  const CutOptimizerResult r = optimize(c, options);
  print_result("cube, split cuts", c, r, seconds_since(t0));
  std::printf("cube without splitting: %d pieces, cut %.1f mm\n", plain.pieces.patches, plain.history.back()[1]);
  EXPECT_EQ(plain.refinements, 0);
  EXPECT_EQ(r.refinements > 0, plain.pieces.patches > 1);
  EXPECT_LE(r.pieces.patches, plain.pieces.patches);
  EXPECT_EQ(r.pieces.patches, 1);
  double across = 0.0;
  for (std::size_t i = 0; i < r.kept.size(); ++i)
    if (r.kept[i] && !on_cube_edge(c.mesh, r.cuts.polylines[i])) across += r.cuts.polylines[i].length_mm;
  EXPECT_EQ(across, 0.0);
  expect_consistent(c, r, options);
}

TEST(CutOptimizer, SameResultTwiceAndOnAnyThreadCount) {
  // The first 6 removals on the 12-patch cube (all candidates simulated, some aborted early, then
  // stale ones re-evaluated): twice on two threads, once on one and once on three.
  const Case c = cube_case();
  CutOptimizerOptions options = default_options();
  options.max_removals = 6;
  const CutOptimizerResult first = optimize(c, options);
  EXPECT_EQ(first.removals, 6);
  EXPECT_GT(first.simulations_aborted, 0);
  for (const int threads : {2, 1, 3}) {
    options.threads = threads;
    const CutOptimizerResult again = optimize(c, options);
    EXPECT_EQ(again.kept, first.kept) << threads << " threads";
    EXPECT_EQ(again.pieces.face_patch, first.pieces.face_patch) << threads << " threads";
    EXPECT_EQ(again.face_max_stretch, first.face_max_stretch) << threads << " threads";
    EXPECT_EQ(again.history, first.history) << threads << " threads";
    EXPECT_EQ(again.simulations, first.simulations) << threads << " threads";
    EXPECT_EQ(again.simulations_aborted, first.simulations_aborted) << threads << " threads";
  }
}

TEST(CutOptimizer, APatchThatCannotComeOffIsSubdivided) {
  // Two patches on a sphere: a cap wrapping 90 % of it (it must stretch its rim over the equator,
  // ≈ 1.7) and the small rest. The cap is split until its parts come off under 1.4.
  Mesh sphere = shapes::icosphere(3, 20.0);
  PatchLayout layout{std::vector<int>(sphere.num_faces()), 2};
  for (int f = 0; f < sphere.num_faces(); ++f) layout.face_patch[f] = face_centroid(sphere, f).z() > -16.0 ? 0 : 1;
  const Case c = make_case(std::move(sphere), layout);
  CutOptimizerOptions options = default_options();
  options.max_removals = 0;  // the initial check only
  const CutOptimizerResult r = optimize(c, options);
  print_result("90 % cap + rest", c, r, 0.0);
  EXPECT_TRUE(r.initial_feasible);
  ASSERT_FALSE(r.subdivided.empty());
  EXPECT_EQ(r.subdivided.front(), 0);
  EXPECT_GT(r.patches.patches, 2);
  EXPECT_LE(r.initial_worst_stretch, kMaxStretch);
  EXPECT_EQ(r.removals, 0);
  EXPECT_EQ(r.pieces.patches, r.patches.patches);
  for (int f = 0; f < c.mesh.num_faces(); ++f) {  // the small patch was left alone
    if (c.initial.face_patch[f] == 1) {
      EXPECT_EQ(r.patches.face_patch[f], 1);
    }
  }
  expect_consistent(c, r, options);
}

TEST(CutOptimizer, AnImpossibleLimitIsReportedNotHidden) {
  // No curved patch comes off without some stretch: under 1.0001 even the subdivided patches
  // fail, and the result says so with the true worst stretch (the CLI exits 3 on it).
  const Case c = voronoi_case(shapes::icosphere(2, 20.0), 4);
  CutOptimizerOptions options = default_options();
  options.max_stretch = 1.0001;
  const CutOptimizerResult r = optimize(c, options);
  print_result("limit 1.0001", c, r, 0.0);
  EXPECT_FALSE(r.initial_feasible);
  EXPECT_GT(r.initial_worst_stretch, options.max_stretch);
  EXPECT_FALSE(r.subdivided.empty());
  EXPECT_EQ(r.removals, 0);
  EXPECT_TRUE(std::all_of(r.kept.begin(), r.kept.end(), [](char k) { return k == 1; }));
}

TEST(CutOptimizer, RejectsBadInput) {
  const Case c = voronoi_case(shapes::icosphere(2, 20.0), 4);
  for (const auto& change : std::vector<std::function<void(CutOptimizerOptions&)>>{
           [](CutOptimizerOptions& o) { o.max_stretch = 1.0; }, [](CutOptimizerOptions& o) { o.threads = 0; },
           [](CutOptimizerOptions& o) { o.batch = 0; }, [](CutOptimizerOptions& o) { o.abort_percentile = 1.5; },
           [](CutOptimizerOptions& o) { o.max_removals = -2; }}) {
    CutOptimizerOptions o = default_options();
    change(o);
    EXPECT_THROW(optimize(c, o), InputError);
  }
  // A patch in two parts: the two polar caps as one patch.
  PatchLayout split{std::vector<int>(c.mesh.num_faces()), 2};
  for (int f = 0; f < c.mesh.num_faces(); ++f)
    split.face_patch[f] = std::abs(face_centroid(c.mesh, f).z()) > 10.0 ? 0 : 1;
  EXPECT_THROW(optimize_cuts(*c.object, c.mesh, c.topology, split, default_options()), InputError);
  PatchLayout short_layout = c.initial;
  short_layout.face_patch.pop_back();
  EXPECT_THROW(optimize_cuts(*c.object, c.mesh, c.topology, short_layout, default_options()), InputError);
}

#else  // FABKIT_SLOW_TESTS

TEST(CutOptimizerSlow, SphereWithTwentyPatchesEndsAsOnePiece) {
  const Case c = voronoi_case(shapes::icosphere(3, 20.0), 20);
  const CutOptimizerOptions options = default_options();
  const auto t0 = std::chrono::steady_clock::now();
  const CutOptimizerResult r = optimize(c, options);
  print_result("sphere, 20 patches", c, r, seconds_since(t0));
  for (const auto& h : r.history) std::printf("  history: %2.0f removals, cut %6.1f mm, max stretch %.4f\n", h[0], h[1], h[2]);
  EXPECT_EQ(r.pieces.patches, 1);
  EXPECT_LT(r.history.back()[1], 0.4 * r.history.front()[1]);
  expect_consistent(c, r, options);
}

TEST(CutOptimizerSlow, HandTimings) {
  // Printed, not asserted beyond the invariants: the hand model scaled to 100 mm, 40 Voronoi
  // patches, on 2 threads and on 1.
  Mesh hand = testing::load_model_scaled("hand", 100.0);
  const auto t0 = std::chrono::steady_clock::now();
  const Case c = voronoi_case(std::move(hand), 40);
  std::printf("hand: %d vertices, %d faces, %d patches, setup %.2f s\n", c.mesh.num_vertices(), c.mesh.num_faces(),
              c.initial.patches, seconds_since(t0));
  CutOptimizerOptions options = default_options();
  for (const int threads : {2, 1}) {
    options.threads = threads;
    double last = 0.0;
    const auto t1 = std::chrono::steady_clock::now();
    options.on_progress = [&](double fraction, const std::string& what) {
      if (seconds_since(t1) - last < 10.0) return;
      last = seconds_since(t1);
      std::printf("  %5.1f s: %3.0f %% %s\n", last, 100 * fraction, what.c_str());
      std::fflush(stdout);
    };
    const CutOptimizerResult r = optimize(c, options);
    const double seconds = seconds_since(t1);
    print_result(threads == 2 ? "hand, 2 threads" : "hand, 1 thread", c, r, seconds);
    for (const auto& h : r.history) std::printf("  history: %2.0f removals, cut %6.1f mm, max stretch %.4f\n", h[0], h[1], h[2]);
    expect_consistent(c, r, options);
    if (seconds > 120.0) break;  // too slow for a second run
  }
}

#endif  // FABKIT_SLOW_TESTS

}  // namespace
}  // namespace fabkit::flexmold
