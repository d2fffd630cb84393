// Extraction simulator of FlexMolds (thesis §4.2.1): checked against closed forms (stretch of a
// scaled, sheared or rigidly moved triangle), invariants of projective dynamics (a rest state stays
// put, the local–global energy never increases, scale invariance), non-penetration against an
// independent inside test (CGAL's ray parity in core/spatial), and the qualitative ordering of
// Fig. 4.21 (a hemisphere comes off with less stretch than a piece wrapping 90 % of a sphere), and
// slits (cut edges inside the piece, Fig. 4.12–4.13): the two sides of a slit move apart, and a slit
// lowers the stretch of a wrapping piece.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <map>
#include <numeric>
#include <queue>
#include <random>

#include "core/error.h"
#include "core/shapes.h"
#include "core/spatial.h"
#include "flexmold/shell_sim.h"

namespace fabkit::flexmold {
namespace {

// Faces of `mesh` whose centroid has z above `z0`.
std::vector<int> faces_above(const Mesh& mesh, double z0) {
  std::vector<int> out;
  for (int f = 0; f < mesh.num_faces(); ++f)
    if (face_centroid(mesh, f).z() > z0) out.push_back(f);
  return out;
}

double patch_area(const Mesh& mesh, const std::vector<int>& faces) {
  double a = 0.0;
  for (int f : faces) a += face_area(mesh, f);
  return a;
}

Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> normal;
  const Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
  return q.normalized().toRotationMatrix();
}

TEST(MaxPrincipalStretch, ClosedForms) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const std::array<Vec3, 3> rest = {Vec3(uni(rng), uni(rng), uni(rng)), Vec3(uni(rng), uni(rng), uni(rng)),
                                      Vec3(uni(rng), uni(rng), uni(rng))};
    const Eigen::Matrix3d rot = random_rotation(rng);
    const Vec3 t(uni(rng), uni(rng), uni(rng));
    auto moved = [&](double s) {
      std::array<Vec3, 3> d;
      for (int k = 0; k < 3; ++k) d[k] = rot * (s * rest[k]) + t;
      return d;
    };
    EXPECT_NEAR(max_principal_stretch(rest, moved(1.0)), 1.0, 1e-9);  // rigid motion
    for (double s : {0.5, 1.7, 3.0}) EXPECT_NEAR(max_principal_stretch(rest, moved(s)), s, 1e-9 * s);
  }
  // In-plane stretch by (a, b) along the axes: max(a, b). Shear [[1, γ], [0, 1]]: σ_max =
  // γ/2 + sqrt(1 + γ²/4) (singular values of a 2×2 shear).
  const std::array<Vec3, 3> rest = {Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0.5, 1.5, 0)};
  auto mapped = [&](const Eigen::Matrix3d& a) {
    return std::array<Vec3, 3>{a * rest[0], a * rest[1], a * rest[2]};
  };
  EXPECT_NEAR(max_principal_stretch(rest, mapped(Eigen::Vector3d(1.3, 0.7, 1.0).asDiagonal())), 1.3, 1e-12);
  EXPECT_NEAR(max_principal_stretch(rest, mapped(Eigen::Vector3d(0.4, 0.9, 5.0).asDiagonal())), 0.9, 1e-12);
  for (double gamma : {0.1, 1.0, 2.5}) {
    Eigen::Matrix3d shear = Eigen::Matrix3d::Identity();
    shear(0, 1) = gamma;
    EXPECT_NEAR(max_principal_stretch(rest, mapped(shear)), gamma / 2 + std::sqrt(1 + gamma * gamma / 4),
                1e-12);
  }
}

TEST(OrientedBox, BoxOfARotatedBoxAndTriangleTests) {
  std::mt19937 rng(5);
  Mesh box = shapes::cube(1.0, 2);
  for (Vec3& p : box.positions) p = p.cwiseProduct(Vec3(4.0, 2.0, 1.0));
  const Eigen::Matrix3d rot = random_rotation(rng);
  transform(box, rot, Vec3(1, 2, 3));
  const OrientedBox obb = oriented_bounding_box(box);
  EXPECT_NEAR(obb.volume(), 8.0, 1e-9);  // the PCA box of a 4×2×1 block is the block itself
  for (const Vec3& p : box.positions) {  // corners lie on the box: test them a hair inside and outside
    EXPECT_TRUE(obb.contains(obb.center + (1 - 1e-9) * (p - obb.center)));
    EXPECT_FALSE(obb.contains(obb.center + (1 + 1e-9) * (p - obb.center)));
  }
  // Box-local coordinates (the box is [−1, 1]³ there); intersection is affine-invariant.
  auto world = [&](const Vec3& l) { return Vec3(obb.center + obb.axes * l.cwiseProduct(obb.half_extents)); };
  auto hits = [&](const Vec3& a, const Vec3& b, const Vec3& c) {
    return obb.intersects_triangle(world(a), world(b), world(c));
  };
  EXPECT_TRUE(hits(Vec3(0, 0, 0), Vec3(0.5, 0, 0), Vec3(0, 0.5, 0)));            // inside
  EXPECT_FALSE(hits(Vec3(0, 0, 1.01), Vec3(9, 0, 1.01), Vec3(0, 9, 1.01)));      // above the top face
  EXPECT_TRUE(hits(Vec3(0, 0, 0.99), Vec3(9, 0, 0.99), Vec3(0, 9, 0.99)));       // just below it
  EXPECT_TRUE(hits(Vec3(-50, -50, 0.2), Vec3(50, -50, 0.2), Vec3(0, 50, 0.2)));  // corners all outside
  // A triangle whose plane cuts the box and whose projections on the box axes overlap it, but
  // whose edge passes δ outside the box edge x = y = 1: only the cross axis e_z × (1, −1, 1)
  // separates it.
  for (const double delta : {1e-3, -1e-3}) {
    const Vec3 p(1 + delta, 1 + delta, 0), d(1, -1, 1);
    EXPECT_EQ(hits(p + 3 * d, p - 3 * d, p + Vec3(5, 5, 0)), delta < 0) << delta;
  }
}

TEST(CastObject, SignedDistanceMatchesTheIndependentParityTest) {
  const Mesh torus = shapes::torus(10.0, 3.0, 48, 24);
  const CastObject obj(torus);
  const SpatialIndex index(torus);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uni(-15.0, 15.0);
  for (int k = 0; k < 300; ++k) {
    const Vec3 p(uni(rng), uni(rng), 0.3 * uni(rng));
    const CastObject::Sample s = obj.sample(p);
    EXPECT_NEAR(s.signed_distance, index.signed_distance(p), 1e-9) << p.transpose();
    EXPECT_NEAR(s.normal.norm(), 1.0, 1e-12);
    EXPECT_NEAR((p - s.closest).norm(), std::abs(s.signed_distance), 1e-12);
    // The outward direction points from the closest point towards p outside, away from p inside.
    if (std::abs(s.signed_distance) > 1e-6) {
      EXPECT_NEAR(s.normal.dot(p - s.closest), s.signed_distance, 1e-9);
    }
  }
  // Surface points: the vertices themselves.
  for (int v = 0; v < torus.num_vertices(); v += 37)
    EXPECT_NEAR(obj.sample(torus.positions[v]).signed_distance, 0.0, 1e-12);
}

TEST(CastObject, RejectsOpenMeshes) {
  EXPECT_THROW(CastObject(shapes::cylinder(1.0, 2.0, 12, 3, false)), InputError);
}

class ShellSim : public ::testing::Test {
 protected:
  static constexpr double kRadius = 20.0;  // mm
};

TEST_F(ShellSim, RestStateWithoutForcesStaysPutWithStretchOne) {
  const Mesh sphere = shapes::icosphere(3, kRadius);
  const CastObject obj(sphere);
  ShellSimOptions opt;
  opt.detaching_acceleration = 0.0;
  opt.moving_acceleration = 0.0;
  opt.max_steps = 150;
  ExtractionSimulator sim(obj, faces_above(sphere, 0.3 * kRadius), opt);
  const std::vector<Vec3> rest = sim.positions();
  for (double s : sim.face_stretch()) EXPECT_NEAR(s, 1.0, 1e-9);
  for (int k = 0; k < 100; ++k) sim.step();
  const std::vector<Vec3> after = sim.positions();
  double moved = 0.0;
  for (std::size_t i = 0; i < rest.size(); ++i) moved = std::max(moved, (after[i] - rest[i]).norm());
  EXPECT_LT(moved, 1e-9 * kRadius);
  for (double s : sim.face_stretch()) EXPECT_NEAR(s, 1.0, 1e-9);
  const ExtractionResult r = sim.run();  // no force: never leaves
  EXPECT_EQ(r.status, ExtractionStatus::kStuck);
  EXPECT_NEAR(r.max_stretch, 1.0, 1e-9);
}

TEST_F(ShellSim, RigidMotionHasStretchOne) {
  const Mesh sphere = shapes::icosphere(3, kRadius);
  const CastObject obj(sphere);
  ExtractionSimulator sim(obj, faces_above(sphere, 0.0));
  std::mt19937 rng(2);
  const Eigen::Matrix3d rot = random_rotation(rng);
  std::vector<Vec3> p = sim.positions();
  for (Vec3& q : p) q = rot * q + Vec3(30, -4, 100);
  sim.set_state(p);
  for (double s : sim.face_stretch()) EXPECT_NEAR(s, 1.0, 1e-9);
  // Uniform scaling by 1.25 about any point: stretch 1.25 everywhere.
  for (Vec3& q : p) q = 1.25 * (q - Vec3(1, 2, 3));
  sim.set_state(p);
  for (double s : sim.face_stretch()) EXPECT_NEAR(s, 1.25, 1e-9);
}

TEST_F(ShellSim, LocalGlobalEnergyNeverIncreases) {
  const Mesh sphere = shapes::icosphere(3, kRadius);
  const CastObject obj(sphere);
  for (const double limit : {1.0, 1.1}) {
    ShellSimOptions opt;
    opt.iterations = 30;
    opt.strain_limit_max = limit;
    ExtractionSimulator sim(obj, faces_above(sphere, -0.5 * kRadius), opt);
    std::mt19937 rng(9);
    std::normal_distribution<double> normal;
    std::vector<Vec3> p = sim.positions(), vel(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      p[i] += 0.4 * Vec3(normal(rng), normal(rng), normal(rng));  // pushes some vertices inside
      vel[i] = 0.3 * Vec3(normal(rng), normal(rng), normal(rng));
    }
    sim.set_state(p, vel);
    for (int s = 0; s < 5; ++s) {
      const StepReport rep = sim.step(true);
      ASSERT_EQ(rep.energies.size(), 31u);
      EXPECT_GT(rep.contacts, 0);
      for (std::size_t k = 1; k < rep.energies.size(); ++k)
        EXPECT_LE(rep.energies[k], rep.energies[k - 1] * (1 + 1e-12) + 1e-12) << "step " << s << " it " << k;
      EXPECT_LT(rep.energies.back(), rep.energies.front());
    }
  }
}

TEST_F(ShellSim, FlatPatchOnABoxIsPushedOff) {
  const double size = 60.0;
  const Mesh cube = shapes::cube(size, 12);
  std::vector<int> patch;  // the middle of the top face
  for (int f = 0; f < cube.num_faces(); ++f) {
    const Vec3 c = face_centroid(cube, f);
    if (c.z() > size - 1e-9 && std::abs(c.x() - size / 2) < size / 3 && std::abs(c.y() - size / 2) < size / 3)
      patch.push_back(f);
  }
  ASSERT_GT(patch.size(), 20u);
  const CastObject obj(cube);
  const ExtractionResult r = simulate_extraction(obj, patch);
  std::printf("flat patch on a box: %s after %d steps, max stretch %.6f\n", to_string(r.status), r.steps,
              r.max_stretch);
  EXPECT_EQ(r.status, ExtractionStatus::kExtracted);
  EXPECT_LT(r.max_stretch, 1.01);
  for (const Vec3& p : r.final_positions) EXPECT_GT(p.z(), size);
  // Detaching force alone: the same acceleration a·D·ẑ on every vertex (all at distance 0 below a
  // flat face), so the step is a rigid translation by exactly a·D (h = 1, at rest): stretch 1.
  ShellSimOptions opt;
  opt.moving_acceleration = 0.0;
  ExtractionSimulator sim(obj, patch, opt);
  const std::vector<Vec3> before = sim.positions();
  sim.step();
  const std::vector<Vec3> after = sim.positions();
  const double lift = opt.detaching_acceleration * obj.diagonal();
  for (std::size_t i = 0; i < before.size(); ++i)
    EXPECT_LT((after[i] - before[i] - lift * Vec3::UnitZ()).norm(), 1e-9 * lift);
  for (double s : sim.face_stretch()) EXPECT_NEAR(s, 1.0, 1e-9);
  EXPECT_TRUE(sim.extracted());
}

TEST_F(ShellSim, ALidMustSlideOffNotJustLeaveTheBox) {
  // Regression: a lid over a box leaves the box's OBB after one outward push while still enclosing
  // it; extraction also needs a separating plane (see is_extracted).
  const double size = 60.0;
  const Mesh cube = shapes::cube(size, 8);
  const CastObject obj(cube);
  std::vector<int> lid, rimmed;
  for (int f = 0; f < cube.num_faces(); ++f) {
    const Vec3 c = face_centroid(cube, f);
    const bool bottom_rim =
        c.z() < 1e-6 && std::max(std::abs(c.x() - size / 2), std::abs(c.y() - size / 2)) > 0.3 * size;
    if (c.z() > 1e-6) lid.push_back(f);
    if (c.z() > 1e-6 || bottom_rim) rimmed.push_back(f);
  }
  ExtractionSimulator sim(obj, lid);
  sim.step();
  const OrientedBox& box = obj.bounding_box();
  for (const Vec3& p : sim.positions()) EXPECT_FALSE(box.contains(p));
  EXPECT_FALSE(sim.extracted());
  const ExtractionResult r_lid = sim.run();
  ShellSimOptions short_budget;
  short_budget.max_steps = 200;
  const ExtractionResult r_rim = simulate_extraction(obj, rimmed, short_budget);
  std::printf(
      "lid: %s, %d steps, max stretch %.4f; lid with an undercut rim: %s, %d steps, max stretch %.4f\n",
      to_string(r_lid.status), r_lid.steps, r_lid.max_stretch, to_string(r_rim.status), r_rim.steps,
      r_rim.max_stretch);
  EXPECT_EQ(r_lid.status, ExtractionStatus::kExtracted);
  EXPECT_GT(r_lid.steps, 10);
  EXPECT_GT(r_rim.max_stretch, r_lid.max_stretch + 0.3);
}

TEST_F(ShellSim, NeverInsideTheObject) {
  const Mesh sphere = shapes::icosphere(3, kRadius);
  const CastObject obj(sphere);
  const SpatialIndex index(sphere);  // independent inside test (ray parity)
  for (double z0 : {0.0, -0.6 * kRadius}) {
    ShellSimOptions opt;
    opt.max_steps = 400;
    ExtractionSimulator sim(obj, faces_above(sphere, z0), opt);
    double worst = 0.0;
    int steps = 0;
    while (!sim.extracted() && steps < opt.max_steps) {
      sim.step();
      ++steps;
      for (const Vec3& p : sim.positions()) worst = std::min(worst, index.signed_distance(p));
    }
    std::printf("cap above z=%.1f: %d steps, deepest vertex %.3g mm\n", z0, steps, worst);
    EXPECT_GE(worst, -0.05);
  }
}

TEST_F(ShellSim, HemisphereComesOffWithLessStretchThanANinetyPercentWrap) {
  const Mesh sphere = shapes::icosphere(4, kRadius);
  const CastObject obj(sphere);
  const double total = patch_area(sphere, faces_above(sphere, -2 * kRadius));
  ShellSimOptions opt;
  const std::vector<int> half = faces_above(sphere, 0.0), wrap = faces_above(sphere, -0.8 * kRadius);
  std::printf("patches: %.0f %% and %.0f %% of the sphere\n", 100 * patch_area(sphere, half) / total,
              100 * patch_area(sphere, wrap) / total);
  const ExtractionResult rh = simulate_extraction(obj, half, opt);
  const ExtractionResult rw = simulate_extraction(obj, wrap, opt);
  std::printf("hemisphere: %s, %d steps, max stretch %.4f, %.3f s\n", to_string(rh.status), rh.steps,
              rh.max_stretch, rh.seconds);
  std::printf("90 %% wrap:  %s, %d steps, max stretch %.4f, %.3f s\n", to_string(rw.status), rw.steps,
              rw.max_stretch, rw.seconds);
  EXPECT_EQ(rh.status, ExtractionStatus::kExtracted);
  EXPECT_LT(rh.max_stretch, 1.15);
  EXPECT_GT(rw.max_stretch, rh.max_stretch + 0.1);
}

TEST_F(ShellSim, ForcesAtRestFollowTheirDefinitions) {
  const Mesh sphere = shapes::icosphere(3, kRadius);
  const CastObject obj(sphere);
  const ShellSimOptions opt;
  ExtractionSimulator sim(obj, faces_above(sphere, -0.3 * kRadius), opt);
  const ExternalForces f = sim.forces();
  const std::vector<Vec3> x = sim.positions();
  const int n = static_cast<int>(x.size());
  const double detach = opt.detaching_acceleration * obj.diagonal();
  const double move = opt.moving_acceleration * obj.diagonal();
  int moving = 0;
  double strongest = 0.0;
  for (int i = 0; i < n; ++i) {
    // On the surface: full magnitude, along the outward normal (radial on a sphere up to the
    // facets: the vertex pseudo-normal of an icosphere vertex is within a degree of radial).
    EXPECT_NEAR(f.detaching[i].norm(), detach, 1e-12 * detach);
    EXPECT_GT(f.detaching[i].normalized().dot(x[i].normalized()), std::cos(1.0 * std::numbers::pi / 180));
    if (f.moving[i].norm() > 0.0) {
      ++moving;
      // The cap is symmetric about z: the isolines rise towards the pole, so τ lifts the piece.
      EXPECT_GT(f.moving[i].normalized().z(), 0.95);
      EXPECT_LE(f.moving[i].norm(), move * (1 + 1e-12));
      strongest = std::max(strongest, f.moving[i].norm());
    }
  }
  // 30 % of the vertices (less the one at the inner border of V_k, intensity 0).
  EXPECT_NEAR(moving, std::ceil(opt.moving_fraction * n), 1.0);
  EXPECT_NEAR(strongest, move, 1e-12 * move);
  // Moving forces depend on the piece's shape only: a rigid motion of the piece rotates them.
  std::mt19937 rng(4);
  const Eigen::Matrix3d rot = random_rotation(rng);
  std::vector<Vec3> moved = x;
  for (Vec3& p : moved) p = rot * p + Vec3(100, 50, -70);
  sim.set_state(moved);
  const ExternalForces g = sim.forces();
  for (int i = 0; i < n; ++i) EXPECT_LT((g.moving[i] - rot * f.moving[i]).norm(), 1e-9 * move);
  // 100 mm from the object, beyond a third of its diagonal: no detaching force.
  for (int i = 0; i < n; ++i) EXPECT_EQ(g.detaching[i].norm(), 0.0);
}

TEST_F(ShellSim, ResultIsScaleInvariant) {
  // Stiffnesses and forces are relative to the diagonal, so a scaled object (by a power of two:
  // exact in floating point) gives the same motion, scaled.
  const Mesh sphere = shapes::icosphere(3, kRadius);
  Mesh big = sphere;
  for (Vec3& p : big.positions) p *= 8.0;
  const std::vector<int> cap = faces_above(sphere, -0.2 * kRadius);
  const ExtractionResult a = simulate_extraction(CastObject(sphere), cap);
  const ExtractionResult b = simulate_extraction(CastObject(big), cap);
  EXPECT_EQ(a.status, ExtractionStatus::kExtracted);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_NEAR(a.max_stretch, b.max_stretch, 1e-9);
  for (std::size_t i = 0; i < a.final_positions.size(); ++i)
    EXPECT_LT((8.0 * a.final_positions[i] - b.final_positions[i]).norm(), 1e-6 * kRadius);
}

TEST_F(ShellSim, EarlyAbortAndTrajectory) {
  const Mesh sphere = shapes::icosphere(3, kRadius);
  const CastObject obj(sphere);
  const std::vector<int> wrap = faces_above(sphere, -0.8 * kRadius);
  ShellSimOptions opt;
  opt.record_every = 5;
  const ExtractionResult full = simulate_extraction(obj, wrap, opt);
  ASSERT_GT(full.max_stretch, 1.3);
  opt.abort_stretch = 1.2;
  const ExtractionResult cut = simulate_extraction(obj, wrap, opt);
  EXPECT_EQ(cut.status, ExtractionStatus::kAborted);
  EXPECT_GT(cut.max_stretch, 1.2);
  EXPECT_LT(cut.steps, full.steps);
  // The per-face maxima are maxima over the steps: the overall one is theirs.
  EXPECT_DOUBLE_EQ(*std::max_element(cut.face_max_stretch.begin(), cut.face_max_stretch.end()),
                   cut.max_stretch);
  EXPECT_EQ(cut.trajectory.size(), static_cast<std::size_t>(cut.steps / 5 + 1));
  // Budget exhausted: stuck.
  opt.abort_stretch = std::numeric_limits<double>::infinity();
  opt.max_steps = 10;
  EXPECT_EQ(simulate_extraction(obj, wrap, opt).status, ExtractionStatus::kStuck);
}

// Shortest path (Dijkstra, Euclidean edge lengths) from `from` to `to` over the edges of `mesh`
// shared by two faces of `patch`: a slit runs through the piece, not along its border.
std::vector<std::array<int, 2>> interior_path(const Mesh& mesh, const std::vector<int>& patch, int from, int to) {
  std::map<std::pair<int, int>, int> count;
  for (int f : patch)
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.faces[f][k], b = mesh.faces[f][(k + 1) % 3];
      ++count[{std::min(a, b), std::max(a, b)}];
    }
  std::vector<std::vector<int>> adj(mesh.num_vertices());
  for (const auto& [e, c] : count)
    if (c == 2) {
      adj[e.first].push_back(e.second);
      adj[e.second].push_back(e.first);
    }
  std::vector<double> dist(mesh.num_vertices(), std::numeric_limits<double>::infinity());
  std::vector<int> prev(mesh.num_vertices(), -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  dist[from] = 0.0;
  queue.push({0.0, from});
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > dist[v]) continue;
    for (int w : adj[v]) {
      const double nd = d + (mesh.positions[w] - mesh.positions[v]).norm();
      if (nd < dist[w]) {
        dist[w] = nd;
        prev[w] = v;
        queue.push({nd, w});
      }
    }
  }
  std::vector<std::array<int, 2>> path;
  for (int v = to; prev[v] >= 0; v = prev[v]) path.push_back({prev[v], v});
  return path;
}

int nearest_vertex(const Mesh& mesh, const Vec3& p) {
  int best = 0;
  for (int v = 1; v < mesh.num_vertices(); ++v)
    if ((mesh.positions[v] - p).norm() < (mesh.positions[best] - p).norm()) best = v;
  return best;
}

TEST_F(ShellSim, TheTwoSidesOfASlitSeparateWithoutItTheyStayJoined) {
  // A square patch (8×8 quads of 5 mm) in the middle of a box's top face, a slit from its border
  // (30, 10) to its centre (30, 30). Far above the box, without the extraction forces, the half
  // x > 30 is set moving up and the half x < 30 down. Measured with and without the slit: the
  // distance between the centroids of the two faces across the slit's middle edge.
  const double size = 60.0;
  const Mesh cube = shapes::cube(size, 12);
  std::vector<int> patch;
  for (int f = 0; f < cube.num_faces(); ++f) {
    const Vec3 c = face_centroid(cube, f);
    if (c.z() > size - 1e-9 && std::abs(c.x() - 30) < 20 && std::abs(c.y() - 30) < 20) patch.push_back(f);
  }
  ASSERT_EQ(patch.size(), 128u);
  const CastObject obj(cube);
  std::vector<std::array<int, 2>> slit;
  for (double y = 10; y < 30 - 1e-9; y += 5)
    slit.push_back({nearest_vertex(cube, Vec3(30, y, size)), nearest_vertex(cube, Vec3(30, y + 5, size))});
  // The two patch faces on the middle slit edge (30, 15)–(30, 20), index into `patch`.
  const std::array<int, 2> mid = slit[1];
  int left = -1, right = -1;
  for (std::size_t i = 0; i < patch.size(); ++i) {
    const Tri& t = cube.faces[patch[i]];
    if (std::count(t.begin(), t.end(), mid[0]) + std::count(t.begin(), t.end(), mid[1]) < 2) continue;
    (face_centroid(cube, patch[i]).x() < 30 ? left : right) = static_cast<int>(i);
  }
  ASSERT_GE(left, 0);
  ASSERT_GE(right, 0);
  ShellSimOptions opt;
  opt.detaching_acceleration = 0.0;
  opt.moving_acceleration = 0.0;
  const double at_rest = (face_centroid(cube, patch[right]) - face_centroid(cube, patch[left])).norm();
  double gap[2];
  for (int with_slit = 0; with_slit < 2; ++with_slit) {
    ExtractionSimulator sim(obj, patch, opt, with_slit ? slit : std::vector<std::array<int, 2>>{});
    const Mesh& rest = sim.rest_mesh();
    // 9×9 grid vertices; the slit doubles its border end and its three inner vertices, not its tip.
    EXPECT_EQ(rest.num_vertices(), with_slit ? 85 : 81);
    std::vector<Vec3> p = sim.positions(), vel(p.size(), Vec3::Zero());
    std::vector<int> incident(p.size(), 0);
    for (int f = 0; f < rest.num_faces(); ++f)
      for (int v : rest.faces[f]) {
        vel[v].z() += face_centroid(rest, f).x() > 30 ? 2.0 : -2.0;  // mm/step
        ++incident[v];
      }
    for (std::size_t i = 0; i < p.size(); ++i) {
      p[i].z() += 1000.0;
      vel[i] /= incident[i];
    }
    sim.set_state(p, vel);
    for (int k = 0; k < 30; ++k) sim.step();
    const Mesh moved{sim.positions(), rest.faces};
    gap[with_slit] = (face_centroid(moved, right) - face_centroid(moved, left)).norm();
  }
  std::printf("faces across the slit: %.2f mm apart at rest, %.2f mm without the slit, %.2f mm with it\n",
              at_rest, gap[0], gap[1]);
  EXPECT_LT(gap[0], 1.5 * at_rest);
  EXPECT_GT(gap[1], 3 * at_rest);
}

TEST_F(ShellSim, ASlitLowersTheStretchOfAWrappingPiece) {
  // Thesis Fig. 4.12–4.13: a cut inside the piece lets it open. The 90 % wrap of a sphere must
  // stretch its rim over the equator; with a slit along a meridian from the rim to z = R/2 it
  // opens like a C instead.
  const Mesh sphere = shapes::icosphere(3, kRadius);
  const CastObject obj(sphere);
  const std::vector<int> wrap = faces_above(sphere, -0.8 * kRadius);
  const double rim_z = -0.8 * kRadius, top_z = 0.5 * kRadius;
  const int from = nearest_vertex(sphere, Vec3(kRadius * std::sqrt(1 - 0.64), 0, rim_z));
  const int to = nearest_vertex(sphere, Vec3(kRadius * std::sqrt(1 - 0.25), 0, top_z));
  const std::vector<std::array<int, 2>> slit = interior_path(sphere, wrap, from, to);
  ASSERT_GE(slit.size(), 4u);
  const ExtractionResult closed = simulate_extraction(obj, wrap);
  const ExtractionResult open = simulate_extraction(obj, wrap, {}, slit);
  std::printf("90 %% wrap: %s, max stretch %.4f; with a %zu-edge slit: %s, %d steps, max stretch %.4f\n",
              to_string(closed.status), closed.max_stretch, slit.size(), to_string(open.status), open.steps,
              open.max_stretch);
  EXPECT_EQ(open.status, ExtractionStatus::kExtracted);
  EXPECT_LT(open.max_stretch, closed.max_stretch - 0.2);
  // Reversed pairs name the same edges.
  std::vector<std::array<int, 2>> reversed;
  for (const auto& [a, b] : slit) reversed.push_back({b, a});
  EXPECT_EQ(simulate_extraction(obj, wrap, {}, reversed).max_stretch, open.max_stretch);
  EXPECT_THROW(ExtractionSimulator(obj, wrap, {}, {{0, sphere.num_vertices()}}), InputError);
}

TEST_F(ShellSim, ACubeCutOpenIntoANetComesOffAsOnePiece) {
  // The whole surface of a box, cut along its 4 vertical edges and 3 of its top edges: a
  // cross-shaped net (a one-piece mold as in Fig. 4.21), developable, so the geometry demands no
  // stretch. What stretch there is comes from the moving force dragging the piece by its far
  // region: least without it, more at the default, most at five times it (the earlier default,
  // 2.5 here, which made such pieces look infeasible to the cut optimizer).
  const double size = 40.0;
  const Mesh cube = shapes::cube(size, 8);
  const CastObject obj(cube);
  const Topology topo = build_topology(cube);
  auto at = [&](double c) { return std::abs(c) < 1e-9 || std::abs(c - size) < 1e-9; };
  std::vector<std::array<int, 2>> cuts;
  for (const auto& e : topo.edges) {
    const Vec3 &a = cube.positions[e[0]], &b = cube.positions[e[1]];
    const bool vertical = at(a.x()) && at(a.y()) && at(b.x()) && at(b.y()) && (a - b).head<2>().norm() < 1e-9;
    const bool top = std::abs(a.z() - size) < 1e-9 && std::abs(b.z() - size) < 1e-9 &&
                     ((at(a.x()) && std::abs(a.x() - b.x()) < 1e-9) ||
                      (std::abs(a.y() - size) < 1e-9 && std::abs(b.y() - size) < 1e-9));
    if (vertical || top) cuts.push_back(e);
  }
  ASSERT_EQ(cuts.size(), 7u * 8u);
  std::vector<int> all(cube.num_faces());
  std::iota(all.begin(), all.end(), 0);
  double stretch[3];
  const double moving[3] = {0.0, ShellSimOptions{}.moving_acceleration, 5 * ShellSimOptions{}.moving_acceleration};
  for (int k = 0; k < 3; ++k) {
    ShellSimOptions opt;
    opt.moving_acceleration = moving[k];
    const ExtractionResult r = simulate_extraction(obj, all, opt, cuts);
    std::printf("cube net, moving acceleration %.0e·D: %s after %d steps, max stretch %.4f\n", moving[k],
                to_string(r.status), r.steps, r.max_stretch);
    EXPECT_EQ(r.status, ExtractionStatus::kExtracted);
    stretch[k] = r.max_stretch;
  }
  EXPECT_LT(stretch[0], 1.3);
  EXPECT_LT(stretch[1], 1.7);
  EXPECT_LT(stretch[0], stretch[1]);
  EXPECT_LT(stretch[1], stretch[2]);
}

TEST_F(ShellSim, RejectsBadPatches) {
  const Mesh sphere = shapes::icosphere(2, kRadius);
  const CastObject obj(sphere);
  std::vector<int> all(sphere.num_faces());
  std::iota(all.begin(), all.end(), 0);
  EXPECT_THROW(ExtractionSimulator(obj, {}), InputError);
  EXPECT_THROW(ExtractionSimulator(obj, {0, 1, sphere.num_faces()}), InputError);
  EXPECT_THROW(ExtractionSimulator(obj, {0, 1, 1}), InputError);
  EXPECT_THROW(ExtractionSimulator(obj, all), InputError);  // closed: no border
  ShellSimOptions bad;
  bad.iterations = 0;
  EXPECT_THROW(ExtractionSimulator(obj, {0, 1}, bad), InputError);
}

TEST_F(ShellSim, Timings) {
  // Printed, not asserted (shared 2-core machine): a ~5k-vertex hemisphere and a ~2.5k cap.
  for (const auto& [subdiv, z0] : {std::pair{5, 0.0}, std::pair{4, -0.3}}) {
    const Mesh sphere = shapes::icosphere(subdiv, kRadius);
    const CastObject obj(sphere);
    const auto t0 = std::chrono::steady_clock::now();
    ExtractionSimulator sim(obj, faces_above(sphere, z0 * kRadius));
    const double setup = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const ExtractionResult r = sim.run();
    std::printf(
        "timing: %d vertices, setup %.3f s, %s after %d steps in %.3f s (%.2f ms/step), max stretch %.4f\n",
        sim.rest_mesh().num_vertices(), setup, to_string(r.status), r.steps, r.seconds,
        1e3 * r.seconds / std::max(1, r.steps), r.max_stretch);
    EXPECT_EQ(r.status, ExtractionStatus::kExtracted);
  }
}

}  // namespace
}  // namespace fabkit::flexmold
