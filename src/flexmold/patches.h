// Initial patch decompositions of a closed triangle mesh and the cut layout between the patches
// (thesis §4.2.1 "Initial Patch Decomposition", §4.4 "Initial patch layout").
//
// The FlexMolds optimizer starts from patches that can each be extracted on their own and then
// greedily removes the border polylines between them (§4.2.1 "Greedy Optimization"). This module
// provides two of the initial layouts compared in §4.4 (Fig. 4.19), Variational Shape
// Approximation [CSAD04] and a geodesic Voronoi partition with Lloyd relaxation [Lév14], and a
// field-aligned variant of the latter standing in for the cross-field quad layout [PPM⁺16]; the
// simplification that merges neighbours with similar average normals (§4.4, threshold π/16);
// the subdivision of a patch that is not extractable; and the cut layout: the border polylines
// and the mold pieces left when only some of them are kept.
//
// Every layout returned here is a partition of all faces into patches that are each one
// edge-connected set of faces (two faces are adjacent when they share a manifold edge).
#pragma once

#include <array>
#include <numbers>
#include <vector>

#include "core/geodesic.h"
#include "core/mesh.h"

namespace fabkit::flexmold {

//! Merge threshold of §4.4: neighbours whose average normals differ by less are merged.
inline constexpr double kMergeAngleRad = std::numbers::pi / 16;

//! A partition of the faces of a mesh into patches.
struct PatchLayout {
  std::vector<int> face_patch;  //!< #F, patch id in [0, patches)
  int patches = 0;
};

//! Area (mm²) of each patch, #patches.
std::vector<double> patch_areas(const Mesh& mesh, const PatchLayout& layout);

//! Area-weighted average normal of each patch, normalized (zero where the normals cancel), #patches.
std::vector<Vec3> patch_normals(const Mesh& mesh, const PatchLayout& layout);

//! Number of edge-connected components of each patch, #patches (1 everywhere for a valid layout).
std::vector<int> patch_components(const Topology& topology, const PatchLayout& layout);

//! Makes every patch one edge-connected set and every face assigned: each patch keeps its largest
//! component (by area); its other components and faces with id -1 are flooded from the adjacent
//! patches in breadth-first rounds (a face joins the patch of its first neighbour, in face-edge
//! order, assigned before the round).
//! Faces of a mesh component that holds no assigned face become one new patch per component.
//! Emptied ids are dropped; the others keep their relative order. Throws InputError if
//! face_patch does not have #F entries or holds an id outside [-1, patches).
PatchLayout make_patches_connected(const Mesh& mesh, const Topology& topology, PatchLayout layout);

// --- Variational Shape Approximation [CSAD04] (CGAL Surface_mesh_approximation, L21 metric) ---

enum class VsaSeeding { kHierarchical, kIncremental, kRandom };

struct VsaOptions {
  //! Number of proxies (= patches), in [1, #F/3). 0: add proxies until the error drop criterion.
  int proxies = 0;
  //! Stop adding proxies once the fitting error falls below this fraction of the one-proxy error,
  //! in (0, 1); 0 = unused. With both criteria the first met stops the seeding.
  double min_error_drop = 0.0;
  int relaxations = 5;  //!< Lloyd-style re-fits interleaved with the seeding
  int iterations = 30;  //!< partition/fit iterations after the seeding and after the merges
  //! With a proxy count: seed oversampling × proxies (at most #F/3 − 1), then merge the adjacent
  //! pair of least L21 error increase until `proxies` remain (escapes the seeding's local minima).
  int oversampling = 3;
  VsaSeeding seeding = VsaSeeding::kHierarchical;  //!< hierarchical and incremental are deterministic
  //! Only for kRandom: CGAL's random seeding draws from std::rand, so this calls std::srand(seed)
  //! (process-global state; not thread-safe).
  unsigned seed = 1;
};

//! VSA patches: faces clustered by L21 fitting error to planar proxies (normal deviation, area
//! weighted), the decomposition of Fig. 4.4 left. Zero-area faces join a neighbouring patch.
//! With a proxy count the result has at most that many patches (fewer if CGAL's seeding stops
//! early, e.g. at zero error). On a cube with 6 proxies the patches are its six sides.
//! Throws InputError for an empty mesh, a face CGAL's halfedge structure refuses (non-manifold or
//! inconsistently oriented), or options out of range (neither criterion set, proxies ≥ #F/3).
PatchLayout vsa_patches(const Mesh& mesh, const VsaOptions& options);

// --- Geodesic Voronoi partition with Lloyd relaxation [Lév14] ---

struct VoronoiOptions {
  int patches = 12;          //!< number of seeds, in [1, #F]
  int lloyd_iterations = 5;  //!< re-centrings (stops early when no seed moves)
  unsigned seed = 1;         //!< picks the first farthest-point seed
};

//! Voronoi patches: seeds by farthest-point sampling on the surface (each next seed is the vertex
//! farthest, by heat-method geodesic distance, from all the seeds so far; the first is random),
//! each face assigned to the seed nearest to it (mean geodesic distance of its three vertices),
//! then Lloyd iterations: every seed moves to the vertex of its patch nearest (Euclidean) to the
//! patch's area-weighted centroid, i.e. the patch vertex that minimizes the centroidal energy
//! Σ_f area_f·|x − c_f|², and faces are reassigned. Finally make_patches_connected. Deterministic
//! for a given seed. The result has at most options.patches patches (fewer only when a seed's
//! cell empties). `geodesic` must be built on `mesh`. Throws InputError for patches outside [1, #F].
PatchLayout voronoi_patches(const Mesh& mesh, const Topology& topology, const HeatGeodesicSolver& geodesic,
                            const VoronoiOptions& options);
//! The same, building the topology and the heat solver.
PatchLayout voronoi_patches(const Mesh& mesh, const VoronoiOptions& options);

// --- Field-aligned patches (beyond the Voronoi layout; cf. the cross-field quad layout, §4.2.1) ---

//! Field-aligned patches: the Voronoi method of voronoi_patches (same farthest-point seeds, face
//! assignment and Lloyd re-centring) under a cross-field metric: the distance from a seed is its
//! heat-method geodesic distance g times max(|cos φ|, |sin φ|), φ the angle between the direction
//! to the point (projected into the seed's tangent plane) and an arm of the seed's cross. On a
//! plane with a constant cross this is the L∞ norm in the field's frame, whose balls are squares
//! along the arms, so cells grow as quads and their borders follow the field, like the
//! curvature-aligned quad layout the thesis starts from (§4.2.1, Fig. 4.7; §4.4 measures it as
//! the best initial layout). The 4-fold symmetry of the cross leaves the factor unchanged, so no
//! matching between faces is needed. `directions` (#F, one arm per face, as from
//! compute_cross_field) must be tangent; a seed whose face has a zero or non-finite one keeps the
//! geodesic distance. Throws InputError for patches outside [1, #F] or a direction count other
//! than #F.
PatchLayout field_patches(const Mesh& mesh, const Topology& topology, const HeatGeodesicSolver& geodesic,
                          const std::vector<Vec3>& directions, const VoronoiOptions& options);

// --- simplification and subdivision ---

//! §4.4 simplification: repeatedly merges the two adjacent patches whose area-weighted average
//! normals differ by the smallest angle, as long as it is < angle_rad, recomputing the merged
//! patch's normal after each merge (greedy, VSA-style). Patches are renumbered in the order of
//! their smallest old id. Throws InputError if the layout does not match the mesh.
PatchLayout merge_by_normals(const Mesh& mesh, const Topology& topology, const PatchLayout& layout,
                             double angle_rad = kMergeAngleRad);

//! Splits `patch` into options.patches parts (≥ 2) by the Voronoi method restricted to the patch
//! (its faces as a mesh with boundary). The first part keeps the id `patch`, the others get the
//! ids layout.patches, layout.patches + 1, ...; other patches are unchanged. Fewer parts result
//! only if the patch is too small to hold them. For the caller to use on a patch that is not
//! extractable (§4.2.1: the initial patches must each be extractable). Throws InputError for a
//! patch id out of range or a part count outside [2, faces of the patch].
PatchLayout subdivide_patch(const Mesh& mesh, const PatchLayout& layout, int patch,
                            const VoronoiOptions& options);

// --- the cut layout: border polylines and mold pieces ---

//! A maximal chain of patch-border edges between two corners (or a closed loop).
struct Polyline {
  std::array<int, 2> patches{};  //!< the patches on its two sides, patches[0] < patches[1]
  std::vector<int> vertices;     //!< the chain; a closed loop repeats its first vertex at the end
  std::vector<int> edges;        //!< Topology edge ids; edges[i] joins vertices[i] and vertices[i + 1]
  double length_mm = 0.0;
  bool closed = false;  //!< a loop through no corner
};

//! The cut layout X of §4.2.1: all border polylines of a patch layout.
struct CutLayout {
  std::vector<Polyline> polylines;
  std::vector<int> edge_polyline;  //!< #E: the polyline holding edge e, -1 if e is no patch border
  //! Sorted ends of the polylines: vertices with a number of border edges other than 2 (where
  //! ≥ 3 patches meet, or a patch touches itself), vertices where the patch pair changes, and the
  //! first vertex of each closed loop.
  std::vector<int> corners;
};

//! The border polylines of `layout`. A border edge is a manifold edge whose two faces are in
//! different patches; boundary and non-manifold edges are never borders. Every border edge is in
//! exactly one polyline. Throws InputError if the layout does not match the mesh.
CutLayout border_polylines(const Mesh& mesh, const Topology& topology, const PatchLayout& layout);

//! `cuts` with every polyline i that has select[i] != 0 and is longer than max_length_mm cut at
//! its vertices into ceil(length / max_length_mm) segments of about equal length (fewer if it
//! has fewer edges; a closed loop into ≥ 2 open segments). The segments keep the polyline's
//! patches and follow it in order; the other polylines are copied. The cut points join
//! `corners`. origin[j] is the polyline of `cuts` that segment j came from (non-decreasing).
//! Lets the greedy removal take away part of a long border and keep the rest as a slit (thesis
//! Fig. 4.12–4.13: "cuts may end inside a patch"). `mesh` gives the lengths. Throws InputError
//! for a select of the wrong size or max_length_mm ≤ 0.
CutLayout split_polylines(const Mesh& mesh, const CutLayout& cuts, const std::vector<char>& select,
                          double max_length_mm, std::vector<int>& origin);

//! The mold pieces when only the polylines with kept[i] != 0 cut the surface: connected
//! components of faces across manifold edges that are not on a kept polyline, numbered in the
//! order of their smallest face. A kept polyline with the same piece on both sides is a slit.
//! Throws InputError if kept does not have one entry per polyline or cuts does not match topology.
PatchLayout pieces_from_cuts(const Topology& topology, const CutLayout& cuts, const std::vector<char>& kept);

//! Total length (mm) of the kept polylines. Throws InputError if kept has the wrong size.
double cut_length(const CutLayout& cuts, const std::vector<char>& kept);

}  // namespace fabkit::flexmold
