// Reading and writing triangle meshes. Formats are chosen by file extension (case-insensitive):
// read: .off .obj .ply (ascii/binary LE/BE) .stl (ascii/binary);
// write: the same plus .3mf (lib3mf) and .glb (binary glTF preview, see write_glb).
// Every reader rejects bad input with InputError("PATH: line N: what" or "PATH: byte N: what").
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/mesh.h"

namespace fabkit {

//! The extension of `path` in lower case with its dot (".off"), "" when it has none.
std::string file_extension(const std::string& path);

//! Reads a mesh; polygons with more than 3 vertices are fan-triangulated.
//! Throws InputError for: missing/unreadable file, empty file, unknown extension, wrong magic,
//! truncated binary data, NaN/inf coordinates, face indices out of range, faces with < 3 vertices.
//! Also rejected: a file with no faces (point cloud), header counts that do not match the data
//! (OFF, PLY; also bytes after the declared data), malformed numbers. Only positions and faces
//! are read (colours, normals, texture coordinates are skipped). STL corners are welded where
//! their positions are bitwise equal, so the result is indexed.
Mesh read_mesh(const std::string& path);

struct WriteOptions {
  bool binary = true;  //!< PLY and STL: binary (default, float32 positions) or ascii
                       //!< (text formats print doubles in their shortest exact form)
};

//! Writes a mesh by extension (.off .obj .ply .stl .3mf .glb). Throws InputError if the file
//! cannot be created (e.g. the folder does not exist or is not writable).
void write_mesh(const Mesh& mesh, const std::string& path, const WriteOptions& options = {});

//! Preview content for write_glb. Colours are linear RGB in [0,1].
struct GlbScene {
  struct Part {
    Mesh mesh;
    std::vector<Eigen::Vector3f> face_colors;    //!< #F, or empty
    std::vector<Eigen::Vector3f> vertex_colors;  //!< #V, or empty (ignored if face_colors set)
    Eigen::Vector3f color{0.8f, 0.8f, 0.8f};     //!< used when both are empty
    std::string name;
  };
  struct Lines {
    std::vector<std::vector<Vec3>> polylines;  //!< each drawn as a line strip
    Eigen::Vector3f color{0.9f, 0.1f, 0.1f};
    std::string name;
  };
  std::vector<Part> parts;
  std::vector<Lines> lines;
};

//! Binary glTF 2.0 (.glb) for previews: one node per part and per line set. Parts without
//! faces and polylines with fewer than 2 points are skipped. Throws InputError if a colour
//! list has the wrong length or the file cannot be written.
void write_glb(const GlbScene& scene, const std::string& path);

//! 3MF (millimetre units, float32 positions) of one mesh, via lib3mf. Throws InputError for
//! a mesh without faces or with a triangle that uses a vertex twice (3MF forbids both).
void write_3mf(const Mesh& mesh, const std::string& path);

}  // namespace fabkit
