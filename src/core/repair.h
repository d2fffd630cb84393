// Repair of real-world meshes (holes, debris, non-manifold bits, self-intersections) into a
// closed, manifold, self-intersection-free, outward-oriented surface. One function every
// pipeline calls through prepare_input(); `fabkit repair` exposes it directly.
#pragma once

#include <functional>
#include <string>

#include "core/mesh.h"
#include "core/progress.h"
#include "core/report.h"
#include "core/validate.h"

namespace fabkit {

enum class RepairMode { kAuto, kOff };
//! Parses "auto" / "off"; throws InputError otherwise.
RepairMode parse_repair_mode(const std::string& text);

struct RepairOptions {
  //! Components with less than this fraction of the total area are dropped as debris.
  double min_component_area_fraction = 1e-3;
  //! Local self-intersection removal is accepted if no input point moves more than this
  //! fraction of the bbox diagonal; otherwise an alpha wrap is tried and the closer one kept.
  double max_deviation_fraction = 0.005;
  //! Alpha wrapping (the fallback) uses alpha = this × bbox diagonal ...
  double wrap_alpha_fraction = 1.0 / 300.0;
  //! ... and offset = this × bbox diagonal.
  double wrap_offset_fraction = 1.0 / 3000.0;
  //! Hausdorff samples per unit area are chosen so about this many points are taken per mesh.
  int hausdorff_samples = 200000;
  //! Called with the fraction done (rough) and the step's name, for progress output.
  std::function<void(double, const char*)> on_progress;
};

struct RepairSummary {
  MeshInfo before;
  MeshInfo after;
  int merged_vertices = 0;
  int removed_faces = 0;            //!< degenerate or duplicated polygons
  int removed_components = 0;
  int split_non_manifold_vertices = 0;
  int holes_filled = 0;
  int holes_unfilled = 0;
  bool self_intersections_removed_locally = false;
  bool alpha_wrapped = false;       //!< the whole surface was replaced by an alpha wrap
  //! Fidelity (sampled): the larger of (a) the largest distance from a point of the input to the
  //! result, skipping input points buried inside the result (material of the result on both
  //! sides; buried surface exists only where the input self-intersects), and (b) the largest
  //! distance from a point of the result to the input with its holes filled.
  double hausdorff_mm = 0.0;
  double hausdorff_over_diagonal = 0.0;
  //! Plain one-sided distance input -> result, buried parts included.
  double hausdorff_input_to_result_mm = 0.0;
  //! Symmetric distance; larger than hausdorff_mm where holes were filled (a patch lies away
  //! from any input surface by up to the hole's radius) or where input surface was buried.
  double hausdorff_symmetric_mm = 0.0;
  std::vector<std::string> actions; //!< human-readable, in order
  //! Self-intersection fixes tried, with their fidelity (see hausdorff_mm); the best was kept.
  std::vector<std::pair<std::string, double>> candidates;

  bool changed() const { return !actions.empty(); }
};

struct RepairResult {
  Mesh mesh;
  RepairSummary summary;
};

//! Repairs `mesh`. The result is clean (MeshInfo::clean()) or InfeasibleError is thrown.
RepairResult repair_mesh(const Mesh& mesh, const RepairOptions& options = {});

Json to_json(const RepairSummary& summary);

//! What a pipeline calls on its input: returns the mesh unchanged if it is already clean; with
//! kAuto repairs it (summary in `summary_out` when given); with kOff throws InputError
//! "PATH: mesh is not clean (...counts...); rerun with --repair auto".
Mesh prepare_input(const Mesh& mesh, const std::string& path, RepairMode mode,
                   RepairSummary* summary_out = nullptr, const RepairOptions& options = {});

//! What a pipeline that needs one closed surface calls (its "validate" stage): prepare_input,
//! then InputError "NAME: N separate components; `why`" for a mesh of several components.
//! Progress of the repair goes to `log`.
Mesh prepare_one_component(const Mesh& input, const std::string& name, RepairMode mode, const std::string& why,
                           RepairSummary* summary_out, const StageLog& log);

//! Sampled one-sided Hausdorff distance max_{p in a} d(p, b), in the meshes' units. `samples`
//! points are spread over `a` by area (fixed seed), plus all its vertices.
//! With `buried_probe` > 0 (b closed), points p of a where both p ± buried_probe·n (n the
//! normal of a there) are inside b -- a's surface is buried in b's material -- are not counted.
double one_sided_hausdorff(const Mesh& a, const Mesh& b, int samples = 200000, double buried_probe = -1.0);
//! max of both one-sided distances.
double hausdorff_distance(const Mesh& a, const Mesh& b, int samples = 200000);

}  // namespace fabkit
