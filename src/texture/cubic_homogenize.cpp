// Symmetry-reduced periodic homogenization of O_h-symmetric cells (see tet_homogenize.h).
#include <Eigen/SparseCore>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <thread>
#include <unordered_map>

#include "core/error.h"
#include "core/point_index.h"
#include "core/progress.h"
#include "core/sparse.h"
#include "texture/p2_block_solver.h"
#include "texture/p2_element.h"
#include "texture/symmetry.h"
#include "texture/tet_homogenize.h"

namespace fabkit::texture {

namespace {

using Clock = std::chrono::steady_clock;

// One load case on the octant: which components are fixed on the planes normal to each axis.
// mask[a] bit k set = component k is zero on the planes normal to axis a.
struct MirrorCase {
  int strain;  // Voigt index of the unit strain
  std::array<int, 3> mask;
};

// Mirror conditions (see the header): bit k of mask[a] = component k vanishes on planes ⟂ a.
constexpr MirrorCase kCases[2] = {{0, {0b001, 0b010, 0b100}}, {3, {0b001, 0b101, 0b011}}};

// The normal-strain case's mirror conditions hold for ε_yy and ε_zz too: with fields, all three.
std::vector<int> case_strains(const MirrorCase& mc, bool fields) {
  return mc.strain == 0 && fields ? std::vector<int>{0, 1, 2} : std::vector<int>{mc.strain};
}

// The octant x, y, z ≥ centre: its tets as P2 elements and the mirror planes of their nodes.
struct Octant {
  std::vector<std::array<int, 10>> elem;
  std::vector<int> tets;              // per element: its tet in the input mesh
  std::vector<Vec3> nodes;
  std::vector<std::uint8_t> on_plane;  // bit a = on a mirror plane normal to axis a
  Vec3 centre = Vec3::Zero();          // the cell centre (the octant's corner)
  double tol = 0.0;                    // coincidence tolerance of nodes
  double volume = 0.0;
  int n() const { return static_cast<int>(nodes.size()); }
};

// Components each node holds at zero in a mirror case.
std::vector<std::uint8_t> fixed_components(const Octant& oct, const MirrorCase& mc) {
  std::vector<std::uint8_t> fixed(oct.on_plane.size(), 0);
  for (std::size_t i = 0; i < oct.on_plane.size(); ++i)
    for (int a = 0; a < 3; ++a)
      if (oct.on_plane[i] & (1 << a)) fixed[i] |= mc.mask[a];
  return fixed;
}

// The two cases' results: C^H(:, strain) · |Y_octant| before the volume division, and with fields
// the fluctuations χ (3·nodes × 4: ε_xx, ε_yy, ε_zz, γ_yz), zero on the fixed components.
struct OctantSolution {
  Eigen::Matrix<double, 6, 1> column[2];
  Eigen::MatrixXd chi;
  double solid_volume = 0.0;
};

// The element loop of both solvers: the load F (3·nodes × 6, eq. 5.5's right-hand sides) and
// add(element, its P2 matrices) per element; returns the solid volume.
template <class Add>
double assemble_octant(const TetMesh& mesh, const Octant& oct, const Matrix6d& c, Eigen::MatrixXd& load, Add&& add) {
  load = Eigen::MatrixXd::Zero(3 * oct.n(), 6);
  double solid_volume = 0.0;
  P2Element pe;
  for (std::size_t t = 0; t < oct.elem.size(); ++t) {
    const auto& v = mesh.tets[oct.tets[t]];
    p2_element({mesh.nodes[v[0]], mesh.nodes[v[1]], mesh.nodes[v[2]], mesh.nodes[v[3]]}, c, pe);
    if (!(pe.volume > 1e-14 * oct.volume))
      throw InputError("tet mesh has a degenerate tetrahedron (" + std::to_string(oct.tets[t]) + ")");
    solid_volume += pe.volume;
    const auto& e = oct.elem[t];
    for (int p = 0; p < 10; ++p) load.middleRows<3>(3 * e[p]) += pe.strain_load.middleRows<3>(3 * p);
    add(e, pe);
  }
  return solid_volume;
}

// run(0) on this thread and run(1) on a second one; an exception of either is rethrown here
// once both have ended.
template <class Run>
void both_cases(Run&& run) {
  std::exception_ptr other_error;
  std::thread other([&] {
    try {
      run(1);
    } catch (...) {
      other_error = std::current_exception();
    }
  });
  try {
    run(0);
  } catch (...) {
    other.join();
    throw;
  }
  other.join();
  if (other_error) std::rethrow_exception(other_error);
}

// Two direct factorizations (one per case) on two threads.
OctantSolution solve_direct(const TetMesh& mesh, const Octant& oct, const Matrix6d& c, bool fields,
                            TetHomogenizationResult& result) {
  const auto t0 = Clock::now();
  const int n_nodes = oct.n();
  OctantSolution sol;
  Eigen::MatrixXd load;
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(oct.elem.size() * 465);
  sol.solid_volume = assemble_octant(mesh, oct, c, load, [&](const std::array<int, 10>& e, const P2Element& pe) {
    for (int p = 0; p < 10; ++p)
      for (int q = 0; q < 10; ++q)
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) {
            const int r = 3 * e[p] + i, s = 3 * e[q] + j;
            if (r >= s) triplets.emplace_back(r, s, pe.stiffness(3 * p + i, 3 * q + j));
          }
  });
  // Sum the duplicates once; the two cases then select their rows from the assembled matrix.
  SparseMatrix k_full(3 * n_nodes, 3 * n_nodes);
  k_full.setFromTriplets(triplets.begin(), triplets.end());
  std::vector<Eigen::Triplet<double>>().swap(triplets);
  result.seconds_setup = seconds_since(t0);

  struct CaseResult {
    Eigen::MatrixXd chi;  // 3·nodes × strains (fields only)
    int dofs = 0;
    double seconds_factor = 0.0, seconds_solve = 0.0;
  };
  const auto solve_case = [&](int ci) {
    const MirrorCase& mc = kCases[ci];
    CaseResult out;
    const std::vector<std::uint8_t> fixed = fixed_components(oct, mc);
    std::vector<int> free_of(3 * n_nodes, -1);
    int n_free = 0;
    for (int i = 0; i < n_nodes; ++i)
      for (int k = 0; k < 3; ++k)
        if (!(fixed[i] & (1 << k))) free_of[3 * i + k] = n_free++;
    std::vector<Eigen::Triplet<double>> reduced;
    reduced.reserve(k_full.nonZeros());
    for (int col = 0; col < k_full.outerSize(); ++col) {
      const int s = free_of[col];
      if (s < 0) continue;
      for (SparseMatrix::InnerIterator it(k_full, col); it; ++it) {
        const int r = free_of[it.row()];
        if (r >= 0) reduced.emplace_back(std::max(r, s), std::min(r, s), it.value());
      }
    }
    SparseMatrix k(n_free, n_free);
    k.setFromTriplets(reduced.begin(), reduced.end());
    Eigen::MatrixXd f(n_free, 6);
    for (int d = 0; d < 3 * n_nodes; ++d)
      if (free_of[d] >= 0) f.row(free_of[d]) = load.row(d);
    const auto t1 = Clock::now();
    SparseCholesky solver;
    try {
      // AMD: no wait for the other case's ordering, and on these ≤ direct_max_dofs octants as
      // fast as CHOLMOD's METIS choice or faster (0.32 s per evaluation against 0.39 s, 0.43 s
      // with the METIS orderings one at a time, at 12 000 dofs per case).
      solver.factor(k, SparseCholesky::Ordering::kAmd);
    } catch (const InternalError&) {
      throw InputError("the material does not form one connected periodic solid (singular stiffness)");
    }
    out.seconds_factor = seconds_since(t1);
    const auto t2 = Clock::now();
    const Eigen::VectorXd chi = solver.solve(Eigen::VectorXd(f.col(mc.strain)));
    if (fields) {
      const std::vector<int> strains = case_strains(mc, true);
      out.chi = Eigen::MatrixXd::Zero(3 * n_nodes, strains.size());
      for (size_t k = 0; k < strains.size(); ++k) {
        const Eigen::VectorXd x = k == 0 ? chi : solver.solve(Eigen::VectorXd(f.col(strains[k])));
        for (int d = 0; d < 3 * n_nodes; ++d)
          if (free_of[d] >= 0) out.chi(d, k) = x[free_of[d]];
      }
    }
    out.seconds_solve = seconds_since(t2);
    // Average stress for the unit strain: (|Y_s| C e − Fᵀ χ) (eq. 5.7 with K χ = F).
    sol.column[ci] = sol.solid_volume * c.col(mc.strain) - f.transpose() * chi;
    out.dofs = n_free;
    return out;
  };
  // The two cases factor on two threads, each with a single-threaded BLAS (measured: 2× faster
  // than two-threaded BLAS in each on 2 cores).
  const ScopedBlasThreads blas_threads(1);
  CaseResult axial, shear;
  both_cases([&](int ci) { (ci == 0 ? axial : shear) = solve_case(ci); });
  result.dofs = std::max(axial.dofs, shear.dofs);
  result.seconds_factor = std::max(axial.seconds_factor, shear.seconds_factor);
  result.seconds_solve = std::max(axial.seconds_solve, shear.seconds_solve);
  if (fields) {
    sol.chi.resize(3 * n_nodes, 4);
    sol.chi << axial.chi, shear.chi;
  }
  return sol;
}

// The node maps of the octant's coordinate swaps x↔y and x↔z (about the centre): swap[s][i] is
// the node at node i's swapped position. Empty when some node has no image, i.e. when the mesh
// does not have the cell's permutation symmetry.
std::array<std::vector<int>, 2> swap_maps(const Octant& oct) {
  PointIndex index(oct.tol);
  for (const Vec3& p : oct.nodes) index.add(p);
  std::array<std::vector<int>, 2> maps;
  for (int s = 0; s < 2; ++s) {
    const int b = s + 1;  // the axis swapped with x
    maps[s].resize(oct.n());
    for (int i = 0; i < oct.n(); ++i) {
      Vec3 q = oct.nodes[i];
      std::swap(q[0], q[b]);
      q[0] += oct.centre[0] - oct.centre[b];
      q[b] += oct.centre[b] - oct.centre[0];
      const int j = index.find(q);
      if (j < 0) return {};
      maps[s][i] = j;
    }
  }
  return maps;
}

// The two cases by conjugate gradients: one block assembly, each case's copy constrained by its
// mirror conditions, the two-level preconditioner on the P1 space of the octant (same
// conditions), all right-hand sides of a case in one block solve; the cases on two threads.
OctantSolution solve_iterative(const TetMesh& mesh, const Octant& oct, const Matrix6d& c, bool fields,
                               const TetHomogenizationOptions& opt, TetHomogenizationResult& result) {
  const auto t0 = Clock::now();
  const int n_nodes = oct.n();
  const double lambda = c(0, 1), mu = c(3, 3);
  OctantSolution sol;
  Eigen::MatrixXd load;
  BlockLower k(oct.elem, n_nodes, /*pin_first=*/false);
  sol.solid_volume = assemble_octant(mesh, oct, c, load, [&](const std::array<int, 10>& e, const P2Element& pe) {
    for (int p = 0; p < 10; ++p)
      for (int q = 0; q < 10; ++q)
        if (e[p] >= e[q]) k.add(e[p], e[q], pe.stiffness.block<3, 3>(3 * p, 3 * q));
  });
  result.seconds_setup = seconds_since(t0);

  // For the fields, the normal case's ε_yy and ε_zz fluctuations are its ε_xx one carried by the
  // swaps (the cell and its mesh are symmetric under them: χ^yy(σp) = Q χ^xx(p), Q the swap of
  // components), so that case carries one column instead of three.
  const std::array<std::vector<int>, 2> swaps = fields ? swap_maps(oct) : std::array<std::vector<int>, 2>{};
  const bool swapped = !swaps[0].empty();
  result.fields_by_symmetry = swapped;
  struct CaseResult {
    Eigen::Matrix<double, 6, 1> column;
    Block6 x;
    std::vector<int> strains;
    int dofs = 0, iterations = 0;
    double seconds_factor = 0.0, seconds_solve = 0.0;
  };
  const auto solve_case = [&](int ci, int threads) {
    const MirrorCase& mc = kCases[ci];
    CaseResult out;
    const auto t1 = Clock::now();
    const std::vector<std::uint8_t> fixed = fixed_components(oct, mc);
    BlockLower kc = k;
    kc.constrain(fixed);
    TwoLevel preconditioner(kc, build_coarse_space(mesh, oct.tets, oct.elem, n_nodes, lambda, mu, false, fixed));
    out.seconds_factor = seconds_since(t1);
    const auto t2 = Clock::now();
    out.strains = case_strains(mc, fields && !swapped);
    Block6 f = Block6::Zero(3 * n_nodes, 6);
    for (int s : out.strains) f.col(s) = load.col(s);
    int n_fixed = 0;
    for (int i = 0; i < n_nodes; ++i)
      for (int a = 0; a < 3; ++a)
        if (fixed[i] >> a & 1) {
          f.row(3 * i + a).setZero();
          ++n_fixed;
        }
    out.iterations = solve_cg(kc, preconditioner, f, out.x, opt.iterative_tolerance, opt.max_iterations, threads);
    out.seconds_solve = seconds_since(t2);
    // Average stress for the unit strain: (|Y_s| C e − Fᵀ χ) (eq. 5.7 with K χ = F); χ is zero on
    // the fixed components, so the unmasked load gives the same product.
    out.column = sol.solid_volume * c.col(mc.strain) - load.transpose() * out.x.col(mc.strain);
    out.dofs = 3 * n_nodes - n_fixed;
    return out;
  };
  // The two cases side by side, each with one-threaded products: the preconditioner, the vector
  // updates and the set-up are serial within a case, so this keeps both cores busy (measured
  // 16-22 % less wall than the cases in turn with two-threaded products; peak memory 1.5×).
  CaseResult cases[2];
  both_cases([&](int ci) { cases[ci] = solve_case(ci, 1); });
  if (fields) sol.chi.resize(3 * n_nodes, 4);
  for (int ci = 0; ci < 2; ++ci) {
    const CaseResult& r = cases[ci];
    sol.column[ci] = r.column;
    if (fields)
      for (std::size_t j = 0; j < r.strains.size(); ++j) sol.chi.col(ci == 0 ? j : 3) = r.x.col(r.strains[j]);
    if (fields && swapped && ci == 0)
      for (int s = 0; s < 2; ++s)
        for (int i = 0; i < n_nodes; ++i) {
          Vec3 v = r.x.block<3, 1>(3 * i, 0);
          std::swap(v[0], v[s + 1]);
          sol.chi.block<3, 1>(3 * swaps[s][i], s + 1) = v;
        }
    result.dofs = std::max(result.dofs, r.dofs);
    result.iterations = std::max(result.iterations, r.iterations);
    result.seconds_factor = std::max(result.seconds_factor, r.seconds_factor);
    result.seconds_solve = std::max(result.seconds_solve, r.seconds_solve);
  }
  result.iterative = true;
  return sol;
}

}  // namespace

TetHomogenizationResult homogenize_cubic_cell(const TetMesh& mesh, const TetHomogenizationOptions& opt,
                                              CubicCellFields* fields) {
  const auto t0 = Clock::now();
  TetHomogenizationResult result;
  const auto [lo, hi] = homogenization_cell(mesh, opt);
  const Vec3 size = hi - lo;
  if (std::abs(size.x() - size.y()) > 1e-9 * size.x() || std::abs(size.x() - size.z()) > 1e-9 * size.x())
    throw InputError("cubic homogenization needs a cubic cell");
  const Vec3 centre = 0.5 * (lo + hi);
  const double half = 0.5 * size.x();
  const double tol = opt.periodic_tolerance * size.x();

  // The node set must be O_h-symmetric about the centre: checked on the generators (swap x y,
  // cycle x y z, x ↦ −x) of the group.
  {
    PointIndex index(tol);
    for (const Vec3& p : mesh.nodes) index.insert((p - centre) / half);
    for (const Vec3& p : index.points()) {
      const Vec3 images[3] = {Vec3(p.y(), p.x(), p.z()), Vec3(p.y(), p.z(), p.x()), Vec3(-p.x(), p.y(), p.z())};
      for (const Vec3& q : images)
        if (index.find(q) < 0)
          throw InputError("tet mesh is not symmetric under the cube's 48 symmetries about its centre");
    }
  }

  // The octant's tets and their quadratic nodes.
  Octant oct;
  oct.volume = half * half * half;
  oct.centre = centre;
  oct.tol = tol;
  auto& elem = oct.elem;
  auto& octant_tets = oct.tets;
  auto& nodes = oct.nodes;
  std::vector<int> corner(mesh.nodes.size(), -1);
  std::unordered_map<std::uint64_t, int> edge_node;
  for (int t = 0; t < static_cast<int>(mesh.tets.size()); ++t) {
    const auto& v = mesh.tets[t];
    const Vec3 g = 0.25 * (mesh.nodes[v[0]] + mesh.nodes[v[1]] + mesh.nodes[v[2]] + mesh.nodes[v[3]]);
    if (!((g - centre).minCoeff() > 0)) continue;
    std::array<int, 10> e;
    for (int k = 0; k < 4; ++k) {
      if (corner[v[k]] < 0) {
        corner[v[k]] = static_cast<int>(nodes.size());
        nodes.push_back(mesh.nodes[v[k]]);
      }
      e[k] = corner[v[k]];
    }
    for (int k = 0; k < 6; ++k) {
      const auto [a, b] = std::minmax(v[kP2Edge[k][0]], v[kP2Edge[k][1]]);
      const auto [it, fresh] = edge_node.emplace((std::uint64_t(a) << 32) | std::uint32_t(b), static_cast<int>(nodes.size()));
      if (fresh) nodes.push_back(0.5 * (mesh.nodes[a] + mesh.nodes[b]));
      e[4 + k] = it->second;
    }
    elem.push_back(e);
    octant_tets.push_back(t);
  }
  if (elem.empty()) throw InputError("tet mesh has no material in the octant above its centre");
  const int n_nodes = oct.n();
  // Planes each node lies on: bit a = a mirror plane normal to axis a (centre or cell face).
  auto& on_plane = oct.on_plane;
  on_plane.assign(n_nodes, 0);
  for (int i = 0; i < n_nodes; ++i)
    for (int a = 0; a < 3; ++a)
      if (std::abs(nodes[i][a] - centre[a]) <= tol || std::abs(nodes[i][a] - hi[a]) <= tol) on_plane[i] |= 1 << a;

  // Direct factorizations up to direct_max_dofs, then the two-level conjugate gradients of
  // p2_block_solver.h (the same switch as homogenize_tets).
  const Matrix6d c = isotropic_stiffness(opt.youngs_modulus_mpa, opt.poisson_ratio);
  const bool iterative = opt.solver == TetSolver::kIterative ||
                         (opt.solver == TetSolver::kAuto && 3 * oct.n() > opt.direct_max_dofs);
  const double seconds_octant = seconds_since(t0);
  // One BLAS thread for the whole solve: the solvers run their own two threads, and an OpenBLAS
  // worker woken once (by the coarse factorization) spins in sched_yield against them for the
  // rest of the solve.
  const ScopedBlasThreads blas_threads(1);
  OctantSolution sol = iterative ? solve_iterative(mesh, oct, c, fields != nullptr, opt, result)
                                 : solve_direct(mesh, oct, c, fields != nullptr, result);
  result.seconds_setup += seconds_octant;

  const double c11 = sol.column[0][0] / oct.volume;
  const double c12 = 0.5 * (sol.column[0][1] + sol.column[0][2]) / oct.volume;
  const double c44 = sol.column[1][3] / oct.volume;
  Matrix6d ch = Matrix6d::Zero();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) ch(i, j) = c12;
    ch(i, i) = c11;
    ch(i + 3, i + 3) = c44;
  }
  result.stiffness = ch;
  result.volume_fraction = sol.solid_volume / oct.volume;
  result.tets = static_cast<int>(mesh.tets.size());
  result.nodes = oct.n();
  if (fields) {
    fields->nodes = std::move(oct.nodes);
    fields->elements = std::move(oct.elem);
    fields->mesh_tets = std::move(oct.tets);
    fields->centre = centre;
    fields->cell_max = hi;
    fields->octant_volume = oct.volume;
    fields->chi = std::move(sol.chi);
    fields->base_stiffness = c;
  }
  return result;
}

}  // namespace fabkit::texture
