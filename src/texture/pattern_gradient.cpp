#include "texture/pattern_gradient.h"

#include <chrono>

#include "core/progress.h"
#include "texture/shape_velocity.h"
#include "texture/tet_homogenize.h"

namespace fabkit::texture {

PatternGradient pattern_gradient(const Pattern& pattern, const PatternGradientOptions& options) {
  using Clock = std::chrono::steady_clock;
  validate_pattern(pattern);
  PatternGradient out;
  auto t = Clock::now();
  const WireNetwork wire = expand_pattern(pattern);
  CellMeshOptions mesh_options;
  mesh_options.resolution = options.resolution;
  mesh_options.cell_size_mm = options.cell_size_mm;
  const CellMesh cell = mesh_cell(wire, mesh_options);
  out.resolution = cell.resolution;
  out.tets = static_cast<int>(cell.tets.tets.size());
  out.enclosed_voids = cell.enclosed_voids;
  out.seconds_mesh = seconds_since(t);
  if (options.stop_at_voids && cell.enclosed_voids > 0) return out;

  t = Clock::now();
  TetHomogenizationOptions h;
  h.youngs_modulus_mpa = options.youngs_modulus_mpa;
  h.poisson_ratio = options.poisson_ratio;
  h.cell_max = Vec3::Constant(cell.cell_size_mm);
  CubicCellFields fields;
  const TetHomogenizationResult solution = homogenize_cubic_cell(cell.tets, h, options.derivatives ? &fields : nullptr);
  out.C = solution.stiffness;
  out.S = out.C.inverse();
  out.volume_fraction = solution.volume_fraction;
  out.seconds_solve = seconds_since(t);
  if (!options.derivatives) return out;

  // Eq. 5.13 (or its volume form) for dC^H, then eq. 5.14 for dS^H.
  t = Clock::now();
  const ShapeVelocity velocity(pattern, wire, cell.cell_size_mm);
  out.dC = cubic_shape_derivative(fields, velocity, options.form, &out.boundary);
  for (const Matrix6d& dc : out.dC) out.dS.push_back(compliance_derivative(out.S, dc));
  out.seconds_derivative = seconds_since(t);
  return out;
}

}  // namespace fabkit::texture
