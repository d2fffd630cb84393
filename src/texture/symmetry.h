// The cube's point group O_h, the base tetrahedron (its fundamental domain) and the 15 candidate
// nodes on it (thesis §5.3 "Ground class of patterns", Fig. 5.8).
//
// Conventions (shared by every texture module):
// - The period cell is [−1, 1]³ in "cell units"; a cell of size s mm maps by x_mm = x·s/2.
// - The base tetrahedron is 1 ≥ x ≥ y ≥ z ≥ 0 with corners v0 = (0,0,0) (cell centre),
//   v1 = (1,0,0) (face centre), v2 = (1,1,0) (edge midpoint), v3 = (1,1,1) (cell corner).
//   Its 48 images under O_h tile the cell, and it is a strict fundamental domain: every O_h orbit
//   (also every orbit of O_h combined with translations by the period 2) meets the closed
//   tetrahedron in exactly one point, the point with coordinates sort(|p|) descending.
// - The 15 base nodes, numbered like the authors' enumerator, with names as in Fig. 5.8:
//     0..3   V0..V3  tet corners v0..v3                               (fixed)
//     4..9   E0..E5  midpoints of v0v1, v0v2, v0v3, v1v2, v1v3, v2v3  (1 offset along the edge)
//     10..13 F0..F3  centroid of the face opposite v0, v1, v2, v3     (2 offsets in the face)
//     14     T0      centroid of the tetrahedron                      (3 offsets)
//   Offsets are barycentric coordinates on the node's simplex (see BaseNode::simplex).
#pragma once

#include <Eigen/Core>
#include <array>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "core/mesh.h"
#include "core/point_index.h"

namespace fabkit::texture {

//! An element of O_h: a signed 3×3 permutation matrix acting as p ↦ M·p.
using CubeSymmetry = Eigen::Matrix3i;

//! The 48 elements of O_h, identity first, in a fixed order (permutations, then sign patterns).
const std::vector<CubeSymmetry>& cube_symmetries();

//! g·p for a point in cell units.
Vec3 apply_symmetry(const CubeSymmetry& g, const Vec3& p);

constexpr int kNumBaseNodes = 15;
constexpr int kNumBasePairs = kNumBaseNodes * (kNumBaseNodes - 1) / 2;  // 105

//! An edge between two base nodes, stored with [0] < [1].
using BaseEdge = std::array<int, 2>;

enum class NodeKind { kVertex, kEdge, kFace, kInterior };

//! One of the 15 candidate nodes (Fig. 5.8b).
struct BaseNode {
  std::string name;  //!< "V0".."V3", "E0".."E5", "F0".."F3", "T0"
  NodeKind kind = NodeKind::kVertex;
  std::vector<int> simplex;           //!< tet corners (0..3, ascending) of the simplex it lives on
  std::array<double, 4> barycentric;  //!< default position on (v0, v1, v2, v3)
  Vec3 position;                      //!< default position, cell units
  //! Degrees of freedom: 0 vertex, 1 edge, 2 face, 3 interior (Fig. 5.8b).
  int dofs() const { return static_cast<int>(simplex.size()) - 1; }
};

//! The four corners v0..v3 of the base tetrahedron, cell units.
const std::array<Vec3, 4>& base_tetrahedron();
//! The 15 base nodes in the numbering above.
const std::array<BaseNode, kNumBaseNodes>& base_nodes();
//! Node id for a name like "E3" (case-sensitive), or −1.
int find_base_node(std::string_view name);
//! "V0-E3" for an edge.
std::string base_edge_name(const BaseEdge& edge);

//! Index 0..104 of the pair {a, b}, a ≠ b, in the order (0,1), (0,2), …, (13,14).
int base_pair_index(int a, int b);
//! The pair with that index (inverse of base_pair_index).
BaseEdge base_pair(int index);

//! Position of base node `node` whose offsets (node.dofs() barycentric coordinates of
//! simplex[1..], the remaining weight going to simplex[0]) are `offsets`; empty = default.
Vec3 base_node_position(int node, std::span<const double> offsets = {});

//! Whether p lies in the closed base tetrahedron, within `tol` (cell units).
bool in_base_tetrahedron(const Vec3& p, double tol = 1e-9);
//! The representative of p's orbit in the base tetrahedron: sort(|p|) descending. With
//! `periodic`, coordinates are first wrapped into (−1, 1] (translations by the period 2).
Vec3 orbit_representative(const Vec3& p, bool periodic = false);

//! Orbit ids (0, 1, … in order of first appearance) of points under O_h, plus translations by
//! the period when `periodic`. Points closer than `tol` are one point.
std::vector<int> point_orbits(const std::vector<Vec3>& points, bool periodic = false, double tol = 1e-9);

//! Orbit ids of the segments `edges` (indices into `points`) under O_h (+ period translations
//! when `periodic`): two segments share an orbit when a group element maps the endpoints of one
//! onto those of the other (either order). Ids in order of first appearance.
std::vector<int> edge_orbits(const std::vector<Vec3>& points, const std::vector<std::array<int, 2>>& edges,
                             bool periodic = false, double tol = 1e-9);

}  // namespace fabkit::texture
