// The one triangle-mesh type of fabkit: positions and triangles, nothing else.
// Adjacency is built on demand into a separate Topology (build_topology), so that a Mesh stays a
// plain value that algorithms can copy, edit and return.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <vector>

namespace fabkit {

using Vec3 = Eigen::Vector3d;
using Tri = std::array<int, 3>;

struct Mesh {
  std::vector<Vec3> positions;  //!< #V, mm once scaled
  std::vector<Tri> faces;       //!< #F, counter-clockwise seen from outside

  int num_vertices() const { return static_cast<int>(positions.size()); }
  int num_faces() const { return static_cast<int>(faces.size()); }
  bool empty() const { return faces.empty(); }
};

struct BBox {
  Vec3 min = Vec3::Constant(0.0);
  Vec3 max = Vec3::Constant(0.0);
  Vec3 extent() const { return max - min; }
  double diagonal() const { return extent().norm(); }
};

BBox bounding_box(const Mesh& mesh);
Vec3 face_normal(const Mesh& mesh, int f);      //!< unit normal (zero for degenerate faces)
double face_area(const Mesh& mesh, int f);
Vec3 face_centroid(const Mesh& mesh, int f);
double signed_volume(const Mesh& mesh);          //!< divergence theorem; meaningful when closed
double mean_edge_length(const Mesh& mesh);

//! Uniformly scales (about the bbox min corner) so the largest bbox extent is `size_mm`.
//! Returns the scale factor applied. Throws InputError for an empty or flat-to-a-point mesh.
double scale_to_size(Mesh& mesh, double size_mm);

//! Applies x -> R x + t to every position.
void transform(Mesh& mesh, const Eigen::Matrix3d& rotation, const Vec3& translation);

//! Appends `other` to `mesh` (vertex indices shifted).
void append(Mesh& mesh, const Mesh& other);

//! Removes vertices no face references; returns old->new index map (-1 for removed).
std::vector<int> remove_unreferenced_vertices(Mesh& mesh);

//! Puts the mesh in a canonical order: vertices sorted by position (x, then y, then z), each face
//! rotated to start at its smallest vertex (orientation kept), faces sorted. Two meshes with the
//! same positions and faces listed in any order become identical, so outputs of algorithms whose
//! element order depends on memory layout (CGAL's corefinement) can be byte-identical.
void canonicalize(Mesh& mesh);

//! Edge-based adjacency. Edges are undirected, stored with v[0] < v[1].
//! face_edges[f][k] is the edge between faces[f][k] and faces[f][(k+1)%3].
struct Topology {
  std::vector<std::array<int, 2>> edges;          //!< #E
  std::vector<std::array<int, 3>> face_edges;     //!< #F
  std::vector<int> edge_face_offsets;             //!< #E+1, CSR into edge_face_list
  std::vector<int> edge_face_list;                //!< faces incident to each edge
  std::vector<int> vertex_face_offsets;           //!< #V+1, CSR into vertex_face_list
  std::vector<int> vertex_face_list;              //!< faces incident to each vertex

  int num_edges() const { return static_cast<int>(edges.size()); }
  int edge_valence(int e) const { return edge_face_offsets[e + 1] - edge_face_offsets[e]; }
  //! The face across edge k of face f, or -1 if the edge is a boundary or non-manifold.
  int neighbor(int f, int k) const;
  bool is_boundary_edge(int e) const { return edge_valence(e) == 1; }
};

Topology build_topology(const Mesh& mesh);

}  // namespace fabkit
