#include "texture/homogenize_pipeline.h"

#include <cmath>

#include "core/error.h"

namespace fabkit::texture {

void HomogenizeOptions::validate() const {
  if (!(youngs_modulus_mpa > 0) || !std::isfinite(youngs_modulus_mpa)) throw InputError("--E: must be positive");
  if (!(poisson_ratio > -1.0 && poisson_ratio < 0.5)) throw InputError("--nu: must lie in (-1, 0.5)");
  source.validate();
}

namespace {

TetHomogenizationOptions solver_options(const HomogenizeOptions& options) {
  TetHomogenizationOptions o;
  o.youngs_modulus_mpa = options.youngs_modulus_mpa;
  o.poisson_ratio = options.poisson_ratio;
  return o;
}

void finish(HomogenizeResult& r) {
  r.compliance = compliance(r.solution.stiffness);
  r.constants = engineering_constants(r.compliance);
}

}  // namespace

HomogenizeResult homogenize(const CellSource& source, const HomogenizeOptions& options,
                            const ProgressCallback& progress) {
  options.validate();
  StageLog log(progress);
  HomogenizeResult r;
  r.meshed = mesh_printable_cell(source, options.source, log);
  TetHomogenizationOptions o = solver_options(options);
  o.cell_min = Vec3::Zero();
  o.cell_max = Vec3::Constant(r.meshed->cell.cell_size_mm);
  {
    auto stage = log.stage("homogenize");
    try {
      // The mesher's cells are exactly O_h-symmetric: C^H is cubic and the octant suffices.
      r.solution = homogenize_cubic_cell(r.meshed->cell.tets, o);
      finish(r);
    } catch (const InputError& e) {
      throw InputError(source.path + ": " + e.what());
    }
  }
  r.stages = log.times();
  return r;
}

HomogenizeResult homogenize(const TetMesh& mesh, const std::string& name, const HomogenizeOptions& options,
                            const ProgressCallback& progress) {
  options.validate();
  StageLog log(progress);
  HomogenizeResult r;
  {
    auto stage = log.stage("homogenize");
    try {
      r.solution = homogenize_tets(mesh, solver_options(options));
      finish(r);
    } catch (const InputError& e) {
      throw InputError(name + ": " + e.what());
    }
  }
  r.stages = log.times();
  return r;
}

Json matrix_json(const Matrix6d& m) {
  Json rows = Json::array();
  for (int i = 0; i < 6; ++i) {
    Json row = Json::array();
    for (int j = 0; j < 6; ++j) row.push_back(m(i, j));
    rows.push_back(row);
  }
  return rows;
}

Json HomogenizeResult::stats_json() const {
  const EngineeringConstants& ec = constants;
  const TetHomogenizationResult& r = solution;
  Json stats;
  stats["convention"] = "Voigt order xx, yy, zz, yz, zx, xy with engineering shear strains; C44 = C_yzyz; MPa";
  stats["C"] = matrix_json(r.stiffness);
  stats["S"] = matrix_json(compliance);
  stats["E"] = {ec.youngs_modulus.x(), ec.youngs_modulus.y(), ec.youngs_modulus.z()};
  // nu per axis pair: nu_xy, nu_yz, nu_zx with nu_ij = -S_ij / S_ii.
  stats["nu"] = {ec.poisson_ratio(0, 1), ec.poisson_ratio(1, 2), ec.poisson_ratio(2, 0)};
  stats["G"] = {ec.shear_modulus.x(), ec.shear_modulus.y(), ec.shear_modulus.z()};  // G_yz, G_zx, G_xy
  stats["anisotropy"] = cubic_anisotropy(r.stiffness);  // A = 2(1+nu)G/E, eq. 5.2
  stats["volume_fraction"] = r.volume_fraction;
  stats["tets"] = r.tets;
  stats["dofs"] = r.dofs;
  stats["seconds"] = {{"setup", r.seconds_setup}, {"factor", r.seconds_factor}, {"solve", r.seconds_solve}};
  if (meshed) {
    stats["seconds"]["mesh"] = meshed->seconds;
    stats["cell"] = cell_json(meshed->cell);
  }
  return stats;
}

std::string HomogenizeResult::summary() const {
  const EngineeringConstants& ec = constants;
  return "volume fraction " + std::to_string(solution.volume_fraction) + ", E_x " +
         std::to_string(ec.youngs_modulus.x()) + " MPa, nu_xy " + std::to_string(ec.poisson_ratio(0, 1)) + ", G_yz " +
         std::to_string(ec.shear_modulus.x()) + " MPa (" + std::to_string(solution.tets) + " tets, " +
         std::to_string(solution.dofs) + " dofs)";
}

}  // namespace fabkit::texture
