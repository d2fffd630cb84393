#include "joinery/isoperimetric.h"

#include <Eigen/Dense>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <numeric>
#include <random>
#include <string>

#include "core/error.h"

namespace fabkit::joinery {

namespace {

// Neighbours with multiplicities (parallel edges merged, self-loops dropped), CSR layout.
struct Adjacency {
  int n = 0;
  std::vector<int> start;   // n + 1 offsets into nbr/mult
  std::vector<int> nbr, mult;
  std::vector<int> degree;  // with multiplicity
};

Adjacency build_adjacency(int n, const std::vector<std::array<int, 2>>& edges) {
  std::vector<std::array<int, 2>> half;
  half.reserve(2 * edges.size());
  for (size_t e = 0; e < edges.size(); ++e) {
    const auto [a, b] = edges[e];
    if (a < 0 || a >= n || b < 0 || b >= n)
      throw InputError("isoperimetric number: edge " + std::to_string(e) + " has bad endpoints");
    if (a == b) continue;
    half.push_back({a, b});
    half.push_back({b, a});
  }
  std::sort(half.begin(), half.end());
  Adjacency g;
  g.n = n;
  g.start.assign(n + 1, 0);
  g.degree.assign(n, 0);
  for (size_t i = 0; i < half.size(); ++i) {
    ++g.degree[half[i][0]];
    if (i > 0 && half[i] == half[i - 1]) {
      ++g.mult.back();
      continue;
    }
    g.nbr.push_back(half[i][1]);
    g.mult.push_back(1);
    ++g.start[half[i][0] + 1];
  }
  for (int v = 0; v < n; ++v) g.start[v + 1] += g.start[v];
  return g;
}

// Connected component label per node; returns the number of components.
int label_components(const Adjacency& g, std::vector<int>& label) {
  label.assign(g.n, -1);
  int count = 0;
  std::vector<int> stack;
  for (int s = 0; s < g.n; ++s) {
    if (label[s] >= 0) continue;
    label[s] = count;
    stack.assign(1, s);
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      for (int i = g.start[v]; i < g.start[v + 1]; ++i)
        if (label[g.nbr[i]] < 0) {
          label[g.nbr[i]] = count;
          stack.push_back(g.nbr[i]);
        }
    }
    ++count;
  }
  return count;
}

// A cut of the node set into U and V \ U, scored |∂U| / min(|U|, n − |U|): the smaller side is
// the set of eq. 3.3 (both sides have the same boundary).
struct Cut {
  long long boundary = -1;  // −1: none yet
  int size = 0;             // |U|
  int n = 0;
  int denominator() const { return std::min(size, n - size); }
  double ratio() const { return static_cast<double>(boundary) / denominator(); }
  // Exact comparison of the ratios (integers, no rounding).
  bool better_than(const Cut& o) const {
    return o.boundary < 0 || boundary * o.denominator() < o.boundary * denominator();
  }
};

// U as a sorted list of the nodes on the smaller side of `in`.
std::vector<int> smaller_side(const std::vector<char>& in) {
  const int n = static_cast<int>(in.size());
  const int k = static_cast<int>(std::count(in.begin(), in.end(), 1));
  const char pick = (k <= n - k) ? 1 : 0;
  std::vector<int> set;
  for (int v = 0; v < n; ++v)
    if (in[v] == pick) set.push_back(v);
  return set;
}

// All 2^(n−1) cuts with node n−1 outside U (a cut and its complement score the same), visited in
// Gray-code order: one node flips per step and |∂U| changes by ±(deg − 2·#neighbours in U).
IsoperimetricResult enumerate_cuts(const Adjacency& g) {
  const int n = g.n;
  std::vector<int> in_count(n, 0);  // per node: neighbours in U, with multiplicity
  std::vector<char> in(n, 0);
  Cut cut{0, 0, n}, best;
  std::uint64_t best_mask = 0;
  const std::uint64_t steps = std::uint64_t{1} << (n - 1);
  for (std::uint64_t i = 1; i < steps; ++i) {
    const int v = std::countr_zero(i);
    const int s = in[v] ? -1 : 1;
    in[v] = static_cast<char>(!in[v]);
    cut.size += s;
    cut.boundary += s * (g.degree[v] - 2 * in_count[v]);
    for (int j = g.start[v]; j < g.start[v + 1]; ++j) in_count[g.nbr[j]] += s * g.mult[j];
    if (cut.better_than(best)) {
      best = cut;
      best_mask = i ^ (i >> 1);
    }
  }
  std::vector<char> side(n, 0);
  for (int v = 0; v < n - 1; ++v) side[v] = static_cast<char>((best_mask >> v) & 1);
  IsoperimetricResult r;
  r.value = r.lower_bound = best.ratio();
  r.exact = true;
  r.set = smaller_side(side);
  return r;
}

// The cut of the nodes on side 1 of `in`.
Cut evaluate(const Adjacency& g, const std::vector<char>& in) {
  Cut c{0, 0, g.n};
  for (int v = 0; v < g.n; ++v) {
    c.size += in[v];
    for (int j = g.start[v]; j < g.start[v + 1]; ++j)
      if (in[v] && !in[g.nbr[j]]) c.boundary += g.mult[j];
  }
  return c;
}

// Sweep cut (the standard rounding of the Cheeger inequality): nodes sorted by x, the best of
// the n − 1 prefixes, each scored against its complement (so prefixes and suffixes of size ≤ n/2
// are both covered). Writes the best prefix to `in`.
Cut sweep(const Adjacency& g, const Eigen::VectorXd& x, std::vector<char>& in) {
  const int n = g.n;
  std::vector<int> order(n), rank(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return x[a] < x[b]; });
  for (int i = 0; i < n; ++i) rank[order[i]] = i;
  Cut cut{0, 0, n}, best;
  int best_k = 0;
  for (int k = 1; k < n; ++k) {
    const int v = order[k - 1];
    int inside = 0;
    for (int j = g.start[v]; j < g.start[v + 1]; ++j)
      if (rank[g.nbr[j]] < k - 1) inside += g.mult[j];
    cut.boundary += g.degree[v] - 2 * inside;
    cut.size = k;
    if (cut.better_than(best)) {
      best = cut;
      best_k = k;
    }
  }
  in.assign(n, 0);
  for (int i = 0; i < best_k; ++i) in[order[i]] = 1;
  return best;
}

// Single-node moves across the cut, applied whenever they lower |∂U| / min(|U|, n − |U|)
// (strictly, in exact integers), for at most `rounds` passes over the nodes.
Cut local_search(const Adjacency& g, std::vector<char>& in, int rounds) {
  const int n = g.n;
  std::vector<int> in_count(n, 0);
  for (int v = 0; v < n; ++v)
    if (in[v])
      for (int j = g.start[v]; j < g.start[v + 1]; ++j) in_count[g.nbr[j]] += g.mult[j];
  Cut cut = evaluate(g, in);
  for (int round = 0; round < rounds; ++round) {
    bool moved = false;
    for (int v = 0; v < n; ++v) {
      const int s = in[v] ? -1 : 1;
      const Cut next{cut.boundary + s * (g.degree[v] - 2 * in_count[v]), cut.size + s, n};
      if (next.size < 1 || next.size > n - 1 || !next.better_than(cut)) continue;
      cut = next;
      in[v] = static_cast<char>(!in[v]);
      for (int j = g.start[v]; j < g.start[v + 1]; ++j) in_count[g.nbr[j]] += s * g.mult[j];
      moved = true;
    }
    if (!moved) break;
  }
  return cut;
}

// y = L x for L = D − A.
void apply_laplacian(const Adjacency& g, const Eigen::VectorXd& x, Eigen::VectorXd& y) {
  y.resize(g.n);
  for (int v = 0; v < g.n; ++v) {
    double s = g.degree[v] * x[v];
    for (int j = g.start[v]; j < g.start[v + 1]; ++j) s -= g.mult[j] * x[g.nbr[j]];
    y[v] = s;
  }
}

Eigen::MatrixXd dense_laplacian(const Adjacency& g) {
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(g.n, g.n);
  for (int v = 0; v < g.n; ++v) {
    L(v, v) = g.degree[v];
    for (int j = g.start[v]; j < g.start[v + 1]; ++j) L(v, g.nbr[j]) -= g.mult[j];
  }
  return L;
}

struct Spectrum {
  Eigen::MatrixXd vectors;  // v2..v(k+1) of L (columns, ascending eigenvalue), or approximations
  double lambda2_lower = 0;  // a proven lower bound on λ2 (0: none)
};

// Certifies λ2 ≥ σ − δ by a successful Cholesky factorization of M = L − σ I + s J/n (J = all
// ones, s = σ + d_max): M has the eigenvalues λi − σ on 1⊥ and d_max > 0 on 1, so M ≻ 0 ⇔ λ2 > σ. A floating-point
// Cholesky that runs to completion factors M + ΔM with |ΔM| ≤ γ_{n+1} |Rᵀ||R|, hence ‖ΔM‖₂ ≲
// (n + 1) ε tr(M) (Demmel; Higham, "Accuracy and Stability of Numerical Algorithms", §10.1), and
// rounding M adds ≤ n ε σ: δ below covers both with a factor 4. Tries σ = θ (1 − 1e-6), 0.99 θ, 0.9 θ, 0.5 θ for
// the Ritz value θ ≥ λ2; 0 if none succeeds.
double certify_lambda2(const Adjacency& g, double theta) {
  if (!(theta > 0)) return 0;
  const int n = g.n;
  const Eigen::MatrixXd L = dense_laplacian(g);
  const double trace_L = L.trace();  // ≥ ‖L‖_F (L ⪰ 0)
  const double d_max = *std::max_element(g.degree.begin(), g.degree.end());
  for (const double f : {1 - 1e-6, 0.99, 0.9, 0.5}) {
    const double sigma = f * theta, shift = sigma + d_max;
    Eigen::MatrixXd M = L;
    M.array() += shift / n;
    M.diagonal().array() -= sigma;
    if (Eigen::LLT<Eigen::MatrixXd>(M).info() != Eigen::Success) continue;
    const double eps = std::numeric_limits<double>::epsilon();
    const double delta = 4.0 * (n + 1) * eps * (trace_L + n * sigma + shift + 1);
    return std::max(0.0, sigma - delta);
  }
  return 0;
}

// The eigenvectors v2..v(k+1) of L. Dense SelfAdjointEigenSolver up to dense_max nodes (exact,
// whole degenerate eigenspaces); above, Lanczos with full reorthogonalization on the complement
// of the constant vector (the kernel of L for a connected graph) and Ritz vectors: approximations,
// and one start vector sees only one direction of a degenerate eigenspace.
Spectrum laplacian_spectrum(const Adjacency& g, int k, const IsoperimetricOptions& options) {
  const int n = g.n;
  const double d_max = *std::max_element(g.degree.begin(), g.degree.end());
  Spectrum out;
  if (n <= options.dense_max_nodes) {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(dense_laplacian(g));
    FABKIT_ASSERT(es.info() == Eigen::Success, "Laplacian eigen-decomposition failed");
    out.vectors = es.eigenvectors().middleCols(1, k);
    // Backward stable: the computed λ2 is within a small multiple of ε ‖L‖ ≤ ε 2 d_max (Weyl);
    // 1e-9 is a generous margin for that.
    out.lambda2_lower = std::max(0.0, es.eigenvalues()(1) - 1e-9 * std::max(1.0, 2 * d_max));
    return out;
  }
  const int m = std::clamp(options.krylov_dimension, k, n - 1);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixXd Q(n, m);
  Eigen::VectorXd alpha(m), beta = Eigen::VectorXd::Zero(m), w(n);
  // x minus its components along 1 and Q's first `cols` columns (twice: "twice is enough").
  auto orthogonalize = [&](Eigen::VectorXd& x, int cols) {
    for (int pass = 0; pass < 2; ++pass) {
      x.array() -= x.mean();
      x -= Q.leftCols(cols) * (Q.leftCols(cols).transpose() * x);
    }
  };
  auto random_unit = [&](int cols) {
    Eigen::VectorXd x(n);
    for (int i = 0; i < n; ++i) x[i] = u(rng);
    orthogonalize(x, cols);
    return Eigen::VectorXd(x / x.norm());
  };
  Eigen::VectorXd q = random_unit(0);
  for (int j = 0; j < m; ++j) {
    Q.col(j) = q;
    apply_laplacian(g, q, w);
    alpha[j] = q.dot(w);
    orthogonalize(w, j + 1);
    if (j + 1 == m) break;
    beta[j] = w.norm();
    if (beta[j] < 1e-10 * 2 * d_max) {  // invariant subspace: continue from a fresh direction
      beta[j] = 0;
      q = random_unit(j + 1);
    } else {
      q = w / beta[j];
    }
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es;
  es.computeFromTridiagonal(alpha, beta.head(m - 1));
  FABKIT_ASSERT(es.info() == Eigen::Success, "Lanczos tridiagonal eigen-decomposition failed");
  out.vectors = Q * es.eigenvectors().leftCols(k);
  // The smallest Ritz value is ≥ λ2 (Courant–Fischer on 1⊥), so it is only a guess to certify.
  if (n <= options.certify_max_nodes) out.lambda2_lower = certify_lambda2(g, es.eigenvalues()(0));
  return out;
}

}  // namespace

IsoperimetricResult isoperimetric_number(int n, const std::vector<std::array<int, 2>>& edges,
                                         const IsoperimetricOptions& options) {
  if (n < 0) throw InputError("isoperimetric number: negative node count");
  if (options.exact_max_nodes < 0 || options.exact_max_nodes > 32)
    throw InputError("isoperimetric number: exact_max_nodes must be in 0..32");
  if (options.dense_max_nodes < 0 || options.certify_max_nodes < 0 || options.krylov_dimension < 1 ||
      options.sweep_vectors < 1 || options.local_search_rounds < 0)
    throw InputError("isoperimetric number: option out of range");
  const Adjacency g = build_adjacency(n, edges);
  IsoperimetricResult r;
  if (n <= 1) {  // no nonempty U with |U| ≤ n/2: h = 0 by convention
    r.exact = true;
    return r;
  }
  // Disconnected: the smallest component has ≤ n/2 nodes and no boundary.
  std::vector<int> label;
  const int components = label_components(g, label);
  if (components > 1) {
    std::vector<int> size(components, 0);
    for (int v = 0; v < n; ++v) ++size[label[v]];
    const int smallest = static_cast<int>(std::min_element(size.begin(), size.end()) - size.begin());
    for (int v = 0; v < n; ++v)
      if (label[v] == smallest) r.set.push_back(v);
    r.exact = true;
    return r;
  }
  if (n <= options.exact_max_nodes) return enumerate_cuts(g);

  // Spectral sweeps over v2.., and over cos θ v_i + sin θ v_j (a degenerate eigenspace, e.g. of
  // a square grid, comes back in an arbitrary basis), each refined by local search.
  const int k = std::min(options.sweep_vectors, n - 1);
  const Spectrum spectrum = laplacian_spectrum(g, k, options);
  const Eigen::MatrixXd& V = spectrum.vectors;
  std::vector<Eigen::VectorXd> directions;
  for (int i = 0; i < k; ++i) directions.push_back(V.col(i));
  constexpr int kAngles = 16;  // over [0, π): θ and θ + π give the same sweep
  for (int i = 0; i < k; ++i)
    for (int j = i + 1; j < k; ++j)
      for (int a = 1; a < kAngles; ++a)
        if (2 * a != kAngles)
          directions.push_back(std::cos(std::numbers::pi * a / kAngles) * V.col(i) + std::sin(std::numbers::pi * a / kAngles) * V.col(j));
  Cut best;
  std::vector<char> in, best_in;
  auto consider = [&](std::vector<char>& candidate) {
    const Cut c = local_search(g, candidate, options.local_search_rounds);
    if (c.better_than(best)) {
      best = c;
      best_in = candidate;
    }
  };
  for (const Eigen::VectorXd& x : directions) {
    sweep(g, x, in);
    consider(in);
  }
  in.assign(n, 0);  // a node of minimum degree on its own
  in[std::min_element(g.degree.begin(), g.degree.end()) - g.degree.begin()] = 1;
  consider(in);

  r.value = best.ratio();
  r.set = smaller_side(best_in);
  // Lower bounds: |∂U| ≥ 1 (connected), and |∂U| ≥ λ2 |U| (n − |U|) / n (Mohar 1989; the
  // Rayleigh quotient of 1_U − |U|/n).
  const int half = n / 2;
  r.lower_bound = std::max(1.0 / half, spectrum.lambda2_lower * (n - half) / n);
  // Two distinct ratios with denominators ≤ ⌊n/2⌋ differ by ≥ 1/⌊n/2⌋², so h ∈ [lower, value]
  // with a narrower interval means h = value.
  if (r.value - r.lower_bound < (1 - 1e-9) / (static_cast<double>(half) * half)) {
    r.exact = true;
    r.lower_bound = r.value;
  }
  r.lower_bound = std::min(r.lower_bound, r.value);
  return r;
}

double isoperimetric_value(int n, const std::vector<std::array<int, 2>>& edges) {
  return isoperimetric_number(n, edges).value;
}

}  // namespace fabkit::joinery
