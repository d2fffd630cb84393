// The solid mold (flexmold/mold_solid.h, thesis §4.3, §4.3.1): closed, manifold,
// self-intersection-free shells whose outer surface is at the thickness from the object
// (spheres, boxes, a torus: closed-form distances and volumes), an equatorial V cut that opens
// the shell exactly where expected, and vent channels that connect the cavity to the outside.
// Set FABKIT_DUMP_MOLDS=1 to write the result meshes to a temporary folder for inspection.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numbers>

#include "core/error.h"
#include "core/io/mesh_io.h"
#include "core/shapes.h"
#include "core/slicing.h"
#include "core/spatial.h"
#include "core/validate.h"
#include "flexmold/mold_solid.h"
#include "testing.h"

namespace fabkit::flexmold {
namespace {


void dump(const Mesh& mesh, const std::string& name) {
  if (!std::getenv("FABKIT_DUMP_MOLDS")) return;
  const std::string keep = std::filesystem::temp_directory_path() / ("fabkit-mold-" + name + ".off");
  write_mesh(mesh, keep);
  std::printf("[dump] %s\n", keep.c_str());
}

void expect_clean_solid(const Mesh& solid) {
  const MeshInfo info = mesh_info(solid);
  EXPECT_TRUE(info.watertight);
  EXPECT_EQ(info.non_manifold_edges, 0);
  EXPECT_EQ(info.non_manifold_vertices, 0);
  EXPECT_EQ(info.boundary_edges, 0);
  EXPECT_EQ(info.self_intersections, 0);
  EXPECT_EQ(info.degenerate_faces, 0);
  ASSERT_TRUE(info.volume.has_value());
  EXPECT_GT(*info.volume, 0);
}

MoldOptions no_vents() {
  MoldOptions o;
  o.air_vents = false;
  return o;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The outer surface of the shell around a polyhedron inscribed in the sphere of radius r, centred at
// the origin. The exact offset surface lies between the spheres of radii r_in + t and r + t
// (r_in: the distance to the nearest face plane), and the mesher's vertices lie on it. Each facet
// is inscribed in a surface Delaunay ball of radius ≤ facet_size = t (the default), so it lies
// inside a cap of height at most the sagitta R − √(R² − t²), and under a flat facet the cap is on
// average at most 3/4 that deep (the equilateral triangle, whose points are nearest its
// circumcentre: mean |x − c|² = ρ²/4, in the paraboloid approximation). Hence
//   0 ≤ V(ball r + t) − V(outer) ≤ ¾·sagitta·area(outer) + V(ball r + t) − V(ball r_in + t).
void expect_inscribed_outer_volume(const MoldSolid& mold, const Mesh& object, double r, double t) {
  double r_in = r;
  for (int f = 0; f < object.num_faces(); ++f)
    r_in = std::min(r_in, std::abs(face_normal(object, f).dot(object.positions[object.faces[f][0]])));
  auto ball = [](double radius) { return 4.0 / 3.0 * std::numbers::pi * std::pow(radius, 3); };
  double area = 0;
  for (int f = 0; f < mold.outer.num_faces(); ++f) area += face_area(mold.outer, f);
  const double big_r = r + t;
  const double sagitta = big_r - std::sqrt(big_r * big_r - t * t);
  const double deficit = ball(big_r) - signed_volume(mold.outer);
  EXPECT_GE(deficit, -1e-6 * ball(big_r));
  EXPECT_LE(deficit, 0.75 * sagitta * area + ball(big_r) - ball(r_in + t));
}

TEST(MoldSolid, SphereShellMatchesTheClosedForm) {
  const double r = 30, t = 2.5;
  const Mesh sphere = shapes::icosphere(4, r);
  const auto t0 = std::chrono::steady_clock::now();
  const MoldSolid mold = build_mold_solid(sphere, {}, no_vents());
  std::printf("[timing] sphere %d faces: %.2f s (offset %.2f s), outer %d faces\n",
              sphere.num_faces(), seconds_since(t0), mold.stats.seconds_offset,
              mold.stats.outer_faces);
  dump(mold.solid, "sphere");
  expect_clean_solid(mold.solid);
  EXPECT_EQ(mesh_info(mold.solid).components, 2);  // outer shell + cavity
  // Outer vertices at the thickness from the sphere (analytic distance |p| − r).
  for (const Vec3& p : mold.outer.positions) EXPECT_NEAR(p.norm() - r, t, 0.1);
  // Shell volume: the outer surface's less the cavity's, the latter the object itself.
  expect_inscribed_outer_volume(mold, sphere, r, t);
  EXPECT_NEAR(mold.stats.mold_volume_ml * 1000, signed_volume(mold.outer) - signed_volume(sphere),
              1e-6 * signed_volume(mold.outer));
  EXPECT_NEAR(mold.stats.cast_volume_ml * 1000, 4.0 / 3.0 * std::numbers::pi * r * r * r,
              0.01 * 4.0 / 3.0 * std::numbers::pi * r * r * r);
  // Inner surface: the stat and an independent check from the object's vertices.
  EXPECT_LE(mold.stats.inner_surface_hausdorff_mm, 0.05);
  const SpatialIndex solid(mold.solid);
  for (const Vec3& p : sphere.positions) EXPECT_LE(solid.closest_point(p).distance, 0.05);
}

TEST(MoldSolid, BoxShellMatchesTheRoundedBoxVolume) {
  // V(offset box) = abc + 2t(ab + bc + ca) + πt²(a + b + c) + 4/3 πt³ (Steiner formula).
  const double a = 40, t = 2.5;
  const Mesh box = shapes::cube(a, 6);
  const MoldSolid mold = build_mold_solid(box, {}, no_vents());
  dump(mold.solid, "box");
  expect_clean_solid(mold.solid);
  const double shell = 2 * t * 3 * a * a + std::numbers::pi * t * t * 3 * a + 4.0 / 3.0 * std::numbers::pi * t * t * t;
  EXPECT_NEAR(mold.stats.mold_volume_ml * 1000, shell, 0.01 * shell);
  // Outer vertices at distance t from the box (exact point–box distance).
  for (const Vec3& p : mold.outer.positions) {
    const Vec3 q = p - Vec3::Constant(a / 2);
    const Vec3 excess = (q.cwiseAbs() - Vec3::Constant(a / 2)).cwiseMax(0.0);
    EXPECT_NEAR(excess.norm(), t, 0.05);
  }
  EXPECT_LE(mold.stats.inner_surface_hausdorff_mm, 0.05);
}

TEST(MoldSolid, TorusOffsetIsClosedGenusOneAtTheThickness) {
  // The bounding sphere's centre lies in the hole, outside the thickened torus: the mesher is
  // seeded from the object, not from random rays out of the centre.
  const double big = 20, small = 5, t = 2.5;
  const Mesh torus = shapes::torus(big, small, 64, 24);
  const Mesh outer = offset_surface(torus, t, t, t / 50);
  const MeshInfo info = mesh_info(outer);
  EXPECT_TRUE(info.clean());
  EXPECT_EQ(info.components, 1);
  ASSERT_TRUE(info.genus.has_value());
  EXPECT_EQ(*info.genus, 1);
  for (const Vec3& p : outer.positions) {
    const double to_core = Vec3(p.x(), p.y(), 0).norm() - big;
    EXPECT_NEAR(std::hypot(to_core, p.z()) - small, t, 0.1);
  }
}

std::vector<std::vector<Vec3>> equator_cut(const Mesh& sphere) {
  std::vector<std::vector<Vec3>> cuts;
  for (const Polyline3& loop : slice_plane(sphere, Vec3::Zero(), Vec3::UnitZ())) {
    std::vector<Vec3> pts = loop.points;
    pts.push_back(pts.front());  // closed
    cuts.push_back(pts);
  }
  return cuts;
}

TEST(MoldSolid, ACoarseCutStillFollowsTheSurface) {
  // Cut polylines arrive with their points on the surface but chords through it (simulation-mesh
  // spacing). Here a meridian of a small sphere (r = 8 mm) given by 3 points 60° apart: its chords
  // run 1.07 mm below the surface, where a prism spanning the chord would open the wall ~1.2 mm
  // wide. The gap must stay 0.3 mm at the wall all along the arc.
  const double r = 8;
  const Mesh sphere = shapes::icosphere(5, r);
  auto on_meridian = [&](double lat_deg, double lateral_mm, double out_mm) {
    const double lat = lat_deg * std::numbers::pi / 180;
    const Vec3 p(std::cos(lat), 0, std::sin(lat));
    const Vec3 east(0, 1, 0);
    const Vec3 q = (r + out_mm) * p + lateral_mm * east;
    return Vec3((r + out_mm) * q.normalized());
  };
  const std::vector<std::vector<Vec3>> cuts{{on_meridian(-60, 0, 0), on_meridian(0, 0, 0), on_meridian(60, 0, 0)}};
  const MoldSolid mold = build_mold_solid(sphere, cuts, no_vents());
  expect_clean_solid(mold.solid);
  const SpatialIndex solid(mold.solid);
  for (const double lat : {-45.0, -30.0, -15.0, 15.0, 30.0, 45.0}) {
    EXPECT_FALSE(solid.contains(on_meridian(lat, 0, 0.05))) << lat << "°: the gap is open";
    EXPECT_TRUE(solid.contains(on_meridian(lat, 0.4, 0.05))) << lat << "°: wall 0.4 mm beside the cut";
    EXPECT_TRUE(solid.contains(on_meridian(lat, -0.4, 0.05))) << lat << "°: wall 0.4 mm beside the cut";
  }
  EXPECT_LE(mold.stats.inner_surface_hausdorff_mm, 0.05);
}

TEST(MoldSolid, EquatorCutOpensTheShellAlongTheGap) {
  const double r = 30, t = 2.5;
  const Mesh sphere = shapes::icosphere(4, r);
  const auto cuts = equator_cut(sphere);
  ASSERT_EQ(cuts.size(), 1u);
  MoldOptions options = no_vents();
  const auto t0 = std::chrono::steady_clock::now();
  const MoldSolid mold = build_mold_solid(sphere, cuts, options);
  std::printf("[timing] equator cut: %.2f s (offset %.2f s, cuts %.2f s), %d pieces\n",
              seconds_since(t0), mold.stats.seconds_offset, mold.stats.seconds_cuts,
              mold.stats.cut_pieces);
  dump(mold.solid, "equator");
  expect_clean_solid(mold.solid);
  // A closed cut around the whole shell splits the mold into two halves.
  EXPECT_EQ(mesh_info(mold.solid).components, 2);
  const SpatialIndex solid(mold.solid);
  for (int k = 0; k < 16; ++k) {
    const double phi = 2 * std::numbers::pi * (k + 0.37) / 16;
    const Vec3 dir(std::cos(phi), std::sin(phi), 0);
    // In the gap: just outside the cavity wall, half-way through and at the outer surface.
    EXPECT_FALSE(solid.contains((r + 0.05) * dir));
    EXPECT_FALSE(solid.contains((r + 0.5 * t) * dir));
    EXPECT_FALSE(solid.contains((r + t - 0.1) * dir));
    // Beside the gap (0.3 mm wide at the inner surface, widening by 30°) the material is there.
    const double lat = 0.4 / r;  // 0.4 mm above the equator on the cavity wall
    EXPECT_TRUE(solid.contains(
        (r + 0.05) * Vec3(std::cos(lat) * dir.x(), std::cos(lat) * dir.y(), std::sin(lat))));
    const double far = 10 * std::numbers::pi / 180;
    EXPECT_TRUE(solid.contains((r + 0.5 * t) * Vec3(std::cos(far) * dir.x(),
                                                    std::cos(far) * dir.y(), std::sin(far))));
  }
  // The removed volume is the V ring through the shell: ∫ (gap + 2 s tan 15°)·2π(r + s) ds over
  // s ∈ [0, t] (the walls are planes through the equator's tangent, nearly radial).
  const double tan_half = std::tan(15 * std::numbers::pi / 180);
  double removed = 0;
  const int n = 1000;
  for (int i = 0; i < n; ++i) {
    const double s = (i + 0.5) * t / n;
    removed += (0.3 + 2 * s * tan_half) * 2 * std::numbers::pi * (r + s) * t / n;
  }
  const MoldSolid uncut = build_mold_solid(sphere, {}, options);
  EXPECT_NEAR((uncut.stats.mold_volume_ml - mold.stats.mold_volume_ml) * 1000, removed,
              0.1 * removed);
  expect_inscribed_outer_volume(uncut, sphere, r, t);
  EXPECT_LE(mold.stats.inner_surface_hausdorff_mm, 0.05);
}

TEST(MoldSolid, OpenCutAndCrossingCutsStayClean) {
  // A half-meridian (open, ends inside the shell) crossing the equator loop.
  const double r = 30;
  const Mesh sphere = shapes::icosphere(4, r);
  auto cuts = equator_cut(sphere);
  for (const Polyline3& loop : slice_plane(sphere, Vec3::Zero(), Vec3::UnitY())) {
    std::vector<Vec3> half;
    for (const Vec3& p : loop.points)
      if (p.x() > 5) half.push_back(p);
    // slice_plane starts anywhere on the loop: order the half by angle to keep it one chain.
    std::sort(half.begin(), half.end(),
              [](const Vec3& a, const Vec3& b) { return std::atan2(a.z(), a.x()) < std::atan2(b.z(), b.x()); });
    cuts.push_back(half);
  }
  const MoldSolid mold = build_mold_solid(sphere, cuts, no_vents());
  dump(mold.solid, "crossing");
  expect_clean_solid(mold.solid);
  const SpatialIndex solid(mold.solid);
  EXPECT_FALSE(solid.contains(Vec3(r + 1, 0, 0)));                 // where the cuts cross
  EXPECT_FALSE(solid.contains((r + 1) * Vec3(1, 0, 1).normalized())); // on the meridian
  EXPECT_TRUE(solid.contains((r + 1) * Vec3(-1, 0, 1).normalized()));  // not cut there
}

TEST(MoldSolid, CutsMeetingEndToEndOnATorusStayClean) {
  // The cut layout arrives as polylines between junctions. Here the inner equator of a torus comes
  // as two halves meeting end to end at both ends (5.6° apart, as a layout's neighbouring border
  // polylines do), and a third polyline, up the tube, starts at one of those junctions. Their end
  // sections there used to cross right at the cavity wall in the same way whatever the cutters'
  // shift, and every retry of the boolean came out self-intersecting (a torus mold of the CLI
  // failed so). The mold must be clean and open along all three.
  const double big = 36, small = 14;
  const int nu = 64, nv = 32;
  const Mesh torus = shapes::torus(big, small, nu, nv);
  auto ring = [&](int i) {  // inner equator vertex i (v = π)
    const double u = 2 * std::numbers::pi * i / nu;
    return Vec3((big - small) * std::cos(u), (big - small) * std::sin(u), 0);
  };
  auto tube = [&](int j) {  // tube circle at u = 0, v = π + 2π j / nv
    const double v = std::numbers::pi + 2 * std::numbers::pi * j / nv;
    return Vec3(big + small * std::cos(v), 0, small * std::sin(v));
  };
  std::vector<Vec3> first, second, up;
  for (int i = 0; i <= nu / 2; ++i) first.push_back(ring(i));
  for (int i = nu / 2; i <= nu; ++i) second.push_back(ring(i % nu));
  for (int j = 0; j <= nv / 4; ++j) up.push_back(tube(j));  // from ring(0) to the top of the tube
  const MoldSolid mold = build_mold_solid(torus, {first, second, up}, no_vents());
  dump(mold.solid, "torus-junctions");
  expect_clean_solid(mold.solid);
  const SpatialIndex solid(mold.solid);
  const double t = 2.5;
  for (int i : {3, 17, 31, 33, 47, 63}) {  // the gap is open all around the inner equator
    const double u = 2 * std::numbers::pi * (i + 0.5) / nu;
    EXPECT_FALSE(solid.contains((big - small - 0.5 * t) * Vec3(std::cos(u), std::sin(u), 0))) << i;
    const Vec3 beside = (big - small - 0.05) * Vec3(std::cos(u), std::sin(u), 0) + Vec3(0, 0, 0.5);
    EXPECT_TRUE(solid.contains(beside)) << i << ": wall beside the cut";
  }
  for (int j : {1, 4, 7}) {  // and up the tube
    const double v = std::numbers::pi + 2 * std::numbers::pi * (j + 0.5) / nv;
    EXPECT_FALSE(solid.contains(Vec3(big + (small + 0.5 * t) * std::cos(v), 0, (small + 0.5 * t) * std::sin(v)))) << j;
  }
  EXPECT_LE(mold.stats.inner_surface_hausdorff_mm, 0.05);
}

void expect_channels_open(const MoldSolid& mold, const Mesh& object) {
  const SpatialIndex solid(mold.solid), cavity(object), outer(mold.outer);
  for (const VentChannel& ch : mold.channels) {
    EXPECT_TRUE(cavity.contains(ch.bottom));  // starts in the cavity
    EXPECT_FALSE(outer.contains(ch.top));     // ends outside the outer surface
    // Along the axis, through the shell, there is no material: the cavity reaches the outside.
    const Vec3 axis = ch.top - ch.bottom;
    for (int i = 1; i < 40; ++i) {
      const Vec3 p = ch.bottom + (i / 40.0) * axis;
      EXPECT_FALSE(solid.contains(p)) << "channel blocked at " << p.transpose();
    }
  }
}

TEST(MoldSolid, SphereGetsOnePourHoleThatReachesTheCavity) {
  const double r = 30, t = 2.5;
  const Mesh sphere = shapes::icosphere(4, r);
  const MoldSolid mold = build_mold_solid(sphere, {}, MoldOptions{});
  dump(mold.solid, "sphere-vents");
  dump(mold.solid_in_casting_orientation(), "sphere-vents-casting");
  expect_clean_solid(mold.solid);
  ASSERT_EQ(mold.channels.size(), 1u);
  EXPECT_EQ(mold.stats.air_vents, 1);
  EXPECT_TRUE(mold.channels[0].pour_hole);
  EXPECT_DOUBLE_EQ(mold.channels[0].diameter_mm, 6.0);
  // All directions tie at one maximum; the tie goes to the one nearest +z.
  EXPECT_EQ(mold.plan.direction, 0);
  EXPECT_LT((mold.casting_rotation * mold.plan.up - Vec3::UnitZ()).norm(), 1e-12);
  const Vec3 top = mold.channels[0].top, bottom = mold.channels[0].bottom;
  EXPECT_LT(bottom.norm(), r);
  EXPECT_GT(top.norm(), r + t);
  expect_channels_open(mold, sphere);
  // One hole joins the outer shell and the cavity into one component of genus 0.
  const MeshInfo info = mesh_info(mold.solid);
  EXPECT_EQ(info.components, 1);
  ASSERT_TRUE(info.genus.has_value());
  EXPECT_EQ(*info.genus, 0);
  // In casting orientation the pour hole is vertical and opens above the mold.
  const Mesh cast = mold.solid_in_casting_orientation();
  const Vec3 axis = mold.casting_rotation * (top - bottom);
  EXPECT_GT(axis.normalized().z(), 1 - 1e-12);
  EXPECT_GT((mold.casting_rotation * top).z(), bounding_box(cast).max.z());
}

TEST(MoldSolid, TwoBumpsUpGetAVentAndThePourHole) {
  Mesh m = shapes::icosphere(4, 1.0);
  const double s = std::sin(40 * std::numbers::pi / 180), c = std::cos(40 * std::numbers::pi / 180);
  const Vec3 b1(s, 0, c), b2(-s, 0, c);
  for (Vec3& p : m.positions) {
    const Vec3 u = p.normalized();
    p = 30 * (1 + 0.8 * (std::exp(-(u - b1).squaredNorm() / 0.15) +
                         std::exp(-(u - b2).squaredNorm() / 0.15))) * u;
  }
  MoldOptions options;
  options.vents.up = Vec3::UnitZ();  // both bump tops trap air
  options.vents.shaking_angle_deg = 0;
  const MoldSolid mold = build_mold_solid(m, {}, options);
  dump(mold.solid, "bumps");
  expect_clean_solid(mold.solid);
  ASSERT_EQ(mold.channels.size(), 2u);
  EXPECT_EQ(mold.stats.air_vents, 2);
  EXPECT_NE(mold.channels[0].pour_hole, mold.channels[1].pour_hole);
  for (const VentChannel& ch : mold.channels) {
    EXPECT_DOUBLE_EQ(ch.diameter_mm, ch.pour_hole ? 6.0 : 1.5);
    EXPECT_GT((ch.top - ch.bottom).normalized().z(), 1 - 1e-12);  // straight up: nothing above
  }
  EXPECT_EQ(mold.stats.blocked_vents, 0);
  expect_channels_open(mold, m);
  EXPECT_LE(mold.stats.inner_surface_hausdorff_mm, 0.05);
}

TEST(MoldSolid, VentUnderARoofTiltsPastIt) {
  // A sphere (r 10) with a 4 mm block 5 mm above its top: straight up, the vent would pierce the
  // block's cavity; tilted it passes beside it.
  Mesh object = shapes::icosphere(4, 10);
  Mesh roof = shapes::cube(4, 4);
  transform(roof, Eigen::Matrix3d::Identity(), Vec3(-2, -2, 15));
  append(object, roof);
  MoldOptions options;
  options.vents.up = Vec3::UnitZ();
  options.pour_diameter_mm = 3;  // on the block's 4 mm top face
  const MoldSolid mold = build_mold_solid(object, {}, options);
  dump(mold.solid, "roof");
  expect_clean_solid(mold.solid);
  ASSERT_EQ(mold.channels.size(), 2u);  // the sphere's top and the block's top face
  EXPECT_EQ(mold.stats.blocked_vents, 0);
  bool tilted = false;
  for (const VentChannel& ch : mold.channels) {
    if (ch.pour_hole) {
      EXPECT_GT(ch.bottom.z(), 15);  // the block is the highest: the pour hole is on it
      continue;
    }
    tilted = (ch.top - ch.bottom).normalized().z() < std::cos(10 * std::numbers::pi / 180);
  }
  EXPECT_TRUE(tilted);
  expect_channels_open(mold, object);
  // The block's cavity wall is intact (only the pour hole opens it).
  EXPECT_LE(mold.stats.inner_surface_hausdorff_mm, 0.05);
  const SpatialIndex solid(mold.solid);
  EXPECT_TRUE(solid.contains(Vec3(0, 0, 14.9)));  // the block's underside wall
}

TEST(MoldSolid, CutStopsShortOfANeighbouringPart) {
  // Two spheres 2 mm apart (shells merge between them); a cut around the left one's equator must
  // not run into the right one's cavity: blind there, open on the far side.
  Mesh left = shapes::icosphere(4, 30), right = shapes::icosphere(4, 30);
  transform(left, Eigen::Matrix3d::Identity(), Vec3(-31, 0, 0));
  transform(right, Eigen::Matrix3d::Identity(), Vec3(31, 0, 0));
  auto cuts = equator_cut(left);
  Mesh object = left;
  append(object, right);
  const MoldSolid mold = build_mold_solid(object, cuts, no_vents());
  dump(mold.solid, "pinched");
  expect_clean_solid(mold.solid);
  EXPECT_GT(mold.stats.blind_cut_sections, 0);
  EXPECT_LE(mold.stats.inner_surface_hausdorff_mm, 0.05);
  const SpatialIndex solid(mold.solid);
  EXPECT_TRUE(solid.contains(Vec3(0.8, 0, 0)));     // material left before the right cavity
  EXPECT_FALSE(solid.contains(Vec3(-62.25, 0, 0)));  // the far side is cut through
}

TEST(MoldSolid, CutPieceStopsShortOfAPartBulgingBetweenItsSections) {
  // A short cut on top of a big sphere (r = 30), 4 mm long, under a small sphere (r = 3, a
  // fingertip) whose lowest point is 1.5 mm above the cut's midpoint. Each end section stops
  // short of the small sphere (it is 2.26 mm above them), but the prism between them would
  // reach 1.56 mm high at mid-chord, into the small sphere's cavity wall.
  Mesh object = shapes::icosphere(5, 30);
  Mesh tip = shapes::icosphere(3, 3);
  transform(tip, Eigen::Matrix3d::Identity(), Vec3(0, 0, 34.5));
  append(object, tip);
  auto on_top = [](double y) { return Vec3(30 * Vec3(0, y, 30).normalized()); };
  const std::vector<std::vector<Vec3>> cuts{{on_top(-2), on_top(2)}};
  const MoldSolid mold = build_mold_solid(object, cuts, no_vents());
  dump(mold.solid, "fingertip");
  expect_clean_solid(mold.solid);
  EXPECT_GT(mold.stats.blind_cut_sections, 0);
  EXPECT_LE(mold.stats.inner_surface_hausdorff_mm, 0.05)
      << "at " << mold.stats.hausdorff_at.transpose();
  const SpatialIndex solid(mold.solid);
  EXPECT_TRUE(solid.contains(Vec3(0, 0, 31.4)));   // material left under the fingertip
  EXPECT_FALSE(solid.contains(Vec3(0, 0, 30.2)));  // the cut is open at the wall
}

// A block 20 × 20 × 10 mm with a slot 1.5 mm wide and 6 mm deep along y through its top: the
// profile (x, z) extruded from y = 0 to 20.
Mesh slotted_block() {
  const std::array<std::array<double, 2>, 8> profile{{{0, 0}, {20, 0}, {20, 10}, {10.75, 10},
                                                      {10.75, 4}, {9.25, 4}, {9.25, 10}, {0, 10}}};
  Mesh m;
  for (const double y : {0.0, 20.0})
    for (const auto& q : profile) m.positions.emplace_back(q[0], y, q[1]);
  // The profile's triangles, counter-clockwise in (x, z), which faces −y: the cap at y = 0.
  const std::array<Tri, 6> cap{{{0, 1, 4}, {1, 2, 3}, {1, 3, 4}, {0, 4, 5}, {0, 5, 6}, {0, 6, 7}}};
  for (const Tri& t : cap) {
    m.faces.push_back({t[0], t[1], t[2]});
    m.faces.push_back({t[0] + 8, t[2] + 8, t[1] + 8});
  }
  for (int i = 0; i < 8; ++i) {
    const int j = (i + 1) % 8;
    m.faces.push_back({i, j + 8, j});
    m.faces.push_back({i, i + 8, j + 8});
  }
  return m;
}

TEST(MoldSolid, CutUpANarrowSlotNarrowsToASlab) {
  // A cut along the bottom of the slot: the shell fills the slot, so the cut must rise 9 mm up
  // it. The V (30°) would reach the slot's walls; a slab as wide as the gap fits and opens the
  // shell all the way, leaving the walls' material beside it.
  const Mesh object = slotted_block();
  ASSERT_NEAR(signed_volume(object), 20 * (200 - 1.5 * 6), 1e-9);
  const std::vector<std::vector<Vec3>> cuts{{Vec3(10, 3, 4), Vec3(10, 10, 4), Vec3(10, 17, 4)}};
  const MoldSolid mold = build_mold_solid(object, cuts, no_vents());
  dump(mold.solid, "slot");
  expect_clean_solid(mold.solid);
  EXPECT_GT(mold.stats.slab_cut_sections, 0);
  EXPECT_LE(mold.stats.inner_surface_hausdorff_mm, 0.05);
  const SpatialIndex solid(mold.solid);
  for (const double z : {4.1, 7.0, 9.9, 11.0}) {
    EXPECT_FALSE(solid.contains(Vec3(10, 10, z))) << "z " << z << ": the cut is open";
    EXPECT_TRUE(solid.contains(Vec3(9.35, 10, z))) << "z " << z << ": material beside the slab";
    EXPECT_TRUE(solid.contains(Vec3(10.65, 10, z))) << "z " << z << ": material beside the slab";
  }
}

// The outputs are byte-identical for the same input (docs/ARCHITECTURE.md, Conventions). Two
// sources of run-to-run variation are removed: the outer surface comes from Mesh_3 (CGAL's older
// Surface_mesher ordered its refinement queues by address, CGAL #6240), and the corefinement's
// vertex order, which varies, is made canonical. A torus with its two cuts and its vent, built
// twice in one process (different heap layouts).
TEST(MoldSolid, SameInputSameSolid) {
  const Mesh torus = shapes::torus(30, 12, 48, 24);
  std::vector<std::vector<Vec3>> cuts;
  for (const Polyline3& loop : slice_plane(torus, Vec3::Zero(), Vec3::UnitY())) {
    std::vector<Vec3> pts = loop.points;
    pts.push_back(pts.front());
    cuts.push_back(pts);
  }
  const MoldSolid first = build_mold_solid(torus, cuts);
  const MoldSolid second = build_mold_solid(torus, cuts);
  EXPECT_EQ(first.outer.positions, second.outer.positions);
  EXPECT_EQ(first.outer.faces, second.outer.faces);
  EXPECT_EQ(first.solid.positions, second.solid.positions);
  EXPECT_EQ(first.solid.faces, second.solid.faces);
}

TEST(MoldSolid, BadInputIsRejected) {
  Mesh open = shapes::cylinder(5, 10, 16, 2, false);
  EXPECT_THROW(build_mold_solid(open, {}), InputError);
  Mesh inside_out = shapes::icosphere(2, 10);
  for (Tri& f : inside_out.faces) std::swap(f[1], f[2]);
  EXPECT_THROW(build_mold_solid(inside_out, {}), InputError);
  MoldOptions bad;
  bad.thickness_mm = -1;
  EXPECT_THROW(build_mold_solid(shapes::icosphere(2, 10), {}, bad), InputError);
  bad = MoldOptions{};
  bad.cut_gap_mm = 3;
  EXPECT_THROW(build_mold_solid(shapes::icosphere(2, 10), {}, bad), InputError);
}

TEST(MoldSolid, BunnyTiming) {
#ifdef __SANITIZE_ADDRESS__
  GTEST_SKIP() << "a timing run of ~20 s in Release; minutes under the sanitizers";
#endif
  const Mesh bunny = fabkit::testing::load_model_scaled("bunny00", 100);
  // A cut: the bunny's cross-section loops at mid height.
  const BBox box = bounding_box(bunny);
  std::vector<std::vector<Vec3>> cuts;
  for (const Polyline3& loop : slice_plane(bunny, 0.5 * (box.min + box.max), Vec3::UnitZ())) {
    if (!loop.closed) continue;
    std::vector<Vec3> pts = loop.points;
    pts.push_back(pts.front());
    cuts.push_back(pts);
  }
  const auto t0 = std::chrono::steady_clock::now();
  const MoldSolid mold = build_mold_solid(bunny, cuts, MoldOptions{});
  std::printf("[timing] bunny %d faces, %zu cut loops: %.2f s (offset %.2f s, cuts+vents %.2f s); "
              "outer %d faces, solid %d faces, %d pieces, %d vents, cast %.1f ml, mold %.1f ml, "
              "inner hausdorff %.4f mm\n",
              bunny.num_faces(), cuts.size(), seconds_since(t0), mold.stats.seconds_offset,
              mold.stats.seconds_cuts, mold.stats.outer_faces, mold.solid.num_faces(),
              mold.stats.cut_pieces, mold.stats.air_vents, mold.stats.cast_volume_ml,
              mold.stats.mold_volume_ml, mold.stats.inner_surface_hausdorff_mm);
  dump(mold.solid, "bunny");
  expect_clean_solid(mold.solid);
  EXPECT_LE(mold.stats.inner_surface_hausdorff_mm, 0.05);
  expect_channels_open(mold, bunny);
}

}  // namespace
}  // namespace fabkit::flexmold
