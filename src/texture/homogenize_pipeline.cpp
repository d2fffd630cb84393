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
  HomogenizeStats& st = r.stats;
  const TetHomogenizationResult& h = r.solution;
  st.C = h.stiffness;
  st.S = compliance(h.stiffness);
  r.constants = engineering_constants(st.S);
  const EngineeringConstants& ec = r.constants;
  st.E = ec.youngs_modulus;
  st.nu = Vec3(ec.poisson_ratio(0, 1), ec.poisson_ratio(1, 2), ec.poisson_ratio(2, 0));
  st.G = ec.shear_modulus;
  st.anisotropy = cubic_anisotropy(h.stiffness);
  st.volume_fraction = h.volume_fraction;
  st.tets = h.tets;
  st.dofs = h.dofs;
  st.solver = h.iterative ? "iterative" : "direct";
  st.iterations = h.iterations;
  st.seconds_setup = h.seconds_setup;
  st.seconds_factor = h.seconds_factor;
  st.seconds_solve = h.seconds_solve;
  if (r.meshed) {
    st.seconds_mesh = r.meshed->seconds;
    st.cell = CellStats::of(r.meshed->cell);
  }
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

Json HomogenizeStats::to_json() const {
  Json stats;
  stats["convention"] = "Voigt order xx, yy, zz, yz, zx, xy with engineering shear strains; C44 = C_yzyz; MPa";
  stats["C"] = matrix_json(C);
  stats["S"] = matrix_json(S);
  stats["E"] = {E.x(), E.y(), E.z()};
  stats["nu"] = {nu.x(), nu.y(), nu.z()};
  stats["G"] = {G.x(), G.y(), G.z()};
  stats["anisotropy"] = anisotropy;
  stats["volume_fraction"] = volume_fraction;
  stats["tets"] = tets;
  stats["dofs"] = dofs;
  stats["solver"] = solver;
  stats["iterations"] = iterations;
  stats["seconds"] = {{"setup", seconds_setup}, {"factor", seconds_factor}, {"solve", seconds_solve}};
  if (seconds_mesh) stats["seconds"]["mesh"] = *seconds_mesh;
  if (cell) stats["cell"] = cell->to_json();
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
