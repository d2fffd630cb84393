// fabkit.texture: enumerate, tile and homogenize (texture/*_pipeline.h), fit (texture/fit.h),
// read_library and lookup (texture/library.h).
#include "core/error.h"
#include "core/io/text_output.h"
#include "core/output.h"
#include "texture/fit.h"
#include "texture/fit_svg.h"
#include "texture/library.h"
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

texture::Matrix6d matrix6_from(const py::object& o) {
  const auto a = o.cast<py::array_t<double, py::array::c_style | py::array::forcecast>>();
  if (a.ndim() != 2 || a.shape(0) != 6 || a.shape(1) != 6) throw InputError("C must be a 6 x 6 array (MPa)");
  texture::Matrix6d m;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) m(i, j) = a.at(i, j);
  return m;
}

py::object pattern_dict(const texture::Pattern& p) { return to_python(Json::parse(texture::pattern_to_json(p))); }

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

  using texture::FitResult;
  py::class_<FitResult>(m, "FitResult", "The result of fabkit.texture.fit")
      .def_property_readonly("stats", [](const FitResult& r) { return to_python(r.stats.to_json()); })
      .def_property_readonly("pattern", [](const FitResult& r) { return pattern_dict(r.pattern); },
                             "The fitted pattern as the dict of its pattern.json")
      .def_property_readonly("C", [](const FitResult& r) { return matrix6(r.solution.C); }, "C^H of the fitted pattern")
      .def_property_readonly("S", [](const FitResult& r) { return matrix6(r.solution.S); }, "S^H of the fitted pattern")
      .def_property_readonly("summary", &FitResult::summary)
      .def("write", [](const FitResult& r, const std::string& folder, const py::object& target) {
        const texture::Matrix6d s = target.is_none() ? r.solution.S : matrix6_from(target);
        py::gil_scoped_release release;
        OutputDir dir(folder);
        texture::write_pattern(dir.file("pattern.json"), r.pattern);
        write_text_file(dir.file("convergence.svg"), texture::convergence_svg(r.stats, texture::describe_compliance(s)));
        Json results;
        results["stats"] = r.stats.to_json();
        write_result_report("texture fit", results, r.stages, dir.file("report.json"));
        dir.commit();
      }, py::arg("folder"), py::kw_only(), py::arg("target_S") = py::none(),
         "pattern.json, convergence.svg (target marked at target_S, default the fitted S) and report.json");
  m.def("fit", [](const std::string& path, const py::object& E, const py::object& nu, const py::object& C,
                  const py::object& progress, const py::kwargs& kwargs) {
    Options options("fit", kwargs);
    texture::FitOptions o;
    options.get("base_E_mpa", o.youngs_modulus_mpa);
    options.get("base_nu", o.poisson_ratio);
    options.get("cell_size_mm", o.cell_size_mm);
    options.get("d_min_mm", o.d_min_mm);
    options.get("resolution", o.resolution);
    options.get("max_iterations", o.max_iterations);
    options.get("proximity", o.proximity_weight);
    options.get("tolerance", o.tolerance);
    options.finish();
    o.validate();
    const bool isotropic = !E.is_none() || !nu.is_none();
    if (isotropic == !C.is_none()) throw InputError("give the target as E and nu, or as C, not both");
    if (isotropic && (E.is_none() || nu.is_none())) throw InputError("E and nu go together");
    const texture::FitTarget target = isotropic ? texture::FitTarget::isotropic(E.cast<double>(), nu.cast<double>())
                                                : texture::FitTarget::stiffness(matrix6_from(C), "C");
    const ProgressCallback callback = progress_callback(progress);
    py::gil_scoped_release release;
    const texture::Pattern start = texture::read_pattern(path);
    try {
      return texture::fit_pattern(start, target, o, callback);
    } catch (const InputError& e) {
      throw InputError(path + ": " + e.what());
    }
  }, py::arg("path"), py::kw_only(), py::arg("E") = py::none(), py::arg("nu") = py::none(), py::arg("C") = py::none(),
        py::arg("progress") = py::none(),
        "A pattern (.json) fitted to an isotropic E (MPa) and nu, or to a 6 x 6 stiffness C (MPa), as `fabkit\n"
        "texture fit`; stats['reached'] says whether the target was met. Keywords: base_E_mpa (200), base_nu\n"
        "(0.35), cell_size_mm, d_min_mm (0.3), resolution (0: automatic), max_iterations (40), proximity, tolerance.");

  using texture::Library;
  py::class_<Library>(m, "Library", "A texture library (library.json of `fabkit texture library build`)")
      .def_property_readonly("stats", [](const Library& l) { return to_python(l.stats.to_json()); })
      .def_property_readonly("entries", [](const Library& l) {
        py::list out;
        for (const auto& e : l.entries) out.append(to_python(e.to_json()));
        return out;
      }, "Per entry: topology, target {E, nu}, E, nu, G, anisotropy, relative_error, resolution, pattern");
  m.def("read_library", [](const py::object& path) {
    const std::string p = path.is_none() ? texture::default_library_path() : path.cast<std::string>();
    py::gil_scoped_release release;
    return texture::read_library(p);
  }, py::arg("path") = py::none(), "Reads a library.json (default: the shipped library)");

  using texture::LookupPatternResult;
  struct Lookup {
    Library library;
    LookupPatternResult result;
  };
  py::class_<Lookup>(m, "LookupResult", "The result of fabkit.texture.lookup")
      .def_property_readonly("stats", [](const Lookup& l) { return to_python(l.result.to_json(l.library)); })
      .def_property_readonly("pattern", [](const Lookup& l) { return pattern_dict(l.result.pattern); })
      .def_property_readonly("summary", [](const Lookup& l) { return l.result.summary(l.library); })
      .def("write", [](const Lookup& l, const std::string& folder) {
        py::gil_scoped_release release;
        OutputDir dir(folder);
        texture::write_pattern(dir.file("pattern.json"), l.result.pattern);
        Json results;
        results["stats"] = l.result.to_json(l.library);
        write_result_report("texture lookup", results, l.result.stages, dir.file("report.json"));
        dir.commit();
      }, py::arg("folder"), "pattern.json and report.json, as `fabkit texture lookup`");
  m.def("lookup", [](double E, double nu, const py::object& library, bool fit, int max_iterations,
                     const py::object& progress) {
    const std::string path = library.is_none() ? texture::default_library_path() : library.cast<std::string>();
    const ProgressCallback callback = progress_callback(progress);
    py::gil_scoped_release release;
    Lookup out{texture::read_library(path), {}};
    texture::LookupOptions o;
    o.fit = fit;
    o.max_iterations = max_iterations;
    out.result = texture::lookup_pattern(out.library, path, E, nu, o, callback);
    return out;
  }, py::arg("E"), py::arg("nu"), py::kw_only(), py::arg("library") = py::none(), py::arg("fit") = true,
        py::arg("max_iterations") = 20, py::arg("progress") = py::none(),
        "The library's pattern for an isotropic E (MPa) and nu, as `fabkit texture lookup`: the nearest entry,\n"
        "fitted to the target unless fit=False. InfeasibleError outside the coverage.");
}

}  // namespace fabkit::python
