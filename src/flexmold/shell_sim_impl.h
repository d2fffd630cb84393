// The state of one extraction simulation (ExtractionSimulator::Impl, shell_sim.h), shared by
// shell_sim.cpp (the projective-dynamics shell) and extraction_forces.cpp (the detaching and
// moving forces of thesis §4.2.1). Internal to src/flexmold.
#pragma once

#include <Eigen/Core>
#include <array>
#include <limits>
#include <utility>
#include <vector>

#include "core/sparse.h"
#include "core/triangle_strain.h"
#include "flexmold/shell_sim.h"

namespace fabkit::flexmold {

using Points = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;  // #V×3, rows contiguous

struct StrainElement {
  std::array<int, 3> v{};
  Mat32 g = Mat32::Zero();
  double weight = 0.0;  // w_f = stretch weight × rest area
  bool valid = false;
};

// A point on a geodesic isoline, tracked through the simulation: (1 − t)·x_a + t·x_b.
struct IsoPoint {
  int a = 0, b = 0;
  double t = 0.0;
};

// Moving-force data of one connected part of the patch (thesis §4.2.1, Fig. 4.10).
struct MovingPart {
  std::vector<std::pair<int, int>> pairs;  // (point on l_i, corresponding point on l_{i+1})
  std::vector<int> vertices;               // V_k: the moving_fraction farthest from the border
  std::vector<double> ramp;                // intensity in [0, 1], linear in the border distance
  double spacing = 0.0;                    // isoline spacing (mm)
};

struct Plane {
  bool active = false;
  Vec3 point = Vec3::Zero(), normal = Vec3::Zero();  // half-space normal·(y − point) ≥ 0
};

// Cached closest-point query of one vertex; see Impl::surface_at.
struct Probe {
  bool valid = false;
  Vec3 at = Vec3::Zero();
  CastObject::Sample sample;
};

struct ExtractionSimulator::Impl {
  struct RestPoint {  // an isoline point at rest (build time only)
    int id;           // index into iso_points
    Vec3 pos, dir;    // rest position, unit geodesic gradient
  };
  using Isolines = std::vector<std::vector<std::vector<RestPoint>>>;  // [part][level][point]

  const CastObject* object = nullptr;
  ShellSimOptions opt;
  double diag = 0.0;  // D (mm)
  Mesh rest;
  std::vector<int> object_vertex;
  std::vector<double> border_distance;
  std::vector<int> part_of;  // connected part of each vertex
  int n = 0;

  // Projective dynamics: constraint data and the pre-factored global matrix.
  Eigen::VectorXd mass;  // lumped rest area per vertex (mm²) = mass (density 1)
  std::vector<StrainElement> elements;
  SparseMatrix bend_op;         // S: rows = interior vertices, (S x)_i = (L x)_i / A_i (1/mm)
  SparseMatrix bend_rhs_op;     // Sᵀ W
  Eigen::VectorXd bend_weight;  // W_i = w_b · A_i
  Eigen::VectorXd bend_rest_norm;
  Eigen::MatrixXd bend_rest;
  Eigen::VectorXd contact_weight;
  SparseCholesky solver;

  // Moving forces: tracked isoline points and, per part, their pairs and V_k.
  std::vector<IsoPoint> iso_points;
  std::vector<MovingPart> parts;

  // State.
  Points x, v;
  std::vector<Probe> probes;
  std::vector<Plane> planes;
  Eigen::VectorXd face_max;
  double max_stretch = 1.0;
  int steps = 0;
  long long queries = 0;  // closest-point queries so far

  void build_patch(const std::vector<int>& patch_faces, const std::vector<std::array<int, 2>>& cut_edges);
  void build_system();
  void build_moving_forces();
  void choose_moving_vertices(const Eigen::VectorXd& g);
  Isolines sample_isolines(const Topology& topo, const Eigen::VectorXd& g, const std::vector<int>& border);
  void pair_isolines(const Isolines& lines);
  CastObject::Sample surface_at(int i, const Vec3& p, double near);
  ExternalForces compute_forces();
  double local_step(const Points& xk, const Points& s, Points& rhs) const;
  Eigen::VectorXd current_face_stretch() const;
  void record_stretch();
  void damp_velocities();
  bool is_extracted() const;
  bool hull_separated(const OrientedBox& box) const;
  Vec3 point(const IsoPoint& p) const {
    return (1.0 - p.t) * x.row(p.a).transpose() + p.t * x.row(p.b).transpose();
  }
};

}  // namespace fabkit::flexmold
