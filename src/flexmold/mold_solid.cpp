// The solid FlexMold (thesis §4.3; see mold_solid.h): the outer offset surface
// (offset_surface_cgal.cpp) around the object as the cavity, minus the V-cut prisms
// (cut_prisms.h) and the vent channels (vent_channels.h) by exact booleans (mold_booleans.h),
// then checked against the object.
#include "flexmold/mold_solid.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numbers>

#include "core/error.h"
#include "core/progress.h"
#include "core/spatial.h"
#include "core/validate.h"
#include "flexmold/cut_prisms.h"
#include "flexmold/mold_booleans.h"
#include "flexmold/object_field.h"
#include "flexmold/offset_surface.h"
#include "flexmold/vent_channels.h"

namespace fabkit::flexmold {
namespace {

using Clock = std::chrono::steady_clock;

double distance_to_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

void check_options(const MoldOptions& o) {
  auto positive = [](double v) { return v > 0 && std::isfinite(v); };
  if (!positive(o.thickness_mm)) throw InputError("mold: thickness must be a positive length");
  if (!positive(o.cut_gap_mm) || o.cut_gap_mm >= o.thickness_mm)
    throw InputError("mold: the cut gap must be positive and below the thickness");
  if (!(o.cut_angle_deg >= 0 && o.cut_angle_deg <= 120))
    throw InputError("mold: the cut angle must be in [0°, 120°]");
  if (!positive(o.cut_depth_mm)) throw InputError("mold: the cut depth must be positive");
  if (!(o.facet_size_mm >= 0) || !(o.facet_distance_mm >= 0))
    throw InputError("mold: facet size and distance must be ≥ 0 (0 = automatic)");
  if (!positive(o.vent_diameter_mm) || !positive(o.pour_diameter_mm))
    throw InputError("mold: vent and pour hole diameters must be positive");
}

// Sampled Hausdorff distance between the object and the cavity wall (see build_mold_solid), and
// the sample where it is reached (`at`).
double inner_surface_hausdorff(const Mesh& object, const ObjectField& field, const Mesh& solid,
                               const std::vector<std::vector<Vec3>>& cuts,
                               const std::vector<VentChannel>& channels, double gap, Vec3& at) {
  const SpatialIndex solid_index(solid);
  auto near_opening = [&](const Vec3& p) {
    for (const auto& cut : cuts)
      for (std::size_t i = 0; i + 1 < cut.size(); ++i)
        if (distance_to_segment(p, cut[i], cut[i + 1]) < 2 * gap) return true;
    // Inside a channel's cylinder (widened by the gap): where a channel meets the wall
    // obliquely its hole is an ellipse, longer than the diameter.
    for (const VentChannel& ch : channels) {
      const Vec3 axis = ch.top - ch.bottom;
      const double t = std::clamp((p - ch.bottom).dot(axis) / axis.squaredNorm(), 0.0, 1.0);
      const double r = 0.5 * ch.diameter_mm + gap;
      if ((p - (ch.bottom + t * axis)).norm() < r) return true;
    }
    return false;
  };
  double hausdorff = 0;
  for (int f = 0; f < object.num_faces(); ++f) {
    for (const Vec3& p : {face_centroid(object, f), object.positions[object.faces[f][0]]}) {
      const double d = solid_index.closest_point(p).distance;
      if (d > hausdorff && !near_opening(p)) {
        hausdorff = d;
        at = p;
      }
    }
  }
  // The other way: no mold material inside the cast, i.e. no vertex of the solid inside the
  // object farther than the tolerance from its surface (the cavity wall itself lies on it).
  for (const Vec3& p : solid.positions) {
    const ClosestPoint c = field.closest(p);
    if (c.distance > hausdorff && !field.outside(p, c)) {
      hausdorff = c.distance;
      at = p;
    }
  }
  return hausdorff;
}

struct OuterParameters {
  double facet_size, facet_distance, margin;
};

OuterParameters outer_parameters(const MoldOptions& options) {
  const double t = options.thickness_mm;
  OuterParameters p;
  p.facet_size = options.facet_size_mm > 0 ? options.facet_size_mm : t;
  p.facet_distance = options.facet_distance_mm > 0 ? options.facet_distance_mm : t / 25.0;
  // How far beyond the meshed outer surface cuts and channels reach, to cut it cleanly.
  p.margin = std::max(3 * p.facet_distance, 0.05 * t);
  return p;
}

}  // namespace

Mesh MoldSolid::solid_in_casting_orientation() const {
  Mesh m = solid;
  transform(m, casting_rotation, Vec3::Zero());
  return m;
}

MoldSolid build_mold_base(const Mesh& object, const MoldOptions& options) {
  const auto t_start = Clock::now();
  check_options(options);
  if (object.empty()) throw InputError("mold: the object has no faces");
  require_watertight(object, "mold: the object", true);
  if (!(signed_volume(object) > 0))
    throw InputError("mold: the object is inside out (negative volume); reorient it");
  const OuterParameters outer = outer_parameters(options);
  MoldSolid result;
  const ObjectField field(object);

  // §4.3: "the initial surface is first inflated" — the outer offset shell.
  result.outer = offset_mesh(object, field, options.thickness_mm, outer.facet_size, outer.facet_distance);
  result.stats.outer_faces = result.outer.num_faces();
  result.stats.seconds_offset = seconds_since(t_start);

  // §4.3.1: orientation, maxima, shaking cover; a channel per kept maximum.
  const auto t_vents = Clock::now();
  if (options.air_vents) {
    result.plan = plan_vents(object, options.vents);
    result.casting_rotation = rotation_to_z(result.plan.up);
    result.channels =
        vent_channels(object, field, result.plan, options, outer.margin, result.stats.blocked_vents);
    result.stats.air_vents = static_cast<int>(result.channels.size());
  }
  result.stats.seconds_vents = seconds_since(t_vents);
  return result;
}

MoldSolid build_mold_solid(const Mesh& object, const std::vector<std::vector<Vec3>>& cuts,
                           const MoldOptions& options) {
  return build_mold_solid(object, cuts, options, build_mold_base(object, options));
}

MoldSolid build_mold_solid(const Mesh& object, const std::vector<std::vector<Vec3>>& cuts,
                           const MoldOptions& options, MoldSolid base) {
  FABKIT_ASSERT(!base.outer.empty(), "build_mold_solid: the base has no outer surface (use build_mold_base)");
  const auto t_start = Clock::now();
  const double t = options.thickness_mm;
  const double margin = outer_parameters(options).margin;
  MoldSolid result = std::move(base);
  const ObjectField field(object);
  // The shell: the outer surface and the object itself (reversed) as the cavity wall.
  Mesh shell = result.outer;
  Mesh cavity = object;
  for (Tri& f : cavity.faces) std::swap(f[1], f[2]);
  append(shell, cavity);

  // §4.3: "cuts are modeled as solid V-shaped prisms and finally subtracted from the volume".
  const auto t_cuts = Clock::now();
  const CutGeometry geometry{options.cut_gap_mm,
                             std::tan(0.5 * options.cut_angle_deg * std::numbers::pi / 180.0),
                             options.cut_depth_mm, t, margin};
  std::vector<std::vector<Vec3>> followed;
  const std::vector<std::vector<Vec3>> pieces =
      cut_pieces(cuts, field, geometry, result.stats.blind_cut_sections,
                 result.stats.slab_cut_sections, followed);
  result.stats.cut_pieces = static_cast<int>(pieces.size());
  result.stats.seconds_prisms = seconds_since(t_cuts);
  std::vector<Mesh> channels;
  for (const VentChannel& ch : result.channels) channels.push_back(channel_mesh(ch));
  // Cuts often meet the object in exactly degenerate ways (a cut along a symmetric mesh's equator
  // has prism edges through mesh edges, a channel's end lands on a grid plane of a box); exact
  // corefinement copes, but rounding its result can break it. A fixed shift of the cutters by
  // 1e-6 of the diagonal (0.1 µm at 100 mm) puts them in general position at a scale doubles
  // resolve; should the rounded result still be broken, larger shifts (≤ 1e-4) are tried.
  const double diagonal = bounding_box(object).diagonal();
  const std::array<Vec3, 6> directions{Vec3(0.5377, 0.3183, 0.7808), Vec3(-0.7071, 0.5773, 0.4082),
                                       Vec3(0.2673, -0.8018, 0.5345), Vec3(-0.4364, -0.2182, 0.8729),
                                       Vec3(0.8165, 0.4082, -0.4082), Vec3(0.1104, 0.9934, 0.0331)};
  for (int attempt = 0;; ++attempt) {
    const Vec3 shift = std::pow(10.0, attempt / 2 - 6) * diagonal * directions[attempt].normalized();
    if (auto solid = subtract_cutters(shell, pieces, channels, shift, 2e-7 * diagonal,
                                      result.stats.dropped_fragments,
                                      attempt == 0 ? &result.stats.flat_cut_pieces : nullptr)) {
      result.solid = std::move(*solid);
      break;
    }
    ++result.stats.boolean_retries;
    FABKIT_ASSERT(attempt + 1 < static_cast<int>(directions.size()),
                  "the mold is not closed or intersects itself after rounding the booleans");
  }
  result.stats.seconds_cuts = seconds_since(t_cuts);
  result.stats.seconds_booleans = result.stats.seconds_cuts - result.stats.seconds_prisms;
  const auto t_check = Clock::now();

  result.stats.cast_volume_ml = signed_volume(object) / 1000.0;
  result.stats.mold_volume_ml = signed_volume(result.solid) / 1000.0;
  result.stats.inner_surface_hausdorff_mm = inner_surface_hausdorff(
      object, field, result.solid, followed, result.channels, options.cut_gap_mm,
      result.stats.hausdorff_at);
  result.stats.seconds_check = seconds_since(t_check);
  result.stats.seconds_total =
      result.stats.seconds_offset + result.stats.seconds_vents + seconds_since(t_start);
  return result;
}

}  // namespace fabkit::flexmold
