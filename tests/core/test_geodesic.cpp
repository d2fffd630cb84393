// Heat-method geodesics and the operators under them, checked against closed forms: great-circle
// distance on the sphere, straight lines in the development of a cylinder, linear precision of the
// cotan Laplacian, and the libigl-style invariants (L·1 = 0, symmetry, scale 1e8 / 1e-8).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "core/error.h"
#include "core/geodesic.h"
#include "core/operators.h"
#include "core/shapes.h"

namespace fabkit {
namespace {


Mesh scaled(Mesh mesh, double s) {
  for (Vec3& p : mesh.positions) p *= s;
  return mesh;
}

double great_circle(const Vec3& a, const Vec3& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
}

// Mean of |d − exact| / exact over vertices with exact ≥ min_exact. Vertices within a few edge
// lengths of a source are left out: there the relative error of any piecewise-linear distance
// blows up (exact → 0) and says nothing about the method.
double mean_relative_error(const Eigen::VectorXd& d, const std::vector<double>& exact,
                           double min_exact) {
  double sum = 0.0;
  int n = 0;
  for (std::size_t v = 0; v < exact.size(); ++v) {
    if (exact[v] < min_exact) continue;
    sum += std::abs(d[v] - exact[v]) / exact[v];
    ++n;
  }
  EXPECT_GT(n, 0);
  return sum / n;
}

TEST(Operators, CotanLaplacianKillsConstantsIsSymmetricAndScaleInvariant) {
  for (const Mesh& base : {shapes::icosphere(3), shapes::torus(2.0, 0.5, 40, 16),
                           shapes::cylinder(1.0, 2.0, 24, 6, false)}) {
    const SparseMatrix l1 = cotan_laplacian(base);
    for (double s : {1.0, 1e8, 1e-8}) {
      const SparseMatrix l = cotan_laplacian(scaled(base, s));
      const Eigen::VectorXd ones = Eigen::VectorXd::Ones(l.cols());
      EXPECT_LT((l * ones).norm(), 1e-12) << "scale " << s;
      EXPECT_LT(SparseMatrix(l - SparseMatrix(l.transpose())).norm(), 1e-12 * l.norm());
      // Cotan weights are dimensionless: the matrix must not change with the unit.
      EXPECT_LT(SparseMatrix(l - l1).norm(), 1e-12 * l1.norm()) << "scale " << s;
    }
  }
}

TEST(Operators, LaplacianIsPositiveSemiDefiniteAndEqualsMinusDivGrad) {
  const Mesh mesh = shapes::torus(2.0, 0.7, 30, 12);
  const SparseMatrix l = cotan_laplacian(mesh);
  const SparseMatrix g = face_gradient(mesh);
  const SparseMatrix d = face_divergence(mesh);
  EXPECT_LT(SparseMatrix(l + d * g).norm(), 1e-12 * l.norm());
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd u(mesh.num_vertices());
    for (auto& x : u) x = normal(rng);
    EXPECT_GE(u.dot(l * u), 0.0);
  }
  // 1ᵀD = 0: the integrated divergence of any field sums to zero on a closed surface.
  Eigen::VectorXd field(3 * mesh.num_faces());
  for (auto& x : field) x = normal(rng);
  EXPECT_NEAR((d * field).sum(), 0.0, 1e-10 * field.norm());
}

TEST(Operators, MassSumsToAreaAndGradientOfLinearFunctionIsItsTangentialPart) {
  const Mesh mesh = shapes::icosphere(2, 1.5);
  const SparseMatrix m = lumped_mass_matrix(mesh);
  double area = 0.0;
  for (int f = 0; f < mesh.num_faces(); ++f) area += face_area(mesh, f);
  EXPECT_NEAR(Eigen::VectorXd(m.diagonal()).sum(), area, 1e-12 * area);

  const Vec3 a(0.3, -1.2, 2.0);  // u(p) = a·p
  Eigen::VectorXd u(mesh.num_vertices());
  for (int v = 0; v < mesh.num_vertices(); ++v) u[v] = a.dot(mesh.positions[v]);
  const Eigen::VectorXd grad = face_gradient(mesh) * u;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Vec3 n = face_normal(mesh, f);
    const Vec3 expected = a - a.dot(n) * n;
    EXPECT_LT((Vec3(grad.segment<3>(3 * f)) - expected).norm(), 1e-12 * a.norm());
  }
}

TEST(Operators, CotanLaplacianHasLinearPrecisionOnFlatPatches) {
  // Inside a flat face of the cube every incident triangle is coplanar, so L·u vanishes there for
  // any linear u (a property of the P1 Laplacian, independent of the triangle shapes).
  const int n = 5;
  const Mesh mesh = shapes::cube(1.0, n);
  const SparseMatrix l = cotan_laplacian(mesh);
  Eigen::VectorXd u(mesh.num_vertices());
  for (int v = 0; v < mesh.num_vertices(); ++v) u[v] = Vec3(1.0, -2.0, 0.5).dot(mesh.positions[v]);
  const Eigen::VectorXd lu = l * u;
  int checked = 0;
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const Vec3& p = mesh.positions[v];
    int interior_coords = 0;
    for (int c = 0; c < 3; ++c) interior_coords += (p[c] > 1e-9 && p[c] < 1.0 - 1e-9);
    if (interior_coords != 2) continue;  // on a face, off the cube's edges
    EXPECT_NEAR(lu[v], 0.0, 1e-12);
    ++checked;
  }
  EXPECT_EQ(checked, 6 * (n - 1) * (n - 1));
}

class SphereGeodesic : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    mesh_ = new Mesh(shapes::icosphere(5, 1.0));
    solver_ = new HeatGeodesicSolver(*mesh_);
  }
  static void TearDownTestSuite() {
    delete solver_;
    delete mesh_;
  }
  static std::vector<double> exact_from(const std::vector<int>& sources) {
    std::vector<double> exact(mesh_->num_vertices(), 1e300);
    for (int v = 0; v < mesh_->num_vertices(); ++v)
      for (int s : sources)
        exact[v] = std::min(exact[v], great_circle(mesh_->positions[v], mesh_->positions[s]));
    return exact;
  }
  // Excluded neighbourhood of a source: about three edge lengths (h ≈ 0.033 at subdivision 5).
  static constexpr double kNearSource = 0.1;
  static Mesh* mesh_;
  static HeatGeodesicSolver* solver_;
};
Mesh* SphereGeodesic::mesh_ = nullptr;
HeatGeodesicSolver* SphereGeodesic::solver_ = nullptr;

TEST_F(SphereGeodesic, MatchesGreatCircleDistanceWithinTwoPercent) {
  for (int source : {0, 1234, 9000}) {  // a valence-5 vertex and two regular ones
    const Eigen::VectorXd d = solver_->distance(source);
    EXPECT_EQ(d[source], 0.0);
    const double err = mean_relative_error(d, exact_from({source}), kNearSource);
    EXPECT_LE(err, 0.02) << "source " << source;
    std::printf("[ info     ] source %d: mean relative error %.4f\n", source, err);
    EXPECT_GE(d.minCoeff(), -0.01);
    EXPECT_NEAR(d.maxCoeff(), std::numbers::pi, 0.05);
  }
}

TEST_F(SphereGeodesic, SeveralSourcesFromOneFactorization) {
  const std::vector<int> sources = {3, 5000, 7777};
  const Eigen::VectorXd d = solver_->distance(sources);
  // The shift zeroes the smallest source value; the others sit within a fraction of an edge.
  const double h = mean_edge_length(*mesh_);
  double min_at_sources = 1e300;
  for (int s : sources) {
    EXPECT_LE(std::abs(d[s]), 0.5 * h) << "source " << s;
    min_at_sources = std::min(min_at_sources, d[s]);
  }
  EXPECT_EQ(min_at_sources, 0.0);
  const double err = mean_relative_error(d, exact_from(sources), kNearSource);
  EXPECT_LE(err, 0.02);
  std::printf("[ info     ] three sources: mean relative error %.4f\n", err);
  // The same solver still answers single sources after a multi-source query.
  EXPECT_LE(mean_relative_error(solver_->distance(5000), exact_from({5000}), kNearSource), 0.02);
}

TEST_F(SphereGeodesic, DistanceIsNearlySymmetric) {
  const std::vector<int> v = {0, 777, 2048, 6001, 10000};
  std::vector<Eigen::VectorXd> d;
  for (int s : v) d.push_back(solver_->distance(s));
  for (std::size_t i = 0; i < v.size(); ++i) {
    for (std::size_t j = i + 1; j < v.size(); ++j) {
      const double exact = great_circle(mesh_->positions[v[i]], mesh_->positions[v[j]]);
      EXPECT_NEAR(d[i][v[j]], d[j][v[i]], 0.02 * exact) << v[i] << " " << v[j];
    }
  }
}

TEST(HeatGeodesic, ScalesLinearlyWithTheMesh) {
  const Mesh base = shapes::icosphere(3);
  const Eigen::VectorXd d1 = heat_geodesic_distance(base, {17});
  for (double s : {1e8, 1e-8}) {
    const Eigen::VectorXd ds = heat_geodesic_distance(scaled(base, s), {17});
    EXPECT_LT((ds / s - d1).norm(), 1e-8 * d1.norm()) << "scale " << s;
  }
}

TEST(HeatGeodesic, OpenCylinderMatchesItsDevelopment) {
  // A prism is developable: the exact polyhedral geodesic is a straight line in the unrolled strip
  // (shortest over the periodic images). Neumann boundary conditions are exercised along both rims.
  const int n_around = 64, n_along = 20;
  const double radius = 1.0, height = 2.0;
  const Mesh mesh = shapes::cylinder(radius, height, n_around, n_along, false);
  const double chord = 2.0 * radius * std::sin(std::numbers::pi / n_around);
  const double circumference = n_around * chord;
  HeatGeodesicSolver solver(mesh);
  for (int source : {0, 10 * n_around + 5}) {  // on the bottom rim, and mid-height
    const Eigen::VectorXd d = solver.distance(source);
    std::vector<double> exact(mesh.num_vertices());
    for (int v = 0; v < mesh.num_vertices(); ++v) {
      const int di = std::abs(v % n_around - source % n_around);
      const double dx = std::min(di, n_around - di) * chord;
      const double dz = mesh.positions[v].z() - mesh.positions[source].z();
      exact[v] = std::hypot(dx, dz);
    }
    EXPECT_LT(circumference, 2 * std::numbers::pi * radius);
    const double err = mean_relative_error(d, exact, 3 * chord);
    EXPECT_LE(err, 0.02) << "source " << source;
    std::printf("[ info     ] cylinder source %d: mean relative error %.4f\n", source, err);
  }
}

TEST(HeatGeodesic, ComponentWithoutSourceIsInfinite) {
  Mesh mesh = shapes::icosphere(2);
  Mesh other = shapes::icosphere(2);
  for (Vec3& p : other.positions) p += Vec3(5, 0, 0);
  const int offset = mesh.num_vertices();
  append(mesh, other);
  mesh.positions.emplace_back(9, 9, 9);  // unreferenced vertex
  HeatGeodesicSolver solver(mesh);
  const Eigen::VectorXd d = solver.distance(0);
  EXPECT_EQ(d[0], 0.0);
  EXPECT_TRUE(std::isfinite(d[offset - 1]));
  EXPECT_TRUE(std::isinf(d[offset]));
  EXPECT_TRUE(std::isinf(d[mesh.num_vertices() - 1]));
  const Eigen::VectorXd both = solver.distance(std::vector<int>{0, offset + 3});
  EXPECT_NEAR(both.head(offset).maxCoeff(), both.segment(offset, offset).maxCoeff(), 1e-9);
}

TEST(HeatGeodesic, RejectsBadInput) {
  const Mesh mesh = shapes::icosphere(1);
  HeatGeodesicSolver solver(mesh);
  EXPECT_THROW(solver.distance(std::vector<int>{}), InputError);
  EXPECT_THROW(solver.distance(-1), InputError);
  EXPECT_THROW(solver.distance(mesh.num_vertices()), InputError);
  EXPECT_THROW(HeatGeodesicSolver(Mesh{}), InputError);
  EXPECT_THROW(HeatGeodesicSolver(mesh, HeatGeodesicOptions{.time_factor = 0.0}), InputError);
}

}  // namespace
}  // namespace fabkit
