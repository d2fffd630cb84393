// A fit on coarse meshes whose result holds on fine ones (defect correction, as in multigrid's τ
// correction): the Levenberg–Marquardt fit of fit.h runs at a coarse mesher resolution, where a
// gradient evaluation is cheap, and the result is checked by one homogenization at the fine
// resolution (the pattern's automatic one by default, what `texture homogenize` uses). If the
// fine S^H misses the target, the coarse fit is rerun towards S* − b, b = S^H_fine − S^H_coarse at
// the current point (the discretization's bias, which varies slowly with the parameters), so
// that the fine S^H lands on S*. Used by the library's lookup map and by `texture lookup`.
#pragma once

#include <optional>

#include "texture/fit.h"

namespace fabkit::texture {

struct TwoLevelFitOptions {
  FitOptions fit;             //!< fit.resolution is ignored: the levels below set it
  int coarse_resolution = 32; //!< at most; the pattern's automatic one when that is coarser
  int fine_resolution = 0;    //!< 0: the fitted pattern's automatic one
  int corrections = 2;        //!< coarse refits towards the bias-corrected target, at most
  double anisotropy_tolerance = 0.05;  //!< the fine |A − 1| must stay within this (isotropic targets)
  bool isotropic = true;      //!< check the anisotropy (targets of `texture lookup` and the map)
};

struct TwoLevelFitResult {
  FitResult coarse;                 //!< the last coarse fit
  Pattern pattern;                  //!< the best pattern (lowest fine error)
  Matrix6d S = Matrix6d::Zero();    //!< its fine S^H
  FitIterate fine;                  //!< its fine E, ν, G, A and error against the target
  int fine_resolution = 0;
  int corrections = 0;              //!< coarse refits made
  int gradient_evaluations = 0;     //!< coarse cells meshed, solved and differentiated
  int fine_evaluations = 0;         //!< fine homogenizations
  bool reached = false;             //!< fine error ≤ fit.tolerance (and |A − 1| within tolerance)
  double seconds = 0;
};

TwoLevelFitResult fit_two_level(const Pattern& start, const FitTarget& target, const TwoLevelFitOptions& options,
                                const ProgressCallback& progress = {});

}  // namespace fabkit::texture
