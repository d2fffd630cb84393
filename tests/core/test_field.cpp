// Curvature, cross fields, singularities and field files. Expected values come from geometry
// (principal curvatures of spheres and cylinders, Poincaré–Hopf, rotation equivariance), not
// from earlier runs of this code.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <set>
#include <string>

#include "core/error.h"
#include "core/field/cross_field.h"
#include "core/field/curvature.h"
#include "core/shapes.h"
#include "testing.h"

namespace fabkit {
namespace {


int euler_characteristic(const Mesh& mesh) {
  const Topology topo = build_topology(mesh);
  return mesh.num_vertices() - topo.num_edges() + mesh.num_faces();
}

int index_sum_quarters(const std::vector<Singularity>& s) {
  int sum = 0;
  for (const Singularity& x : s) sum += x.index_quarters;
  return sum;
}

// Angle between two tangent directions modulo the quarter turn of a cross, in [0, π/4].
double cross_angle(const Vec3& a, const Vec3& b) {
  const double t = std::atan2(a.cross(b).norm(), a.dot(b));  // [0, π]
  const double r = std::fmod(t, 0.5 * std::numbers::pi);
  return std::min(r, 0.5 * std::numbers::pi - r);
}


// A flat n x n grid in the z = 0 plane, interior vertices jittered in the plane by up to
// `amount` (in grid steps) so that it is irregular.
Mesh flat_grid(int n, unsigned seed, double amount = 0.3) {
  Mesh m;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-amount, amount);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const bool inner = i > 0 && j > 0 && i < n && j < n;
      m.positions.emplace_back(i + (inner ? jitter(rng) : 0.0), j + (inner ? jitter(rng) : 0.0),
                               0.0);
    }
  auto id = [&](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

Eigen::Matrix3d some_rotation() {
  return Eigen::Quaterniond(0.3, -0.5, 0.7, 0.4).normalized().toRotationMatrix();
}

// ---------------------------------------------------------------- curvature

TEST(Curvature, SphereIsUmbilicWithCurvatureOneOverRadius) {
  const double radius = 2.5;
  const Mesh m = shapes::icosphere(4, radius);
  const PrincipalCurvatures pc = face_principal_curvatures(m, build_topology(m));
  ASSERT_EQ(static_cast<int>(pc.kappa_max.size()), m.num_faces());
  for (int f = 0; f < m.num_faces(); ++f) {
    EXPECT_NEAR(pc.kappa_max[f] * radius, 1.0, 0.05) << "face " << f;
    EXPECT_NEAR(pc.kappa_min[f] * radius, 1.0, 0.05) << "face " << f;
    const Vec3 n = face_normal(m, f);
    EXPECT_NEAR(pc.max_direction[f].norm(), 1.0, 1e-12);
    EXPECT_NEAR(pc.max_direction[f].dot(n), 0.0, 1e-12);
    EXPECT_NEAR(pc.min_direction[f].dot(pc.max_direction[f]), 0.0, 1e-12);
  }
  const PrincipalCurvatures pv = vertex_principal_curvatures(m, build_topology(m));
  for (int v = 0; v < m.num_vertices(); ++v) {
    EXPECT_NEAR(pv.kappa_max[v] * radius, 1.0, 0.05) << "vertex " << v;
    EXPECT_NEAR(pv.kappa_min[v] * radius, 1.0, 0.05) << "vertex " << v;
  }
}

TEST(Curvature, InsideOutSphereIsNegative) {
  Mesh m = shapes::icosphere(3, 1.0);
  for (Tri& t : m.faces) std::swap(t[1], t[2]);
  const PrincipalCurvatures pc = face_principal_curvatures(m, build_topology(m));
  for (int f = 0; f < m.num_faces(); ++f) EXPECT_NEAR(pc.kappa_max[f], -1.0, 0.05);
}

TEST(Curvature, CylinderBendsAroundNotAlong) {
  const double radius = 1.5;
  for (bool capped : {false, true}) {
    const double height = 6.0;
    const Mesh m = shapes::cylinder(radius, height, 48, 24, capped);
    const PrincipalCurvatures pc = face_principal_curvatures(m, build_topology(m));
    int checked = 0;
    for (int f = 0; f < m.num_faces(); ++f) {
      const Vec3 c = face_centroid(m, f);
      if (std::abs(face_normal(m, f).z()) > 0.5) continue;  // cap
      if (capped && (c.z() < 0.2 * height || c.z() > 0.8 * height)) continue;
      ++checked;
      EXPECT_NEAR(pc.kappa_max[f] * radius, 1.0, 0.02) << "face " << f;
      EXPECT_NEAR(pc.kappa_min[f] * radius, 0.0, 0.02) << "face " << f;
      EXPECT_LT(std::abs(pc.max_direction[f].z()), 0.02) << "max direction is not circumferential";
      EXPECT_GT(std::abs(pc.min_direction[f].z()), 0.999) << "min direction is not axial";
    }
    EXPECT_GT(checked, 1000);
  }
}

TEST(Curvature, TorusMatchesAnalyticCurvatures) {
  // Meridians bend by 1/r; parallels by cos v / (R + r cos v), negative on the inner (saddle) side.
  const double big_r = 2.0, small_r = 0.7;
  const Mesh m = shapes::torus(big_r, small_r, 120, 48);
  const PrincipalCurvatures pc = face_principal_curvatures(m, build_topology(m));
  for (int f = 0; f < m.num_faces(); ++f) {
    const Vec3 c = face_centroid(m, f);
    const double v = std::atan2(c.z(), std::hypot(c.x(), c.y()) - big_r);
    const Vec3 parallel = Vec3(-c.y(), c.x(), 0.0).normalized();
    EXPECT_NEAR(pc.kappa_max[f] * small_r, 1.0, 0.03) << "face " << f;
    EXPECT_NEAR(pc.kappa_min[f], std::cos(v) / (big_r + small_r * std::cos(v)), 0.03)
        << "face " << f;
    EXPECT_LT(std::abs(pc.max_direction[f].dot(parallel)), 0.05) << "face " << f;
  }
}

TEST(Curvature, RejectsNonFiniteVertices) {
  Mesh m = shapes::icosphere(1);
  m.positions[3].x() = std::nan("");
  EXPECT_THROW(face_principal_curvatures(m, build_topology(m)), InputError);
}

// ---------------------------------------------------------------- Poincaré–Hopf

void expect_poincare_hopf(const Mesh& m, int chi, const CrossFieldOptions& options = {}) {
  ASSERT_EQ(euler_characteristic(m), chi) << "test mesh is not what it claims";
  const CrossField field = compute_cross_field(m, options);
  ASSERT_EQ(static_cast<int>(field.directions.size()), m.num_faces());
  EXPECT_EQ(index_sum_quarters(field.singularities), 4 * chi);
  for (const Singularity& s : field.singularities) EXPECT_NE(s.index_quarters, 0);
}

TEST(CrossField, PoincareHopfIcosphere) { expect_poincare_hopf(shapes::icosphere(3), 2); }
TEST(CrossField, PoincareHopfTorus) { expect_poincare_hopf(shapes::torus(2.0, 0.7, 48, 24), 0); }
TEST(CrossField, PoincareHopfGenusSlab) { expect_poincare_hopf(shapes::genus_slab(3, 2), -4); }
TEST(CrossField, PoincareHopfCube) { expect_poincare_hopf(shapes::cube(1.0, 4), 2); }
TEST(CrossField, PoincareHopfCappedCylinder) {
  expect_poincare_hopf(shapes::cylinder(1.0, 3.0, 32, 12, true), 2);
}

TEST(CrossField, PoincareHopfSmoothestFieldWithoutAlignment) {
  CrossFieldOptions options;
  options.alignment_weight = 0.0;
  expect_poincare_hopf(shapes::icosphere(3), 2, options);
  expect_poincare_hopf(shapes::genus_slab(2, 2), -2, options);
}

TEST(CrossField, PoincareHopfModels) {
  for (const auto& [name, chi] : {std::pair<std::string, int>{"knot1", 0}, {"eight", -2}}) {
    const Mesh m = testing::load_model(name);
    SCOPED_TRACE(name);
    expect_poincare_hopf(m, chi);
  }
}

// ---------------------------------------------------------------- alignment and symmetry

TEST(CrossField, CylinderFollowsAxisAndCircumference) {
  const double height = 4.0;
  for (bool capped : {false, true}) {
    SCOPED_TRACE(capped ? "capped" : "open");
    const Mesh m = shapes::cylinder(1.0, height, 40, 20, capped);
    const CrossField field = compute_cross_field(m);
    double worst = 0.0;
    for (int f = 0; f < m.num_faces(); ++f) {
      const Vec3 c = face_centroid(m, f);
      if (std::abs(face_normal(m, f).z()) > 0.5) continue;  // cap
      if (capped && (c.z() < 0.15 * height || c.z() > 0.85 * height)) continue;
      worst = std::max(worst, cross_angle(field.directions[f], Vec3::UnitZ()));
    }
    EXPECT_LT(worst, 5.0 * std::numbers::pi / 180.0);
  }
}

void expect_rotates_with_mesh(const Mesh& m) {
  const Eigen::Matrix3d r = some_rotation();
  Mesh rotated = m;
  transform(rotated, r, Vec3(0.3, -2.0, 1.0));
  const CrossField a = compute_cross_field(m);
  const CrossField b = compute_cross_field(rotated);
  double worst = 0.0;
  for (int f = 0; f < m.num_faces(); ++f)
    worst = std::max(worst, cross_angle(r * a.directions[f], b.directions[f]));
  EXPECT_LT(worst, 1e-6);
  ASSERT_EQ(a.singularities.size(), b.singularities.size());
  for (std::size_t i = 0; i < a.singularities.size(); ++i) {
    EXPECT_EQ(a.singularities[i].vertex, b.singularities[i].vertex);
    EXPECT_EQ(a.singularities[i].index_quarters, b.singularities[i].index_quarters);
  }
}

TEST(CrossField, RotatesWithTheMesh) {
  expect_rotates_with_mesh(shapes::torus(2.0, 0.7, 40, 20));
  expect_rotates_with_mesh(shapes::genus_slab(2, 2));
  expect_rotates_with_mesh(testing::load_model("knot1"));
}

TEST(CrossField, UnitTangentDirections) {
  const Mesh m = shapes::torus(2.0, 0.7, 30, 15);
  const CrossField field = compute_cross_field(m);
  for (int f = 0; f < m.num_faces(); ++f) {
    EXPECT_NEAR(field.directions[f].norm(), 1.0, 1e-12);
    EXPECT_NEAR(field.directions[f].dot(face_normal(m, f)), 0.0, 1e-12);
  }
}

// ---------------------------------------------------------------- smoothness and constraints

TEST(CrossField, SmoothnessOnlyFieldOnAPlaneIsConstant) {
  Mesh m = flat_grid(12, 7);
  transform(m, some_rotation(), Vec3::Zero());  // a tilted plane: frames are not axis-aligned
  CrossFieldOptions options;
  options.alignment_weight = 0.0;
  const CrossField free_field = compute_cross_field(m, options);
  for (int f = 1; f < m.num_faces(); ++f)
    EXPECT_LT(cross_angle(free_field.directions[f], free_field.directions[0]), 1e-8) << f;
  EXPECT_TRUE(free_field.singularities.empty());

  const Vec3 wanted = some_rotation() * Vec3(std::cos(0.3), std::sin(0.3), 0.0);
  options.constraints = {{17, wanted}};
  const CrossField pinned = compute_cross_field(m, options);
  for (int f = 0; f < m.num_faces(); ++f)
    EXPECT_LT(cross_angle(pinned.directions[f], wanted), 1e-8) << f;
}

TEST(CrossField, FlatPartNextToCurvedPartIsConstant) {
  // Two components: the flat one has no anisotropy and must get its own smoothest field.
  Mesh m = shapes::torus(2.0, 0.7, 30, 15);
  const int first_flat = m.num_faces();
  Mesh grid = flat_grid(8, 11);
  transform(grid, some_rotation(), Vec3(10.0, 0.0, 0.0));
  append(m, grid);
  const CrossField field = compute_cross_field(m);
  for (int f = first_flat + 1; f < m.num_faces(); ++f)
    EXPECT_LT(cross_angle(field.directions[f], field.directions[first_flat]), 1e-8) << f;
  EXPECT_EQ(index_sum_quarters(field.singularities), 0);
}

TEST(CrossField, ZeroAreaFaceKeepsPoincareHopf) {
  // Split one triangle at the midpoint of an edge and close the T-junction with a zero-area face:
  // still a closed manifold, but one face has no normal of its own.
  Mesh m = shapes::icosphere(2);
  const Tri t = m.faces[0];
  const int mid = m.num_vertices();
  m.positions.push_back(0.5 * (m.positions[t[0]] + m.positions[t[1]]));
  m.faces[0] = {t[0], mid, t[2]};
  m.faces.push_back({mid, t[1], t[2]});
  m.faces.push_back({t[0], t[1], mid});
  ASSERT_EQ(face_area(m, m.num_faces() - 1), 0.0);
  const PrincipalCurvatures pc = face_principal_curvatures(m, build_topology(m));
  for (int f = 0; f < m.num_faces(); ++f) {
    EXPECT_TRUE(std::isfinite(pc.kappa_max[f]) && std::isfinite(pc.kappa_min[f]));
    EXPECT_NEAR(pc.max_direction[f].norm(), 1.0, 1e-12);
  }
  expect_poincare_hopf(m, 2);
  CrossFieldOptions smooth_only;
  smooth_only.alignment_weight = 0.0;
  expect_poincare_hopf(m, 2, smooth_only);
}

TEST(CrossField, HardConstraintsAreExact) {
  const Mesh m = shapes::torus(2.0, 0.7, 40, 20);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> face(0, m.num_faces() - 1);
  std::normal_distribution<double> gauss;
  CrossFieldOptions options;
  std::set<int> used;
  while (options.constraints.size() < 5) {
    const int f = face(rng);
    if (!used.insert(f).second) continue;
    options.constraints.push_back({f, Vec3(gauss(rng), gauss(rng), gauss(rng))});
  }
  const CrossField field = compute_cross_field(m, options);
  for (const FieldConstraint& c : options.constraints) {
    const Vec3 n = face_normal(m, c.face);
    const Vec3 expected = (c.direction - n.dot(c.direction) * n).normalized();
    EXPECT_LT((field.directions[c.face] - expected).norm(), 1e-12);
  }
  EXPECT_EQ(index_sum_quarters(field.singularities), 0);
}

TEST(CrossField, RejectsBadOptions) {
  const Mesh m = shapes::icosphere(1);
  CrossFieldOptions o;
  o.alignment_weight = -1.0;
  EXPECT_THROW(compute_cross_field(m, o), InputError);
  o = {};
  o.constraints = {{m.num_faces(), Vec3::UnitX()}};
  EXPECT_THROW(compute_cross_field(m, o), InputError);
  o.constraints = {{0, Vec3::UnitX()}, {0, Vec3::UnitY()}};
  EXPECT_THROW(compute_cross_field(m, o), InputError);
  o.constraints = {{0, face_normal(m, 0)}};
  EXPECT_THROW(compute_cross_field(m, o), InputError);
  o.constraints = {{0, Vec3::Zero()}};
  EXPECT_THROW(compute_cross_field(m, o), InputError);
  o = {};
  o.curvature.smoothing_passes = -1;
  EXPECT_THROW(compute_cross_field(m, o), InputError);
}

TEST(CrossField, SingularitiesOfAGivenField) {
  // Axis-aligned crosses on a cube are parallel across every edge: each corner has index 1/4.
  const Mesh m = shapes::cube(1.0, 3);
  std::vector<Vec3> field(m.num_faces());
  for (int f = 0; f < m.num_faces(); ++f) {
    const Vec3 n = face_normal(m, f);
    field[f] = std::abs(n.x()) > 0.5 ? Vec3::UnitY() : Vec3::UnitX();
  }
  const auto s = cross_field_singularities(m, build_topology(m), field);
  ASSERT_EQ(s.size(), 8u);
  for (const Singularity& x : s) {
    EXPECT_EQ(x.index_quarters, 1);
    const Vec3& p = m.positions[x.vertex];
    for (int a = 0; a < 3; ++a) EXPECT_TRUE(p[a] == 0.0 || p[a] == 1.0);
  }
  EXPECT_THROW(cross_field_singularities(m, build_topology(m), std::vector<Vec3>(3)), InputError);
}

TEST(CrossField, PlanarVortexIndices) {
  // A field turning k times as fast as the polar angle around a vertex has index k there. A
  // cross can only turn < 45° per face across a dual edge, so the valence-6 centre of a regular
  // grid resolves |k| <= 1/2.
  const Mesh m = flat_grid(12, 5, 0.0);
  const int centre = 6 * 13 + 6;
  const Vec3 o = m.positions[centre];
  for (const double k : {0.25, -0.25, 0.5, -0.5}) {
    SCOPED_TRACE(k);
    std::vector<Vec3> field(m.num_faces());
    for (int f = 0; f < m.num_faces(); ++f) {
      const Vec3 d = face_centroid(m, f) - o;
      const double a = k * std::atan2(d.y(), d.x());
      field[f] = Vec3(std::cos(a), std::sin(a), 0.0);
    }
    const auto s = cross_field_singularities(m, build_topology(m), field);
    ASSERT_EQ(s.size(), 1u);
    EXPECT_EQ(s[0].vertex, centre);
    EXPECT_EQ(s[0].index_quarters, static_cast<int>(std::lround(4 * k)));
  }
}

// ---------------------------------------------------------------- field files

TEST(FieldFile, RoundTrip) {
  const Mesh m = shapes::torus(2.0, 0.7, 20, 10);
  const CrossField field = compute_cross_field(m);
  const std::string path = testing::temp_dir() + "/torus.field";
  write_field(path, field.directions);
  const std::vector<Vec3> back = read_field(path, m);
  ASSERT_EQ(back.size(), field.directions.size());
  for (std::size_t f = 0; f < back.size(); ++f)
    EXPECT_LT((back[f] - field.directions[f]).norm(), 1e-14);
  EXPECT_EQ(read_field(path, m.num_faces()).size(), back.size());
}

TEST(FieldFile, ProjectsAndNormalizesOnRead) {
  Mesh m;
  m.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  m.faces = {{0, 1, 2}};
  const std::string path = testing::temp_dir() + "/one.field";
  std::ofstream(path) << "1\n3 4 7\n";
  const std::vector<Vec3> d = read_field(path, m);
  EXPECT_LT((d[0] - Vec3(0.6, 0.8, 0.0)).norm(), 1e-15);
  std::ofstream(path) << "1\n0 0 -2\n";
  EXPECT_THROW(read_field(path, m), InputError);
}

void expect_bad(const std::string& content, int count, const std::string& where) {
  const std::string path = testing::temp_dir() + "/bad.field";
  std::ofstream(path) << content;
  try {
    read_field(path, count);
    ADD_FAILURE() << "no error for: " << content;
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ": " + where, 0), 0u) << "message: " << e.what();
  }
}

TEST(FieldFile, BadFilesNameFileAndLine) {
  expect_bad("", 2, "line 1: empty file");
  expect_bad("two\n1 0 0\n0 1 0\n", 2, "line 1:");
  expect_bad("-1\n", 2, "line 1:");
  expect_bad("3\n1 0 0\n0 1 0\n0 0 1\n", 2, "line 1: field has 3 faces but the mesh has 2");
  expect_bad("2\n1 0 0\n", 2, "line 3: end of file");
  expect_bad("2\n1 0 0\n0 1\n", 2, "line 3: expected a direction");
  expect_bad("2\n1 0 0\n0 1 0 4\n", 2, "line 3: expected a direction");
  expect_bad("2\n1 0 x\n0 1 0\n", 2, "line 2: expected a direction");
  expect_bad("2\n1 0 0\nnan 1 0\n", 2, "line 3: direction is not finite");
  expect_bad("2\n1 0 inf\n0 1 0\n", 2, "line 2: direction is not finite");
  expect_bad("2\n0 0 0\n0 1 0\n", 2, "line 2: direction is the zero vector");
  expect_bad("2\n1 0 0\n0 1 0\n\n0 0 1\n", 2, "line 5: unexpected content");
  EXPECT_THROW(read_field(testing::temp_dir() + "/missing.field", 2), InputError);
  EXPECT_THROW(write_field(testing::temp_dir() + "/no/such/dir.field", {}), InputError);
}

TEST(FieldFile, AcceptsCrlfAndTrailingBlankLines) {
  const std::string path = testing::temp_dir() + "/crlf.field";
  std::ofstream(path) << "2\r\n1 0 0\r\n0 2 0\r\n\r\n";
  const std::vector<Vec3> d = read_field(path, 2);
  EXPECT_EQ(d[1], Vec3(0, 1, 0));
}

}  // namespace
}  // namespace fabkit
