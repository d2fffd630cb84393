#include "texture/p2_block_solver.h"

#include <Eigen/Dense>
#include <algorithm>
#include <string>
#include <thread>

#include "core/error.h"
#include "texture/p2_element.h"

namespace fabkit::texture {

namespace {

// y += (the stored blocks of columns [c_begin, c_end), with their transposes) x; touches only
// the rows of blocks >= c_begin. x, y: row-major #dofs × M.
template <int M>
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
// The product is compute-bound at SSE2 width: an AVX2/FMA clone, picked at load time, runs the
// M-wide inner loops in 4- and 2-wide FMAs.
__attribute__((target_clones("arch=haswell", "default")))
#endif
void multiply_range(const double* __restrict x, double* __restrict y, int c_begin, int c_end, const int* col_ptr, const int* row,
                  const double* val) {
  for (int c = c_begin; c < c_end; ++c) {
    const double* xc = x + 3 * M * c;
    double yc[3 * M] = {};
    for (int k = col_ptr[c]; k < col_ptr[c + 1]; ++k) {
      const int r = row[k];
      const double* blk = &val[9 * k];  // column-major: B(a, b) = blk[3b + a]
      if (r == c) {
        for (int a = 0; a < 3; ++a)
          for (int bb = 0; bb < 3; ++bb)
            for (int j = 0; j < M; ++j) yc[M * a + j] += blk[3 * bb + a] * xc[M * bb + j];
        continue;
      }
      double* yr = y + 3 * M * r;
      const double* xr = x + 3 * M * r;
      for (int a = 0; a < 3; ++a)
        for (int bb = 0; bb < 3; ++bb) {
          const double v = blk[3 * bb + a];
          for (int j = 0; j < M; ++j) {
            yr[M * a + j] += v * xc[M * bb + j];
            yc[M * bb + j] += v * xr[M * a + j];
          }
        }
    }
    for (int j = 0; j < 3 * M; ++j) y[3 * M * c + j] += yc[j];
  }
}

using MultiplyFn = void (*)(const double*, double*, int, int, const int*, const int*, const double*);

MultiplyFn multiply_kernel(Eigen::Index columns) {
  switch (columns) {
    case 1: return multiply_range<1>;
    case 2: return multiply_range<2>;
    case 3: return multiply_range<3>;
    case 4: return multiply_range<4>;
    case 5: return multiply_range<5>;
    case 6: return multiply_range<6>;
  }
  throw InternalError("block product: 1 to 6 columns, not " + std::to_string(columns));
}

}  // namespace

Eigen::Matrix3d isotropic_block(const Eigen::Matrix3d& s, double lambda, double mu) {
  return lambda * s + mu * s.transpose() + (mu * s.trace()) * Eigen::Matrix3d::Identity();
}

template <std::size_t N>
BlockLower::BlockLower(const std::vector<std::array<int, N>>& elems, int n_nodes, bool pin_first)
    : n_(n_nodes - (pin_first ? 1 : 0)), offset_(pin_first ? 1 : 0) {
  std::vector<std::uint64_t> pairs;
  pairs.reserve(elems.size() * N * (N + 1) / 2);
  for (const auto& e : elems)
    for (std::size_t i = 0; i < N; ++i)
      for (std::size_t j = 0; j < N; ++j)
        if (e[i] >= e[j] && e[j] >= offset_)
          pairs.push_back((std::uint64_t(e[j] - offset_) << 32) | std::uint32_t(e[i] - offset_));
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

template BlockLower::BlockLower(const std::vector<std::array<int, 4>>&, int, bool);
template BlockLower::BlockLower(const std::vector<std::array<int, 10>>&, int, bool);

void BlockLower::add(int r, int c, const Eigen::Matrix3d& k) {
  if (r < c || c < offset_) return;
  const int br = r - offset_, bc = c - offset_;
  const auto first = row_.begin() + col_ptr_[bc], last = row_.begin() + col_ptr_[bc + 1];
  const auto it = std::lower_bound(first, last, br);
  FABKIT_ASSERT(it != last && *it == br, "stiffness pattern is missing a block");
  Eigen::Map<Eigen::Matrix3d>(&val_[9 * (it - row_.begin())]) += k;
}

Eigen::Map<const Eigen::Matrix3d> BlockLower::diagonal(int b) const {
  return Eigen::Map<const Eigen::Matrix3d>(&val_[9 * col_ptr_[b]]);
}

void BlockLower::constrain(const std::vector<std::uint8_t>& fixed) {
  for (int c = 0; c < n_; ++c)
    for (int k = col_ptr_[c]; k < col_ptr_[c + 1]; ++k) {
      const int r = row_[k];
      const std::uint8_t fr = fixed[r + offset_], fc = fixed[c + offset_];
      if (!(fr | fc)) continue;
      Eigen::Map<Eigen::Matrix3d> blk(&val_[9 * k]);
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
          if ((fr >> a & 1) || (fc >> b & 1)) blk(a, b) = (r == c && a == b) ? 1.0 : 0.0;
    }
}

SparseMatrix BlockLower::to_sparse() const {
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
  return Eigen::Map<const SparseMatrix>(3 * n_, 3 * n_, static_cast<int>(values.size()), outer.data(), inner.data(),
                                        values.data());
}

// Both threads stream half of the stored blocks each (split by block count). The symmetric
// scatter y_c += B_rcᵀ x_r crosses the split, so the second thread accumulates into its own
// buffer, added at the end.
void BlockLower::multiply(const double* x, double* y, int columns, int threads) const {
  const MultiplyFn kernel = multiply_kernel(columns);
  if (threads < 2) {
    std::fill(y, y + 3 * static_cast<std::size_t>(n_) * columns, 0.0);
    kernel(x, y, 0, n_, col_ptr_.data(), row_.data(), val_.data());
    return;
  }
  const int split = static_cast<int>(
      std::lower_bound(col_ptr_.begin(), col_ptr_.end(), col_ptr_.back() / 2) - col_ptr_.begin());
  const int mid = std::clamp(split, 0, n_);
  const std::size_t rows = 3 * static_cast<std::size_t>(n_) * columns, head = 3 * static_cast<std::size_t>(mid) * columns;
  if (spare_.size() < rows) spare_.resize(rows);
  std::thread other([&] {
    std::fill(spare_.begin() + head, spare_.begin() + rows, 0.0);
    kernel(x, spare_.data(), mid, n_, col_ptr_.data(), row_.data(), val_.data());
  });
  std::fill(y, y + rows, 0.0);
  kernel(x, y, 0, mid, col_ptr_.data(), row_.data(), val_.data());
  other.join();
  for (std::size_t i = head; i < rows; ++i) y[i] += spare_[i];
}

CoarseSpace build_coarse_space(const TetMesh& mesh, const std::vector<int>& tet_of,
                               const std::vector<std::array<int, 10>>& elem, int n_nodes, double lambda, double mu,
                               bool pin_first, const std::vector<std::uint8_t>& fixed) {
  CoarseSpace cs;
  const int nt = static_cast<int>(elem.size());
  cs.coarse_of.assign(n_nodes, -1);
  cs.ends.assign(n_nodes, {0, 0});
  int n_coarse = 0;
  std::vector<std::uint8_t> coarse_fixed;
  for (const auto& e : elem)
    for (int q = 0; q < 4; ++q)
      if (cs.coarse_of[e[q]] < 0) {
        cs.coarse_of[e[q]] = n_coarse++;
        coarse_fixed.push_back(fixed.empty() ? 0 : fixed[e[q]]);
      }
  FABKIT_ASSERT(!pin_first || cs.coarse_of[0] == 0, "the pinned node must be a corner");
  std::vector<std::array<int, 4>> coarse_elem(nt);
  for (int t = 0; t < nt; ++t) {
    const auto& e = elem[t];
    for (int q = 0; q < 4; ++q) coarse_elem[t][q] = cs.coarse_of[e[q]];
    for (int n = 4; n < 10; ++n) cs.ends[e[n]] = {e[kP2Edge[n - 4][0]], e[kP2Edge[n - 4][1]]};
  }
  BlockLower k_coarse(coarse_elem, n_coarse, pin_first);
  for (int t = 0; t < nt; ++t) {
    const auto& v = mesh.tets[tet_of.empty() ? t : tet_of[t]];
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
  if (!fixed.empty()) k_coarse.constrain(coarse_fixed);
  cs.blocks = k_coarse.blocks();
  cs.offset = k_coarse.offset();
  cs.fixed.assign(coarse_fixed.begin() + cs.offset, coarse_fixed.end());
  try {
    cs.factor.factor(k_coarse.to_sparse());
  } catch (const InternalError&) {
    throw InputError("the material does not form one connected periodic solid (singular stiffness)");
  }
  return cs;
}

TwoLevel::TwoLevel(const BlockLower& k, CoarseSpace&& coarse)
    : nc_(coarse.blocks), coarse_fixed_(std::move(coarse.fixed)), coarse_(std::move(coarse.factor)) {
  const int n = k.blocks();
  d_inv_.resize(n);
  for (int c = 0; c < n; ++c) d_inv_[c] = k.diagonal(c).inverse();
  prolong_.resize(n);
  const auto& coarse_of = coarse.coarse_of;
  const int fo = k.offset(), co = coarse.offset;
  for (int b = 0; b < n; ++b) {
    const int f = b + fo;
    auto& p = prolong_[b];
    if (coarse_of[f] >= 0) {
      p = {coarse_of[f] - co, -1, 1.0};
    } else {
      p = {coarse_of[coarse.ends[f][0]] - co, coarse_of[coarse.ends[f][1]] - co, 0.5};
    }
  }
}

// Additive, so one fine product per CG iteration.
void TwoLevel::apply(const double* r_data, double* z_data, int columns, const bool* active) const {
  using Rows = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const int n = static_cast<int>(d_inv_.size());
  const Eigen::Map<const Rows> r(r_data, 3 * n, columns);
  Eigen::Map<Rows> z(z_data, 3 * n, columns);
  int cols[6], m = 0;
  for (int j = 0; j < columns; ++j)
    if (active[j]) cols[m++] = j;
  if (m == 0) return;
  Eigen::MatrixXd rc = Eigen::MatrixXd::Zero(3 * nc_, m);
  for (int f = 0; f < n; ++f) {
    const auto& p = prolong_[f];
    for (int a = 0; a < 3; ++a)
      for (int k = 0; k < m; ++k) {
        const double v = r(3 * f + a, cols[k]);
        if (p.c0 >= 0) rc(3 * p.c0 + a, k) += p.w * v;
        if (p.c1 >= 0) rc(3 * p.c1 + a, k) += p.w * v;
      }
  }
  // Fixed coarse components are no part of the coarse space: their restricted residual is
  // dropped, so their coarse value is 0 and the prolongation never moves a fixed fine component.
  for (int c = 0; c < nc_; ++c)
    if (coarse_fixed_[c])
      for (int a = 0; a < 3; ++a)
        if (coarse_fixed_[c] >> a & 1) rc.row(3 * c + a).setZero();
  const Eigen::MatrixXd xc = coarse_.solve(rc);
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 6> zf(3, columns);
  for (int f = 0; f < n; ++f) {
    const auto& p = prolong_[f];
    zf.noalias() = d_inv_[f] * r.middleRows<3>(3 * f);
    for (int a = 0; a < 3; ++a)
      for (int k = 0; k < m; ++k) {
        double v = zf(a, cols[k]);
        if (p.c0 >= 0) v += p.w * xc(3 * p.c0 + a, k);
        if (p.c1 >= 0) v += p.w * xc(3 * p.c1 + a, k);
        z(3 * f + a, cols[k]) = v;
      }
  }
}

namespace {

// The recurrences on W columns side by side (W fixed for the six of the periodic cell, so that
// Eigen unrolls the per-row work; dynamic for fewer).
template <int W>
int cg_columns(const BlockLower& k, const TwoLevel& m, Eigen::Matrix<double, Eigen::Dynamic, W, Eigen::RowMajor>& r,
               Eigen::Matrix<double, Eigen::Dynamic, W, Eigen::RowMajor>& x, double tol, int max_iterations, int threads) {
  using Rhs = Eigen::Matrix<double, Eigen::Dynamic, W, Eigen::RowMajor>;
  using Row = Eigen::Array<double, 1, W>;
  using Mask = Eigen::Array<bool, 1, W>;
  const Eigen::Index n = r.rows(), w = r.cols();
  x = Rhs::Zero(n, w);
  // z starts at zero: a frozen column of z keeps a finite value, which the zero steps of x then
  // never turn into a NaN.
  Rhs z = Rhs::Zero(n, w), p(n, w), q(n, w);
  const Row goal = tol * r.colwise().norm().array();
  Mask active = Mask::Constant(w, true);
  m.apply(r.data(), z.data(), static_cast<int>(w), active.data());
  p = z;
  Row rz = (r.array() * z.array()).colwise().sum();
  int it = 0;
  while (active.any()) {
    if (++it > max_iterations)
      throw InternalError("tet homogenization: conjugate gradients did not converge in " +
                          std::to_string(max_iterations) + " iterations");
    k.multiply(p.data(), q.data(), static_cast<int>(w), threads);
    const Row pq = (p.array() * q.array()).colwise().sum();
    const Row alpha = active.select(rz / pq, 0.0);
    x += p * alpha.matrix().asDiagonal();
    r -= q * alpha.matrix().asDiagonal();
    active = active && (r.colwise().norm().array() > goal);
    if (!active.any()) break;
    m.apply(r.data(), z.data(), static_cast<int>(w), active.data());
    const Row rz_new = (r.array() * z.array()).colwise().sum();
    const Row beta = active.select(rz_new / rz, 0.0);
    p = z + p * beta.matrix().asDiagonal();
    rz = rz_new;
  }
  return it;
}

}  // namespace

int solve_cg(const BlockLower& k, const TwoLevel& m, const Block6& f, Block6& x, double tol, int max_iterations,
             int threads) {
  // The coarse solves are small triangular products: a second BLAS thread would spin
  // (sched_yield) against the two threads of the fine products.
  const ScopedBlasThreads blas_threads(1);
  const Eigen::Index n = f.rows();
  // Only the nonzero columns of f take part: the products and vector updates cost in proportion
  // to the columns carried (the octant's cases have one or three of the six).
  std::vector<int> used;
  for (int j = 0; j < 6; ++j)
    if (f.col(j).squaredNorm() > 0) used.push_back(j);
  const int w = static_cast<int>(used.size());
  if (w == 6) {
    Block6 r = f;
    return cg_columns<6>(k, m, r, x, tol, max_iterations, threads);
  }
  x = Block6::Zero(n, 6);
  if (w == 0) return 0;
  using Rhs = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  Rhs r(n, w), xs;
  for (int j = 0; j < w; ++j) r.col(j) = f.col(used[j]);
  const int it = cg_columns<Eigen::Dynamic>(k, m, r, xs, tol, max_iterations, threads);
  for (int j = 0; j < w; ++j) x.col(used[j]) = xs.col(j);
  return it;
}

}  // namespace fabkit::texture
