// convergence.svg of `texture fit` (thesis Figs. 5.16–5.17): J per iteration on a log scale, and
// the path of (E, ν) from the start to the fitted pattern with the target marked.
#pragma once

#include <string>

#include "texture/fit.h"

namespace fabkit::texture {

std::string convergence_svg(const FitStats& stats, const FitIterate& target);

}  // namespace fabkit::texture
