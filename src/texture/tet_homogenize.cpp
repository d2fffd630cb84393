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

// Six right-hand sides side by side, one row per dof: a node's 3×6 slab is contiguous, which is
// what the 3×3-block products below stream through.
using Block6 = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>;

// y += (the stored blocks of columns [c_begin, c_end), with their transposes) x; touches only
// the rows of blocks >= c_begin. x, y: row-major #dofs × 6.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
// The product is compute-bound at SSE2 width: an AVX2/FMA clone, picked at load time, runs the
// 6-wide inner loops in one 4-wide and one 2-wide FMA.
__attribute__((target_clones("arch=haswell", "default")))
#endif
void multiply_range(const double* __restrict x, double* __restrict y, int c_begin, int c_end, const int* col_ptr, const int* row,
                  const double* val) {
  for (int c = c_begin; c < c_end; ++c) {
    const double* xc = x + 18 * c;
    double yc[18] = {};
    for (int k = col_ptr[c]; k < col_ptr[c + 1]; ++k) {
      const int r = row[k];
      const double* blk = &val[9 * k];  // column-major: B(a, b) = blk[3b + a]
      if (r == c) {
        for (int a = 0; a < 3; ++a)
          for (int bb = 0; bb < 3; ++bb)
            for (int j = 0; j < 6; ++j) yc[6 * a + j] += blk[3 * bb + a] * xc[6 * bb + j];
        continue;
      }
      double* yr = y + 18 * r;
      const double* xr = x + 18 * r;
      for (int a = 0; a < 3; ++a)
        for (int bb = 0; bb < 3; ++bb) {
          const double v = blk[3 * bb + a];
          for (int j = 0; j < 6; ++j) {
            yr[6 * a + j] += v * xc[6 * bb + j];
            yc[6 * bb + j] += v * xr[6 * a + j];
          }
        }
    }
    for (int j = 0; j < 18; ++j) y[18 * c + j] += yc[j];
  }
}

// Lower triangle of a symmetric matrix with 3×3 node blocks (3 dofs per periodic node), block
// columns in CSC order with the diagonal block first. Node 0 is pinned and has no row/column:
// node k >= 1 is block k-1. One index per block instead of one per scalar keeps the pattern at
// ~1/9 of scalar CSC, and the assembly looks up blocks, not entries.
class BlockLower {
 public:
  //! Pattern from elements of N node ids (node 0 pinned), `n_nodes` node ids in all.
  template <std::size_t N>
  BlockLower(const std::vector<std::array<int, N>>& elems, int n_nodes) : n_(n_nodes - 1) {
    std::vector<std::uint64_t> pairs;
    pairs.reserve(elems.size() * N * (N + 1) / 2);
    for (const auto& e : elems)
      for (std::size_t i = 0; i < N; ++i)
        for (std::size_t j = 0; j < N; ++j)
          if (e[i] >= e[j] && e[j] != 0)
            pairs.push_back((std::uint64_t(e[j] - 1) << 32) | std::uint32_t(e[i] - 1));
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    col_ptr_.assign(n_ + 1, 0);
    row_.resize(pairs.size());
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      ++col_ptr_[(pairs[k] >> 32) + 1];
      row_[k] = static_cast<int>(pairs[k] & 0xffffffffu);
    }
    for (int c = 0; c < n_; ++c) col_ptr_[c + 1] += col_ptr_[c];
    val_.assign(9 * row_.size(), 0.0);
  }

  int blocks() const { return n_; }

  //! K(node r, node c) += k (3×3, rows of r); only r >= c is stored, pinned nodes are dropped.
  void add(int r, int c, const Eigen::Matrix3d& k) {
    if (r < c || c == 0) return;
    const auto first = row_.begin() + col_ptr_[c - 1], last = row_.begin() + col_ptr_[c];
    const auto it = std::lower_bound(first, last, r - 1);
    FABKIT_ASSERT(it != last && *it == r - 1, "stiffness pattern is missing a block");
    Eigen::Map<Eigen::Matrix3d>(&val_[9 * (it - row_.begin())]) += k;
  }

  Eigen::Map<const Eigen::Matrix3d> diagonal(int c) const {
    return Eigen::Map<const Eigen::Matrix3d>(&val_[9 * col_ptr_[c]]);
  }

  //! Scalar lower-triangle CSC for SparseCholesky (3 dofs per block).
  SparseMatrix to_sparse() const {
    std::vector<int> outer(3 * n_ + 1, 0), inner;
    std::vector<double> values;
    const std::size_t nnz = 9 * row_.size() - 3 * n_;
    inner.reserve(nnz);
    values.reserve(nnz);
    for (int c = 0; c < n_; ++c)
      for (int b = 0; b < 3; ++b) {
        for (int k = col_ptr_[c]; k < col_ptr_[c + 1]; ++k) {
          const int r = row_[k];
          for (int a = (r == c ? b : 0); a < 3; ++a) {
            inner.push_back(3 * r + a);
            values.push_back(val_[9 * k + 3 * b + a]);
          }
        }
        outer[3 * c + b + 1] = static_cast<int>(inner.size());
      }
    return Eigen::Map<const SparseMatrix>(3 * n_, 3 * n_, static_cast<int>(values.size()), outer.data(),
                                          inner.data(), values.data());
  }

  //! y = K x for all six columns, both threads streaming half of the stored blocks each (split
  //! by block count). The symmetric scatter y_c += B_rcᵀ x_r crosses the split, so the second
  //! thread accumulates into its own buffer, added at the end.
  void multiply(const Block6& x, Block6& y) const {
    const int split = static_cast<int>(
        std::lower_bound(col_ptr_.begin(), col_ptr_.end(), col_ptr_.back() / 2) - col_ptr_.begin());
    const int mid = std::clamp(split, 0, n_);
    if (spare_.rows() != x.rows()) spare_.resize(x.rows(), 6);
    std::thread other([&] {
      spare_.bottomRows(3 * (n_ - mid)).setZero();
      multiply_range(x.data(), spare_.data(), mid, n_, col_ptr_.data(), row_.data(), val_.data());
    });
    y.setZero(x.rows(), 6);
    multiply_range(x.data(), y.data(), 0, mid, col_ptr_.data(), row_.data(), val_.data());
    other.join();
    y.bottomRows(3 * (n_ - mid)) += spare_.bottomRows(3 * (n_ - mid));
  }

 private:
  int n_;
  std::vector<int> col_ptr_, row_;
  std::vector<double> val_;
  mutable Block6 spare_;  // the second thread's product buffer
};

// Isotropic 3×3 block of the stiffness between two nodes whose gradient outer products, weighted
// and summed over the quadrature points, are s = Σ w ∇φ_p ∇φ_qᵀ:
// a(φ_q e_j, φ_p e_i) = λ s_ij + μ s_ji + μ δ_ij tr s.
Eigen::Matrix3d isotropic_block(const Eigen::Matrix3d& s, double lambda, double mu) {
  return lambda * s + mu * s.transpose() + (mu * s.trace()) * Eigen::Matrix3d::Identity();
}

// The P1 space of the same tets: coarse nodes are the corner classes (class 0, pinned, among
// them), and each edge class hangs on its two ends.
struct CoarseSpace {
  std::vector<int> coarse_of;            // per fine node: coarse node, or -1 for an edge node
  std::vector<std::array<int, 2>> ends;  // per fine edge node: its two corner nodes (fine ids)
  int blocks = 0;                        // unpinned coarse nodes
  SparseCholesky factor;                 // of the P1 stiffness
};

// Assembles and factors the P1 stiffness (isotropic λ, μ). Throws InputError if singular.
CoarseSpace build_coarse_space(const TetMesh& mesh, const std::vector<std::array<int, 10>>& elem, int n_nodes,
                               double lambda, double mu) {
  CoarseSpace cs;
  const int nt = static_cast<int>(elem.size());
  cs.coarse_of.assign(n_nodes, -1);
  cs.ends.assign(n_nodes, {0, 0});
  int n_coarse = 0;
  for (const auto& e : elem)
    for (int q = 0; q < 4; ++q)
      if (cs.coarse_of[e[q]] < 0) cs.coarse_of[e[q]] = n_coarse++;
  FABKIT_ASSERT(cs.coarse_of[0] == 0, "the pinned node must be a corner");
  std::vector<std::array<int, 4>> coarse_elem(nt);
  for (int t = 0; t < nt; ++t) {
    const auto& e = elem[t];
    for (int q = 0; q < 4; ++q) coarse_elem[t][q] = cs.coarse_of[e[q]];
    for (int n = 4; n < 10; ++n) cs.ends[e[n]] = {e[kEdge[n - 4][0]], e[kEdge[n - 4][1]]};
  }
  BlockLower k_coarse(coarse_elem, n_coarse);
  for (int t = 0; t < nt; ++t) {
    const auto& v = mesh.tets[t];
    Eigen::Matrix3d jac;
    for (int q = 0; q < 3; ++q) jac.col(q) = mesh.nodes[v[q + 1]] - mesh.nodes[v[0]];
    const double vol = std::abs(jac.determinant()) / 6.0;
    const Eigen::Matrix3d inv = jac.inverse();
    Eigen::Matrix<double, 4, 3> g;
    g.bottomRows<3>() = inv;
    g.row(0) = -(inv.row(0) + inv.row(1) + inv.row(2));
    for (int p = 0; p < 4; ++p)
      for (int q = 0; q < 4; ++q) {
        const Eigen::Matrix3d sb = vol * g.row(p).transpose() * g.row(q);
        k_coarse.add(coarse_elem[t][p], coarse_elem[t][q], isotropic_block(sb, lambda, mu));
      }
  }
  cs.blocks = k_coarse.blocks();
  try {
    cs.factor.factor(k_coarse.to_sparse());
  } catch (const InternalError&) {
    throw InputError("the material does not form one connected periodic solid (singular stiffness)");
  }
  return cs;
}

// Two-level preconditioner for the P2 stiffness: 3×3 block Jacobi on the fine level plus an
// exact solve on the P1 space of the same tets. P1 ⊂ P2 exactly (an edge node's value is the
// mean of its ends), so the Galerkin coarse matrix Pᵀ K P is just the P1 stiffness, and the
// complement (edge bubbles) is well conditioned independently of h: the iteration count stays
// flat as the cell refines.
class TwoLevel {
 public:
  TwoLevel(const BlockLower& k, CoarseSpace&& coarse)
      : nc_(coarse.blocks), coarse_(std::move(coarse.factor)) {
    const int n = k.blocks();
    d_inv_.resize(n);
    for (int c = 0; c < n; ++c) d_inv_[c] = k.diagonal(c).inverse();
    prolong_.resize(n);
    const auto& coarse_of = coarse.coarse_of;
    for (int f = 1; f <= n; ++f) {
      auto& p = prolong_[f - 1];
      if (coarse_of[f] >= 0) {
        p = {coarse_of[f] - 1, -1, 1.0};
      } else {
        p = {coarse_of[coarse.ends[f][0]] - 1, coarse_of[coarse.ends[f][1]] - 1, 0.5};
      }
    }
  }

  //! z = (ω D⁻¹ + P K_c⁻¹ Pᵀ) r: additive, so one fine product per CG iteration.
  void apply(const Block6& r, Block6& z) const {
    const int n = static_cast<int>(d_inv_.size());
    Eigen::MatrixXd rc = Eigen::MatrixXd::Zero(3 * nc_, 6);
    for (int f = 0; f < n; ++f) {
      const auto& p = prolong_[f];
      const auto rf = r.middleRows<3>(3 * f);
      if (p.c0 >= 0) rc.middleRows<3>(3 * p.c0) += p.w * rf;
      if (p.c1 >= 0) rc.middleRows<3>(3 * p.c1) += p.w * rf;
    }
    const Eigen::MatrixXd xc = coarse_.solve(rc);
    for (int f = 0; f < n; ++f) {
      const auto& p = prolong_[f];
      Eigen::Matrix<double, 3, 6> zf = d_inv_[f] * r.middleRows<3>(3 * f);
      if (p.c0 >= 0) zf += p.w * xc.middleRows<3>(3 * p.c0);
      if (p.c1 >= 0) zf += p.w * xc.middleRows<3>(3 * p.c1);
      z.middleRows<3>(3 * f) = zf;
    }
  }

 private:
  struct Prolong {
    int c0, c1;  // coarse blocks (-1: none or pinned)
    double w;
  };
  int nc_;
  std::vector<Eigen::Matrix3d> d_inv_;
  std::vector<Prolong> prolong_;
  SparseCholesky coarse_;
};

// Six independent preconditioned CG recurrences sharing each product K·P; a column freezes once
// ‖r‖ ≤ tol ‖f‖. Returns the iterations of the slowest column.
int solve_cg(const BlockLower& k, const TwoLevel& m, const Block6& f, Block6& x, double tol,
             int max_iterations) {
  const Eigen::Index n = f.rows();
  x = Block6::Zero(n, 6);
  Block6 r = f, z(n, 6), p(n, 6), q(n, 6);
  Eigen::Array<double, 1, 6> goal = tol * f.colwise().norm().array();
  Eigen::Array<bool, 1, 6> active = f.colwise().norm().array() > 0;
  m.apply(r, z);
  p = z;
  Eigen::Array<double, 1, 6> rz = (r.array() * z.array()).colwise().sum();
  int it = 0;
  while (active.any()) {
    if (++it > max_iterations)
      throw InternalError("tet homogenization: conjugate gradients did not converge in " +
                          std::to_string(max_iterations) + " iterations");
    k.multiply(p, q);
    const Eigen::Array<double, 1, 6> pq = (p.array() * q.array()).colwise().sum();
    const Eigen::Array<double, 1, 6> alpha = active.select(rz / pq, 0.0);
    x += p * alpha.matrix().asDiagonal();
    r -= q * alpha.matrix().asDiagonal();
    active = active && (r.colwise().norm().array() > goal);
    if (!active.any()) break;
    m.apply(r, z);
    const Eigen::Array<double, 1, 6> rz_new = (r.array() * z.array()).colwise().sum();
    const Eigen::Array<double, 1, 6> beta = active.select(rz_new / rz, 0.0);
    p = z + p * beta.matrix().asDiagonal();
    rz = rz_new;
  }
  return it;
}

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
  BlockLower k(elem, n_nodes);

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
        coarse = build_coarse_space(mesh, elem, n_nodes, lambda, mu);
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
