// What the modules of the Python bindings share: meshes as numpy arrays, JSON as Python objects,
// keyword options checked against the options structs, and the progress callback (which also
// lets Ctrl-C interrupt a long run).
#pragma once

#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <set>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/polygon2.h"
#include "core/progress.h"
#include "core/report.h"

namespace fabkit::python {

namespace py = pybind11;

using Points = py::array_t<double, py::array::c_style | py::array::forcecast>;
using Indices = py::array_t<int, py::array::c_style | py::array::forcecast>;

//! An (n, 3) float64 array of positions and an (m, 3) int32 array of faces.
Points to_numpy(const std::vector<Vec3>& points);
Points to_numpy(const std::vector<Vec2>& points);
Indices to_numpy(const std::vector<Tri>& faces);
//! A Mesh from (n, 3) positions (any real or integer dtype) and (m, 3) faces (an integer dtype);
//! ValueError for bad shapes, dtypes, non-finite coordinates or indices out of range.
Mesh mesh_from_numpy(const py::array& vertices, const py::array& faces);
//! A Python list of (k, 3) arrays.
py::list polylines_to_numpy(const std::vector<std::vector<Vec3>>& lines);

//! JSON as the Python object json.loads would give.
py::object to_python(const Json& json);

//! [{"name", "seconds"}, ...] of a result's stages.
Json stage_json(const std::vector<StageTime>& stages);
//! report.json for a result written from Python: command "COMMAND (python)", its stages and
//! `results` (no command line, no parameters).
void write_result_report(const std::string& command, const Json& results, const std::vector<StageTime>& stages,
                         const std::string& path);

//! Keyword options: get() sets a field when its keyword was given (TypeError naming the keyword
//! if the value has the wrong type); finish() raises TypeError for keywords nobody took.
class Options {
 public:
  Options(const char* function, const py::kwargs& kwargs);
  template <class T>
  void get(const char* name, T& field) {
    if (!kwargs_.contains(name)) return;
    used_.insert(name);
    try {
      field = kwargs_[name].cast<T>();
    } catch (const py::cast_error&) {
      throw py::type_error(std::string(function_) + "(): " + name + " has the wrong type (" +
                           std::string(py::str(py::type::of(kwargs_[name]).attr("__name__"))) + ")");
    }
  }
  bool has(const char* name) const { return kwargs_.contains(name); }
  void finish() const;

 private:
  const char* function_;
  py::kwargs kwargs_;
  std::set<std::string> used_;
};

//! The `progress` keyword: None, or a callable (kind, stage, fraction, text) with kind one of
//! "begin", "update", "end", "abandon", "message". The returned callback takes the GIL to call
//! it, and on every event checks for a pending Ctrl-C (KeyboardInterrupt ends the run).
ProgressCallback progress_callback(const py::object& callable);

//! Registers Mesh, the exceptions and the helpers of this file on `m`.
void bind_common(py::module_& m);
void bind_mesh_functions(py::module_& m);
void bind_joinery(py::module_& m);
void bind_flexmold(py::module_& m);
void bind_texture(py::module_& m);

//! The mesh argument of a function: a fabkit.Mesh or a (vertices, faces) pair.
Mesh mesh_argument(const py::object& mesh);

}  // namespace fabkit::python
