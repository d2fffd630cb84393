#include "texture/tet_homogenize.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <unordered_map>

#include "core/error.h"
#include "core/sparse.h"

namespace fabkit::texture {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Isotropic stiffness in Voigt order xx, yy, zz, yz, zx, xy with engineering shear strains.
Matrix6 isotropic(double e, double nu) {
  const double lambda = e * nu / ((1 + nu) * (1 - 2 * nu));
  const double mu = e / (2 * (1 + nu));
  Matrix6 c = Matrix6::Zero();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) c(i, j) = lambda;
    c(i, i) = lambda + 2 * mu;
    c(3 + i, 3 + i) = mu;
  }
  return c;
}

// Local P2 node k >= 4 sits on the edge (kEdge[k-4][0], kEdge[k-4][1]).
constexpr int kEdge[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};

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
    const long q[3] = {std::lround(t[0] / tol_ / 4), std::lround(t[1] / tol_ / 4), std::lround(t[2] / tol_ / 4)};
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
    return (std::uint64_t(x & 0x1fffff) << 42) | (std::uint64_t(y & 0x1fffff) << 21) | std::uint64_t(z & 0x1fffff);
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
  if (mesh.tets.empty()) throw InputError("tet mesh has no tetrahedra");
  if (!(opt.youngs_modulus_mpa > 0) || !(opt.poisson_ratio > -1 && opt.poisson_ratio < 0.5))
    throw InputError("base material out of range: need E > 0 and -1 < nu < 0.5");
  Vec3 lo = opt.cell_min, hi = opt.cell_max;
  if (lo == hi) {
    lo = hi = mesh.nodes[mesh.tets[0][0]];
    for (const auto& t : mesh.tets)
      for (int v : t) {
        lo = lo.cwiseMin(mesh.nodes[v]);
        hi = hi.cwiseMax(mesh.nodes[v]);
      }
  }
  const Vec3 size = hi - lo;
  if (!(size.minCoeff() > 0)) throw InputError("tet mesh cell has zero extent");
  const double cell_volume = size.prod();

  // Quadratic nodes: the corners and one node per edge midpoint, then periodic classes.
  const int nt = static_cast<int>(mesh.tets.size());
  std::vector<std::array<int, 10>> elem(nt);
  std::vector<Vec3> p2_nodes;
  std::unordered_map<int, int> corner_id;
  std::unordered_map<std::uint64_t, int> edge_id;
  for (int t = 0; t < nt; ++t) {
    const auto& v = mesh.tets[t];
    for (int k = 0; k < 4; ++k) {
      auto [it, inserted] = corner_id.emplace(v[k], static_cast<int>(p2_nodes.size()));
      if (inserted) p2_nodes.push_back(mesh.nodes[v[k]]);
      elem[t][k] = it->second;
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
        throw InputError("tet mesh is not periodic: opposite cell faces do not match (node at (" + std::to_string(p.x()) +
                         ", " + std::to_string(p.y()) + ", " + std::to_string(p.z()) + ") on the " +
                         (seen == 1 ? "min " : "max ") + std::string(1, char('x' + a)) + " face has no partner)");
      }
    }
  }
  const int n_nodes = index.size();
  for (auto& e : elem)
    for (int& k : e) k = cls[k];

  // Dofs: 3 per class; class 0 is pinned (removes the rigid translations of the periodic problem).
  const int n_dofs = 3 * (n_nodes - 1);
  auto dof = [](int node, int a) { return node == 0 ? -1 : 3 * (node - 1) + a; };

  // Sparsity of the lower triangle from node adjacency, CSC.
  std::vector<std::uint64_t> pairs;
  pairs.reserve(static_cast<std::size_t>(nt) * 55);
  for (const auto& e : elem)
    for (int i = 0; i < 10; ++i)
      for (int j = 0; j < 10; ++j)
        if (e[i] >= e[j] && e[j] != 0) pairs.push_back((std::uint64_t(e[j]) << 32) | std::uint32_t(e[i]));
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  std::vector<int> outer(n_dofs + 1, 0);
  std::vector<int> inner;
  {
    // Column dof 3(j-1)+b holds rows 3(j-1)+a (a >= b) and 3(i-1)+0..2 for neighbours i > j.
    std::size_t k = 0;
    inner.reserve(pairs.size() * 9);
    for (int j = 1; j < n_nodes; ++j) {
      const std::size_t begin = k;
      while (k < pairs.size() && static_cast<int>(pairs[k] >> 32) == j) ++k;
      for (int b = 0; b < 3; ++b) {
        const int col = dof(j, b);
        for (std::size_t q = begin; q < k; ++q) {
          const int i = static_cast<int>(pairs[q] & 0xffffffffu);
          for (int a = (i == j ? b : 0); a < 3; ++a) inner.push_back(dof(i, a));
        }
        outer[col + 1] = static_cast<int>(inner.size());
      }
    }
  }
  std::vector<double> values(inner.size(), 0.0);
  auto slot = [&](int row, int col) -> double& {
    const auto first = inner.begin() + outer[col], last = inner.begin() + outer[col + 1];
    const auto it = std::lower_bound(first, last, row);
    FABKIT_ASSERT(it != last && *it == row, "stiffness pattern is missing an entry");
    return values[it - inner.begin()];
  };

  // Element matrices with the 4-point degree-2 rule (exact: gradients of P2 are linear).
  const Matrix6 c = isotropic(opt.youngs_modulus_mpa, opt.poisson_ratio);
  const double qa = 0.5854101966249685, qb = 0.1381966011250105;
  Eigen::MatrixXd load = Eigen::MatrixXd::Zero(n_dofs, 6);
  double solid_volume = 0.0;
  Eigen::Matrix<double, 6, 30> b;
  Eigen::Matrix<double, 30, 30> ke;
  Eigen::Matrix<double, 30, 6> fe;
  for (int t = 0; t < nt; ++t) {
    const auto& v = mesh.tets[t];
    Eigen::Matrix3d jac;
    for (int k = 0; k < 3; ++k) jac.col(k) = mesh.nodes[v[k + 1]] - mesh.nodes[v[0]];
    const double det = jac.determinant();
    const double vol = std::abs(det) / 6.0;
    if (!(vol > 1e-14 * cell_volume)) throw InputError("tet mesh has a degenerate tetrahedron (" + std::to_string(t) + ")");
    solid_volume += vol;
    const Eigen::Matrix3d inv = jac.inverse();  // rows: gradients of barycentric coords 1..3
    Eigen::Matrix<double, 4, 3> grad_lambda;
    grad_lambda.row(1) = inv.row(0);
    grad_lambda.row(2) = inv.row(1);
    grad_lambda.row(3) = inv.row(2);
    grad_lambda.row(0) = -(inv.row(0) + inv.row(1) + inv.row(2));
    ke.setZero();
    fe.setZero();
    for (int q = 0; q < 4; ++q) {
      double lambda[4] = {qb, qb, qb, qb};
      lambda[q] = qa;
      b.setZero();
      for (int n = 0; n < 10; ++n) {
        Eigen::RowVector3d g;
        if (n < 4) {
          g = (4.0 * lambda[n] - 1.0) * grad_lambda.row(n);
        } else {
          const int i = kEdge[n - 4][0], j = kEdge[n - 4][1];
          g = 4.0 * (lambda[i] * grad_lambda.row(j) + lambda[j] * grad_lambda.row(i));
        }
        const int col = 3 * n;
        b(0, col) = g[0];
        b(1, col + 1) = g[1];
        b(2, col + 2) = g[2];
        b(3, col + 1) = g[2];
        b(3, col + 2) = g[1];
        b(4, col) = g[2];
        b(4, col + 2) = g[0];
        b(5, col) = g[1];
        b(5, col + 1) = g[0];
      }
      const double w = vol / 4.0;
      const Eigen::Matrix<double, 30, 6> bt_c = b.transpose() * c;
      ke.noalias() += w * bt_c * b;
      fe.noalias() += w * bt_c;  // right-hand sides of eq. 5.5 for the six unit strains ε⁰
    }
    const auto& e = elem[t];
    for (int r = 0; r < 30; ++r) {
      const int row = dof(e[r / 3], r % 3);
      if (row < 0) continue;
      load.row(row) += fe.row(r);
      for (int s = 0; s < 30; ++s) {
        const int col = dof(e[s / 3], s % 3);
        if (col < 0 || row < col) continue;
        slot(row, col) += ke(r, s);
      }
    }
  }
  const Eigen::Map<const SparseMatrix> k_map(n_dofs, n_dofs, static_cast<int>(values.size()), outer.data(),
                                             inner.data(), values.data());
  const SparseMatrix k = k_map;
  result.seconds_setup = seconds_since(t0);

  const auto t1 = Clock::now();
  SparseCholesky solver;
  try {
    solver.factor(k);
  } catch (const InternalError&) {
    throw InputError("the material does not form one connected periodic solid (singular stiffness)");
  }
  result.seconds_factor = seconds_since(t1);
  const auto t2 = Clock::now();
  const Eigen::MatrixXd chi = solver.solve(load);
  // C^H = (1/|Y|)(|Y_s| C − χᵀ F): eq. 5.7 expanded with the discrete equilibrium K χ = F.
  Matrix6 ch = (solid_volume * c - chi.transpose() * load) / cell_volume;
  result.stiffness = 0.5 * (ch + ch.transpose());
  result.seconds_solve = seconds_since(t2);
  result.volume_fraction = solid_volume / cell_volume;
  result.tets = nt;
  result.nodes = n_nodes;
  result.dofs = n_dofs;
  return result;
}

}  // namespace fabkit::texture
