// The slice graph of thesis §3.5.1: nodes are slices, arcs are their intersections, an arc
// s → t means s is plugged onto t (t is assembled first). Sink set by randomized maximal
// independent sets, initial order by maximal divergence, greedy arc flips that lower the
// divergence Λ (eq. 3.2) and never create a cycle.
#pragma once

#include <cstdint>
#include <vector>

#include "core/mesh.h"

namespace fabkit::joinery {

//! One intersection of slices a and b, with the direction of its segment ℓ (any sign).
struct GraphEdge {
  int a = 0, b = 0;
  Vec3 direction = Vec3::UnitZ();
};

//! Angle between the lines of two segment directions, in [0, π/2].
double line_angle(const Vec3& u, const Vec3& v);

//! Divergence of a slice (eq. 3.2) given the directions of the segments it is plugged along:
//! Λ = min_i max_{j≠i} ANGLE(ℓ_i, ℓ_j); 0 for fewer than two segments.
double divergence(const std::vector<Vec3>& segments);

struct SinkSetOptions {
  int tries = 100000;         //!< randomized maximal independent sets (thesis: 10k–100k)
  std::uint64_t seed = 1;
  //! Nodes that must be sinks (the user's edit of thesis §3.7); the random sets complete them.
  //! Two forced nodes joined by an edge: InputError.
  std::vector<int> forced;
};

//! The maximal independent set containing options.forced with the most incident arcs among `tries`
//! random ones (ties: the first found). Deterministic for a seed. Nodes are 0..n−1.
std::vector<int> find_sink_set(int n, const std::vector<GraphEdge>& edges, const SinkSetOptions& options = {});

struct SliceGraph {
  int n = 0;
  std::vector<GraphEdge> edges;
  std::vector<char> forward;   //!< per edge: true = a → b (a plugs onto b), false = b → a
  std::vector<char> sink;      //!< per node
  //! Per node: Λ over its outgoing arcs (eq. 3.2).
  std::vector<double> node_divergence(const std::vector<char>& orientation) const;
  std::vector<double> node_divergence() const { return node_divergence(forward); }
  bool acyclic() const;
  //! An assembly order (each node after every node it plugs onto); empty if cyclic.
  std::vector<int> topological_order() const;
};

struct GraphOptions {
  SinkSetOptions sinks;
  int max_flips = 100000;
  //! Per node, if not empty: the sink set to use instead of searching one (must be independent).
  std::vector<char> fixed_sinks;
};

//! Builds and optimizes the slice graph (thesis §3.5.1): sinks get only incoming arcs; the other
//! nodes are ordered by their maximal pairwise segment angle (smallest first) and plug onto
//! earlier ones; then the arc flip that lowers the total divergence most is applied, repeatedly,
//! skipping flips that would create a cycle or give a sink an outgoing arc.
SliceGraph build_slice_graph(int n, const std::vector<GraphEdge>& edges, const GraphOptions& options = {});

}  // namespace fabkit::joinery
