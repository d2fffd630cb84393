#include "texture/tet_homogenize.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <thread>
#include <unordered_map>

#include "core/error.h"
#include "core/progress.h"
#include "core/sparse.h"
#include "texture/p2_block_solver.h"
#include "texture/p2_element.h"

namespace fabkit::texture {

namespace {

using Clock = std::chrono::steady_clock;

// Local P2 node k >= 4 sits on the edge kEdge[k − 4] (p2_element.h).
constexpr const auto& kEdge = kP2Edge;

// Periodic identification of points: a point's coordinates are wrapped into the cell and
// quantized; lookups also probe the neighbouring bins so rounding never separates twins.
class PeriodicIndex {
 public:
  PeriodicIndex(const Vec3& lo, const Vec3& hi, double tol) : lo_(lo), size_(hi - lo), tol_(tol) {}

  //! Cell-relative coordinates in [0, 1), with the max faces folded onto the min faces.
  Vec3 wrap(const Vec3& p) const {
    Vec3 t = (p - lo_).cwiseQuotient(size_);
    for (int a = 0; a < 3; ++a)
      if (t[a] > 1.0 - tol_) t[a] -= 1.0;
    return t;
  }
  //! The class of p (existing twin within tol, or a new class).
  int find_or_add(const Vec3& p) {
    const Vec3 t = wrap(p);
    const long q[3] = {std::lround(t[0] / tol_ / 4), std::lround(t[1] / tol_ / 4),
                       std::lround(t[2] / tol_ / 4)};
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = bins_.find(key(q[0] + dx, q[1] + dy, q[2] + dz));
          if (it == bins_.end()) continue;
          for (int c : it->second)
            if ((reps_[c] - t).cwiseAbs().maxCoeff() <= tol_) return c;
        }
    const int c = static_cast<int>(reps_.size());
    reps_.push_back(t);
    bins_[key(q[0], q[1], q[2])].push_back(c);
    return c;
  }
  int size() const { return static_cast<int>(reps_.size()); }

 private:
  static std::uint64_t key(long x, long y, long z) {
    return (std::uint64_t(x & 0x1fffff) << 42) | (std::uint64_t(y & 0x1fffff) << 21) |
           std::uint64_t(z & 0x1fffff);
  }
  Vec3 lo_, size_;
  double tol_;
  std::vector<Vec3> reps_;
  std::unordered_map<std::uint64_t, std::vector<int>> bins_;
};

}  // namespace

TetHomogenizationResult homogenize_tets(const TetMesh& mesh, const TetHomogenizationOptions& opt) {
  const auto t0 = Clock::now();
  TetHomogenizationResult result;
  const auto [lo, hi] = homogenization_cell(mesh, opt);
  const Vec3 size = hi - lo;
  const double cell_volume = size.prod();

  // Quadratic nodes: the corners and one node per edge midpoint, then periodic classes.
  const int nt = static_cast<int>(mesh.tets.size());
  std::vector<std::array<int, 10>> elem(nt);
  std::vector<Vec3> p2_nodes;
  std::vector<int> corner_id(mesh.nodes.size(), -1);
  std::unordered_map<std::uint64_t, int> edge_id;
  for (int t = 0; t < nt; ++t) {
    const auto& v = mesh.tets[t];
    for (int k = 0; k < 4; ++k) {
      if (corner_id[v[k]] < 0) {
        corner_id[v[k]] = static_cast<int>(p2_nodes.size());
        p2_nodes.push_back(mesh.nodes[v[k]]);
      }
      elem[t][k] = corner_id[v[k]];
    }
    for (int e = 0; e < 6; ++e) {
      const auto [a, b] = std::minmax(v[kEdge[e][0]], v[kEdge[e][1]]);
      const std::uint64_t key = (std::uint64_t(a) << 32) | std::uint32_t(b);
      auto [it, inserted] = edge_id.emplace(key, static_cast<int>(p2_nodes.size()));
      if (inserted) p2_nodes.push_back(0.5 * (mesh.nodes[a] + mesh.nodes[b]));
      elem[t][4 + e] = it->second;
    }
  }
  PeriodicIndex index(lo, hi, opt.periodic_tolerance);
  std::vector<int> cls(p2_nodes.size());
  // Per class and axis: bit 0 = has a node on the min face, bit 1 = on the max face.
  std::vector<std::array<std::uint8_t, 3>> faces_seen;
  for (std::size_t i = 0; i < p2_nodes.size(); ++i) {
    cls[i] = index.find_or_add(p2_nodes[i]);
    if (cls[i] >= static_cast<int>(faces_seen.size())) faces_seen.push_back({0, 0, 0});
    const Vec3 t = (p2_nodes[i] - lo).cwiseQuotient(size);
    for (int a = 0; a < 3; ++a) {
      if (t[a] < opt.periodic_tolerance) faces_seen[cls[i]][a] |= 1;
      if (t[a] > 1.0 - opt.periodic_tolerance) faces_seen[cls[i]][a] |= 2;
    }
  }
  for (std::size_t i = 0; i < p2_nodes.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      const int seen = faces_seen[cls[i]][a];
      if (seen == 1 || seen == 2) {
        const Vec3& p = p2_nodes[i];
        throw InputError("tet mesh is not periodic: opposite cell faces do not match (node at (" +
                         std::to_string(p.x()) + ", " + std::to_string(p.y()) + ", " + std::to_string(p.z()) +
                         ") on the " + (seen == 1 ? "min " : "max ") + std::string(1, char('x' + a)) +
                         " face has no partner)");
      }
    }
  }
  const int n_nodes = index.size();
  for (auto& e : elem)
    for (int& k : e) k = cls[k];

  // Dofs: 3 per class; class 0 (a corner of tet 0) is pinned, removing the rigid translations of
  // the periodic problem.
  const int n_dofs = 3 * (n_nodes - 1);
  const bool iterative =
      opt.solver == TetSolver::kIterative || (opt.solver == TetSolver::kAuto && n_dofs > opt.direct_max_dofs);
  BlockLower k(elem, n_nodes, /*pin_first=*/true);

  // Element matrices with the 4-point degree-2 rule (exact: gradients of P2 are linear).
  const Matrix6d c = isotropic_stiffness(opt.youngs_modulus_mpa, opt.poisson_ratio);
  const double lambda = c(0, 1), mu = c(3, 3);
  Block6 load = Block6::Zero(n_dofs, 6);
  double solid_volume = 0.0;
  // The coarse space needs only the mesh and the node classes: build and factor it on a second
  // thread while this one assembles the fine stiffness.
  CoarseSpace coarse;
  std::exception_ptr coarse_error;
  std::thread coarse_thread;
  if (iterative)
    coarse_thread = std::thread([&] {
      try {
        coarse = build_coarse_space(mesh, {}, elem, n_nodes, lambda, mu, /*pin_first=*/true, {});
      } catch (...) {
        coarse_error = std::current_exception();
      }
    });
  // Joins the coarse thread on every exit, including the throws of the element loop.
  struct Joiner {
    std::thread& t;
    ~Joiner() {
      if (t.joinable()) t.join();
    }
  } joiner{coarse_thread};
  Eigen::Matrix<double, 6, 30> b;
  Eigen::Matrix<double, 30, 30> ke;
  for (int t = 0; t < nt; ++t) {
    const auto& v = mesh.tets[t];
    double signed_volume = 0.0;
    const Eigen::Matrix<double, 4, 3> grad_lambda = barycentric_gradients(
        {mesh.nodes[v[0]], mesh.nodes[v[1]], mesh.nodes[v[2]], mesh.nodes[v[3]]}, &signed_volume);
    const double vol = std::abs(signed_volume);
    if (!(vol > 1e-14 * cell_volume))
      throw InputError("tet mesh has a degenerate tetrahedron (" + std::to_string(t) + ")");
    solid_volume += vol;
    // s(p, q) = Σ w ∇φ_p ∇φ_qᵀ over the quadrature points, then the isotropic blocks from it.
    Eigen::Matrix<double, 10, 3> g_sum = Eigen::Matrix<double, 10, 3>::Zero();
    Eigen::Matrix<double, 10, 10> s[3][3];
    if (iterative)
      for (auto& row : s)
        for (auto& m : row) m.setZero();
    const double w = vol / 4.0;
    if (!iterative) ke.setZero();
    for (int q = 0; q < 4; ++q) {
      double lam[4];
      tet_rule_degree2(q, lam);
      const Eigen::Matrix<double, 10, 3> g = p2_shape_gradients(grad_lambda, lam);
      g_sum += w * g;
      if (iterative) {
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) s[i][j].noalias() += (w * g.col(i)) * g.col(j).transpose();
      } else {
        // The direct path keeps the plain Bᵀ C B product: cells with a zero-energy mode that is
        // not a translation (a bar free to spin about its axis, orthogonal to every load) then
        // still factor as before, where a rounding change can flip CHOLMOD's last pivot sign.
        b = p2_strain_matrix(g);
        const Eigen::Matrix<double, 30, 6> bt_c = b.transpose() * c;
        ke.noalias() += w * bt_c * b;
      }
    }
    const auto& e = elem[t];
    for (int p = 0; p < 10; ++p) {
      if (e[p] != 0) {
        // Right-hand sides of eq. 5.5 for the six unit strains ε⁰: ∫ Bᵀ C, B linear in ∇φ.
        Eigen::Matrix<double, 6, 3> bp = Eigen::Matrix<double, 6, 3>::Zero();
        const Eigen::RowVector3d gp = g_sum.row(p);
        bp(0, 0) = gp[0];
        bp(1, 1) = gp[1];
        bp(2, 2) = gp[2];
        bp(3, 1) = gp[2];
        bp(3, 2) = gp[1];
        bp(4, 0) = gp[2];
        bp(4, 2) = gp[0];
        bp(5, 0) = gp[1];
        bp(5, 1) = gp[0];
        load.middleRows<3>(3 * (e[p] - 1)) += bp.transpose() * c;
      }
      for (int q = 0; q < 10; ++q) {
        if (e[p] < e[q] || e[q] == 0) continue;
        if (!iterative) {
          k.add(e[p], e[q], ke.block<3, 3>(3 * p, 3 * q));
          continue;
        }
        Eigen::Matrix3d sb;
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) sb(i, j) = s[i][j](p, q);
        k.add(e[p], e[q], isotropic_block(sb, lambda, mu));
      }
    }
  }
  result.seconds_setup = seconds_since(t0);

  Block6 chi;
  if (!iterative) {
    const auto t1 = Clock::now();
    SparseCholesky solver;
    try {
      solver.factor(k.to_sparse());
    } catch (const InternalError&) {
      throw InputError("the material does not form one connected periodic solid (singular stiffness)");
    }
    result.seconds_factor = seconds_since(t1);
    const auto t2 = Clock::now();
    chi = solver.solve(Eigen::MatrixXd(load));
    result.seconds_solve = seconds_since(t2);
  } else {
    const auto t1 = Clock::now();
    coarse_thread.join();
    if (coarse_error) std::rethrow_exception(coarse_error);
    const TwoLevel preconditioner(k, std::move(coarse));
    // Only the part of the coarse factorization that did not overlap the fine assembly.
    result.seconds_factor = seconds_since(t1);
    const auto t2 = Clock::now();
    result.iterations = solve_cg(k, preconditioner, load, chi, opt.iterative_tolerance, opt.max_iterations);
    result.seconds_solve = seconds_since(t2);
  }
  // C^H = (1/|Y|)(|Y_s| C − χᵀ F): eq. 5.7 expanded with the discrete equilibrium K χ = F.
  Matrix6d ch = (solid_volume * c - chi.transpose() * load) / cell_volume;
  result.stiffness = 0.5 * (ch + ch.transpose());
  result.iterative = iterative;
  result.volume_fraction = solid_volume / cell_volume;
  result.tets = nt;
  result.nodes = n_nodes;
  result.dofs = n_dofs;
  return result;
}

}  // namespace fabkit::texture
