// From sampled traces to an assemblable structure (thesis §3.5): ribbons, their intersection
// segments, removal of improper and double intersections by splits, the optimized slice graph,
// and joints oriented for slits (a plugs onto b, moving along +direction).
#pragma once

#include <vector>

#include "joinery/sampling.h"
#include "joinery/slice_graph.h"
#include "joinery/slices.h"

namespace fabkit::joinery {

struct FieldStructureOptions {
  double depth_mm = 20.0;      //!< ribbon depth into the volume
  double thickness_mm = 3.0;   //!< τ, for split widths (eq. 3.1)
  double min_joint_mm = 6.0;   //!< shorter overlaps are not joints
  GraphOptions graph;
};

struct FieldStructure {
  //! Slices (index = id = trace index) with ribbon regions after the splits; joints oriented so
  //! that joint.a plugs onto joint.b, moving along joint.direction (from the surface inwards).
  Structure structure;
  SliceGraph graph;         //!< nodes = slices, edges parallel to structure.joints
  //! Assembly order of the kept slice ids: each after all it plugs onto, the next one nearest to
  //! the previous (§3.6); empty if the graph has a cycle.
  std::vector<int> order;
  int improper_removed = 0; //!< segments not touching the surface, split away (§3.5.4)
  int double_removed = 0;   //!< extra segments between the same two slices, split away (§3.5.5)
  int double_left = 0;
  int improper_left = 0;
  //! Slices not connected to the largest group after the splits: emptied and left out of `order`.
  int dropped_slices = 0;
  int perfect_fits_before = 0, perfect_fits_after = 0;  //!< slices with Λ = 0 before/after the flips
  int over_45_before = 0, over_45_after = 0;            //!< slices with Λ > 45°
};

//! Builds ribbons of depth_mm along every sampled trace, finds their intersection segments, splits
//! away improper ones (no end on the surface) on both slices and, for a pair meeting more than
//! once, all but the longest segment on the slice with more intersections, then orients the slice
//! graph. A segment end lies on the surface if it is within `surface_tol_mm` of the mesh.
FieldStructure build_field_structure(const Mesh& mesh, const Topology& topology, const Sampling& sampling,
                                     const FieldStructureOptions& options, double surface_tol_mm);

}  // namespace fabkit::joinery
