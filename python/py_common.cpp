#include "py_common.h"

#include "core/error.h"

namespace fabkit::python {

Points to_numpy(const std::vector<Vec3>& points) {
  Points out({static_cast<py::ssize_t>(points.size()), py::ssize_t{3}});
  auto a = out.mutable_unchecked<2>();
  for (size_t i = 0; i < points.size(); ++i)
    for (int k = 0; k < 3; ++k) a(i, k) = points[i][k];
  return out;
}

Points to_numpy(const std::vector<Vec2>& points) {
  Points out({static_cast<py::ssize_t>(points.size()), py::ssize_t{2}});
  auto a = out.mutable_unchecked<2>();
  for (size_t i = 0; i < points.size(); ++i)
    for (int k = 0; k < 2; ++k) a(i, k) = points[i][k];
  return out;
}

Indices to_numpy(const std::vector<Tri>& faces) {
  Indices out({static_cast<py::ssize_t>(faces.size()), py::ssize_t{3}});
  auto a = out.mutable_unchecked<2>();
  for (size_t i = 0; i < faces.size(); ++i)
    for (int k = 0; k < 3; ++k) a(i, k) = faces[i][k];
  return out;
}

Mesh mesh_from_numpy(const py::array& vertices_in, const py::array& faces_in) {
  if (!vertices_in || !faces_in) throw py::type_error("Mesh: vertices and faces must be arrays");
  const char vk = vertices_in.dtype().kind(), fk = faces_in.dtype().kind();
  if (vertices_in.ndim() != 2 || vertices_in.shape(1) != 3 || (vk != 'f' && vk != 'i' && vk != 'u'))
    throw py::value_error("Mesh: vertices must be an (n, 3) array of numbers");
  if (faces_in.ndim() != 2 || faces_in.shape(1) != 3 || (fk != 'i' && fk != 'u'))
    throw py::value_error("Mesh: faces must be an (m, 3) array of integers");
  // Indices are read as 64-bit so that none wraps into range on the way to int.
  const Points vertices = Points::ensure(vertices_in);
  const auto faces = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(faces_in);
  if (!vertices || !faces) throw py::value_error("Mesh: cannot read the arrays as numbers");
  Mesh mesh;
  const auto v = vertices.unchecked<2>();
  const auto f = faces.unchecked<2>();
  mesh.positions.resize(v.shape(0));
  for (py::ssize_t i = 0; i < v.shape(0); ++i) {
    mesh.positions[i] = Vec3(v(i, 0), v(i, 1), v(i, 2));
    if (!mesh.positions[i].allFinite())
      throw py::value_error("Mesh: vertex " + std::to_string(i) + " has a NaN or infinite coordinate");
  }
  mesh.faces.resize(f.shape(0));
  for (py::ssize_t i = 0; i < f.shape(0); ++i)
    for (int k = 0; k < 3; ++k) {
      const long long index = f(i, k);
      if (index < 0 || index >= mesh.num_vertices())
        throw py::value_error("Mesh: face " + std::to_string(i) + " uses vertex " + std::to_string(index) +
                              ", outside [0, " + std::to_string(mesh.num_vertices()) + ")");
      mesh.faces[i][k] = static_cast<int>(index);
    }
  return mesh;
}

py::list polylines_to_numpy(const std::vector<std::vector<Vec3>>& lines) {
  py::list out;
  for (const auto& line : lines) out.append(to_numpy(line));
  return out;
}

py::object to_python(const Json& json) { return py::module_::import("json").attr("loads")(json.dump()); }

Json stage_json(const std::vector<StageTime>& stages) {
  Json out = Json::array();
  for (const StageTime& s : stages) out.push_back({{"name", s.name}, {"seconds", s.seconds}});
  return out;
}

void write_result_report(const std::string& command, const Json& results, const std::vector<StageTime>& stages,
                         const std::string& path) {
  Report report(command + " (python)", 0, nullptr);
  report.add_stages(stages);
  report.results() = results;
  report.write(path);
}

Options::Options(const char* function, const py::kwargs& kwargs) : function_(function), kwargs_(kwargs) {}

void Options::finish() const {
  for (const auto& item : kwargs_) {
    const std::string name = py::str(item.first);
    if (!used_.count(name))
      throw py::type_error(std::string(function_) + "() got an unexpected keyword argument '" + name + "'");
  }
}

ProgressCallback progress_callback(const py::object& callable) {
  const bool call = !callable.is_none();
  if (call && !PyCallable_Check(callable.ptr())) throw py::type_error("progress must be None or a callable");
  struct State {
    py::object function;
    bool call = false;
    std::string detail;  // what the last "update" said (kUpdateSame repeats it)
  };
  auto state = std::make_shared<State>(State{callable, call, {}});
  return [state](const ProgressEvent& e) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    if (e.kind == ProgressEvent::Kind::kBeginStage) state->detail.clear();
    if (e.kind == ProgressEvent::Kind::kUpdate) state->detail = std::string(e.text);
    if (!state->call) return;
    static const char* const kinds[] = {"begin", "update", "update", "end", "abandon", "message"};
    const bool update = e.kind == ProgressEvent::Kind::kUpdate || e.kind == ProgressEvent::Kind::kUpdateSame;
    state->function(kinds[static_cast<int>(e.kind)], std::string(e.stage), e.fraction,
                    update ? state->detail : std::string(e.text));
  };
}

Mesh mesh_argument(const py::object& mesh) {
  if (py::isinstance<Mesh>(mesh)) return mesh.cast<Mesh>();
  if (py::isinstance<py::tuple>(mesh) || py::isinstance<py::list>(mesh)) {
    const py::sequence pair = mesh;
    if (pair.size() == 2)
      return mesh_from_numpy(py::array::ensure(pair[0]), py::array::ensure(pair[1]));
  }
  throw py::type_error("mesh must be a fabkit.Mesh or a (vertices, faces) pair of arrays");
}

void bind_common(py::module_& m) {
  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<InfeasibleError>(m, "InfeasibleError", PyExc_RuntimeError);
  py::register_exception<InternalError>(m, "InternalError", PyExc_RuntimeError);

  py::class_<Mesh>(m, "Mesh", "A triangle mesh: vertices (n, 3) float64 and faces (m, 3) int32, counter-clockwise "
                              "seen from outside")
      .def(py::init([](const py::array& vertices, const py::array& faces) { return mesh_from_numpy(vertices, faces); }),
           py::arg("vertices"), py::arg("faces"))
      .def_property_readonly("vertices", [](const Mesh& mesh) { return to_numpy(mesh.positions); },
                             "Positions, an (n, 3) float64 array (a copy)")
      .def_property_readonly("faces", [](const Mesh& mesh) { return to_numpy(mesh.faces); },
                             "Triangles, an (m, 3) int32 array of vertex indices (a copy)")
      .def_property_readonly("num_vertices", &Mesh::num_vertices)
      .def_property_readonly("num_faces", &Mesh::num_faces)
      .def("__repr__", [](const Mesh& mesh) {
        return "<fabkit.Mesh " + std::to_string(mesh.num_vertices()) + " vertices, " +
               std::to_string(mesh.num_faces()) + " faces>";
      });
}

}  // namespace fabkit::python
