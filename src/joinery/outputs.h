// The files of a joinery result (README "joinery"): sheets/sheet-NN.svg and .dxf, assembly.json,
// assembly.html and structure.glb. report.json is the caller's (it knows the command line).
#pragma once

#include <string>

#include "core/output.h"
#include "joinery/pipeline.h"

namespace fabkit::joinery {

//! assembly.json: {"method", "steps": [{step, piece, slice, sheet, plane_origin_mm, plane_normal,
//! insertion, insertion_direction, plugs_onto, mates}, ...]} in assembly order.
Json assembly_json(const JoineryResult& result);

//! Writes every file but report.json into `dir`. assembly.html is headed "fabkit joinery: INPUT
//! (METHOD)", INPUT the options' input_name.
void write_joinery_outputs(const JoineryResult& result, const OutputDir& dir);

//! The names written, for messages: "sheets/, assembly.json, assembly.html, structure.glb".
inline constexpr const char* kJoineryOutputs = "sheets/, assembly.json, assembly.html, structure.glb";

}  // namespace fabkit::joinery
