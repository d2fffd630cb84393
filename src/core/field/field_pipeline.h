// `fabkit field` as one library call: a mesh's smooth curvature-aligned cross-field (or one read
// from a file), its singularities and the Poincaré–Hopf check, and the preview with cross glyphs,
// so users can look at the field a pipeline would use, save it, edit it and bring it back.
#pragma once

#include <string>
#include <vector>

#include "core/field/cross_field.h"
#include "core/io/mesh_io.h"
#include "core/progress.h"
#include "core/repair.h"

namespace fabkit {

struct FieldPipelineOptions {
  double size_mm = 0;  //!< the mesh is scaled so its largest extent is this; 0: as given
  RepairMode repair = RepairMode::kAuto;
  std::string field_file;  //!< analyse this field file (write_field format) instead of computing one
  CrossFieldOptions field;
  std::string input_name = "mesh";  //!< names the input in error messages (the CLI: its path)
};

struct FieldResult {
  Mesh mesh;  //!< as used: scaled, repaired
  RepairSummary repair;
  CrossField field;
  MeshInfo info;  //!< of `mesh`
  std::vector<StageTime> stages;  //!< validate, cross field

  //! Sum of the singularities' indices, in quarter turns (4 × the Euler characteristic on a
  //! closed surface).
  int index_quarters() const;
  //! report.json results: repair, faces, singularities, singularities_by_index, index_sum,
  //! euler_characteristic, poincare_hopf_holds (null for an open surface).
  Json to_json() const;
  std::string summary() const;
};

//! Repairs (or refuses, per options.repair) the mesh, then computes its cross-field, or reads
//! options.field_file (InputError if the mesh needed repair: its faces no longer match the file).
FieldResult compute_field(Mesh mesh, const FieldPipelineOptions& options, const ProgressCallback& progress = {});

//! The mesh with cross glyphs (two short segments per face, on an even subset of at most
//! `max_glyphs` faces) and a small star at each singularity: red for positive index, blue for
//! negative.
GlbScene field_preview(const FieldResult& result, int max_glyphs = 20000);

}  // namespace fabkit
