#include "core/geodesic.h"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "core/error.h"
#include "core/operators.h"
#include "core/sparse.h"

namespace fabkit {
namespace {

// Same criterion as the operators (core/operators.cpp): a face counts iff 2·area is positive
// and finite. Components must be built from exactly the faces that L sees, otherwise a component
// joined only through slivers would leave the pinned L singular.
bool face_counts(const Mesh& mesh, int f) {
  const Tri& t = mesh.faces[f];
  const double double_area = (mesh.positions[t[1]] - mesh.positions[t[0]])
                                 .cross(mesh.positions[t[2]] - mesh.positions[t[0]])
                                 .norm();
  return double_area > 0.0 && std::isfinite(double_area);
}

int find_root(std::vector<int>& parent, int v) {
  while (parent[v] != v) {
    parent[v] = parent[parent[v]];
    v = parent[v];
  }
  return v;
}

// Component id per vertex (0..k-1) over the counted faces; every unreferenced vertex is its own.
std::vector<int> vertex_components(const Mesh& mesh, int& num_components) {
  const int nv = mesh.num_vertices();
  std::vector<int> parent(nv);
  std::iota(parent.begin(), parent.end(), 0);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    if (!face_counts(mesh, f)) continue;
    const Tri& t = mesh.faces[f];
    for (int k = 1; k < 3; ++k) {
      const int a = find_root(parent, t[0]), b = find_root(parent, t[k]);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  }
  std::vector<int> component(nv, -1);
  num_components = 0;
  for (int v = 0; v < nv; ++v) {
    const int r = find_root(parent, v);
    if (component[r] < 0) component[r] = num_components++;
    component[v] = component[r];
  }
  return component;
}

}  // namespace

struct HeatGeodesicSolver::Impl {
  int num_vertices = 0;
  double heat_time = 0.0;
  SparseMatrix gradient;            // 3F×V
  SparseMatrix area_gradient_t;     // V×3F, Gᵀ A = −D
  SparseCholesky heat;              // M + tL
  SparseCholesky poisson;           // L with one vertex per component pinned
  std::vector<int> component;       // per vertex
  std::vector<int> pinned;          // per component: the pinned vertex
  int num_components = 0;
};

HeatGeodesicSolver::HeatGeodesicSolver(const Mesh& mesh, const HeatGeodesicOptions& options)
    : impl_(std::make_unique<Impl>()) {
  if (mesh.empty()) throw InputError("heat geodesic: mesh has no faces");
  if (!(options.time_factor > 0.0) || !std::isfinite(options.time_factor))
    throw InputError("heat geodesic: time_factor must be a positive number, got " +
                     std::to_string(options.time_factor));
  const double h = mean_edge_length(mesh);
  if (!(h > 0.0) || !std::isfinite(h))
    throw InputError("heat geodesic: mean edge length is zero or not finite");
  Impl& s = *impl_;
  s.num_vertices = mesh.num_vertices();
  s.heat_time = options.time_factor * h * h;

  const SparseMatrix l = cotan_laplacian(mesh);
  const SparseMatrix m = lumped_mass_matrix(mesh);
  s.gradient = face_gradient(mesh);
  s.area_gradient_t = -face_divergence(mesh);

  // Vertices outside every counted face have empty rows in M and L; a unit diagonal keeps the
  // heat matrix definite and leaves their heat at the (zero) right-hand side.
  SparseMatrix heat_matrix = m + s.heat_time * l;
  for (int v = 0; v < s.num_vertices; ++v) {
    if (m.coeff(v, v) == 0.0) heat_matrix.coeffRef(v, v) = 1.0;
  }
  s.heat.factor(heat_matrix);

  s.component = vertex_components(mesh, s.num_components);
  s.pinned.assign(s.num_components, -1);
  std::vector<char> is_pinned(s.num_vertices, 0);
  for (int v = 0; v < s.num_vertices; ++v) {
    if (s.pinned[s.component[v]] < 0) {
      s.pinned[s.component[v]] = v;
      is_pinned[v] = 1;
    }
  }
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(l.nonZeros() + s.num_components);
  for (int col = 0; col < l.outerSize(); ++col) {
    for (SparseMatrix::InnerIterator it(l, col); it; ++it) {
      if (!is_pinned[it.row()] && !is_pinned[it.col()])
        triplets.emplace_back(it.row(), it.col(), it.value());
    }
  }
  for (int p : s.pinned) triplets.emplace_back(p, p, 1.0);
  SparseMatrix poisson_matrix(s.num_vertices, s.num_vertices);
  poisson_matrix.setFromTriplets(triplets.begin(), triplets.end());
  s.poisson.factor(poisson_matrix);
}

HeatGeodesicSolver::~HeatGeodesicSolver() = default;
HeatGeodesicSolver::HeatGeodesicSolver(HeatGeodesicSolver&&) noexcept = default;
HeatGeodesicSolver& HeatGeodesicSolver::operator=(HeatGeodesicSolver&&) noexcept = default;

int HeatGeodesicSolver::num_vertices() const { return impl_->num_vertices; }
double HeatGeodesicSolver::heat_time() const { return impl_->heat_time; }

Eigen::VectorXd HeatGeodesicSolver::distance(int source) const {
  return distance(std::vector<int>{source});
}

Eigen::VectorXd HeatGeodesicSolver::distance(const std::vector<int>& sources) const {
  const Impl& s = *impl_;
  if (sources.empty()) throw InputError("heat geodesic: no source vertex given");
  Eigen::VectorXd delta = Eigen::VectorXd::Zero(s.num_vertices);
  for (int v : sources) {
    if (v < 0 || v >= s.num_vertices)
      throw InputError("heat geodesic: source vertex " + std::to_string(v) + " out of range [0, " +
                       std::to_string(s.num_vertices) + ")");
    delta[v] = 1.0;
  }
  const Eigen::VectorXd u = s.heat.solve(delta);

  // Unit field pointing away from the heat. Faces with no heat gradient (no source in their
  // component, or exact symmetry) contribute nothing rather than NaN.
  Eigen::VectorXd field = -(s.gradient * u);
  for (Eigen::Index f = 0; f < field.size() / 3; ++f) {
    auto x = field.segment<3>(3 * f);
    const double n = x.norm();
    if (n > 0.0 && std::isfinite(n)) {
      x /= n;
    } else {
      x.setZero();
    }
  }
  Eigen::VectorXd rhs = s.area_gradient_t * field;
  for (int p : s.pinned) rhs[p] = 0.0;
  Eigen::VectorXd phi = s.poisson.solve(rhs);

  const double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> shift(s.num_components, kInf);
  for (int v : sources) shift[s.component[v]] = std::min(shift[s.component[v]], phi[v]);
  for (int v = 0; v < s.num_vertices; ++v) {
    const double c = shift[s.component[v]];
    phi[v] = c == kInf ? kInf : phi[v] - c;
  }
  return phi;
}

Eigen::VectorXd heat_geodesic_distance(const Mesh& mesh, const std::vector<int>& sources,
                                       const HeatGeodesicOptions& options) {
  return HeatGeodesicSolver(mesh, options).distance(sources);
}

}  // namespace fabkit
