// The files of a FlexMolds result (README "flexmold"): mold.stl and mold.3mf in casting
// orientation (pour hole up), cuts.obj (the kept cut polylines on the object, same frame) and
// preview.glb. report.json is the caller's (it knows the command line).
#pragma once

#include <string>

#include "core/io/mesh_io.h"
#include "core/output.h"
#include "flexmold/pipeline.h"

namespace fabkit::flexmold {

//! preview.glb's scene: the simulation surface coloured by final piece, a copy beside it coloured
//! by each triangle's max stretch (blue 1 → red at the stretch limit), and the cut lines.
GlbScene preview_scene(const FlexmoldResult& result);

//! Writes every file but report.json into `dir`.
void write_flexmold_outputs(const FlexmoldResult& result, const OutputDir& dir);

//! The names written, for messages.
inline constexpr const char* kFlexmoldOutputs = "mold.stl, mold.3mf, cuts.obj, preview.glb";

}  // namespace fabkit::flexmold
