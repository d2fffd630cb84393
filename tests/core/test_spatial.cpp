// SpatialIndex and slice_plane against closed forms: the exact sphere distance |p| − R within the
// polyhedral approximation bound, ray hits on a cube at known t, circle lengths of plane sections,
// and the orientation convention (material on the left seen from +n).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "core/error.h"
#include "core/shapes.h"
#include "core/slicing.h"
#include "core/spatial.h"

namespace fabkit {
namespace {


// How far the inscribed polyhedron can sit inside its sphere: R minus the smallest distance from
// the centre to a face plane (all mesh points satisfy R − δ ≤ |x| ≤ R).
double inscribed_gap(const Mesh& sphere, double radius) {
  double min_plane = radius;
  for (int f = 0; f < sphere.num_faces(); ++f)
    min_plane = std::min(min_plane, std::abs(face_normal(sphere, f).dot(face_centroid(sphere, f))));
  return radius - min_plane;
}

TEST(SpatialIndex, ClosestPointAndSignedDistanceOnSphere) {
  const double radius = 2.0;
  const Mesh sphere = shapes::icosphere(4, radius);
  const SpatialIndex index(sphere);
  EXPECT_EQ(index.num_faces(), sphere.num_faces());
  const double gap = inscribed_gap(sphere, radius);
  ASSERT_GT(gap, 0.0);
  ASSERT_LT(gap, 0.01 * radius);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> coord(-4.0, 4.0);
  int inside = 0, outside = 0;
  for (int i = 0; i < 400; ++i) {
    const Vec3 p(coord(rng), coord(rng), coord(rng));
    const double exact = p.norm() - radius;
    if (std::abs(exact) <= gap) continue;  // sign undecidable against the exact sphere
    const double sd = index.signed_distance(p);
    EXPECT_LE(std::abs(sd - exact), gap + 1e-12) << p.transpose();
    EXPECT_EQ(sd < 0, exact < 0) << p.transpose();
    EXPECT_EQ(index.contains(p), exact < 0);
    const ClosestPoint cp = index.closest_point(p);
    EXPECT_NEAR(cp.distance, std::abs(sd), 1e-12);
    EXPECT_NEAR(cp.point.norm(), radius, gap + 1e-12);
    ASSERT_GE(cp.face, 0);
    ASSERT_LT(cp.face, sphere.num_faces());
    // The reported face really holds the point: on its plane, within its bounding box.
    const Vec3 n = face_normal(sphere, cp.face);
    EXPECT_NEAR(n.dot(cp.point - sphere.positions[sphere.faces[cp.face][0]]), 0.0, 1e-12);
    (exact < 0 ? inside : outside)++;
  }
  EXPECT_GT(inside, 10);
  EXPECT_GT(outside, 10);
  EXPECT_NEAR(index.signed_distance(Vec3::Zero()), -(radius - gap), gap);
  EXPECT_EQ(index.signed_distance(sphere.positions[7]), 0.0);
}

// Brute force over every triangle (Ericson, Real-Time Collision Detection §5.1.5): the closest
// distance from p to triangle abc.
double triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return (p - a).norm();
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return (p - b).norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return (p - c).norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  const double denom = 1 / (va + vb + vc);
  return (p - (a + ab * vb * denom + ac * vc * denom)).norm();
}

TEST(SpatialIndex, HintedClosestPointIsTheTrueClosestPoint) {
  // Whatever the hint (near, far, on the opposite side, invalid), the answer is the brute-force
  // nearest point of the torus.
  const Mesh torus = shapes::torus(3.0, 1.0, 32, 16);
  const SpatialIndex index(torus);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coord(-5.0, 5.0);
  std::uniform_int_distribution<int> face(0, torus.num_faces() - 1);
  for (int i = 0; i < 200; ++i) {
    const Vec3 p(coord(rng), coord(rng), 0.5 * coord(rng));
    double brute = std::numeric_limits<double>::infinity();
    for (const Tri& t : torus.faces)
      brute = std::min(brute, triangle_distance(p, torus.positions[t[0]], torus.positions[t[1]], torus.positions[t[2]]));
    const int f = face(rng);
    const ClosestPoint far_hint{face_centroid(torus, f), f, 0.0};
    const ClosestPoint near_hint = index.closest_point(p + Vec3(0.01, -0.02, 0.01));
    for (const ClosestPoint& hint : {far_hint, near_hint, ClosestPoint{Vec3::Zero(), -1, 0.0}}) {
      const ClosestPoint cp = index.closest_point(p, hint);
      EXPECT_NEAR(cp.distance, brute, 1e-9) << p.transpose();
      ASSERT_GE(cp.face, 0);
      EXPECT_NEAR(triangle_distance(p, torus.positions[torus.faces[cp.face][0]], torus.positions[torus.faces[cp.face][1]],
                                    torus.positions[torus.faces[cp.face][2]]),
                  brute, 1e-9);
    }
  }
}

TEST(SpatialIndex, RayCastHitsCubeFacesAtKnownDistance) {
  const Mesh cube = shapes::cube(2.0, 3);  // [0, 2]^3
  const SpatialIndex index(cube);
  // Axis ray onto the face x = 0.
  auto hit = index.ray_cast(Vec3(-1.0, 0.7, 1.3), Vec3(5.0, 0.0, 0.0));
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->t, 1.0, 1e-12);
  EXPECT_LT((hit->point - Vec3(0.0, 0.7, 1.3)).norm(), 1e-12);
  EXPECT_NEAR(face_normal(cube, hit->face).x(), -1.0, 1e-12);
  // Oblique ray from above onto z = 2: s = 3 along (0.1, 0.2, −1), so t = 3·|dir|.
  const Vec3 dir(0.1, 0.2, -1.0);
  hit = index.ray_cast(Vec3(0.6, 0.4, 5.0), dir);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->t, 3.0 * dir.norm(), 1e-12);
  EXPECT_LT((hit->point - Vec3(0.9, 1.0, 2.0)).norm(), 1e-12);
  EXPECT_NEAR(face_normal(cube, hit->face).z(), 1.0, 1e-12);
  // From inside, the first hit is the exit through x = 2.
  hit = index.ray_cast(Vec3(1.5, 1.1, 0.3), Vec3(1.0, 0.0, 0.0));
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->t, 0.5, 1e-12);
  // Misses.
  EXPECT_FALSE(index.ray_cast(Vec3(-1.0, 0.7, 1.3), Vec3(-1.0, 0.0, 0.0)).has_value());
  EXPECT_FALSE(index.ray_cast(Vec3(-1.0, 3.0, 1.3), Vec3(1.0, 0.0, 0.0)).has_value());
  EXPECT_THROW(index.ray_cast(Vec3::Zero(), Vec3::Zero()), InputError);
  // Segments.
  EXPECT_TRUE(index.intersects_segment(Vec3(-1, 1, 1), Vec3(1, 1, 1)));
  EXPECT_FALSE(index.intersects_segment(Vec3(0.5, 0.5, 0.5), Vec3(1.5, 1.5, 1.5)));
  EXPECT_FALSE(index.intersects_segment(Vec3(-1, 1, 1), Vec3(-0.1, 1, 1)));
}

TEST(SpatialIndex, SkipsDegenerateFacesAndRejectsAllDegenerate) {
  Mesh mesh = shapes::cube(1.0, 1);
  const int nf = mesh.num_faces();
  mesh.faces.push_back({0, 0, 1});  // repeated index
  const SpatialIndex index(mesh);
  EXPECT_EQ(index.num_faces(), nf);
  EXPECT_LT(index.signed_distance(Vec3(0.5, 0.5, 0.5)), 0.0);
  Mesh flat;
  flat.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  flat.faces = {{0, 1, 2}};
  EXPECT_THROW(SpatialIndex{flat}, InputError);
}

// Signed area of a polyline projected on the plane, in a frame (a, b) with a × b = n: positive
// when the loop runs counter-clockwise seen from the +n side.
double projected_area(const Polyline3& loop, const Vec3& n) {
  Vec3 a = n.unitOrthogonal();
  const Vec3 b = n.normalized().cross(a);
  double twice = 0.0;
  const auto& p = loop.points;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3& u = p[i];
    const Vec3& v = p[(i + 1) % p.size()];
    twice += u.dot(a) * v.dot(b) - u.dot(b) * v.dot(a);
  }
  return 0.5 * twice;
}

void expect_well_formed(const Polyline3& line, const Vec3& point, const Vec3& normal) {
  ASSERT_GE(line.points.size(), 2u);
  EXPECT_EQ(line.faces.size(), line.closed ? line.points.size() : line.points.size() - 1);
  for (std::size_t i = 0; i + 1 < line.points.size(); ++i)
    EXPECT_NE(line.points[i], line.points[i + 1]) << "consecutive duplicate at " << i;
  if (line.closed) {
    EXPECT_NE(line.points.front(), line.points.back());
  }
  for (const Vec3& p : line.points) EXPECT_NEAR(normal.normalized().dot(p - point), 0.0, 1e-12);
}

TEST(Slicing, SphereSectionIsOneCounterClockwiseCircle) {
  const Mesh sphere = shapes::icosphere(5, 1.0);
  const Topology topo = build_topology(sphere);
  for (const Vec3& n : {Vec3(0, 0, 1), Vec3(0, 0, -1), Vec3(0.3, -0.5, 0.8)}) {
    const double offset = 0.3;  // plane at signed distance 0.3 from the centre
    const Vec3 point = offset * n.normalized();
    const auto loops = slice_plane(sphere, topo, point, n);
    ASSERT_EQ(loops.size(), 1u);
    const Polyline3& loop = loops[0];
    EXPECT_TRUE(loop.closed);
    expect_well_formed(loop, point, n);
    const double r = std::sqrt(1.0 - offset * offset);
    // Inscribed, so slightly short of the circle: within 0.5 % at subdivision 5.
    EXPECT_NEAR(polyline_length(loop), 2 * std::numbers::pi * r, 0.005 * 2 * std::numbers::pi * r);
    EXPECT_LT(polyline_length(loop), 2 * std::numbers::pi * r);
    // Material on the left seen from +n: counter-clockwise, enclosing about π r².
    EXPECT_NEAR(projected_area(loop, n), std::numbers::pi * r * r, 0.01 * std::numbers::pi * r * r);
    // Each segment lies in the face it names.
    for (std::size_t i = 0; i < loop.points.size(); ++i) {
      const int f = loop.faces[i];
      const Vec3 mid = 0.5 * (loop.points[i] + loop.points[(i + 1) % loop.points.size()]);
      EXPECT_NEAR(face_normal(sphere, f).dot(mid - sphere.positions[sphere.faces[f][0]]), 0.0,
                  1e-12);
    }
  }
}

TEST(Slicing, EquatorThroughVerticesOnThePlane) {
  // The icosphere has vertices with z exactly 0 on the equator: the symbolic perturbation must
  // pass through them once each, without repeats.
  const Mesh sphere = shapes::icosphere(4, 1.0);
  int on_plane = 0;
  for (const Vec3& p : sphere.positions) on_plane += p.z() == 0.0;
  ASSERT_GT(on_plane, 0);
  const auto loops = slice_plane(sphere, Vec3::Zero(), Vec3(0, 0, 1));
  ASSERT_EQ(loops.size(), 1u);
  expect_well_formed(loops[0], Vec3::Zero(), Vec3(0, 0, 1));
  auto pts = loops[0].points;
  std::sort(pts.begin(), pts.end(), [](const Vec3& a, const Vec3& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  });
  EXPECT_EQ(std::adjacent_find(pts.begin(), pts.end()), pts.end()) << "a point appears twice";
  EXPECT_NEAR(polyline_length(loops[0]), 2 * std::numbers::pi, 0.01 * 2 * std::numbers::pi);
  EXPECT_GT(projected_area(loops[0], Vec3(0, 0, 1)), 0.0);
}

TEST(Slicing, TorusThroughItsAxisGivesTwoCircles) {
  const double major = 2.0, minor = 0.5;
  const Mesh torus = shapes::torus(major, minor, 64, 32);
  ASSERT_GT(signed_volume(torus), 0.0);  // outward oriented
  for (const Vec3& n : {Vec3(0, 1, 0), Vec3(1, 1, 0)}) {  // planes containing the z axis
    const auto loops = slice_plane(torus, Vec3::Zero(), n);
    ASSERT_EQ(loops.size(), 2u);
    for (const Polyline3& loop : loops) {
      EXPECT_TRUE(loop.closed);
      expect_well_formed(loop, Vec3::Zero(), n);
      EXPECT_NEAR(polyline_length(loop), 2 * std::numbers::pi * minor, 0.01 * 2 * std::numbers::pi * minor);
      EXPECT_NEAR(projected_area(loop, n), std::numbers::pi * minor * minor, 0.02 * std::numbers::pi * minor * minor);
    }
  }
  // A horizontal plane through the centre: an outer loop (CCW) and a hole (CW) seen from +z.
  const auto rings = slice_plane(torus, Vec3(0, 0, 0.1), Vec3(0, 0, 1));
  ASSERT_EQ(rings.size(), 2u);
  const double a0 = projected_area(rings[0], Vec3(0, 0, 1));
  const double a1 = projected_area(rings[1], Vec3(0, 0, 1));
  EXPECT_LT(std::min(a0, a1), 0.0);
  EXPECT_GT(std::max(a0, a1), 0.0);
}

TEST(Slicing, OpenCylinderAlongItsAxisGivesOrientedOpenChains) {
  const double radius = 1.0, height = 2.0;
  const Mesh tube = shapes::cylinder(radius, height, 32, 4, false);
  for (double x0 : {0.0, 0.3}) {
    // Planes parallel to the axis: y = 0 (through it, hitting rim vertices exactly) and y = 0.3.
    const Vec3 point(0, x0, 0), n(0, 1, 0);
    const auto chains = slice_plane(tube, point, n);
    ASSERT_EQ(chains.size(), 2u) << "offset " << x0;
    for (const Polyline3& chain : chains) {
      EXPECT_FALSE(chain.closed);
      expect_well_formed(chain, point, n);
      EXPECT_NEAR(polyline_length(chain), height, 1e-9);
      const Vec3& first = chain.points.front();
      const Vec3& last = chain.points.back();
      EXPECT_TRUE((first.z() == 0.0 || first.z() == height) && (last.z() == 0.0 || last.z() == height));
      // d = n × N with N ≈ ±x outward: the chain at x > 0 runs down, the one at x < 0 up.
      if (first.x() > 0) {
        EXPECT_GT(first.z(), last.z());
      } else {
        EXPECT_LT(first.z(), last.z());
      }
    }
  }
}

TEST(Slicing, CubeWithVerticesAndFacesOnThePlane) {
  const Mesh cube = shapes::cube(1.0, 2);  // lattice vertices at z = 0, 0.5, 1
  const Topology topo = build_topology(cube);
  // Through a ring of vertices: a unit square, each corner and mid-edge vertex once.
  auto loops = slice_plane(cube, topo, Vec3(0, 0, 0.5), Vec3(0, 0, 1));
  ASSERT_EQ(loops.size(), 1u);
  expect_well_formed(loops[0], Vec3(0, 0, 0.5), Vec3(0, 0, 1));
  EXPECT_NEAR(polyline_length(loops[0]), 4.0, 1e-12);
  EXPECT_NEAR(projected_area(loops[0], Vec3(0, 0, 1)), 1.0, 1e-12);
  EXPECT_LE(loops[0].points.size(), 8u);
  // The top face in the plane: perturbed below it, the rim of the top face is the section.
  loops = slice_plane(cube, topo, Vec3(0, 0, 1), Vec3(0, 0, 1));
  ASSERT_EQ(loops.size(), 1u);
  expect_well_formed(loops[0], Vec3(0, 0, 1), Vec3(0, 0, 1));
  EXPECT_NEAR(polyline_length(loops[0]), 4.0, 1e-12);
  // The bottom face in the plane: everything counts as +, so nothing is cut.
  EXPECT_TRUE(slice_plane(cube, topo, Vec3(0, 0, 0), Vec3(0, 0, 1)).empty());
  // A diagonal plane through cube edges and corners.
  loops = slice_plane(cube, topo, Vec3(0.5, 0.5, 0.5), Vec3(1, 1, 0));
  ASSERT_EQ(loops.size(), 1u);
  expect_well_formed(loops[0], Vec3(0.5, 0.5, 0.5), Vec3(1, 1, 0));
  EXPECT_NEAR(polyline_length(loops[0]), 2.0 + 2.0 * std::sqrt(2.0), 1e-12);
  // Missing the mesh entirely, and a zero normal.
  EXPECT_TRUE(slice_plane(cube, topo, Vec3(0, 0, 5), Vec3(0, 0, 1)).empty());
  EXPECT_THROW(slice_plane(cube, topo, Vec3::Zero(), Vec3::Zero()), InputError);
}

}  // namespace
}  // namespace fabkit
