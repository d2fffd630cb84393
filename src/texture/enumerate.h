// Enumeration of pattern topologies (thesis §5.3 "Ground class of patterns", with the exact
// definitions of the thesis authors' released enumerator), interface families (§5.3
// "Tileability", Fig. 5.11) and printability at the default node positions (Fig. 5.12).
//
// Candidates: every set of 1..max_edges of the 105 pairs of base nodes (symmetry.h), in the
// order singles, pairs, triples, each lexicographic in base_pair_index (193 025 for 3). Filters,
// in order (the stage names of Enumeration::stages):
//   "no self-intersection"  two chosen edges that share no node are farther apart than
//                           intersection_tolerance (segment distance, default positions);
//   "connected"             the images of the chosen edges under the 48 point symmetries and the
//                           27 translations by 2·(i,j,k), i,j,k ∈ {−1,0,1}, form one connected
//                           graph on the 3×3×3 block; its nodes are the endpoints of those images
//                           (merged by position), unused nodes are not part of it;
//   "no coinciding edges"   no tet edge vi–vj together with vi–mij or mij–vj (mij its midpoint);
//   "no dangling edges"     no node of the closed cell [−1, 1]³ has valence 1 in the block graph,
//                           whose edges are merged by endpoint positions;
//   "max valence"           no node of the closed cell has valence > max_valence.
// Every survivor is kept: the base tetrahedron is a fundamental domain, so topologies related
// only by a half-period translation stay distinct (as in the authors' enumerator: 1 205 topologies).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "texture/symmetry.h"

namespace fabkit::texture {

struct EnumerateOptions {
  int max_edges = 3;                      //!< §5.3 "at most 3 graph edges per tetrahedron"
  int max_valence = 7;                    //!< §5.3 "node valences do not exceed 7"
  double intersection_tolerance = 1e-10;  //!< cell units, filter "no self-intersection"
  //! Called now and then with the fraction of candidates processed (may be empty).
  std::function<void(double)> progress;
};

struct StageCount {
  std::string filter;
  std::int64_t count = 0;  //!< candidates left after this filter
};

//! The interface of a topology: its nodes and edges on the cell faces (Fig. 5.11). By symmetry
//! it is fixed by what lies on the base tetrahedron's face v1v2v3 (on the cell face x = 1), so
//! it is stored as base nodes and base edges of that face.
struct Interface {
  std::vector<int> nodes;       //!< used base nodes on face v1v2v3, ascending
  std::vector<BaseEdge> edges;  //!< chosen base edges inside that face, sorted
  //! Canonical text, e.g. "nodes V1,E3; edges V1-E3" or "nodes E4; edges none" (equal keys =
  //! same family).
  std::string key() const;
};

//! The interface of any topology (edges among base nodes).
Interface interface_of(const std::vector<BaseEdge>& edges);

struct EnumeratedTopology {
  int id = 0;                         //!< 1-based, in candidate order (the authors' NNNN)
  std::vector<BaseEdge> edges;        //!< sorted
  std::vector<int> node_orbits;       //!< used base nodes (one orbit each)
  std::vector<int> node_orbit_sizes;  //!< nodes of each orbit in the closed full cell
  std::vector<int> edge_orbit_sizes;  //!< edges of each orbit (parallel to edges) in the full cell
  bool printable_at_default = false;  //!< support_test at default offsets
  int family = 0;                     //!< index into Enumeration::families
};

struct InterfaceFamily {
  int id = 0;  //!< families are numbered in order of first appearance
  Interface interface;
  std::vector<int> members;  //!< topology ids
};

struct Enumeration {
  std::int64_t candidates = 0;
  std::vector<StageCount> stages;  //!< the five filters, in order
  std::vector<EnumeratedTopology> topologies;
  std::vector<InterfaceFamily> families;
  double seconds = 0.0;  //!< wall time of enumerate_topologies
};

//! Runs the enumeration (see the header comment). Deterministic; single-threaded (≈ 1 s).
Enumeration enumerate_topologies(const EnumerateOptions& options = {});

//! topologies.json of `fabkit texture enumerate`: {"topologies": [{"id", "edges" (pairs of base
//! node ids), "edge_names", "node_orbits" [{"node", "size"}], "edge_orbits" [{"edge", "size"}],
//! "printable_at_default", "family"}], "families": [{"id", "key", "size", "members"}]}.
std::string topologies_json(const Enumeration& enumeration);

}  // namespace fabkit::texture
