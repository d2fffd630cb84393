// `texture fit` as one library call: fit a pattern's parameters to a target elasticity (thesis
// §5.5, eqs. 5.8–5.10). Minimizes
//   J(p) = ½ ‖S^H(p) − S*‖²_F  (+ a small proximity term to the start point, §5.5 "A simple
//                                regularization term ... picks a unique solution")
// with Ceres' Levenberg–Marquardt, residuals the entries of S^H − S* (weighted so that their
// squares sum to the Frobenius norm of the rank-4 tensors), Jacobian dS^H = −S^H dC^H S^H from the
// shape derivative (eqs. 5.13–5.14). Only admissible points are evaluated: thicknesses are
// projected back into their bounds (at least d_min; Ceres' bounds); offsets move only in directions
// that keep the start's same-level ties along edges (the support test of §5.3 would fail on
// either side of most ties, fit.cpp); a step that breaks an offset bound (the implied barycentric
// coordinate included), the no-self-intersection rule, the support test or the connected,
// void-free solid is rejected (the step shrinks), so every point reported can be printed.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/progress.h"
#include "core/report.h"
#include "texture/elasticity.h"
#include "texture/pattern.h"
#include "texture/pattern_gradient.h"

namespace fabkit::texture {

//! What the fit aims at: a compliance S* (Voigt as elasticity.h, 1/MPa).
struct FitTarget {
  Matrix6d S = Matrix6d::Zero();
  std::string description;  //!< e.g. "E 3 MPa, nu 0.1"
  //! An isotropic target; InputError unless E > 0 and −1 < ν < 0.5.
  static FitTarget isotropic(double youngs_modulus_mpa, double poisson_ratio);
  //! A stiffness C* (MPa); InputError unless symmetric positive definite.
  static FitTarget stiffness(const Matrix6d& c, std::string description);
};

//! Reads a target stiffness file: JSON with "C" (6 rows of 6 numbers, MPa) at the top or under
//! results.stats (a `texture homogenize` report.json). InputError "PATH: what" otherwise.
FitTarget read_fit_target(const std::string& path);

struct FitOptions {
  double youngs_modulus_mpa = 200;  //!< base material (thesis §5.2 "Base Material"), > 0
  double poisson_ratio = 0.35;      //!< base material, in (−1, 0.5)
  double cell_size_mm = 0;          //!< > 0; 0: the pattern's
  double d_min_mm = 0.3;            //!< the thinnest printable bar at cell_size_mm
  //! Mesher resolution, fixed through the fit (C^H jumps where it changes); 0: the start
  //! pattern's automatic one.
  int resolution = 0;
  int max_iterations = 40;           //!< Levenberg–Marquardt iterations, ≥ 1
  //! Weight of the proximity term Σ ((p − p0) / range)², relative to J / ‖S*‖²_F.
  double proximity_weight = 1e-6;
  //! The target counts as reached when ‖S^H − S*‖_F / ‖S*‖_F ≤ this.
  double tolerance = 0.02;
  //! The fit stops as soon as ‖S^H − S*‖_F / ‖S*‖_F ≤ this (further steps only polish the mesh
  //! noise of C^H, which is of this order).
  double stop_error = 1e-3;
  void validate() const;  //!< InputError naming the CLI's option
};

//! One accepted iterate.
struct FitIterate {
  int iteration = 0;
  double J = 0;               //!< ½ ‖S^H − S*‖²_F (1/MPa²)
  double relative_error = 0;  //!< ‖S^H − S*‖_F / ‖S*‖_F
  double E = 0, nu = 0, G = 0, anisotropy = 0;  //!< axis means of S^H's engineering constants
};

struct FitStats {
  int iterations = 0;                //!< Levenberg–Marquardt iterations run
  int gradient_evaluations = 0;      //!< meshed, solved and differentiated cells
  int rejected_steps = 0;            //!< steps outside the admissible set (or not meshable)
  //! rejected_steps by the kind of reason, numbers as '#' (e.g. "a parameter beyond its bounds",
  //! "the tiling encloses empty space (# voids)").
  std::map<std::string, int> rejected_by_reason;
  std::vector<FitIterate> history;   //!< start point first
  FitIterate final;
  bool reached = false;              //!< final.relative_error ≤ tolerance
  std::string termination;           //!< Ceres' reason
  double seconds = 0;
  int resolution = 0;
  //! Directions the offsets may move in without breaking a same-level tie of the support test
  //! (see fit.cpp); the thicknesses are always free.
  int free_offsets = 0;
  //! report.json stats: iterations, J (per iteration), E, nu, G, anisotropy, relative_error,
  //! reached, seconds, gradient_evaluations, rejected_steps, rejected_by_reason, path [{E, nu}],
  //! resolution.
  Json to_json() const;
};

struct FitResult {
  Pattern pattern;           //!< the fitted pattern (the best admissible point)
  PatternGradient solution;  //!< its C^H and S^H
  FitStats stats;
  std::vector<StageTime> stages;  //!< "fit"
  std::string summary() const;
};

//! Fits `start` to `target`. InputError if the start pattern is invalid or not admissible
//! (unprintable, thinner than d_min, not one void-free solid). Reaching the target is not
//! required: stats.reached says whether it was (the CLI then exits 3 with the closest point).
FitResult fit_pattern(const Pattern& start, const FitTarget& target, const FitOptions& options,
                      const ProgressCallback& progress = {});

//! Axis means of S's engineering constants and eq. 5.2's anisotropy, as FitIterate reports them.
FitIterate describe_compliance(const Matrix6d& S);

//! ‖·‖_F of the rank-4 tensor a Voigt (engineering shear) compliance stands for: shear rows and
//! columns weigh ½ each, shear pairs count twice.
double compliance_frobenius(const Matrix6d& S);

}  // namespace fabkit::texture
