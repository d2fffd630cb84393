// A truss pattern of the ground class (thesis §5.3, Fig. 5.8–5.10): a topology (edges among the
// 15 base nodes of texture/symmetry.h) plus node offsets and thicknesses, expanded by the 48
// symmetries of O_h into the full-cell wire network with node and edge orbits (Fig. 5.9); the
// support test of §5.3 "Printability" (Fig. 5.12); and the JSON pattern file.
//
// Pattern file (JSON, one object; key order free, unknown keys rejected):
//   {
//     "format": "fabkit-pattern",   required, exactly this
//     "version": 1,                  required, exactly 1
//     "cell_size_mm": 5,             optional (default 5): the cell [−1, 1]³ is this wide in mm
//     "edges": [["V0","E3"], ...],   required, >= 1: base edges; a node is a name (V0..V3,
//                                    E0..E5, F0..F3, T0, see symmetry.h) or its id 0..14
//     "offsets": {"E3": [0.5], "T0": [0.25, 0.25, 0.25]},
//                                    optional: barycentric coordinates on the node's simplex
//                                    (1, 2, 3 numbers for edge, face, interior nodes; the rest
//                                    of the weight goes to simplex[0]); default = simplex centroid
//     "thickness_on": "nodes",       optional: "nodes" (default) or "edges": one thickness per
//                                    node orbit (used base node) or per edge orbit (base edge)
//     "thickness_mm": {"V0": 0.5, "E3-T0": 0.6},
//                                    optional: keys are node names (thickness_on nodes) or
//                                    "A-B" edge names as in "edges" (thickness_on edges);
//                                    missing orbits get "default_thickness_mm"
//     "default_thickness_mm": 0.5,   optional (default 0.5)
//     "bounds": {"offset": [0.05, 0.95], "thickness_mm": [0.3, 2.5]}
//                                    optional (these defaults): every barycentric coordinate of
//                                    every used node, including the implied one, and every
//                                    thickness must lie in its closed interval
//   }
// Lengths are mm at cell_size_mm; node positions are cell units ([−1, 1]³). Reading throws
// InputError("PATH: line L: what") on malformed JSON and InputError("PATH: /json/pointer: what")
// on unknown keys or node names, wrong types or counts, duplicate or degenerate edges and
// parameters out of bounds.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "texture/symmetry.h"

namespace fabkit::texture {

enum class ThicknessOn { kNodes, kEdges };

//! Bounds of a pattern's parameters (the box the shape optimizer of §5.5 will search).
struct PatternBounds {
  double offset_min = 0.05;       //!< lower bound of every barycentric coordinate of a node
  double offset_max = 0.95;       //!< upper bound of the same
  double thickness_min_mm = 0.3;  //!< d_min, the printability threshold of §5.2 (criterion 2)
  double thickness_max_mm = 2.5;  //!< half the default 5 mm cell
};

//! One scalar parameter of a pattern, for optimizers: its name ("E3.offset0", "T0.thickness").
struct ParameterInfo {
  std::string name;
  double lower = 0.0;
  double upper = 0.0;
};

struct Pattern {
  std::vector<BaseEdge> edges;  //!< sorted, unique, each [0] < [1]
  //! Per base node: its dofs() barycentric offsets (see base_node_position); empty = default.
  std::array<std::vector<double>, kNumBaseNodes> offsets;
  ThicknessOn thickness_on = ThicknessOn::kNodes;
  //! mm; one per node orbit (parallel to node_orbits()) or per edge orbit (parallel to edges).
  std::vector<double> thickness_mm;
  double cell_size_mm = 5.0;
  PatternBounds bounds;

  //! A pattern on `edges` (any order, each pair any order) at default offsets and a uniform
  //! thickness. Throws InputError on ids outside 0..14 or an edge from a node to itself.
  static Pattern from_topology(std::vector<BaseEdge> edges, ThicknessOn on = ThicknessOn::kNodes,
                               double thickness_mm = 0.5);

  //! The base nodes that some edge uses, ascending: node orbit k is node_orbits()[k].
  std::vector<int> node_orbits() const;
  //! Position (cell units) of base node `node` at this pattern's offsets.
  Vec3 node_position(int node) const;

  //! All free parameters in a fixed order: offsets of the used nodes (node order, then
  //! coordinate), then the thicknesses.
  std::vector<double> parameters() const;
  //! Sets parameters() from a vector of the same length (InputError otherwise).
  void set_parameters(const std::vector<double>& values);
  //! Names and bounds of parameters(), same order.
  std::vector<ParameterInfo> parameter_info() const;
};

//! Throws InputError("WHAT: …") if the pattern is malformed (no edges, bad ids, wrong counts),
//! a parameter is out of bounds, or at its offsets two edges that share no node intersect or two
//! that share one overlap (the "no self-intersection" and "no coinciding edges" rules of §5.3).
void validate_pattern(const Pattern& pattern, const std::string& what = "pattern");

//! The full-cell wire network, cell units ([−1, 1]³), nodes on the cell boundary included on
//! both opposite faces (the closed cell).
struct WireNetwork {
  std::vector<Vec3> positions;            //!< #N
  std::vector<std::array<int, 2>> edges;  //!< #E, node indices, [0] < [1]
  std::vector<int> node_orbit;            //!< #N orbit id (for patterns: index into node_orbits())
  std::vector<int> edge_orbit;            //!< #E orbit id (for patterns: index into edges)
  ThicknessOn thickness_on = ThicknessOn::kNodes;
  std::vector<double> thickness_mm;  //!< #N or #E per thickness_on; empty when unknown
  double cell_size_mm = 5.0;
};

struct ExpandOptions {
  double merge_tolerance = 1e-9;  //!< cell units: images closer than this are one node
};

//! Expands a pattern by the 48 elements of O_h (Fig. 5.9): nodes deduplicated by position,
//! edges by endpoints. The first nodes are the used base nodes in node_orbits() order.
WireNetwork expand_pattern(const Pattern& pattern, const ExpandOptions& options = {});

//! Fills node_orbit and edge_orbit of any wire network (e.g. an imported one) with
//! point_orbits / edge_orbits, periodic.
void compute_orbits(WireNetwork& wire, double tol = 1e-9);

struct SupportOptions {
  double level_tolerance = 1e-9;  //!< cell units: nodes whose z differ less are "at the same level"
};

struct SupportResult {
  bool printable = false;
  std::vector<int> unsupported_nodes;  //!< node indices of the wire network, ascending
};

//! Support test of §5.3 "Printability" (Fig. 5.12), Z up, on the periodically tiled network:
//! a node is supported when an edge joins it to a node strictly below it (across the cell
//! boundary too: the tiling continues below), or, by breadth-first search, to a supported node at
//! the same level. Printable iff every node is supported. Nodes on opposite cell faces are one
//! node of the tiling and get one verdict. (As the thesis notes, long horizontal bars on a single
//! support pass; d_min is checked by the thickness bounds.)
SupportResult support_test(const WireNetwork& wire, const SupportOptions& options = {});

//! Shortest distance between the segments [p0, p1] and [q0, q1] (any units; degenerate
//! segments allowed).
double segment_distance(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1);

//! Pattern file I/O (format above). `name` is what error messages call the text.
Pattern parse_pattern(std::string_view text, const std::string& name);
Pattern read_pattern(const std::string& path);
std::string pattern_to_json(const Pattern& pattern);
//! Writes the file (InputError if it cannot be written).
void write_pattern(const std::string& path, const Pattern& pattern);

}  // namespace fabkit::texture
