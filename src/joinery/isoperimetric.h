// Isoperimetric number (Cheeger constant) of the intersection graph, thesis §3.5.2 eq. 3.3
// [BHT00]: h(G) = min over nonempty U ⊂ V with |U| ≤ n/2 of |∂U| / |U|, ∂U = the edges with
// exactly one endpoint in U. The split decisions of §3.5.5–3.5.6 pick the operation that keeps
// h largest. Exact by Gray-code enumeration for small graphs; otherwise spectral sweeps plus
// local search (an upper bound) and the Mohar bound λ2/2 (a lower bound).
#pragma once

#include <array>
#include <vector>

namespace fabkit::joinery {

struct IsoperimetricResult {
  double value = 0;        //!< h(G) if exact, else the smallest ratio found: an upper bound on h
  bool exact = false;      //!< value is h(G) (enumerated, disconnected, or certified by the bounds)
  double lower_bound = 0;  //!< a proven lower bound on h(G); equals value when exact
  std::vector<int> set;    //!< a set U with |∂U| / |U| = value and 1 ≤ |U| ≤ n/2, sorted
};

struct IsoperimetricOptions {
  int exact_max_nodes = 22;      //!< enumerate all 2^(n−1) cuts up to this many nodes (≤ 32)
  //! Dense eigen-decomposition of L up to this many nodes (~10 ms at 200, 0.8 s at 1000): exact
  //! eigenvectors, whole degenerate eigenspaces. Above: Lanczos (one direction per eigenspace).
  int dense_max_nodes = 200;
  int krylov_dimension = 200;    //!< Lanczos steps above dense_max_nodes (memory n × this)
  //! Above dense_max_nodes, λ2 ≥ σ is certified by a dense Cholesky factorization (n³/3: ~40 ms
  //! at 1000, 0.2 s at 2000) up to this many nodes; beyond, only lower_bound = 1/⌊n/2⌋.
  int certify_max_nodes = 2000;
  int sweep_vectors = 3;         //!< Laplacian eigenvectors v2.. used for sweeps (and their pairs)
  int local_search_rounds = 50;  //!< per start set: passes of single-vertex moves (O(n + m) each)
};

//! h(G) of the undirected multigraph on nodes 0..n−1 (eq. 3.3). Parallel edges count with
//! multiplicity, self-loops are ignored. Conventions: n ≤ 1 gives h = 0 (exact, empty set) since
//! no nonempty U has |U| ≤ n/2; a disconnected graph gives h = 0 exactly with its smallest
//! component as U.
//! Exact for n ≤ exact_max_nodes. Otherwise `value` is the best ratio among sweeps of the
//! Fiedler vector (and the next eigenvectors and their pairwise combinations) over the prefixes
//! and suffixes of size ≤ n/2, each improved by single-vertex moves; `lower_bound` is
//! max(λ2 ⌈n/2⌉ / n, 1/⌊n/2⌋) ≥ λ2/2, where λ2 (or a certified lower bound on it, see the options)
//! is the algebraic connectivity of L = D − A: |∂U| ≥ λ2 |U| (n − |U|) / n (B. Mohar, "Isoperimetric
//! numbers of graphs", JCTB 47, 1989: h ≥ λ2/2; it holds for multigraphs too), and |∂U| ≥ 1 in
//! a connected graph. Mohar also gives h ≤ sqrt(λ2 (2 d_max − λ2)) for simple graphs other than
//! K1, K2, K3.
//! If value − lower_bound < 1/⌊n/2⌋² the value is certified exact (two different ratios with
//! denominators ≤ ⌊n/2⌋ differ by at least that much). Deterministic.
//! Throws InputError for an endpoint outside 0..n−1 or an option out of range.
IsoperimetricResult isoperimetric_number(int n, const std::vector<std::array<int, 2>>& edges,
                                         const IsoperimetricOptions& options = {});

//! isoperimetric_number(n, edges).value: the (upper-bound) h(G) used to compare split choices.
double isoperimetric_value(int n, const std::vector<std::array<int, 2>>& edges);

}  // namespace fabkit::joinery
