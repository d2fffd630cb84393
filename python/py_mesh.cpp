// fabkit.read_mesh, write_mesh, info and repair.
#include "core/io/mesh_io.h"
#include "core/repair.h"
#include "core/validate.h"
#include "py_common.h"

namespace fabkit::python {

void bind_mesh_functions(py::module_& m) {
  m.def(
      "read_mesh",
      [](const std::string& path) {
        py::gil_scoped_release release;
        return read_mesh(path);
      },
      py::arg("path"), "Reads .off .obj .ply .stl (InputError naming the file, line or byte, and what is wrong)");
  m.def(
      "write_mesh",
      [](const py::object& mesh, const std::string& path, bool binary) {
        const Mesh m = mesh_argument(mesh);
        WriteOptions options;
        options.binary = binary;
        py::gil_scoped_release release;
        write_mesh(m, path, options);
      },
      py::arg("mesh"), py::arg("path"), py::kw_only(), py::arg("binary") = true,
      "Writes by extension: .off .obj .ply .stl .3mf .glb (PLY and STL binary unless binary=False)");
  m.def(
      "info",
      [](const py::object& mesh, bool self_intersections) {
        const Mesh m = mesh_argument(mesh);
        InfoOptions options;
        options.self_intersections = self_intersections;
        MeshInfo info;
        {
          py::gil_scoped_release release;
          info = mesh_info(m, options);
        }
        return to_python(to_json(info));
      },
      py::arg("mesh"), py::kw_only(), py::arg("self_intersections") = true,
      "Counts, topology, defects, genus, volume and bounding box, as the keys of `fabkit info --json`");
  m.def(
      "repair",
      [](const py::object& mesh, const py::object& progress) {
        const Mesh m = mesh_argument(mesh);
        RepairOptions options;
        const ProgressCallback callback = progress_callback(progress);
        StageLog log(callback);
        if (const auto cb = log.detail_callback())
          options.on_progress = [cb](double f, const char* what) { cb(f, what); };
        RepairResult result;
        {
          py::gil_scoped_release release;
          auto stage = log.stage("repair");
          result = repair_mesh(m, options);
        }
        return py::make_tuple(result.mesh, to_python(to_json(result.summary)));
      },
      py::arg("mesh"), py::kw_only(), py::arg("progress") = py::none(),
      "Makes the mesh closed, manifold, outward-oriented and free of self-intersections; returns (mesh, summary) "
      "with the summary as the `results` of `fabkit repair`'s report.json");
}

}  // namespace fabkit::python
