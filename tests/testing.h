// Shared test helpers: where the test models live, and loading them.
#pragma once

#include <string>

#include "core/mesh.h"

namespace fabkit::testing {

//! Path of a libcgal-demo model extracted by scripts/setup.sh, e.g. model_path("bunny00").
std::string model_path(const std::string& name);
//! Reads a libcgal-demo model (fails the test with a clear message if setup was not run).
Mesh load_model(const std::string& name);
//! The same, uniformly scaled about the origin so that its largest bounding-box extent is size_mm.
Mesh load_model_scaled(const std::string& name, double size_mm);
//! A fresh empty temporary directory, removed at process exit.
std::string temp_dir();

}  // namespace fabkit::testing
