// read_mesh and write_mesh: the format by extension, the readers and writers in off.cpp, obj.cpp,
// ply.cpp and stl.cpp. Every reader loads the whole file with one fread and parses the buffer with
// std::from_chars: iostreams per token and std::regex are 10-50x slower, and the speed budget
// (bunny00, 75k faces: binary <= 50 ms, text <= 150 ms) does not allow them.
#include "core/io/mesh_io.h"

#include "core/io/format_common.h"

namespace fabkit {

using namespace io;

Mesh read_mesh(const std::string& path) {
  const std::string ext = file_extension(path);
  if (ext.empty()) fail(path, "no file extension to tell the mesh format (expected .off .obj .ply .stl)");
  if (ext != ".off" && ext != ".obj" && ext != ".ply" && ext != ".stl") {
    fail(path, "unknown mesh file extension " + quote(ext) + " (expected .off .obj .ply .stl)");
  }
  const std::string data = read_whole_file(path);
  if (ext == ".off") return read_off(path, data);
  if (ext == ".obj") return read_obj(path, data);
  if (ext == ".ply") return read_ply(path, data);
  return read_stl(path, data);
}

void write_mesh(const Mesh& mesh, const std::string& path, const WriteOptions& options) {
  const std::string ext = file_extension(path);
  if (ext.empty()) fail(path, "no file extension to tell the mesh format (expected .off .obj .ply .stl .3mf .glb)");
  if (ext != ".off" && ext != ".obj" && ext != ".ply" && ext != ".stl" && ext != ".3mf" && ext != ".glb") {
    fail(path, "unknown mesh file extension " + quote(ext) + " (expected .off .obj .ply .stl .3mf .glb)");
  }
  check_indices(mesh, path);
  if (ext == ".3mf") return write_3mf(mesh, path);
  if (ext == ".glb") {
    GlbScene scene;
    scene.parts.push_back({mesh, {}, {}, {0.8f, 0.8f, 0.8f}, "mesh"});
    return write_glb(scene, path);
  }
  std::string data;
  if (ext == ".off") data = format_off(mesh);
  if (ext == ".obj") data = format_obj(mesh);
  if (ext == ".ply") data = format_ply(mesh, options.binary);
  if (ext == ".stl") data = format_stl(mesh, options.binary);
  write_file(path, data);
}

}  // namespace fabkit

