#include "texture/voxel_homogenize.h"

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <utility>

#include "core/error.h"
#include "core/progress.h"
#include "core/sparse.h"
#include "core/union_find.h"

namespace fabkit::texture {
namespace {

using Matrix24d = Eigen::Matrix<double, 24, 24>;
using Matrix24x6 = Eigen::Matrix<double, 24, 6>;
using Clock = std::chrono::steady_clock;

// Local node m of a voxel sits at corner offset (m&1, (m>>1)&1, (m>>2)&1); its dofs are 3m..3m+2.
int corner_offset(int m, int axis) { return (m >> axis) & 1; }

// Everything about one voxel element; all voxels of a grid are the same box, so this is computed once.
struct BrickMatrices {
  Matrix24d stiffness;  // ∫ Bᵀ C B
  Matrix24x6 load;      // ∫ Bᵀ C: nodal forces of the unit macroscopic strains
  Matrix24x6 affine;    // nodal values of u = ε⁰_i·x (local coordinates): B·affine = I exactly
  double volume = 0.0;
};

// Voigt unit strain i (engineering shear) as a symmetric 3×3 tensor: shear cases put 1/2 in two
// off-diagonal slots so that γ = 2ε = 1.
Eigen::Matrix3d unit_strain_tensor(int i) {
  Eigen::Matrix3d e = Eigen::Matrix3d::Zero();
  if (i < 3) {
    e(i, i) = 1.0;
  } else {
    const int a = (i - 2) % 3, b = (i - 1) % 3;  // 3 → (1,2) yz, 4 → (2,0) zx, 5 → (0,1) xy
    e(a, b) = e(b, a) = 0.5;
  }
  return e;
}

BrickMatrices brick_matrices(const Eigen::Vector3d& h, const Matrix6d& c) {
  BrickMatrices out;
  out.stiffness.setZero();
  out.load.setZero();
  out.volume = h.prod();
  // 2×2×2 Gauss points ±1/√3, weights 1: exact, the integrand BᵀCB is at most quadratic in each
  // natural coordinate. Jacobian diag(h/2), so dN/dx = (2/h)·dN/dξ and det J = hx·hy·hz/8.
  const double g = 1.0 / std::sqrt(3.0);
  const double weight = out.volume / 8.0;
  for (int p = 0; p < 8; ++p) {
    const Eigen::Vector3d xi((p & 1) ? g : -g, (p & 2) ? g : -g, (p & 4) ? g : -g);
    Eigen::Matrix<double, 6, 24> b = Eigen::Matrix<double, 6, 24>::Zero();
    for (int m = 0; m < 8; ++m) {
      Eigen::Vector3d s, f;  // natural corner coordinate ±1, and factors (1 + s_d ξ_d)
      for (int d = 0; d < 3; ++d) {
        s[d] = 2.0 * corner_offset(m, d) - 1.0;
        f[d] = 1.0 + s[d] * xi[d];
      }
      const Eigen::Vector3d dn(s[0] * f[1] * f[2] / 8.0 * 2.0 / h[0], f[0] * s[1] * f[2] / 8.0 * 2.0 / h[1],
                               f[0] * f[1] * s[2] / 8.0 * 2.0 / h[2]);
      // Rows xx, yy, zz, γyz, γzx, γxy.
      b(0, 3 * m + 0) = dn[0];
      b(1, 3 * m + 1) = dn[1];
      b(2, 3 * m + 2) = dn[2];
      b(3, 3 * m + 1) = dn[2];
      b(3, 3 * m + 2) = dn[1];
      b(4, 3 * m + 0) = dn[2];
      b(4, 3 * m + 2) = dn[0];
      b(5, 3 * m + 0) = dn[1];
      b(5, 3 * m + 1) = dn[0];
    }
    const Eigen::Matrix<double, 24, 6> btc = b.transpose() * c;
    out.stiffness.noalias() += weight * btc * b;
    out.load.noalias() += weight * btc;
  }
  for (int i = 0; i < 6; ++i) {
    const Eigen::Matrix3d e = unit_strain_tensor(i);
    for (int m = 0; m < 8; ++m) {
      const Eigen::Vector3d x(corner_offset(m, 0) * h[0], corner_offset(m, 1) * h[1],
                              corner_offset(m, 2) * h[2]);
      out.affine.block<3, 1>(3 * m, i) = e * x;
    }
  }
  return out;
}

void validate(const VoxelGrid& grid, const VoxelHomogenizeOptions& options) {
  if (grid.nx < 1 || grid.ny < 1 || grid.nz < 1)
    throw InputError("voxel grid dimensions must be >= 1, got " + std::to_string(grid.nx) + "x" +
                     std::to_string(grid.ny) + "x" + std::to_string(grid.nz));
  if (static_cast<long long>(grid.solid.size()) != static_cast<long long>(grid.nx) * grid.ny * grid.nz)
    throw InputError("voxel grid occupancy has " + std::to_string(grid.solid.size()) +
                     " entries, expected nx*ny*nz = " + std::to_string(grid.num_voxels()));
  if (!(grid.cell_size_mm.minCoeff() > 0.0) || !grid.cell_size_mm.allFinite())
    throw InputError("voxel cell size must be positive in every axis (mm)");
  if (!(options.void_stiffness_ratio >= 0.0 && options.void_stiffness_ratio < 1.0))
    throw InputError("void_stiffness_ratio must lie in [0, 1), got " +
                     std::to_string(options.void_stiffness_ratio));
  if (!(options.regularization > 0.0 && options.regularization < 1e-2))
    throw InputError("regularization must lie in (0, 1e-2), got " + std::to_string(options.regularization));
  if (!(options.refinement_tolerance > 0.0) || options.max_refinement_steps < 0)
    throw InputError("refinement_tolerance must be > 0 and max_refinement_steps >= 0");
  // isotropic_stiffness() checks E and ν.
}

}  // namespace

double VoxelGrid::solid_fraction() const {
  if (solid.empty()) return 0.0;
  const auto count = std::count_if(solid.begin(), solid.end(), [](std::uint8_t s) { return s != 0; });
  return static_cast<double>(count) / static_cast<double>(solid.size());
}

struct VoxelHomogenizer::Impl {
  VoxelGrid grid;
  BrickMatrices brick;
  double void_ratio = 0.0;
  Eigen::MatrixXd chi;  // 3·#nodes × 6, full node layout
  VoxelHomogenization result;

  double element_scale(int e) const { return grid.solid[e] ? 1.0 : void_ratio; }

  // Global node indices of the 8 corners of voxel e, periodic.
  std::array<int, 8> element_nodes(int e) const {
    const int i = e % grid.nx, j = (e / grid.nx) % grid.ny, k = e / (grid.nx * grid.ny);
    std::array<int, 8> n{};
    for (int m = 0; m < 8; ++m)
      n[m] = grid.index((i + corner_offset(m, 0)) % grid.nx, (j + corner_offset(m, 1)) % grid.ny,
                        (k + corner_offset(m, 2)) % grid.nz);
    return n;
  }

  // (ε⁰_i − ε(χ_i)) at voxel e as nodal displacements, 24×6.
  Matrix24x6 element_deformation(int e) const {
    const std::array<int, 8> n = element_nodes(e);
    Matrix24x6 d = brick.affine;
    for (int m = 0; m < 8; ++m) d.middleRows<3>(3 * m) -= chi.middleRows<3>(3 * n[m]);
    return d;
  }

  std::vector<int> number_nodes();
  SparseMatrix stiffness_pattern(const std::vector<int>& reduced, int num_free) const;
  void assemble(const std::vector<int>& reduced, SparseMatrix& k, Eigen::MatrixXd& f) const;
  Eigen::MatrixXd solve(SparseMatrix& k, const Eigen::MatrixXd& f, const VoxelHomogenizeOptions& options);
  Matrix6d homogenized_tensor() const;
  void run(const VoxelHomogenizeOptions& options);
};

// Reduced node numbers: −1 for nodes touching no voxel with stiffness and for the pinned node (the
// smallest) of each connected piece of material; 0, 1, ... in node order for the others.
std::vector<int> VoxelHomogenizer::Impl::number_nodes() {
  const int num_nodes = grid.num_voxels();
  UnionFind pieces(num_nodes);  // root = smallest node of the piece
  std::vector<char> active(num_nodes, 0);
  for (int e = 0; e < grid.num_voxels(); ++e) {
    if (element_scale(e) == 0.0) continue;
    const std::array<int, 8> n = element_nodes(e);
    for (int m = 0; m < 8; ++m) {
      active[n[m]] = 1;
      pieces.unite(n[0], n[m]);
    }
  }
  std::vector<int> reduced(num_nodes, -1);
  int num_free = 0;
  for (int v = 0; v < num_nodes; ++v) {
    if (!active[v]) continue;
    ++result.nodes;
    if (pieces.find(v) == v)
      ++result.components;
    else
      reduced[v] = num_free++;
  }
  result.dofs = 3 * num_free;
  return reduced;
}

// Lower-triangle CSC pattern of K: column node a couples with the row nodes b >= a that share a voxel
// with stiffness; values zero.
SparseMatrix VoxelHomogenizer::Impl::stiffness_pattern(const std::vector<int>& reduced, int num_free) const {
  std::vector<std::vector<int>> neighbours(num_free);
  for (int e = 0; e < grid.num_voxels(); ++e) {
    if (element_scale(e) == 0.0) continue;
    const std::array<int, 8> n = element_nodes(e);
    for (int a = 0; a < 8; ++a) {
      const int ra = reduced[n[a]];
      if (ra < 0) continue;
      for (int b = 0; b < 8; ++b) {
        const int rb = reduced[n[b]];
        if (rb >= ra) neighbours[ra].push_back(rb);
      }
    }
  }
  const int ndof = 3 * num_free;
  std::vector<int> outer(ndof + 1, 0);
  long long nonzeros = 0;
  for (int a = 0; a < num_free; ++a) {
    auto& nb = neighbours[a];
    std::sort(nb.begin(), nb.end());
    nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
    // nb[0] == a (a voxel couples a node with itself): rows 3a+t..3a+2, then 3 per neighbour.
    for (int t = 0; t < 3; ++t) {
      nonzeros += (3 - t) + 3 * static_cast<long long>(nb.size() - 1);
      if (nonzeros > std::numeric_limits<int>::max())
        throw InputError("voxel grid too large: the stiffness matrix exceeds 2^31 nonzeros");
      outer[3 * a + t + 1] = static_cast<int>(nonzeros);
    }
  }
  SparseMatrix k(ndof, ndof);
  k.resizeNonZeros(outer[ndof]);
  std::copy(outer.begin(), outer.end(), k.outerIndexPtr());
  int* inner = k.innerIndexPtr();
  for (int a = 0; a < num_free; ++a)
    for (int t = 0; t < 3; ++t) {
      int pos = outer[3 * a + t];
      for (int s = t; s < 3; ++s) inner[pos++] = 3 * a + s;
      for (std::size_t q = 1; q < neighbours[a].size(); ++q)
        for (int s = 0; s < 3; ++s) inner[pos++] = 3 * neighbours[a][q] + s;
    }
  std::fill(k.valuePtr(), k.valuePtr() + k.nonZeros(), 0.0);
  return k;
}

// Adds every voxel's k_e into the pattern of K (lower triangle) and its unit-strain loads into f.
void VoxelHomogenizer::Impl::assemble(const std::vector<int>& reduced, SparseMatrix& k,
                                      Eigen::MatrixXd& f) const {
  const int* outer = k.outerIndexPtr();
  const int* inner = k.innerIndexPtr();
  double* values = k.valuePtr();
  for (int e = 0; e < grid.num_voxels(); ++e) {
    const double scale = element_scale(e);
    if (scale == 0.0) continue;
    const std::array<int, 8> n = element_nodes(e);
    for (int a = 0; a < 8; ++a) {
      const int ra = reduced[n[a]];
      if (ra < 0) continue;
      f.middleRows<3>(3 * ra) += scale * brick.load.middleRows<3>(3 * a);
      for (int b = 0; b < 8; ++b) {
        const int rb = reduced[n[b]];
        if (rb < ra) continue;  // includes pinned/void (−1); the mirrored pair (b, a) fills it
        for (int t = 0; t < 3; ++t) {
          const int col = 3 * ra + t;
          if (rb == ra) {  // a == b, or two corners of a thin grid that are one periodic node
            for (int s = t; s < 3; ++s)
              values[outer[col] + s - t] += scale * brick.stiffness(3 * b + s, 3 * a + t);
          } else {
            const int pos = static_cast<int>(
                std::lower_bound(inner + outer[col], inner + outer[col + 1], 3 * rb) - inner);
            for (int s = 0; s < 3; ++s) values[pos + s] += scale * brick.stiffness(3 * b + s, 3 * a + t);
          }
        }
      }
    }
  }
}

// K χ = f for the 6 columns: one factorization of K + δ·diag(K), then iterative refinement
// x ← x + (K + δ·diag K)⁻¹ (f − K x), which converges to a solution of K χ = f (see the header).
Eigen::MatrixXd VoxelHomogenizer::Impl::solve(SparseMatrix& k, const Eigen::MatrixXd& f,
                                              const VoxelHomogenizeOptions& options) {
  const Clock::time_point t_factor = Clock::now();
  const int ndof = static_cast<int>(k.rows());
  Eigen::VectorXd diag(ndof);
  double* values = k.valuePtr();
  const int* outer = k.outerIndexPtr();
  for (int c = 0; c < ndof; ++c) {  // the diagonal is the first entry of each lower column
    diag[c] = values[outer[c]];
    values[outer[c]] += options.regularization * diag[c];
  }
  const SparseCholesky solver(k);
  for (int c = 0; c < ndof; ++c) values[outer[c]] = diag[c];
  result.seconds.factor = seconds_since(t_factor);

  const Clock::time_point t_solve = Clock::now();
  const auto kx = [&k](const Eigen::MatrixXd& v) -> Eigen::MatrixXd {
    return k.selfadjointView<Eigen::Lower>() * v;
  };
  Eigen::MatrixXd x = solver.solve(f);
  Eigen::MatrixXd r = f - kx(x);
  const double f_norm = f.norm();
  double residual = r.norm();
  for (int step = 0; step < options.max_refinement_steps; ++step) {
    if (residual <= options.refinement_tolerance * f_norm) break;
    Eigen::MatrixXd x_next = x + solver.solve(r);
    Eigen::MatrixXd r_next = f - kx(x_next);
    const double next = r_next.norm();
    if (!(next < residual)) break;  // stagnated at rounding level: keep the better iterate
    x = std::move(x_next);
    r = std::move(r_next);
    residual = next;
    ++result.refinement_steps;
  }
  result.relative_residual = f_norm > 0.0 ? residual / f_norm : 0.0;
  result.seconds.solve = seconds_since(t_solve);
  return x;
}

// Energy form, eq. 5.12: C^H_ij = (1/|Y|) Σ_e (u⁰_i − χ_i)ᵀ k_e (u⁰_j − χ_j).
Matrix6d VoxelHomogenizer::Impl::homogenized_tensor() const {
  Matrix6d c = Matrix6d::Zero();
  for (int e = 0; e < grid.num_voxels(); ++e) {
    const double scale = element_scale(e);
    if (scale == 0.0) continue;
    const Matrix24x6 d = element_deformation(e);
    c.noalias() += scale * d.transpose() * (brick.stiffness * d);
  }
  c /= grid.cell_size_mm.prod();
  return 0.5 * (c + c.transpose());  // symmetric up to rounding; make it exactly so
}

void VoxelHomogenizer::Impl::run(const VoxelHomogenizeOptions& options) {
  const Clock::time_point t_start = Clock::now();
  const Eigen::Vector3d h = grid.cell_size_mm.cwiseQuotient(Eigen::Vector3d(grid.nx, grid.ny, grid.nz));
  brick = brick_matrices(h, isotropic_stiffness(options.youngs_modulus, options.poisson_ratio));
  void_ratio = options.void_stiffness_ratio;
  // Periodic grid: one node per voxel (its lower corner), so #nodes = #voxels.
  chi = Eigen::MatrixXd::Zero(3 * static_cast<Eigen::Index>(grid.num_voxels()), 6);
  result.solid_voxels = static_cast<int>(
      std::count_if(grid.solid.begin(), grid.solid.end(), [](std::uint8_t s) { return s != 0; }));
  result.volume_fraction = static_cast<double>(result.solid_voxels) / grid.num_voxels();

  const std::vector<int> reduced = number_nodes();
  SparseMatrix k = stiffness_pattern(reduced, result.dofs / 3);
  Eigen::MatrixXd f = Eigen::MatrixXd::Zero(result.dofs, 6);
  assemble(reduced, k, f);
  result.seconds.assemble = seconds_since(t_start);

  if (result.dofs > 0) {
    const Eigen::MatrixXd x = solve(k, f, options);
    for (int v = 0; v < grid.num_voxels(); ++v)
      if (reduced[v] >= 0) chi.middleRows<3>(3 * v) = x.middleRows<3>(3 * reduced[v]);
  }
  const Clock::time_point t_tensor = Clock::now();
  result.stiffness = homogenized_tensor();
  result.seconds.tensor = seconds_since(t_tensor);
  result.seconds.total = seconds_since(t_start);
}

VoxelHomogenizer::VoxelHomogenizer(const VoxelGrid& grid, const VoxelHomogenizeOptions& options)
    : impl_(std::make_unique<Impl>()) {
  validate(grid, options);
  impl_->grid = grid;
  impl_->run(options);
}

VoxelHomogenizer::~VoxelHomogenizer() = default;
VoxelHomogenizer::VoxelHomogenizer(VoxelHomogenizer&&) noexcept = default;
VoxelHomogenizer& VoxelHomogenizer::operator=(VoxelHomogenizer&&) noexcept = default;

const VoxelHomogenization& VoxelHomogenizer::result() const { return impl_->result; }

Eigen::MatrixXd VoxelHomogenizer::fluctuation(const Vector6d& macro_strain) const {
  const Eigen::VectorXd flat = impl_->chi * macro_strain;
  Eigen::MatrixXd out(impl_->grid.num_voxels(), 3);
  for (Eigen::Index v = 0; v < out.rows(); ++v) out.row(v) = flat.segment<3>(3 * v).transpose();
  return out;
}

Eigen::VectorXd VoxelHomogenizer::voxel_energy_density(const Vector6d& macro_strain) const {
  const Impl& m = *impl_;
  Eigen::VectorXd w = Eigen::VectorXd::Zero(m.grid.num_voxels());
  for (int e = 0; e < m.grid.num_voxels(); ++e) {
    const double scale = m.element_scale(e);
    if (scale == 0.0) continue;
    const Eigen::Matrix<double, 24, 1> d = m.element_deformation(e) * macro_strain;
    w[e] = 0.5 * scale * d.dot(m.brick.stiffness * d) / m.brick.volume;
  }
  return w;
}

VoxelHomogenization homogenize_voxels(const VoxelGrid& grid, const VoxelHomogenizeOptions& options) {
  return VoxelHomogenizer(grid, options).result();
}

VoxelGrid voxelize_struts(const std::vector<Segment>& segments, double radius_mm, const Eigen::Vector3i& dims,
                          const Eigen::Vector3d& cell_size_mm) {
  if (dims.minCoeff() < 1) throw InputError("voxel grid dimensions must be >= 1");
  if (!(cell_size_mm.minCoeff() > 0.0) || !cell_size_mm.allFinite())
    throw InputError("voxel cell size must be positive in every axis (mm)");
  if (!(radius_mm >= 0.0) || !std::isfinite(radius_mm))
    throw InputError("strut radius must be >= 0 (mm), got " + std::to_string(radius_mm));
  VoxelGrid grid;
  grid.nx = dims[0];
  grid.ny = dims[1];
  grid.nz = dims[2];
  grid.cell_size_mm = cell_size_mm;
  grid.solid.assign(grid.num_voxels(), 0);
  const Eigen::Vector3d h = cell_size_mm.cwiseQuotient(dims.cast<double>());
  const double r2 = radius_mm * radius_mm;
  for (const Segment& seg : segments) {
    const Eigen::Vector3d& a = seg.first;
    const Eigen::Vector3d ab = seg.second - seg.first;
    const double len2 = ab.squaredNorm();
    if (!a.allFinite() || !seg.second.allFinite()) throw InputError("strut endpoint is not finite");
    // Visit voxel centres (i + ½)h inside the segment's box grown by r, with unwrapped indices:
    // a centre outside the cell stands for its periodic image inside, which tests the periodic
    // copies of the segment without enumerating them.
    Eigen::Vector3i lo, hi;
    for (int d = 0; d < 3; ++d) {
      const double box_lo = std::min(a[d], seg.second[d]) - radius_mm;
      const double box_hi = std::max(a[d], seg.second[d]) + radius_mm;
      lo[d] = static_cast<int>(std::ceil(box_lo / h[d] - 0.5));
      hi[d] = static_cast<int>(std::floor(box_hi / h[d] - 0.5));
    }
    for (int k = lo[2]; k <= hi[2]; ++k)
      for (int j = lo[1]; j <= hi[1]; ++j)
        for (int i = lo[0]; i <= hi[0]; ++i) {
          const Eigen::Vector3d p((i + 0.5) * h[0], (j + 0.5) * h[1], (k + 0.5) * h[2]);
          const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
          if ((a + t * ab - p).squaredNorm() > r2) continue;
          const auto wrap = [](int v, int n) { return ((v % n) + n) % n; };
          grid.solid[grid.index(wrap(i, grid.nx), wrap(j, grid.ny), wrap(k, grid.nz))] = 1;
        }
  }
  return grid;
}

}  // namespace fabkit::texture
