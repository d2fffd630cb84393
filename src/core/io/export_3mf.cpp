// 3MF export through the lib3mf 1.8 C interface (the Debian 12 package; lib3mf 2.x has a
// different API).
#include <lib3mf/Model/COM/NMR_DLLInterfaces.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/io/mesh_io.h"

namespace fabkit {
namespace {

// Owns one lib3mf object and releases it on scope exit, so every error path below is leak-free.
class Lib3mfHandle {
 public:
  Lib3mfHandle() = default;
  Lib3mfHandle(const Lib3mfHandle&) = delete;
  Lib3mfHandle& operator=(const Lib3mfHandle&) = delete;
  ~Lib3mfHandle() {
    if (handle_) NMR::lib3mf_release(handle_);
  }
  NMR::PLib3MFBase* get() const { return handle_; }
  NMR::PLib3MFBase** out() { return &handle_; }

 private:
  NMR::PLib3MFBase* handle_ = nullptr;
};

// Throws InputError naming the failed lib3mf call and lib3mf's own message, if it has one.
void check(LIB3MFRESULT result, NMR::PLib3MFBase* object, const std::string& path, const char* call) {
  if (result == 0) return;
  std::string message;
  DWORD code = 0;
  LPCSTR text = nullptr;
  if (object && NMR::lib3mf_getlasterror(object, &code, &text) == 0 && text) message = text;
  for (char& c : message) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  throw InputError(path + ": cannot write 3MF: " + call + " failed (code " +
                   std::to_string(result) + (message.empty() ? "" : ": " + message) + ")");
}

// A UUID (RFC 4122 layout, version 8 "custom") derived from the geometry and a role, instead of
// lib3mf's random ones: the same mesh gives a byte-identical file. FNV-1a 64 over the raw vertex
// and triangle data, run twice with different offsets for the 128 bits.
std::string geometry_uuid(const std::vector<NMR::MODELMESHVERTEX>& vertices,
                          const std::vector<NMR::MODELMESHTRIANGLE>& triangles, const char* role) {
  auto fnv = [&](std::uint64_t h) {
    auto eat = [&h](const void* data, std::size_t n) {
      const auto* bytes = static_cast<const unsigned char*>(data);
      for (std::size_t i = 0; i < n; ++i) h = (h ^ bytes[i]) * 0x100000001b3ull;
    };
    eat(role, std::strlen(role));
    eat(vertices.data(), vertices.size() * sizeof(NMR::MODELMESHVERTEX));
    eat(triangles.data(), triangles.size() * sizeof(NMR::MODELMESHTRIANGLE));
    return h;
  };
  std::uint64_t hi = fnv(0xcbf29ce484222325ull), lo = fnv(0x84222325cbf29ce4ull);
  hi = (hi & ~0xf000ull) | 0x8000ull;                     // version 8
  lo = (lo & 0x3fffffffffffffffull) | 0x8000000000000000ull;  // variant 10
  char text[37];
  std::snprintf(text, sizeof text, "%08x-%04x-%04x-%04x-%012llx", static_cast<unsigned>(hi >> 32),
                static_cast<unsigned>((hi >> 16) & 0xffff), static_cast<unsigned>(hi & 0xffff),
                static_cast<unsigned>(lo >> 48),
                static_cast<unsigned long long>(lo & 0xffffffffffffull));
  return text;
}

// Builds the lib3mf model (one mesh object, one build item) and writes it.
void write_model(std::vector<NMR::MODELMESHVERTEX>& vertices, std::vector<NMR::MODELMESHTRIANGLE>& triangles,
                 const std::string& path) {
  Lib3mfHandle model;
  check(NMR::lib3mf_createmodel(model.out()), nullptr, path, "lib3mf_createmodel");
  check(NMR::lib3mf_model_setunit(model.get(), NMR::MODELUNIT_MILLIMETER), model.get(), path,
        "lib3mf_model_setunit");
  Lib3mfHandle object;
  check(NMR::lib3mf_model_addmeshobject(model.get(), object.out()), model.get(), path,
        "lib3mf_model_addmeshobject");
  check(NMR::lib3mf_object_setnameutf8(object.get(), "fabkit mesh"), object.get(), path,
        "lib3mf_object_setnameutf8");
  check(NMR::lib3mf_meshobject_setgeometry(object.get(), vertices.data(),
                                           static_cast<DWORD>(vertices.size()), triangles.data(),
                                           static_cast<DWORD>(triangles.size())),
        object.get(), path, "lib3mf_meshobject_setgeometry");
  check(NMR::lib3mf_object_setuuidutf8(object.get(), geometry_uuid(vertices, triangles, "object").c_str()),
        object.get(), path, "lib3mf_object_setuuidutf8");
  Lib3mfHandle build_item;
  check(NMR::lib3mf_model_addbuilditem(model.get(), object.get(), nullptr, build_item.out()), model.get(),
        path, "lib3mf_model_addbuilditem");
  check(NMR::lib3mf_builditem_setuuidutf8(build_item.get(), geometry_uuid(vertices, triangles, "item").c_str()),
        build_item.get(), path, "lib3mf_builditem_setuuidutf8");
  check(NMR::lib3mf_model_setbuilduuidutf8(model.get(), geometry_uuid(vertices, triangles, "build").c_str()),
        model.get(), path, "lib3mf_model_setbuilduuidutf8");
  Lib3mfHandle writer;
  check(NMR::lib3mf_model_querywriter(model.get(), "3mf", writer.out()), model.get(), path,
        "lib3mf_model_querywriter");
  check(NMR::lib3mf_writer_writetofileutf8(writer.get(), path.c_str()), writer.get(), path,
        "lib3mf_writer_writetofileutf8");
}

}  // namespace

void write_3mf(const Mesh& mesh, const std::string& path) {
  const int nv = mesh.num_vertices();
  if (mesh.faces.empty()) throw InputError(path + ": cannot write 3MF: the mesh has no faces");
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Tri& t = mesh.faces[f];
    for (int v : t) {
      if (v < 0 || v >= nv) {
        throw InputError(path + ": cannot write: face " + std::to_string(f) + " has vertex index " +
                         std::to_string(v) + " out of range [0, " + std::to_string(nv) + ")");
      }
    }
    // lib3mf rejects these with an opaque "invalid index" error; say what is wrong instead.
    if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) {
      throw InputError(path + ": cannot write 3MF: face " + std::to_string(f) +
                       " uses a vertex twice (3MF forbids such triangles; repair the mesh first)");
    }
  }
  // lib3mf's own message for an unwritable path is a bare error code; check first so the user
  // gets the same message as for every other format.
  if (std::FILE* probe = std::fopen(path.c_str(), "wb")) {
    std::fclose(probe);
  } else {
    throw InputError(path + ": cannot write file (folder missing or not writable)");
  }

  std::vector<NMR::MODELMESHVERTEX> vertices(mesh.positions.size());
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    for (int k = 0; k < 3; ++k) vertices[i].m_fPosition[k] = static_cast<float>(mesh.positions[i][k]);
  }
  std::vector<NMR::MODELMESHTRIANGLE> triangles(mesh.faces.size());
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) triangles[f].m_nIndices[k] = static_cast<DWORD>(mesh.faces[f][k]);
  }

  try {
    write_model(vertices, triangles, path);
  } catch (const InputError&) {
    std::remove(path.c_str());  // do not leave the empty probe file behind
    throw;
  }
}

}  // namespace fabkit
