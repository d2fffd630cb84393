// `import fabkit`: the library's pipelines from Python (pybind11). Meshes go in and out as numpy
// arrays, options as keyword arguments, statistics as dicts; errors raise fabkit.InputError
// (a ValueError), fabkit.InfeasibleError or fabkit.InternalError (RuntimeErrors) with the one-line
// message the CLI prints. The GIL is released while a pipeline runs.
#include "core/report.h"
#include "py_common.h"

PYBIND11_MODULE(fabkit, m) {
  using namespace fabkit::python;
  m.doc() = "fabkit: turn 3D models into things cheap machines can make (joinery, FlexMolds, elastic textures)";
  m.attr("__version__") = fabkit::fabkit_version();
  m.attr("git_commit") = fabkit::fabkit_git_commit();
  bind_common(m);
  bind_mesh_functions(m);
  bind_joinery(m);
  bind_flexmold(m);
  bind_texture(m);
}
