// Extraction simulation of one FlexMold piece (thesis §4.2.1 "Evaluation of a Patch Layout" and
// "Extraction Path"): the mold piece starts on the object's surface and is driven off it by the
// detaching and moving forces; the score of the piece is the largest principal stretch any of its
// triangles suffers on the way.
//
// Model (projective dynamics, Bouaziz, Martin, Liu, Kavan, Pauly, SIGGRAPH 2014 — "[BML⁺14]"):
// implicit Euler with step h on a thin shell, one step minimizes
//   E(x) = 1/(2h²)·‖M^½ (x − s)‖² + Σ_c w_c/2 · dist(A_c S_c x, C_c)²,   s = q + h v + h² M⁻¹ f,
// by alternating a local step (project every constraint onto its set C_c) and a global step (one
// linear solve with the constant, pre-factored matrix M/h² + Σ w_c S_cᵀ A_cᵀ A_c S_c, three
// right-hand sides x, y, z). Constraints:
//   - strain, one per triangle: deformation gradient F (3×2) onto {U Σ* Vᵀ}, Σ* = the singular
//     values clamped to [strain_limit_min, strain_limit_max] ([BML⁺14] strain constraint and its
//     limiting variant);
//   - bending, one per interior vertex: the mean-curvature vector (cotan Laplacian / vertex area)
//     onto the sphere of its rest magnitude ([BML⁺14] bending constraint);
//   - contact, one per vertex, always in the matrix with a fixed weight: its set is the half-space
//     outside the plane through the vertex's closest object point (normal = the outward
//     direction) when the vertex is within the contact margin, else all of space — then the
//     projection is the vertex itself and the term only damps the iteration. This is the
//     thesis's "dynamic plane constraints" without ever refactoring (see shell_sim.cpp).
// Contact planes are chosen once per step (so each step minimizes one fixed energy: the
// local–global loop never increases it); a vertex still inside after the step is put back on the
// surface, so the shell never ends a step inside the object.
//
// Units and defaults. Time is measured in steps (h = 1) and the shell's mass per area is 1;
// stiffnesses and forces are relative to the object's bounding-box diagonal D, so a scaled input
// gives the same motion, scaled (tested). The thesis gives no values; the defaults were chosen on
// spheres, boxes and tori so that a piece without undercut comes off in 20–100 steps with a
// stretch of 4–10 %, one that must pass an undercut stretches about as much as the geometry
// demands (a 90 % sphere cap: ≈ 1.7–1.8, the ratio of the equator to its rim), and the result
// hardly depends on the iteration count (±0.01 from 6 to 20 at D/ℓ ≈ 50): the bending weight is a
// shell of
// thickness t = D·√(12·bending/stretch) ≈ 0.015·D; a stiffer bending weight, or patches much
// finer than D/ℓ ≈ 100 (ℓ = edge length; the thesis remeshes each patch for the simulation), need
// more iterations, since projective dynamics converges slowly on stiff, fine shells and an
// unconverged step over-reports stretch. The moving force is as strong as the detaching force:
// it drags the whole piece by the 30 % of its vertices farthest from the border, so on a large
// piece its pull, not the geometry, sets the stretch (converged, not an iteration artefact). A
// cube's surface cut open into a cross-shaped net peels off with 1.16 without moving forces,
// 1.58 at this default and 2.56 at 5× it (1e-3, the earlier default), while the 90 % cap needs
// its 1.7 at any of them — only slower (91 → 149 steps). The object is rigid and fixed; contact
// is frictionless.
// CHOLMOD may use BLAS threads for the solves: a caller running simulations on several threads
// should limit them (core/sparse.h ScopedBlasThreads).
#pragma once

#include <array>
#include <limits>
#include <memory>
#include <vector>

#include "core/mesh.h"
#include "core/oriented_box.h"
#include "flexmold/cast_object.h"

namespace fabkit::flexmold {

//! Largest singular value of the in-plane deformation gradient mapping the rest triangle onto the
//! deformed one (thesis §4.2.1: "the maximum singular value obtained from the polar decomposition
//! of the in-plane deformation gradient"). 1 for a rigid motion, s for a uniform scaling by s.
//! Returns 0 for a degenerate rest triangle.
double max_principal_stretch(const std::array<Vec3, 3>& rest, const std::array<Vec3, 3>& deformed);

struct ShellSimOptions {
  // --- shell (projective dynamics) ---
  //! Strain weight per mm² of rest area is stretch_stiffness·D² (momentum per mm² is 1/h² = 1).
  double stretch_stiffness = 1e-3;
  //! Bending weight per mm² of rest area is bending_stiffness·D⁴ (curvature is in 1/mm).
  double bending_stiffness = 2e-8;
  //! Singular values of the strain projection are clamped to [min, max]; 1, 1 = as rigid as possible.
  double strain_limit_min = 1.0;
  double strain_limit_max = 1.0;
  //! Contact weight of a vertex = contact_stiffness × its diagonal entry of the rest of the matrix.
  double contact_stiffness = 0.1;
  //! A vertex gets a contact plane when within contact_margin·D (+ twice its predicted motion).
  double contact_margin = 1e-3;
  int iterations = 6;  //!< local–global iterations per step (≥ 1)
  //! Fraction of the non-rigid part of the velocity removed each step, [0, 1) (Müller et al. 2007
  //! "Position Based Dynamics" §3.5: damps deformation, keeps the piece's rigid motion).
  double damping = 0.2;
  double drag = 0.0;  //!< fraction of the whole velocity removed each step, [0, 1)

  // --- forces (accelerations, D per step²) ---
  //! Detaching force: magnitude detaching_acceleration·D on the surface, decreasing linearly to 0
  //! at detaching_range·D (thesis: one third of the bounding-box diagonal).
  double detaching_acceleration = 2e-4;
  double detaching_range = 1.0 / 3.0;
  //! Moving force: maximum magnitude moving_acceleration·D, on the vertex farthest from the border.
  double moving_acceleration = 2e-4;
  double isoline_spacing = 1.0 / 20.0;  //!< geodesic isolines every isoline_spacing·D (thesis: 1/20)
  double moving_fraction = 0.3;         //!< moving forces act on this fraction of the vertices (30 %)

  // --- stopping ---
  int max_steps = 600;  //!< more steps: the piece is not extractable ("stuck")
  //! Stop as soon as the running max stretch exceeds this (the optimizer's early abort, §4.2.1).
  double abort_stretch = std::numeric_limits<double>::infinity();
  int record_every = 0;  //!< keep the positions every k steps in the result (0: never)
};

enum class ExtractionStatus {
  kExtracted,  //!< the piece no longer meets the object's oriented bounding box and a plane
               //!< separates the two (see is_extracted in shell_sim.cpp)
  kAborted,    //!< the max stretch went above options.abort_stretch
  kStuck,      //!< max_steps reached without extraction (thesis: "non feasible")
};
const char* to_string(ExtractionStatus status);

struct ExtractionResult {
  ExtractionStatus status = ExtractionStatus::kStuck;
  int steps = 0;                              //!< simulation steps taken
  double max_stretch = 1.0;                   //!< over all faces and all steps (incl. the rest state)
  std::vector<double> face_max_stretch;       //!< per patch face (order of patch_faces), over all steps
  std::vector<Vec3> final_positions;          //!< per patch vertex (see ExtractionSimulator::rest_mesh)
  std::vector<std::vector<Vec3>> trajectory;  //!< every record_every steps, from run()'s start
  double seconds = 0.0;                       //!< wall time of run()
};

//! Forces of the current state, as accelerations (mm/step²) per patch vertex.
struct ExternalForces {
  std::vector<Vec3> detaching;
  std::vector<Vec3> moving;
};

//! Per-step diagnostics.
struct StepReport {
  //! PD energy (momentum term included) before the first and after every local–global
  //! iteration (iterations + 1 values); filled only by step(true). Non-increasing.
  std::vector<double> energies;
  int contacts = 0;       //!< vertices with a contact plane in this step
  int projected_out = 0;  //!< vertices found inside after the step and put back on the surface
  int queries = 0;        //!< closest-point queries against the object in this step
};

//! The simulation of one mold piece, keeping its factorization. Not thread-safe (one per thread);
//! `object` must outlive it.
class ExtractionSimulator {
 public:
  //! patch_faces: indices into object.mesh().faces; the piece's rest shape is these faces where
  //! they lie (ideally a uniformly remeshed patch, thesis §4.2.1). Builds the geodesic isolines
  //! and factors the global matrix.
  //! cut_edges: object-vertex pairs (either order) of edges along which the piece is cut open —
  //! slits, cuts with the piece on both sides (thesis Fig. 4.12–4.13). A vertex on such an edge
  //! inside the patch gets one copy per fan of its incident patch faces, fans being separated by
  //! the cut edges, so the two sides of a slit move independently; its border becomes part of the
  //! piece's border (moving forces, bending). A slit's inner tip stays one vertex, so a slit of a
  //! single edge with both ends inside the patch opens nothing. Pairs that are no interior edge of
  //! the patch are ignored; vertices on no cut edge stay one vertex as without cuts.
  //! Throws InputError for an empty patch, an index out of range or repeated, a cut edge that is
  //! not a pair of distinct object vertices, a connected part of the patch without border (a
  //! closed piece cannot come off), or options out of range.
  ExtractionSimulator(const CastObject& object, const std::vector<int>& patch_faces,
                      const ShellSimOptions& options = {},
                      const std::vector<std::array<int, 2>>& cut_edges = {});
  ExtractionSimulator(CastObject&&, const std::vector<int>&, const ShellSimOptions& = {},
                      const std::vector<std::array<int, 2>>& = {}) = delete;
  ~ExtractionSimulator();
  ExtractionSimulator(ExtractionSimulator&&) noexcept;
  ExtractionSimulator& operator=(ExtractionSimulator&&) noexcept;

  //! The piece at rest: its vertices (renumbered, in order of first use by the faces) and faces
  //! (in patch_faces order).
  const Mesh& rest_mesh() const;
  //! Object vertex index of each patch vertex (repeated for the copies along cut edges).
  const std::vector<int>& object_vertex() const;
  //! Geodesic distance (mm) of each patch vertex from the patch border, at rest.
  const std::vector<double>& border_distance() const;

  std::vector<Vec3> positions() const;
  //! Replaces the state (positions and velocities in mm/step, #V each; velocities may be empty =
  //! zero). Stretch maxima are not reset. Throws InputError on a size mismatch.
  void set_state(const std::vector<Vec3>& positions, const std::vector<Vec3>& velocities = {});

  ExternalForces forces() const;             //!< at the current positions
  std::vector<double> face_stretch() const;  //!< current max principal stretch per face
  //! The piece does not meet the object's bounding box, and a plane separates them.
  bool extracted() const;

  //! One implicit-Euler step; with record_energy also traces the PD energy per iteration.
  StepReport step(bool record_energy = false);

  //! Steps from the current state until extracted, aborted or options.max_steps steps in all.
  ExtractionResult run();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

//! One-shot: builds the simulator and runs it.
ExtractionResult simulate_extraction(const CastObject& object, const std::vector<int>& patch_faces,
                                     const ShellSimOptions& options = {},
                                     const std::vector<std::array<int, 2>>& cut_edges = {});

}  // namespace fabkit::flexmold
