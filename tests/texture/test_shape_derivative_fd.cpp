// Shape velocities and derivatives against differences of remeshed cells (thesis §5.5): the
// velocities predict the volume change of meshes at p ± h, and dC^H matches central differences
// of the homogenized C^H (cross and bcc). Numerically heavy (tens of meshes and cell problems), so
// not built in the sanitizer tree; the unit checks are in test_shape_derivative.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "texture/cell_mesh.h"
#include "texture/pattern_cases.h"
#include "texture/shape_derivative.h"
#include "texture/shape_velocity.h"
#include "texture/tet_homogenize.h"
#include "texture/triangle_quadrature.h"

namespace fabkit::texture {
namespace {

// (f(p + h e_a) − f(p − h e_a)) / 2h for a function of the pattern.
template <class F>
auto central_difference(const Pattern& pattern, size_t a, double h, F f) {
  const auto at = [&](double step) {
    Pattern moved = pattern;
    std::vector<double> p = pattern.parameters();
    p[a] += step;
    moved.set_parameters(p);
    return f(moved);
  };
  return decltype(at(h))((at(h) - at(-h)) / (2 * h));
}

bool on_cell_face(const Mesh& m, int f, double size) {
  for (int a = 0; a < 3; ++a)
    for (double plane : {0.0, size}) {
      bool all = true;
      for (int k = 0; k < 3; ++k) all = all && std::abs(m.positions[m.faces[f][k]][a] - plane) < 1e-9 * size;
      if (all) return true;
    }
  return false;
}

// ∫_∂ω v·n dA per parameter over the material surface of a cell mesh.
Eigen::VectorXd boundary_flux(const CellMesh& cell, const ShapeVelocity& velocity) {
  Eigen::VectorXd flux = Eigen::VectorXd::Zero(velocity.parameters());
  const Mesh& m = cell.surface;
  for (int f = 0; f < static_cast<int>(m.faces.size()); ++f) {
    if (on_cell_face(m, f, cell.cell_size_mm)) continue;
    const Vec3 &a = m.positions[m.faces[f][0]], &b = m.positions[m.faces[f][1]], &c = m.positions[m.faces[f][2]];
    const double area = 0.5 * (b - a).cross(c - a).norm();
    for (const TrianglePoint& q : triangle_rule_degree5())
      flux += q.weight * area *
              velocity.normal_velocity(q.barycentric[0] * a + q.barycentric[1] * b + q.barycentric[2] * c);
  }
  return flux;
}

TEST(ShapeVelocity, PredictsTheVolumeChangeWithinOnePercent) {
  // ∫_∂ω v·n dA on the mesh's surface against differences of the volumes of meshes at p ± h
  // (their volume is the Richardson estimate of the curved solid's, cell_mesh.h), all at twice the
  // automatic resolution: at the automatic one the volume differences scatter by ±1–5 %.
  for (const Case& c : velocity_cases()) {
    CellMeshOptions fine;
    fine.resolution = 2 * mesh_cell(expand_pattern(c.pattern)).resolution;
    const ShapeVelocity velocity(c.pattern);
    const Eigen::VectorXd flux = boundary_flux(mesh_cell(expand_pattern(c.pattern), fine), velocity);
    const std::vector<double> p0 = c.pattern.parameters();
    const auto info = c.pattern.parameter_info();
    std::vector<double> difference(p0.size());
    for (size_t a = 0; a < p0.size(); ++a) {
      // Central differences at h and 2h, extrapolated (D(h) = D + c h² + …): the union's volume
      // curves strongly in some offsets (an interior node's bars sliding over each other).
      const auto central = [&](double h) {
        return central_difference(c.pattern, a, h,
                                  [&](const Pattern& q) { return mesh_cell(expand_pattern(q), fine).volume_mm3; });
      };
      difference[a] = (4 * central(0.02) - central(0.04)) / 3;
    }
    // Within 1 % of each parameter's volume change, or of 0.5 % of the pattern's largest where a
    // parameter hardly changes the volume (an interior node moving along a symmetric direction).
    double largest = 0;
    for (double d : difference) largest = std::max(largest, std::abs(d));
    for (size_t a = 0; a < p0.size(); ++a) {
      std::printf("%s %s: flux %.6f, volume difference %.6f (%.3f %%)\n", c.name, info[a].name.c_str(), flux[a],
                  difference[a], 100 * (flux[a] - difference[a]) / difference[a]);
      EXPECT_NEAR(flux[a], difference[a], 0.01 * std::max(std::abs(difference[a]), 0.005 * largest))
          << c.name << " " << info[a].name;
    }
  }
}

// C^H and its shape derivative at a fixed mesh resolution.
struct Evaluated {
  Matrix6d c;
  std::vector<Matrix6d> dc, dc_boundary;
  BoundaryStats boundary;
  int resolution = 0;
};

Evaluated evaluate(const Pattern& pattern, int resolution, bool derivative) {
  CellMeshOptions mo;
  mo.resolution = resolution;
  const CellMesh cell = mesh_cell(expand_pattern(pattern), mo);
  TetHomogenizationOptions o;
  o.cell_max = Vec3::Constant(cell.cell_size_mm);
  CubicCellFields fields;
  Evaluated out;
  out.c = homogenize_cubic_cell(cell.tets, o, derivative ? &fields : nullptr).stiffness;
  out.resolution = cell.resolution;
  if (derivative) {
    const ShapeVelocity velocity(pattern);
    out.dc = cubic_shape_derivative(fields, velocity, ShapeDerivativeForm::kVolume, &out.boundary);
    out.dc_boundary = cubic_shape_derivative(fields, velocity, ShapeDerivativeForm::kBoundary);
  }
  return out;
}

TEST(ShapeDerivative, MatchesCentralDifferencesOfHomogenizedC) {
  // Central differences of remeshed cells at the same resolution. The steps come from the study in
  // BENCHMARKS.md (bench/shape_derivative_study): below them the mesher's jumps dominate.
  // (Enumerated topologies with free offsets are not here yet: on E1-E4 at 1 mm the remeshed
  // differences and the derivative differ by 25 % at resolution 20 and 6-9 % at 40, converging
  // with the mesh; BENCHMARKS.md has the study.)
  const std::vector<Case> cases = {{"cross", example("cross")}, {"bcc", example("bcc")}};
  for (const Case& c : cases) {
    const Evaluated base = evaluate(c.pattern, 0, true);
    const std::vector<double> p0 = c.pattern.parameters();
    const auto info = c.pattern.parameter_info();
    ASSERT_EQ(base.dc.size(), p0.size());
    for (size_t a = 0; a < p0.size(); ++a) {
      const double h = info[a].name.find("thickness") != std::string::npos ? 0.06 : 0.1;
      const Matrix6d fd = central_difference(
          c.pattern, a, h, [&](const Pattern& q) -> Matrix6d { return evaluate(q, base.resolution, false).c; });
      const double error = (base.dc[a] - fd).norm() / fd.norm();
      const double error_boundary = (base.dc_boundary[a] - fd).norm() / fd.norm();
      std::printf("%s %s h %.3f: dC11 %.4f / %.4f, dC12 %.4f / %.4f, dC44 %.4f / %.4f: %.2f %% (eq. 5.13 on the "
                  "boundary: %.2f %%)\n",
                  c.name, info[a].name.c_str(), h, base.dc[a](0, 0), fd(0, 0), base.dc[a](0, 1), fd(0, 1),
                  base.dc[a](3, 3), fd(3, 3), 100 * error, 100 * error_boundary);
      EXPECT_LT(error, 0.02) << c.name << " " << info[a].name;
    }
  }
}

}  // namespace
}  // namespace fabkit::texture
