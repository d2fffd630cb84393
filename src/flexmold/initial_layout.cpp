#include "flexmold/initial_layout.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.h"
#include "core/field/cross_field.h"
#include "core/geodesic.h"

namespace fabkit::flexmold {

PatchMethod parse_patch_method(const std::string& text) {
  if (text == "auto") return PatchMethod::kAuto;
  if (text == "vsa") return PatchMethod::kVsa;
  if (text == "voronoi") return PatchMethod::kVoronoi;
  if (text == "field") return PatchMethod::kField;
  throw InputError("--patches: expected auto, vsa, voronoi or field, got \"" + text + "\"");
}

const char* patch_method_name(PatchMethod method) {
  switch (method) {
    case PatchMethod::kAuto: return "auto";
    case PatchMethod::kVsa: return "vsa";
    case PatchMethod::kVoronoi: return "voronoi";
    case PatchMethod::kField: return "field";
  }
  return "?";
}

int initial_patch_count(PatchMethod method, double area_mm2, double diagonal_mm) {
  const double radius = diagonal_mm / (method == PatchMethod::kVsa ? 7.0 : 8.5);
  return std::clamp(static_cast<int>(std::lround(area_mm2 / (std::numbers::pi * radius * radius))), 8, 200);
}

InitialLayout initial_layout(const Mesh& mesh, const Topology& topology, PatchMethod method, int count,
                             unsigned seed) {
  PatchLayout layout;
  if (method == PatchMethod::kVsa) {
    VsaOptions o;
    o.proxies = count;
    o.seed = seed;
    layout = vsa_patches(mesh, o);
  } else if (method == PatchMethod::kField) {
    // Cells grown under the L∞ metric of the surface's cross-field (curvature-aligned, as the
    // quad layout of thesis §4.2.1 / Fig. 4.7).
    VoronoiOptions o;
    o.patches = count;
    o.seed = seed;
    const CrossField field = compute_cross_field(mesh, topology);
    const HeatGeodesicSolver geodesic(mesh);
    layout = field_patches(mesh, topology, geodesic, field.directions, o);
  } else if (method == PatchMethod::kVoronoi) {
    VoronoiOptions o;
    o.patches = count;
    o.seed = seed;
    layout = voronoi_patches(mesh, o);
  } else {
    FABKIT_ASSERT(false, "initial_layout: pick one decomposition (vsa, voronoi or field), not auto");
  }
  InitialLayout out;
  out.before_merge = layout.patches;
  out.layout = merge_by_normals(mesh, topology, layout, kMergeAngleRad);
  return out;
}

}  // namespace fabkit::flexmold
