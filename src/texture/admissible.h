// Whether a pattern may be printed as it stands, before it is meshed: well formed, inside its
// parameter bounds and free of self-intersections (validate_pattern, §5.3 "no self-intersection"),
// every bar at least d_min thick at the cell size it is made at (§5.2 criterion 2), and every node
// supported (the support test of §5.3 "Printability", Fig. 5.12). The checks after meshing (one
// connected solid, no enclosed voids) are cell_checks.h's. Shared by the fit and the sweeps.
#pragma once

#include <string>

#include "texture/pattern.h"

namespace fabkit::texture {

//! Why `pattern` is not admissible at `cell_size_mm` (0: its own) with thinnest bar `d_min_mm`,
//! or "" if it is.
std::string inadmissible_reason(const Pattern& pattern, double cell_size_mm, double d_min_mm);

}  // namespace fabkit::texture
