// Plain-text outputs that several pipelines write: a whole file from a string (JSON documents
// such as assembly.json and topologies.json) and polylines as OBJ lines (cuts.obj).
#pragma once

#include <string>
#include <vector>

#include "core/mesh.h"

namespace fabkit {

//! Writes `text` to `path` as it is, through a temporary file beside it renamed into place (no
//! half-written file). Throws InputError "PATH: cannot write ..." on failure.
void write_text_file(const std::string& path, const std::string& text);

//! Polylines as Wavefront OBJ: the comment line `header` (without "# "), then per polyline its
//! points as `v x y z` (%.6f) and one `l i j k ...` element (1-based, across the whole file).
//! A polyline is closed when its last point repeats its first. Throws as write_text_file.
void write_obj_polylines(const std::string& path, const std::vector<std::vector<Vec3>>& polylines,
                         const std::string& header);

}  // namespace fabkit
