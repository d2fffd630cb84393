// The fabrication-ready solid FlexMold (thesis §4.3): "the initial surface is first inflated,
// then cuts are modeled as solid V-shaped prisms and finally subtracted from the volume by
// performing boolean operations", plus the air vents and the pour hole of §4.3.1.
//
// The cavity is the object's own mesh (faces reversed), so the inner surface reproduces the
// object exactly; the outer surface is the offset surface at distance `thickness_mm`, meshed by
// CGAL Mesh_3's restricted-Delaunay facet refinement with its manifold option (closed and
// manifold by construction, and the same for the same input). Cuts and vent channels
// are subtracted by corefinement. CGAL lives in offset_surface_cgal.cpp, cut_prisms_cgal.cpp and
// mold_booleans_cgal.cpp; mold_solid.cpp puts the parts together.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/mesh.h"
#include "flexmold/vents.h"

namespace fabkit::flexmold {

struct MoldOptions {
  double thickness_mm = 2.5;   //!< shell thickness (the offset distance of the outer surface)
  double cut_gap_mm = 0.3;     //!< cut width at the inner surface (§4.4: narrower gaps fuse in SLS)
  double cut_angle_deg = 30;   //!< full opening angle of the V, in [0°, 120°]
  double cut_depth_mm = 0.5;   //!< how far a cut prism reaches below the inner surface, > 0
  double facet_size_mm = 0;    //!< outer surface: max Delaunay ball radius; 0 = thickness
  double facet_distance_mm = 0;  //!< outer surface: max facet–surface distance; 0 = thickness/25
  bool air_vents = true;       //!< plan the casting orientation and cut vents + pour hole
  VentOptions vents;           //!< orientation sampling and shaking angle (§4.3.1)
  double vent_diameter_mm = 1.5;  //!< air vent channels
  double pour_diameter_mm = 6.0;  //!< the pour hole, at the highest kept maximum
};

struct MoldStats {
  double cast_volume_ml = 0;              //!< object volume (divergence theorem), 1 ml = 1000 mm³
  double mold_volume_ml = 0;              //!< volume of the final solid
  double inner_surface_hausdorff_mm = 0;  //!< sampled, object vs. cavity wall (see build_mold_solid)
  Vec3 hausdorff_at = Vec3::Zero();  //!< where that largest departure was sampled (object frame)
  int air_vents = 0;                      //!< holes at kept maxima, the pour hole included
  int outer_faces = 0;                    //!< faces of the offset surface
  int cut_pieces = 0;                     //!< convex prism pieces unioned into the cuts
  int blind_cut_sections = 0;  //!< cut cross-sections stopped short of the outer surface, where
                               //!< the shell is pinched against another part of the object
  int slab_cut_sections = 0;   //!< cut cross-sections narrowed from the V to a slab as wide as
                               //!< the gap, where the V would nick the cavity wall (a crevice)
  int flat_cut_pieces = 0;     //!< cut hulls skipped as flat (coplanar sections, no volume)
  int dropped_fragments = 0;   //!< crumbs (< 1e-4 of the mold's volume) left between cutters, removed
  int boolean_retries = 0;     //!< booleans redone with a larger general-position shift
  int blocked_vents = 0;       //!< channels with no clear way out within 45° of up (cut along up
                               //!< through what is above)
  double seconds_offset = 0;    //!< checks and the outer surface
  double seconds_vents = 0;     //!< casting orientation, maxima, vent channels
  double seconds_prisms = 0;    //!< cut prism pieces (sections, heights, wall checks)
  double seconds_booleans = 0;  //!< hulls, booleans and their check (retries included)
  double seconds_cuts = 0;      //!< prisms, channels, booleans and their check
  double seconds_check = 0;     //!< volumes and the inner-surface Hausdorff distance
  double seconds_total = 0;
};

//! One vent channel: a cylinder of `diameter_mm` around the segment bottom → top. The bottom is
//! inside the object (the cavity), the top beyond the outer surface.
struct VentChannel {
  Vec3 bottom = Vec3::Zero(), top = Vec3::Zero();
  double diameter_mm = 0;
  bool pour_hole = false;
  int maximum = -1;  //!< index into VentPlan::maxima
};

struct MoldSolid {
  Mesh solid;  //!< closed, manifold, outward oriented, in the object's frame (outer shell + cavity)
  Mesh outer;  //!< the offset surface alone (closed, outward)
  VentPlan plan;                      //!< empty unless options.air_vents
  std::vector<VentChannel> channels;  //!< as cut, pour hole included
  Eigen::Matrix3d casting_rotation = Eigen::Matrix3d::Identity();  //!< R·plan.up = +z
  MoldStats stats;

  //! The solid rotated into casting orientation (+z up), e.g. for mold.stl.
  Mesh solid_in_casting_orientation() const;
};

//! The closed offset surface {x : dist(x, object) = distance_mm} around a closed object (its
//! outer components only: enclosed voids are filled), outward oriented. Vertices lie on the
//! offset within ~1e-6 of the bbox diagonal; facets within facet_distance_mm of it.
//! Throws InputError for an object that is not closed, consistently oriented, manifold and free of
//! self-intersections, or a non-positive parameter.
Mesh offset_surface(const Mesh& object, double distance_mm, double facet_size_mm,
                    double facet_distance_mm);

//! The solid mold of §4.3 around a closed, outward-oriented, manifold, self-intersection-free
//! object (mm). `cuts` are polylines on the object's surface (a polyline is closed when its last
//! point equals its first; points closer than gap/4 are merged); each becomes a V-shaped prism —
//! `cut_gap_mm` wide at the inner surface, widening by `cut_angle_deg` outwards, from
//! `cut_depth_mm` inside the cavity (less in parts thinner than twice that) to beyond the outer
//! surface — built as the union of the convex hulls of consecutive cross-sections (convex pieces
//! need no sweep self-intersection handling at sharp turns) and subtracted from the shell. Where
//! the shell is pinched against another part of the object the prism stops short of that part's
//! cavity (stats.blind_cut_sections). With air_vents, the casting orientation and vents come from
//! plan_vents; each kept maximum gets a channel along up, or tilted up to 45° past an overhang
//! (the highest kept maximum gets the pour hole). The inner-surface Hausdorff is sampled both
//! ways: object vertices and face centroids to the solid, away from the cut and vent openings;
//! and the solid's vertices inside the object to its surface (no mold material in the cast).
//! Throws InputError for a broken object or options out of range; InternalError if a boolean
//! operation fails.
MoldSolid build_mold_solid(const Mesh& object, const std::vector<std::vector<Vec3>>& cuts,
                           const MoldOptions& options = {});

//! The parts of the mold that depend on the object alone: the input checks, the outer offset
//! surface (`outer`, §4.3) and, with air_vents, the casting orientation, plan and channels
//! (§4.3.1); `solid` stays empty. They can be built ahead, e.g. on another thread while the cuts
//! are still being optimized, and finished by the overload below. Throws as build_mold_solid.
MoldSolid build_mold_base(const Mesh& object, const MoldOptions& options = {});

//! build_mold_solid from a `base` that build_mold_base made from the same object and options.
MoldSolid build_mold_solid(const Mesh& object, const std::vector<std::vector<Vec3>>& cuts,
                           const MoldOptions& options, MoldSolid base);

}  // namespace fabkit::flexmold
