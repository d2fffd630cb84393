// fabkit.joinery(mesh, **options) -> JoineryResult (joinery/pipeline.h).
#include "core/output.h"
#include "core/repair.h"
#include "joinery/outputs.h"
#include "joinery/pipeline.h"
#include "py_common.h"

namespace fabkit::python {

namespace {

joinery::JoineryOptions joinery_options(const py::kwargs& kwargs) {
  joinery::JoineryOptions o;
  Options options("joinery", kwargs);
  std::string method = joinery::method_name(o.method), repair = "auto";
  options.get("method", method);
  options.get("size_mm", o.size_mm);
  options.get("thickness_mm", o.thickness_mm);
  options.get("kerf_mm", o.kerf_mm);
  options.get("sheet_width_mm", o.sheet_width_mm);
  options.get("sheet_height_mm", o.sheet_height_mm);
  options.get("spacing_mm", o.spacing_mm);
  options.get("radius", o.radius);
  options.get("depth_mm", o.depth_mm);
  options.get("delta_deg", o.delta_deg);
  options.get("seed", o.seed);
  options.get("repair", repair);
  options.get("field_file", o.field_file);
  options.get("regularize", o.regularize);
  options.get("rigid_substructures", o.rigid_substructures);
  options.get("sinks", o.sinks);
  options.get("splits", o.splits);
  options.get("input_name", o.input_name);
  options.finish();
  o.method = joinery::parse_method(method);
  o.repair = parse_repair_mode(repair);
  o.validate();
  return o;
}

py::dict part_dict(const joinery::Part& part) {
  py::list cut, engrave;
  for (const Polygon2& ring : part.cut) cut.append(to_numpy(ring));
  for (const joinery::Polyline2& line : part.engrave) engrave.append(to_numpy(line));
  py::dict d;
  d["name"] = part.name;
  d["cut"] = cut;
  d["engrave"] = engrave;
  return d;
}

}  // namespace

void bind_joinery(py::module_& m) {
  using joinery::JoineryResult;
  py::class_<JoineryResult>(m, "JoineryResult", "The result of fabkit.joinery")
      .def_property_readonly("stats", [](const JoineryResult& r) { return to_python(r.stats.to_json()); },
                             "report.json results.stats, as a dict")
      .def_property_readonly("results", [](const JoineryResult& r) { return to_python(r.to_json()); },
                             "report.json results (repair, stats, collisions, blocked), as a dict")
      .def_property_readonly("assembly", [](const JoineryResult& r) { return to_python(assembly_json(r)); },
                             "assembly.json, as a dict")
      .def_property_readonly("mesh", [](const JoineryResult& r) { return r.mesh; }, "The input as used (scaled, repaired)")
      .def_property_readonly("parts",
                             [](const JoineryResult& r) {
                               py::list parts;
                               for (const joinery::Part& p : r.parts) parts.append(part_dict(p));
                               return parts;
                             },
                             "Per piece: name, cut rings ((k, 2) arrays, mm, kerf-compensated) and engraved strokes")
      .def_property_readonly("stages", [](const JoineryResult& r) { return to_python(stage_json(r.stages)); })
      .def_property_readonly("summary", &JoineryResult::summary)
      .def(
          "write",
          [](const JoineryResult& r, const std::string& folder) {
            py::gil_scoped_release release;
            OutputDir dir(folder);
            write_joinery_outputs(r, dir);
            write_result_report("joinery", r.to_json(), r.stages, dir.file("report.json"));
            dir.commit();
          },
          py::arg("folder"), "Writes sheets/, assembly.json, assembly.html, structure.glb and report.json");

  m.def(
      "joinery",
      [](const py::object& mesh, const py::object& progress, const py::kwargs& kwargs) {
        const Mesh input = mesh_argument(mesh);
        const joinery::JoineryOptions o = joinery_options(kwargs);
        const ProgressCallback callback = progress_callback(progress);
        py::gil_scoped_release release;
        return joinery::build(input, o, callback);
      },
      py::arg("mesh"), py::kw_only(), py::arg("progress") = py::none(),
      "Mesh joinery (thesis chapter 3): interlocking flat pieces on laser-cutter sheets with an assembly order.\n"
      "Keywords as `fabkit joinery` (defaults in parentheses): method ('field' | 'waffle'), size_mm (400),\n"
      "thickness_mm (3), kerf_mm (0.15), sheet_width_mm (600), sheet_height_mm (400), spacing_mm (3),\n"
      "radius (0.05), depth_mm (0: max(r/2, 4 thickness)), delta_deg (10), seed (1), repair ('auto' | 'off'),\n"
      "field_file (''), regularize (False), rigid_substructures (False), sinks ([]), splits ([]),\n"
      "input_name ('mesh'); progress: None or callable(kind, stage, fraction, text).");
}

}  // namespace fabkit::python
