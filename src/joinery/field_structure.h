// From sampled traces to an assemblable structure (thesis §3.5–3.6): ribbons, their intersection
// segments, removal of improper and double intersections by splits, the pieces, the optimized
// slice graph over the pieces, splits that lower high divergence, and the assembly order by
// greedy removal guided by the isoperimetric number of the intersection graph.
#pragma once

#include <numbers>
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
  std::vector<int> sinks;      //!< trace indices that must be sinks (thesis §3.7 user edit)
  std::vector<int> splits;     //!< trace indices to split once more (thesis §3.7 user edit)
  //! Pieces with divergence above this are split (§3.5.6) when a split brings every resulting
  //! piece below it and keeps the structure connected.
  double split_divergence_rad = std::numbers::pi / 4;
  //! Then pieces with any divergence are split into perfect fits while the isoperimetric number
  //! of the intersection graph stays at least this fraction of its value before (0: never).
  double perfect_fit_min_h_ratio = 0.5;
  //! Width of the cut that separates a ribbon between two of its joints (mm; 0: τ).
  double cut_gap_mm = 0.0;
  //! Crossings of planes meeting at less than this are split away instead of jointed (0: none).
  double min_joint_angle_rad = 35.0 * std::numbers::pi / 180;
};

struct FieldStructure {
  //! Pieces (index = id; `source` = trace index) and joints oriented so that joint.a plugs onto
  //! joint.b (its head is assembled first); joint.start is the end on the surface, joint.end the
  //! inner one, direction = start → end. Insertion directions are not chosen here.
  Structure structure;
  SliceGraph graph;          //!< nodes = pieces, edges parallel to structure.joints
  std::vector<char> sink;    //!< per piece
  //! Assembly order of the piece ids (every piece after the pieces it plugs onto), by greedy
  //! removal (§3.6); empty if the graph has a cycle.
  std::vector<int> order;
  int improper_removed = 0;  //!< segments not touching the surface, split away (§3.5.4)
  int oblique_removed = 0;   //!< crossings below min_joint_angle_rad, split away
  int double_removed = 0;    //!< extra segments between the same two slices, split away (§3.5.5)
  int double_left = 0;
  int improper_left = 0;
  int divergence_splits = 0; //!< pieces split to lower their divergence (§3.5.6)
  int user_splits = 0;
  //! Pieces not connected to the largest group after the splits (left out).
  int dropped_pieces = 0;
  int perfect_fits_before = 0, perfect_fits_after = 0;  //!< pieces with Λ = 0 before/after the optimization
  int over_45_before = 0, over_45_after = 0;            //!< pieces with Λ > 45°
  double isoperimetric_number = 0.0;  //!< h of the final intersection graph (eq. 3.3)
  bool isoperimetric_exact = false;
  double isoperimetric_lower_bound = 0.0;
  int intersection_nodes = 0, intersection_arcs = 0;
};

//! Builds ribbons of depth_mm along every sampled trace, finds their intersection segments, splits
//! away improper ones (no end within `surface_tol_mm` of the mesh) on both slices, and double ones
//! by the split that keeps the isoperimetric number highest (ties: the non-sink slice with more
//! intersections), cuts the slices into pieces, optimizes the slice graph, splits pieces with high
//! divergence, and orders the assembly. Throws InputError for bad user edits.
FieldStructure build_field_structure(const Mesh& mesh, const Topology& topology, const Sampling& sampling,
                                     const FieldStructureOptions& options, double surface_tol_mm);

//! The intersection graph of thesis §3.5.2 for pieces cut from traced slices: one node per joint,
//! one arc per pair of joints that are consecutive along a piece's trace curve (and last–first on a
//! piece that is still a whole ring). `curves[source]` is the trace in the slice's plane coordinates,
//! `closed[source]` whether it is a loop. Pieces with active[p] == 0 and their joints are left out
//! (nodes keep their joint index; inactive joints are isolated and must be skipped by the caller).
std::vector<std::array<int, 2>> intersection_graph(const Structure& structure, const std::vector<Polygon2>& curves,
                                                   const std::vector<char>& closed, const std::vector<char>& active);

}  // namespace fabkit::joinery
