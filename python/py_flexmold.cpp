// fabkit.flexmold(mesh, **options) -> FlexmoldResult (flexmold/pipeline.h).
#include "core/output.h"
#include "flexmold/outputs.h"
#include "flexmold/pipeline.h"
#include "py_common.h"

namespace fabkit::python {

namespace {

flexmold::FlexmoldOptions flexmold_options(const py::kwargs& kwargs) {
  flexmold::FlexmoldOptions o;
  Options options("flexmold", kwargs);
  std::string patches = flexmold::patch_method_name(o.patches), repair = "auto";
  options.get("size_mm", o.size_mm);
  options.get("thickness_mm", o.thickness_mm);
  options.get("gap_mm", o.gap_mm);
  options.get("max_stretch", o.max_stretch);
  options.get("patches", patches);
  options.get("patch_count", o.patch_count);
  options.get("resolution", o.resolution);
  options.get("shaking_angle_deg", o.shaking_angle_deg);
  options.get("seed", o.seed);
  options.get("repair", repair);
  options.get("input_name", o.input_name);
  options.finish();
  o.patches = flexmold::parse_patch_method(patches);
  o.repair = parse_repair_mode(repair);
  o.validate();
  return o;
}

}  // namespace

void bind_flexmold(py::module_& m) {
  using flexmold::FlexmoldResult;
  py::class_<FlexmoldResult>(m, "FlexmoldResult", "The result of fabkit.flexmold")
      .def_property_readonly("stats", [](const FlexmoldResult& r) { return to_python(r.stats.to_json()); },
                             "report.json results.stats, as a dict")
      .def_property_readonly("results", [](const FlexmoldResult& r) { return to_python(r.to_json()); },
                             "report.json results (repair, simulation_mesh, patch_attempts, warnings, stats, "
                             "cut_history), as a dict")
      .def_property_readonly("mold", [](const FlexmoldResult& r) { return r.mold.solid_in_casting_orientation(); },
                             "The printable mold in casting orientation (mold.stl)")
      .def_property_readonly("object", [](const FlexmoldResult& r) { return r.object; },
                             "The cast object as used (scaled, repaired), in its own frame")
      .def_property_readonly("simulation_mesh", [](const FlexmoldResult& r) { return r.sim; })
      .def_property_readonly("cut_lines", [](const FlexmoldResult& r) { return polylines_to_numpy(r.cut_lines); },
                             "The kept cuts on the object, (k, 3) arrays in the object's frame")
      .def_property_readonly("casting_rotation",
                             [](const FlexmoldResult& r) {
                               py::array_t<double> a({3, 3});
                               auto v = a.mutable_unchecked<2>();
                               for (int i = 0; i < 3; ++i)
                                 for (int j = 0; j < 3; ++j) v(i, j) = r.mold.casting_rotation(i, j);
                               return a;
                             },
                             "R with mold = R · (object frame); +z is up while casting")
      .def_property_readonly("warnings", [](const FlexmoldResult& r) { return r.warnings; })
      .def_property_readonly("stages", [](const FlexmoldResult& r) { return to_python(stage_json(r.stages)); })
      .def_property_readonly("summary", &FlexmoldResult::summary)
      .def(
          "write",
          [](const FlexmoldResult& r, const std::string& folder) {
            py::gil_scoped_release release;
            OutputDir dir(folder);
            write_flexmold_outputs(r, dir);
            write_result_report("flexmold", r.to_json(), r.stages, dir.file("report.json"));
            dir.commit();
          },
          py::arg("folder"), "Writes mold.stl, mold.3mf, cuts.obj, preview.glb and report.json");

  m.def(
      "flexmold",
      [](const py::object& mesh, const py::object& progress, const py::kwargs& kwargs) {
        const Mesh input = mesh_argument(mesh);
        const flexmold::FlexmoldOptions o = flexmold_options(kwargs);
        const ProgressCallback callback = progress_callback(progress);
        py::gil_scoped_release release;
        return flexmold::make_mold(input, o, callback);
      },
      py::arg("mesh"), py::kw_only(), py::arg("progress") = py::none(),
      "FlexMolds (thesis chapter 4): a flexible one-piece mold with cuts placed by simulated extraction.\n"
      "Keywords as `fabkit flexmold` (defaults in parentheses): size_mm (100), thickness_mm (2.5), gap_mm (0.3),\n"
      "max_stretch (1.5), patches ('auto' | 'vsa' | 'voronoi' | 'field'), patch_count (0: from the area),\n"
      "resolution (30), shaking_angle_deg (10), seed (1), repair ('auto' | 'off'), input_name ('mesh');\n"
      "progress: None or callable(kind, stage, fraction, text).");
}

}  // namespace fabkit::python
