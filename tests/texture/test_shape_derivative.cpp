// Shape velocities and shape derivatives (thesis §5.5): the quadrature against closed forms, the
// round cone's derivatives against differences of its distance, the velocities against the
// volume change of meshes at p ± h, and dC^H against central differences of homogenized C^H.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <cstdio>
#include <random>
#include <set>
#include <stdexcept>

#include "texture/cell_mesh.h"
#include "texture/enumerate.h"
#include "texture/pattern.h"
#include "texture/shape_derivative.h"
#include "texture/shape_velocity.h"
#include "texture/strut_field.h"
#include "texture/tet_homogenize.h"
#include "texture/triangle_quadrature.h"
#include "testing.h"
#include "texture/pattern_cases.h"

namespace fabkit::texture {
namespace {

double factorial(int n) { return n <= 1 ? 1.0 : n * factorial(n - 1); }

TEST(TriangleRule, IntegratesEveryMonomialOfDegreeFiveExactly) {
  // ∫_T λ0^a λ1^b λ2^c dA = 2 |T| a! b! c! / (a + b + c + 2)!.
  for (int a = 0; a <= 5; ++a)
    for (int b = 0; a + b <= 5; ++b)
      for (int c = 0; a + b + c <= 5; ++c) {
        double sum = 0;
        for (const TrianglePoint& q : triangle_rule_degree5())
          sum += q.weight * std::pow(q.barycentric[0], a) * std::pow(q.barycentric[1], b) *
                 std::pow(q.barycentric[2], c);
        const double exact = 2.0 * factorial(a) * factorial(b) * factorial(c) / factorial(a + b + c + 2);
        EXPECT_NEAR(sum, exact, 1e-15) << a << " " << b << " " << c;
      }
}

TEST(RoundCone, GradientMatchesDifferencesOfTheDistance) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1), r(0.05, 0.4);
  const double h = 1e-6;
  int checked = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Strut s{Vec3(u(rng), u(rng), u(rng)), Vec3(u(rng), u(rng), u(rng)), r(rng), r(rng)};
    // Points near the surface, where the optimizer uses them.
    const Vec3 p = 0.5 * (s.a + s.b) + 0.6 * Vec3(u(rng), u(rng), u(rng));
    const RoundConeGradient g = round_cone_gradient(p, s);
    EXPECT_NEAR(g.distance, round_cone_distance(p, s), 1e-14);
    const auto diff = [&](auto&& moved) {
      Strut plus = s, minus = s;
      moved(plus, h);
      moved(minus, -h);
      return (round_cone_distance(p, plus) - round_cone_distance(p, minus)) / (2 * h);
    };
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(diff([&](Strut& t, double d) { t.a[k] += d; }), -(1 - g.lambda) * g.normal[k], 1e-6);
      EXPECT_NEAR(diff([&](Strut& t, double d) { t.b[k] += d; }), -g.lambda * g.normal[k], 1e-6);
      Vec3 e = Vec3::Zero();
      e[k] = h;
      EXPECT_NEAR((round_cone_distance(p + e, s) - round_cone_distance(p - e, s)) / (2 * h), g.normal[k], 1e-6);
    }
    EXPECT_NEAR(diff([&](Strut& t, double d) { t.ra += d; }), -(1 - g.lambda), 1e-6);
    EXPECT_NEAR(diff([&](Strut& t, double d) { t.rb += d; }), -g.lambda, 1e-6);
    ++checked;
  }
  EXPECT_EQ(checked, 400);
}

TEST(ShapeVelocity, IsTheLevelSetsSpeedAtEverySurfacePoint) {
  // v·n at a point of the surface is −∂φ/∂p (|∇φ| = 1): against differences of the field of the
  // moved pattern, at the vertices of the cell mesh's material surface. Where two bars are
  // equally near (a crease of the min; the mesher puts vertices exactly there on symmetric
  // lattices) φ has no derivative: the forward and backward differences disagree, and such points
  // are left out (they must be few).
  for (const Case& c : velocity_cases()) {
    const CellMesh cell = mesh_cell(expand_pattern(c.pattern));
    const ShapeVelocity velocity(c.pattern);
    const std::vector<double> p0 = c.pattern.parameters();
    const double h = 1e-5, to_mm = 0.5 * cell.cell_size_mm;
    std::vector<StrutField> fields;
    for (size_t a = 0; a < p0.size(); ++a)
      for (double step : {h, -h}) {
        Pattern moved = c.pattern;
        std::vector<double> p = p0;
        p[a] += step;
        moved.set_parameters(p);
        fields.emplace_back(wire_struts(expand_pattern(moved)), Vec3::Constant(-1.05), Vec3::Constant(1.05), 16, 0.5);
      }
    const StrutField still(wire_struts(expand_pattern(c.pattern)), Vec3::Constant(-1.05), Vec3::Constant(1.05), 16, 0.5);
    double worst = 0, scale = 0;
    int checked = 0, creases = 0;
    for (int v = 0; v < cell.surface.num_vertices(); v += 3) {
      const Vec3& x = cell.surface.positions[v];
      const Vec3 y = (x - Vec3::Constant(to_mm)) / to_mm;
      const Eigen::VectorXd vn = velocity.normal_velocity(x);
      const double phi = still(y);
      for (size_t a = 0; a < p0.size(); ++a) {
        const double forward = -(fields[2 * a](y) - phi) / h * to_mm, backward = -(phi - fields[2 * a + 1](y)) / h * to_mm;
        scale = std::max(scale, std::abs(forward));
        if (std::abs(forward - backward) > 1e-3 * (1 + std::abs(forward))) {
          ++creases;
          continue;
        }
        ++checked;
        worst = std::max(worst, std::abs(0.5 * (forward + backward) - vn[a]));
      }
    }
    std::printf("%s: worst |v·n − FD| %.3g of max %.3g at %d points (%d on creases left out)\n", c.name, worst, scale,
                checked, creases);
    EXPECT_LT(worst, 1e-4 * scale) << c.name;
    EXPECT_LT(creases, checked / 20) << c.name;
  }
}

// A smooth O_h-equivariant motion that keeps the mirror planes and cell faces in place.
Vec3 test_motion(const Vec3& x, const Vec3& centre, double size) {
  const Vec3 y = x - centre;
  Vec3 v;
  for (int a = 0; a < 3; ++a) v[a] = 0.1 * std::sin(2 * std::numbers::pi * y[a] / size) * (1 + y.squaredNorm() / (size * size));
  return v;
}

TEST(ShapeDerivative, VolumeFormIsTheDerivativeOfTheDiscreteC) {
  // Move every node of a meshed cell (no remeshing): the volume form must equal central
  // differences of homogenize_cubic_cell on the moved meshes.
  const CellMesh cell = mesh_cell(expand_pattern(example("bccz")));
  TetHomogenizationOptions o;
  o.cell_max = Vec3::Constant(cell.cell_size_mm);
  CubicCellFields fields;
  homogenize_cubic_cell(cell.tets, o, &fields);
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> v(fields.nodes.size());
  for (size_t n = 0; n < fields.nodes.size(); ++n) v[n] = test_motion(fields.nodes[n], fields.centre, cell.cell_size_mm);
  const Matrix6d dc = cubic_shape_derivative(fields, v).at(0);
  const double h = 1e-4;
  Matrix6d side[2];
  for (int s = 0; s < 2; ++s) {
    TetMesh moved = cell.tets;
    for (Vec3& x : moved.nodes) x += (s == 0 ? h : -h) * test_motion(x, fields.centre, cell.cell_size_mm);
    side[s] = homogenize_cubic_cell(moved, o).stiffness;
  }
  const Matrix6d fd = (side[0] - side[1]) / (2 * h);
  std::printf("dC11 %.8f / %.8f, dC12 %.8f / %.8f, dC44 %.8f / %.8f\n", dc(0, 0), fd(0, 0), dc(0, 1), fd(0, 1),
              dc(3, 3), fd(3, 3));
  EXPECT_LT((dc - fd).norm(), 1e-5 * fd.norm());
}

}  // namespace
}  // namespace fabkit::texture
