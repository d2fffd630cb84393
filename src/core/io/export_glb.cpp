// Binary glTF preview export through tinygltf 2.7. The Debian package ships tinygltf compiled
// (with its stb image code), so the header is included without TINYGLTF_IMPLEMENTATION.
#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/io/mesh_io.h"

namespace fabkit {
namespace {

constexpr int kComponentFloat = TINYGLTF_COMPONENT_TYPE_FLOAT;
constexpr int kComponentUint = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;

// Builds the single buffer and its views/accessors; bufferView offsets stay 4-byte aligned as
// the spec requires for float and uint32 data.
class GltfBuilder {
 public:
  explicit GltfBuilder(tinygltf::Model& model) : model_(model) { model_.buffers.emplace_back(); }

  //! VEC3 float accessor; `with_bounds` sets min/max (required for POSITION).
  int add_vec3(const std::vector<Eigen::Vector3f>& data, bool with_bounds) {
    const int view = add_view(data.data(), data.size() * sizeof(Eigen::Vector3f), TINYGLTF_TARGET_ARRAY_BUFFER);
    tinygltf::Accessor accessor;
    accessor.bufferView = view;
    accessor.componentType = kComponentFloat;
    accessor.type = TINYGLTF_TYPE_VEC3;
    accessor.count = data.size();
    if (with_bounds) {
      Eigen::Vector3f lo = data.front(), hi = data.front();
      for (const Eigen::Vector3f& p : data) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      accessor.minValues = {lo.x(), lo.y(), lo.z()};
      accessor.maxValues = {hi.x(), hi.y(), hi.z()};
    }
    model_.accessors.push_back(std::move(accessor));
    return static_cast<int>(model_.accessors.size()) - 1;
  }

  int add_indices(const std::vector<std::uint32_t>& data) {
    const int view = add_view(data.data(), data.size() * sizeof(std::uint32_t),
                              TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    tinygltf::Accessor accessor;
    accessor.bufferView = view;
    accessor.componentType = kComponentUint;
    accessor.type = TINYGLTF_TYPE_SCALAR;
    accessor.count = data.size();
    model_.accessors.push_back(std::move(accessor));
    return static_cast<int>(model_.accessors.size()) - 1;
  }

  int add_material(const Eigen::Vector3f& color, const std::string& name, bool unlit) {
    tinygltf::Material material;
    material.name = name;
    material.pbrMetallicRoughness.baseColorFactor = {color.x(), color.y(), color.z(), 1.0};
    material.pbrMetallicRoughness.metallicFactor = 0.0;
    material.pbrMetallicRoughness.roughnessFactor = 0.8;
    // Previews often show open or badly oriented meshes; back faces must not vanish.
    material.doubleSided = true;
    if (unlit) {
      material.extensions["KHR_materials_unlit"] = tinygltf::Value(tinygltf::Value::Object());
      if (std::find(model_.extensionsUsed.begin(), model_.extensionsUsed.end(), "KHR_materials_unlit") ==
          model_.extensionsUsed.end()) {
        model_.extensionsUsed.push_back("KHR_materials_unlit");
      }
    }
    model_.materials.push_back(std::move(material));
    return static_cast<int>(model_.materials.size()) - 1;
  }

  void add_node(tinygltf::Mesh mesh) {
    model_.meshes.push_back(std::move(mesh));
    tinygltf::Node node;
    node.name = model_.meshes.back().name;
    node.mesh = static_cast<int>(model_.meshes.size()) - 1;
    model_.nodes.push_back(std::move(node));
    model_.scenes[0].nodes.push_back(static_cast<int>(model_.nodes.size()) - 1);
  }

 private:
  int add_view(const void* data, size_t bytes, int target) {
    std::vector<unsigned char>& buffer = model_.buffers[0].data;
    buffer.resize((buffer.size() + 3) / 4 * 4);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = buffer.size();
    view.byteLength = bytes;
    view.target = target;
    buffer.resize(buffer.size() + bytes);
    std::memcpy(buffer.data() + view.byteOffset, data, bytes);
    model_.bufferViews.push_back(std::move(view));
    return static_cast<int>(model_.bufferViews.size()) - 1;
  }

  tinygltf::Model& model_;
};

// glTF requires unit normals; degenerate faces and isolated vertices get +z instead of zero.
Eigen::Vector3f safe_unit(const Vec3& n) {
  const double len = n.norm();
  return len > 0.0 ? Eigen::Vector3f((n / len).cast<float>()) : Eigen::Vector3f(0.0f, 0.0f, 1.0f);
}

Vec3 area_normal(const Mesh& mesh, const Tri& t) {
  return (mesh.positions[t[1]] - mesh.positions[t[0]]).cross(mesh.positions[t[2]] - mesh.positions[t[0]]);
}

void check_part(const GlbScene::Part& part, const std::string& path) {
  const int nv = part.mesh.num_vertices();
  const std::string who = "part '" + part.name + "'";
  for (int f = 0; f < part.mesh.num_faces(); ++f) {
    for (int v : part.mesh.faces[f]) {
      if (v < 0 || v >= nv) {
        throw InputError(path + ": cannot write: " + who + " face " + std::to_string(f) +
                         " has vertex index " + std::to_string(v) + " out of range [0, " +
                         std::to_string(nv) + ")");
      }
    }
  }
  if (!part.face_colors.empty() && part.face_colors.size() != part.mesh.faces.size()) {
    throw InputError(path + ": cannot write: " + who + " has " + std::to_string(part.face_colors.size()) +
                     " face colours for " + std::to_string(part.mesh.faces.size()) + " faces");
  }
  if (part.face_colors.empty() && !part.vertex_colors.empty() &&
      part.vertex_colors.size() != part.mesh.positions.size()) {
    throw InputError(path + ": cannot write: " + who + " has " + std::to_string(part.vertex_colors.size()) +
                     " vertex colours for " + std::to_string(part.mesh.positions.size()) + " vertices");
  }
}

// Per-face colours: every face gets its own three vertices (flat shading, one colour each).
tinygltf::Primitive flat_primitive(const GlbScene::Part& part, GltfBuilder& builder) {
  const Mesh& mesh = part.mesh;
  std::vector<Eigen::Vector3f> positions, normals, colors;
  positions.reserve(mesh.faces.size() * 3);
  normals.reserve(mesh.faces.size() * 3);
  colors.reserve(mesh.faces.size() * 3);
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const Eigen::Vector3f n = safe_unit(area_normal(mesh, mesh.faces[f]));
    for (int v : mesh.faces[f]) {
      positions.push_back(mesh.positions[v].cast<float>());
      normals.push_back(n);
      colors.push_back(part.face_colors[f]);
    }
  }
  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  primitive.attributes["POSITION"] = builder.add_vec3(positions, true);
  primitive.attributes["NORMAL"] = builder.add_vec3(normals, false);
  primitive.attributes["COLOR_0"] = builder.add_vec3(colors, false);
  return primitive;
}

// Shared vertices with area-weighted vertex normals, COLOR_0 if vertex colours are given.
tinygltf::Primitive smooth_primitive(const GlbScene::Part& part, GltfBuilder& builder) {
  const Mesh& mesh = part.mesh;
  std::vector<Vec3> accumulated(mesh.positions.size(), Vec3::Zero());
  std::vector<std::uint32_t> indices;
  indices.reserve(mesh.faces.size() * 3);
  for (const Tri& t : mesh.faces) {
    const Vec3 n = area_normal(mesh, t);
    for (int v : t) {
      accumulated[v] += n;
      indices.push_back(static_cast<std::uint32_t>(v));
    }
  }
  std::vector<Eigen::Vector3f> positions, normals;
  positions.reserve(mesh.positions.size());
  normals.reserve(mesh.positions.size());
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    positions.push_back(mesh.positions[v].cast<float>());
    normals.push_back(safe_unit(accumulated[v]));
  }
  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  primitive.attributes["POSITION"] = builder.add_vec3(positions, true);
  primitive.attributes["NORMAL"] = builder.add_vec3(normals, false);
  if (!part.vertex_colors.empty()) primitive.attributes["COLOR_0"] = builder.add_vec3(part.vertex_colors, false);
  primitive.indices = builder.add_indices(indices);
  return primitive;
}

void write_bytes(const std::string& path, const std::string& data) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) throw InputError(path + ": cannot write file (folder missing or not writable)");
  const size_t written = std::fwrite(data.data(), 1, data.size(), file);
  const bool close_failed = std::fclose(file) != 0;
  if (written != data.size() || close_failed) throw InputError(path + ": write failed (disk full?)");
}

}  // namespace

void write_glb(const GlbScene& scene, const std::string& path) {
  for (const GlbScene::Part& part : scene.parts) check_part(part, path);

  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "fabkit";
  model.scenes.emplace_back();
  model.scenes[0].name = "fabkit";  // tinygltf writes a scene with no fields as null (invalid)
  model.defaultScene = 0;
  GltfBuilder builder(model);

  for (size_t i = 0; i < scene.parts.size(); ++i) {
    const GlbScene::Part& part = scene.parts[i];
    if (part.mesh.faces.empty()) continue;  // accessors may not be empty
    tinygltf::Mesh mesh;
    mesh.name = part.name.empty() ? "part " + std::to_string(i) : part.name;
    const bool colored = !part.face_colors.empty() || !part.vertex_colors.empty();
    // COLOR_0 multiplies the base colour, so coloured parts get a white material.
    tinygltf::Primitive primitive =
        !part.face_colors.empty() ? flat_primitive(part, builder) : smooth_primitive(part, builder);
    primitive.material =
        builder.add_material(colored ? Eigen::Vector3f(1.0f, 1.0f, 1.0f) : part.color, mesh.name, false);
    mesh.primitives.push_back(std::move(primitive));
    builder.add_node(std::move(mesh));
  }

  for (size_t i = 0; i < scene.lines.size(); ++i) {
    const GlbScene::Lines& lines = scene.lines[i];
    tinygltf::Mesh mesh;
    mesh.name = lines.name.empty() ? "lines " + std::to_string(i) : lines.name;
    int material = -1;
    for (const std::vector<Vec3>& polyline : lines.polylines) {
      if (polyline.size() < 2) continue;  // a strip needs two points
      // Lines have no normals to shade with; unlit keeps their colour exact in viewers.
      if (material < 0) material = builder.add_material(lines.color, mesh.name, true);
      std::vector<Eigen::Vector3f> points;
      points.reserve(polyline.size());
      for (const Vec3& p : polyline) points.push_back(p.cast<float>());
      tinygltf::Primitive primitive;
      primitive.mode = TINYGLTF_MODE_LINE_STRIP;
      primitive.attributes["POSITION"] = builder.add_vec3(points, true);
      primitive.material = material;
      mesh.primitives.push_back(std::move(primitive));
    }
    if (!mesh.primitives.empty()) builder.add_node(std::move(mesh));
  }
  model.buffers[0].data.resize((model.buffers[0].data.size() + 3) / 4 * 4);
  if (model.buffers[0].data.empty()) model.buffers.clear();  // a buffer may not be empty

  std::ostringstream stream;
  tinygltf::TinyGLTF gltf;
  if (!gltf.WriteGltfSceneToStream(&model, stream, false, true)) {
    throw InputError(path + ": cannot write GLB: tinygltf failed to serialise the scene");
  }
  write_bytes(path, stream.str());
}

}  // namespace fabkit
