// One gradient evaluation of the shape optimization (thesis §5.5 "Numerical computation"):
// inflate and mesh the pattern, solve the cell problems, and differentiate C^H and S^H by every
// parameter (eqs. 5.12–5.14). What `texture fit` calls at each step.
#pragma once

#include <vector>

#include "texture/cell_mesh.h"
#include "texture/elasticity.h"
#include "texture/pattern.h"
#include "texture/shape_derivative.h"

namespace fabkit::texture {

struct PatternGradientOptions {
  double youngs_modulus_mpa = 200.0;  //!< base material (thesis §5.2 "Base Material")
  double poisson_ratio = 0.35;
  //! Mesher grid intervals across the cell (0 = automatic for this pattern). An optimizer fixes it
  //! at the start: C^H jumps a little where the automatic resolution changes.
  int resolution = 0;
  double cell_size_mm = 0.0;  //!< 0 = the pattern's
  ShapeDerivativeForm form = ShapeDerivativeForm::kVolume;
  bool derivatives = true;    //!< false: C^H and S^H only
  //! Stop after meshing when the cell encloses voids (enclosed_voids > 0; C, S stay zero): for
  //! callers that reject such cells anyway (the fit's steps, the library's sweeps).
  bool stop_at_voids = false;
};

struct PatternGradient {
  Matrix6d C = Matrix6d::Zero();       //!< C^H, Voigt as elasticity.h, MPa
  Matrix6d S = Matrix6d::Zero();       //!< S^H = (C^H)⁻¹, 1/MPa
  std::vector<Matrix6d> dC, dS;        //!< per parameter (Pattern::parameters() order)
  double volume_fraction = 0.0;
  int resolution = 0;                  //!< the mesher's
  int tets = 0;
  int enclosed_voids = 0;              //!< CellMesh::enclosed_voids (0 for a printable cell)
  BoundaryStats boundary;
  double seconds_mesh = 0, seconds_solve = 0, seconds_derivative = 0;
};

//! Throws InputError for an invalid pattern or one whose material does not connect.
PatternGradient pattern_gradient(const Pattern& pattern, const PatternGradientOptions& options = {});

}  // namespace fabkit::texture
