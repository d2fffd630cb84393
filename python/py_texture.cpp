// fabkit.texture: enumerate, tile and homogenize (texture/*_pipeline.h).
#include "core/output.h"
#include "texture/enumerate_pipeline.h"
#include "texture/homogenize_pipeline.h"
#include "texture/tet_mesh.h"
#include "texture/tile_pipeline.h"
#include "py_common.h"

namespace fabkit::python {

namespace {

texture::CellSourceOptions source_options(Options& options) {
  texture::CellSourceOptions o;
  options.get("cell_size_mm", o.cell_size_mm);
  options.get("thickness_mm", o.thickness_mm);
  options.get("d_min_mm", o.d_min_mm);
  options.get("resolution", o.resolution);
  return o;
}

py::array_t<double> matrix6(const texture::Matrix6d& m) {
  py::array_t<double> a({6, 6});
  auto v = a.mutable_unchecked<2>();
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) v(i, j) = m(i, j);
  return a;
}

py::tuple tets_to_numpy(const texture::TetMesh& tets) {
  py::array_t<int> t({static_cast<py::ssize_t>(tets.tets.size()), py::ssize_t{4}});
  auto v = t.mutable_unchecked<2>();
  for (size_t i = 0; i < tets.tets.size(); ++i)
    for (int k = 0; k < 4; ++k) v(i, k) = tets.tets[i][k];
  return py::make_tuple(to_numpy(tets.nodes), t);
}

}  // namespace

void bind_texture(py::module_& parent) {
  py::module_ m = parent.def_submodule("texture", "Elastic textures (thesis chapter 5)");
  using texture::EnumerateResult;
  using texture::HomogenizeResult;
  using texture::TileResult;

  py::class_<EnumerateResult>(m, "EnumerateResult", "The result of fabkit.texture.enumerate")
      .def_property_readonly("stats", [](const EnumerateResult& r) { return to_python(r.stats.to_json()); })
      .def_property_readonly("topologies", [](const EnumerateResult& r) {
        py::list out;
        for (const auto& t : r.enumeration.topologies) {
          py::list edges;
          for (const auto& e : t.edges) edges.append(py::make_tuple(e[0], e[1]));
          py::dict d;
          d["id"] = t.id;
          d["edges"] = edges;
          d["printable_at_default"] = t.printable_at_default;
          d["family"] = t.family;
          out.append(d);
        }
        return out;
      }, "Per topology: id, edges (pairs of base nodes), printable_at_default, family")
      .def_property_readonly("summary", &EnumerateResult::summary)
      .def("write", [](const EnumerateResult& r, const std::string& folder, bool wires) {
        py::gil_scoped_release release;
        OutputDir dir(folder);
        write_enumerate_outputs(r, wires, dir);
        Json results;
        results["stats"] = r.stats.to_json();
        write_result_report("texture enumerate", results, r.stages, dir.file("report.json"));
        dir.commit();
      }, py::arg("folder"), py::kw_only(), py::arg("wires") = false);
  m.def("enumerate", [](const py::object& progress) {
    const ProgressCallback callback = progress_callback(progress);
    py::gil_scoped_release release;
    return texture::enumerate(texture::EnumerateOptions{}, callback);
  }, py::kw_only(), py::arg("progress") = py::none(), "The truss topologies of thesis §5.3 (as `fabkit texture enumerate`)");

  py::class_<TileResult>(m, "TileResult", "The result of fabkit.texture.tile")
      .def_property_readonly("stats", [](const TileResult& r) { return to_python(r.stats.to_json()); })
      .def_property_readonly("block", [](const TileResult& r) { return r.block; }, "The tiled surface (tile.stl), mm")
      .def_property_readonly("cell_tets", [](const TileResult& r) { return tets_to_numpy(r.cell.tets); },
                             "The periodic cell as (nodes (n, 3) mm, tets (m, 4))")
      .def_property_readonly("summary", &TileResult::summary)
      .def("write", [](const TileResult& r, const std::string& folder) {
        py::gil_scoped_release release;
        OutputDir dir(folder);
        write_tile_outputs(r, dir);
        Json results;
        results["stats"] = r.stats.to_json();
        write_result_report("texture tile", results, r.stages, dir.file("report.json"));
        dir.commit();
      }, py::arg("folder"));
  m.def("tile", [](const std::string& path, const py::object& progress, const py::kwargs& kwargs) {
    Options options("tile", kwargs);
    texture::TileOptions o;
    options.get("cells", o.cells);
    o.source = source_options(options);
    options.finish();
    const ProgressCallback callback = progress_callback(progress);
    py::gil_scoped_release release;
    const texture::CellSource source = texture::read_cell_source(path, o.source);
    return texture::tile(source, o, callback);
  }, py::arg("path"), py::kw_only(), py::arg("progress") = py::none(),
        "A printable block of a pattern (.json) or .wire cell, as `fabkit texture tile`. Keywords: cells\n"
        "((3, 3, 1)), cell_size_mm (0: the pattern's), thickness_mm (.wire only, 0: 0.5), d_min_mm (0.3),\n"
        "resolution (0: automatic).");

  py::class_<HomogenizeResult>(m, "HomogenizeResult", "The result of fabkit.texture.homogenize")
      .def_property_readonly("stats", [](const HomogenizeResult& r) { return to_python(r.stats.to_json()); })
      .def_property_readonly("C", [](const HomogenizeResult& r) { return matrix6(r.solution.stiffness); },
                             "C^H, 6 × 6, Voigt xx yy zz yz zx xy with engineering shear (MPa)")
      .def_property_readonly("S", [](const HomogenizeResult& r) { return matrix6(r.stats.S); }, "S^H = (C^H)^-1")
      .def_property_readonly("summary", &HomogenizeResult::summary);
  m.def("homogenize", [](const std::string& path, const py::object& progress, const py::kwargs& kwargs) {
    Options options("homogenize", kwargs);
    texture::HomogenizeOptions o;
    options.get("E_mpa", o.youngs_modulus_mpa);
    options.get("nu", o.poisson_ratio);
    const bool source = texture::is_cell_source(path);
    if (source) o.source = source_options(options);
    options.finish();
    const ProgressCallback callback = progress_callback(progress);
    py::gil_scoped_release release;
    if (source) return texture::homogenize(texture::read_cell_source(path, o.source), o, callback);
    return texture::homogenize(texture::read_tet_mesh(path), path, o, callback);
  }, py::arg("path"), py::kw_only(), py::arg("progress") = py::none(),
        "C^H of a periodic tet cell (.msh, .mesh) or of a pattern (.json) / .wire meshed here, as `fabkit\n"
        "texture homogenize`. Keywords: E_mpa (200), nu (0.35); for patterns also cell_size_mm, thickness_mm,\n"
        "d_min_mm, resolution.");
}

}  // namespace fabkit::python
