// coverage.svg of `texture library build` (thesis Fig. 5.3): the region of (log E, ν) each
// topology of the covering set covers (the convex hull of its nearly isotropic sweep points,
// and the points), and the library's entries as black dots.
#pragma once

#include <string>

namespace fabkit::texture {

struct Library;

std::string coverage_svg(const Library& library);

}  // namespace fabkit::texture
