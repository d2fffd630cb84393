// `texture homogenize` as one library call: the homogenized elasticity C^H (thesis eq. 5.5–5.6,
// §5.4) of a periodic tet cell made by any tool, or of a pattern or wire cell inflated and meshed
// here (texture/cell_source.h) and solved on one octant of its exactly O_h-symmetric mesh.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/progress.h"
#include "texture/cell_source.h"
#include "texture/elasticity.h"
#include "texture/tet_homogenize.h"

namespace fabkit::texture {

struct HomogenizeOptions {
  double youngs_modulus_mpa = 200;  //!< base material (thesis §5.2 "Base Material"), > 0
  double poisson_ratio = 0.35;      //!< base material, in (−1, 0.5)
  CellSourceOptions source;         //!< pattern and .wire inputs only
  void validate() const;            //!< InputError naming the CLI's option
};

struct HomogenizeStats {
  Matrix6d C = Matrix6d::Zero();  //!< C^H, Voigt xx yy zz yz zx xy, engineering shear (MPa)
  Matrix6d S = Matrix6d::Zero();  //!< S^H = (C^H)^-1
  Vec3 E = Vec3::Zero();          //!< E_x, E_y, E_z
  Vec3 nu = Vec3::Zero();         //!< ν_xy, ν_yz, ν_zx with ν_ij = −S_ij / S_ii
  Vec3 G = Vec3::Zero();          //!< G_yz, G_zx, G_xy
  double anisotropy = 0;          //!< A = 2(1+ν)G/E, eq. 5.2
  double volume_fraction = 0;
  int tets = 0, dofs = 0;
  std::string solver;  //!< "direct" (sparse Cholesky) or "iterative" (two-level conjugate gradients)
  int iterations = 0;  //!< conjugate-gradient iterations of the slowest column (0 when direct)
  double seconds_setup = 0, seconds_factor = 0, seconds_solve = 0;
  std::optional<double> seconds_mesh;  //!< when the cell was meshed here
  std::optional<CellStats> cell;       //!< likewise
  //! report.json stats: convention, C, S, E, nu, G, anisotropy, volume_fraction, tets, dofs,
  //! solver, iterations, seconds (and cell when meshed here).
  Json to_json() const;
};

struct HomogenizeResult {
  TetHomogenizationResult solution;
  EngineeringConstants constants;
  std::optional<MeshedCell> meshed;  //!< set when the cell was meshed here
  HomogenizeStats stats;
  std::vector<StageTime> stages;     //!< (mesh), homogenize

  std::string summary() const;
};

//! C^H of a pattern or wire cell: meshed (stage "mesh", printability checks), then the cubic
//! octant solver (stage "homogenize").
HomogenizeResult homogenize(const CellSource& source, const HomogenizeOptions& options,
                            const ProgressCallback& progress = {});

//! C^H of a periodic tet mesh whose bounding box is the cell (stage "homogenize"); errors name
//! `name` (its path).
HomogenizeResult homogenize(const TetMesh& mesh, const std::string& name, const HomogenizeOptions& options,
                            const ProgressCallback& progress = {});

//! A 6×6 matrix as 6 rows of 6 numbers.
Json matrix_json(const Matrix6d& m);

}  // namespace fabkit::texture
