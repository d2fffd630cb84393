// Isoperimetric number (joinery/isoperimetric.h, thesis eq. 3.3): closed forms for complete
// graphs, cycles, paths, the Petersen graph, hypercubes, grids and the cuboctahedron of thesis
// §3.5.5 (h = 8/6); disconnected graphs and multigraphs; the heuristic against brute force on
// random graphs; Mohar's spectral bounds with λ2 computed here.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <random>
#include <set>

#include "core/error.h"
#include "joinery/isoperimetric.h"

namespace fabkit::joinery {
namespace {

using Edges = std::vector<std::array<int, 2>>;

Edges complete(int n) {
  Edges e;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) e.push_back({i, j});
  return e;
}
Edges path(int n) {
  Edges e;
  for (int i = 0; i + 1 < n; ++i) e.push_back({i, i + 1});
  return e;
}
Edges cycle(int n) {
  Edges e = path(n);
  e.push_back({n - 1, 0});
  return e;
}
Edges petersen() {
  Edges e;
  for (int i = 0; i < 5; ++i) {
    e.push_back({i, (i + 1) % 5});          // outer pentagon
    e.push_back({i, i + 5});                // spoke
    e.push_back({5 + i, 5 + (i + 2) % 5});  // inner pentagram
  }
  return e;
}
Edges hypercube(int d) {
  Edges e;
  for (int i = 0; i < (1 << d); ++i)
    for (int b = 0; b < d; ++b)
      if (i < (i ^ (1 << b))) e.push_back({i, i ^ (1 << b)});
  return e;
}
Edges grid(int w, int h) {  // node x + w·y
  Edges e;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (x + 1 < w) e.push_back({x + w * y, x + 1 + w * y});
      if (y + 1 < h) e.push_back({x + w * y, x + w * (y + 1)});
    }
  return e;
}
// Cuboctahedron: vertices = the permutations of (±1, ±1, 0), edges at distance √2.
Edges cuboctahedron(int& n) {
  std::set<std::array<int, 3>> pts;
  std::array<int, 3> p = {0, 1, 1};
  do {
    for (int s = 0; s < 8; ++s) {
      std::array<int, 3> q = p;
      for (int c = 0; c < 3; ++c)
        if (s >> c & 1) q[c] = -q[c];
      pts.insert(q);
    }
  } while (std::next_permutation(p.begin(), p.end()));
  const std::vector<std::array<int, 3>> v(pts.begin(), pts.end());
  n = static_cast<int>(v.size());
  Edges e;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      int d2 = 0;
      for (int c = 0; c < 3; ++c) d2 += (v[i][c] - v[j][c]) * (v[i][c] - v[j][c]);
      if (d2 == 2) e.push_back({i, j});
    }
  return e;
}
// The cycle C_n plus `chords` random chords (no parallel edges): connected, no leaves.
Edges cycle_with_chords(int n, int chords, std::mt19937_64& rng) {
  Edges e = cycle(n);
  std::set<std::array<int, 2>> have;
  for (const auto& [a, b] : e) have.insert({std::min(a, b), std::max(a, b)});
  while (chords > 0) {
    const int a = static_cast<int>(rng() % n), b = static_cast<int>(rng() % n);
    if (a == b || !have.insert({std::min(a, b), std::max(a, b)}).second) continue;
    e.push_back({a, b});
    --chords;
  }
  return e;
}
// G(n, p) plus a random spanning tree (so connected; no parallel edges).
Edges random_connected(int n, double p, std::mt19937_64& rng) {
  Edges e;
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 1; i < n; ++i) e.push_back({static_cast<int>(rng() % i), i});
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (u(rng) < p) e.push_back({i, j});
  return e;
}

// |∂U| counted straight from the edge list (self-loops never cross).
int boundary(int n, const Edges& edges, const std::vector<int>& set) {
  std::vector<char> in(n, 0);
  for (int v : set) in[v] = 1;
  int b = 0;
  for (const auto& [a, c] : edges) b += in[a] != in[c];
  return b;
}

// The minimum of |∂U| / |U| over all 0 < |U| ≤ n/2 by plain enumeration (no Gray code).
double brute_force(int n, const Edges& edges) {
  double best = 1e300;
  for (std::uint32_t m = 1; m < (1u << n); ++m) {
    const int k = std::popcount(m);
    if (2 * k > n) continue;
    int b = 0;
    for (const auto& [a, c] : edges) b += ((m >> a) & 1) != ((m >> c) & 1);
    best = std::min(best, static_cast<double>(b) / k);
  }
  return best;
}

double lambda2(int n, const Edges& edges) {
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n, n);
  for (const auto& [a, b] : edges)
    if (a != b) {
      L(a, a) += 1, L(b, b) += 1;
      L(a, b) -= 1, L(b, a) -= 1;
    }
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(L, Eigen::EigenvaluesOnly).eigenvalues()(1);
}

int max_degree(int n, const Edges& edges) {
  std::vector<int> d(n, 0);
  for (const auto& [a, b] : edges) ++d[a], ++d[b];
  return *std::max_element(d.begin(), d.end());
}

// The result is consistent: U valid, |∂U| / |U| = value, lower_bound ≤ value.
void expect_consistent(int n, const Edges& edges, const IsoperimetricResult& r) {
  ASSERT_FALSE(r.set.empty());
  EXPECT_LE(2 * static_cast<int>(r.set.size()), n);
  EXPECT_TRUE(std::is_sorted(r.set.begin(), r.set.end()));
  EXPECT_EQ(std::adjacent_find(r.set.begin(), r.set.end()), r.set.end());
  EXPECT_GE(r.set.front(), 0);
  EXPECT_LT(r.set.back(), n);
  EXPECT_NEAR(static_cast<double>(boundary(n, edges, r.set)) / r.set.size(), r.value, 1e-12);
  EXPECT_LE(r.lower_bound, r.value + 1e-12);
  if (r.exact) {
    EXPECT_EQ(r.lower_bound, r.value);
  }
}

IsoperimetricResult checked(int n, const Edges& edges, const IsoperimetricOptions& o = {}) {
  const IsoperimetricResult r = isoperimetric_number(n, edges, o);
  expect_consistent(n, edges, r);
  return r;
}

IsoperimetricOptions heuristic_only() {
  IsoperimetricOptions o;
  o.exact_max_nodes = 0;
  return o;
}

TEST(Isoperimetric, CompleteGraphsHaveCeilHalfN) {
  // |U| = k: |∂U| = k (n − k), ratio n − k, smallest at k = ⌊n/2⌋.
  for (int n = 2; n <= 9; ++n) {
    const auto r = checked(n, complete(n));
    EXPECT_TRUE(r.exact);
    EXPECT_DOUBLE_EQ(r.value, (n + 1) / 2) << "K" << n;
    EXPECT_EQ(static_cast<int>(r.set.size()), n / 2);
  }
}

TEST(Isoperimetric, CyclesAndPaths) {
  // The best U is an arc of ⌊n/2⌋ nodes, cut by 2 edges (cycle) or 1 edge (path).
  for (int n = 3; n <= 22; ++n) {
    const auto c = checked(n, cycle(n));
    EXPECT_TRUE(c.exact);
    EXPECT_DOUBLE_EQ(c.value, 2.0 / (n / 2)) << "C" << n;
  }
  for (int n = 2; n <= 22; ++n) {
    const auto p = checked(n, path(n));
    EXPECT_TRUE(p.exact);
    EXPECT_DOUBLE_EQ(p.value, 1.0 / (n / 2)) << "P" << n;
  }
}

TEST(Isoperimetric, PetersenAndHypercubesHaveOne) {
  EXPECT_DOUBLE_EQ(checked(10, petersen()).value, 1.0);  // e.g. the outer pentagon: 5 spokes
  EXPECT_DOUBLE_EQ(checked(8, hypercube(3)).value, 1.0);  // a facet Q2: 4 edges / 4 nodes
  EXPECT_DOUBLE_EQ(checked(16, hypercube(4)).value, 1.0);
}

TEST(Isoperimetric, CuboctahedronOfThesisFigure3_14HasEightSixths) {
  int n = 0;
  const Edges e = cuboctahedron(n);
  ASSERT_EQ(n, 12);
  ASSERT_EQ(e.size(), 24u);
  EXPECT_EQ(max_degree(n, e), 4);
  // The thesis' closed form, by plain enumeration: 6 intersections with 8 connections out
  // (sum of degrees 24 = 2·8 inner edges + 8 boundary edges).
  EXPECT_DOUBLE_EQ(brute_force(n, e), 8.0 / 6.0);
  const auto r = checked(n, e);
  EXPECT_TRUE(r.exact);
  EXPECT_DOUBLE_EQ(r.value, 4.0 / 3.0);
  EXPECT_EQ(r.set.size(), 6u);
  EXPECT_EQ(boundary(n, e, r.set), 8);
}

TEST(Isoperimetric, DisconnectedGraphsHaveZero) {
  // K4 on 0..3, a triangle on 4..6, node 7 isolated: the smallest component.
  Edges e = complete(4);
  for (const auto& [a, b] : complete(3)) e.push_back({a + 4, b + 4});
  auto r = isoperimetric_number(8, e);
  EXPECT_TRUE(r.exact);
  EXPECT_EQ(r.value, 0.0);
  EXPECT_EQ(r.set, std::vector<int>({7}));
  // Largest component (6 nodes) above n/2: the rest is the set.
  e = complete(6);
  e.push_back({6, 7});
  r = isoperimetric_number(8, e);
  EXPECT_EQ(r.value, 0.0);
  EXPECT_EQ(r.set, std::vector<int>({6, 7}));
  EXPECT_EQ(boundary(8, e, r.set), 0);
  // Too big to enumerate: two disjoint 50-cycles.
  e = cycle(50);
  for (const auto& [a, b] : cycle(50)) e.push_back({a + 50, b + 50});
  r = isoperimetric_number(100, e);
  EXPECT_TRUE(r.exact);
  EXPECT_EQ(r.value, 0.0);
  EXPECT_EQ(r.set.size(), 50u);
  EXPECT_EQ(boundary(100, e, r.set), 0);
}

TEST(Isoperimetric, TrivialGraphsAndBadInput) {
  for (int n : {0, 1}) {
    const auto r = isoperimetric_number(n, n == 1 ? Edges{{0, 0}} : Edges{});
    EXPECT_TRUE(r.exact);
    EXPECT_EQ(r.value, 0.0);
    EXPECT_TRUE(r.set.empty());
  }
  EXPECT_THROW(isoperimetric_number(3, {{0, 3}}), InputError);
  EXPECT_THROW(isoperimetric_number(3, {{-1, 0}}), InputError);
  IsoperimetricOptions o;
  o.exact_max_nodes = 40;
  EXPECT_THROW(isoperimetric_number(3, path(3), o), InputError);
}

TEST(Isoperimetric, MultigraphCountsParallelEdgesAndIgnoresLoops) {
  Edges e = cycle(6);
  const Edges c6 = e;
  e.insert(e.end(), c6.begin(), c6.end());
  for (int v = 0; v < 6; ++v) e.push_back({v, v});
  const auto r = checked(6, e);
  EXPECT_TRUE(r.exact);
  EXPECT_DOUBLE_EQ(r.value, 2 * (2.0 / 3));
  const auto h = checked(6, e, heuristic_only());
  EXPECT_DOUBLE_EQ(h.value, 2 * (2.0 / 3));
  // λ2 of the doubled C6 = 2 (2 − 2 cos 60°) = 2; bound λ2 ⌈n/2⌉ / n = 1.
  EXPECT_NEAR(h.lower_bound, 1.0, 1e-7);
  EXPECT_DOUBLE_EQ(isoperimetric_value(6, e), 4.0 / 3);
}

TEST(Isoperimetric, HeuristicOnLargerGraphsWithKnownValues) {
  // C60: an arc of 30 nodes, 2 edges out. Lower bound: |∂U| ≥ 1 gives 1/30 > λ2/2.
  auto r = checked(60, cycle(60));
  EXPECT_FALSE(r.exact);
  EXPECT_NEAR(r.value, 2.0 / 30, 1e-12);
  EXPECT_NEAR(r.lower_bound, 1.0 / 30, 1e-12);
  // 10×10 grid: the middle line, m / (m²/2) = 2/m (Bollobás–Leader: |∂U| ≥ min(2√|U|, m)).
  // Its λ2 = 2 − 2 cos(π/10) is double, so the sweep has to search the eigenspace.
  r = checked(100, grid(10, 10));
  EXPECT_GE(r.value, 0.2 - 1e-12);
  EXPECT_LE(r.value, 0.2 * 1.05);
  EXPECT_NEAR(r.lower_bound, (2 - 2 * std::cos(std::numbers::pi / 10)) / 2, 1e-7);
  std::printf("10x10 grid: h <= %.4f (exact 0.2), >= %.4f\n", r.value, r.lower_bound);
  // K30: every half is optimal, and λ2/2 = 15 certifies it.
  r = checked(30, complete(30));
  EXPECT_TRUE(r.exact);
  EXPECT_DOUBLE_EQ(r.value, 15.0);
  EXPECT_EQ(r.set.size(), 15u);
  // P40: value 1/20 meets the connectivity bound 1/⌊n/2⌋, so it is certified.
  r = checked(40, path(40));
  EXPECT_TRUE(r.exact);
  EXPECT_DOUBLE_EQ(r.value, 1.0 / 20);
}

TEST(Isoperimetric, LanczosPathAboveTheDenseLimit) {
  // 50×30 grid (1500 > dense_max_nodes): cut across the long side, 30 / 750 = 2/50; a simple λ2.
  const auto t0 = std::chrono::steady_clock::now();
  auto r = checked(1500, grid(50, 30));
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(r.value, 0.04 - 1e-12);
  EXPECT_LE(r.value, 0.04 * 1.01);
  // λ2 = 2 − 2 cos(π/50) certified by Cholesky to within 1 % (from below); n even: bound λ2/2.
  const double l2 = 2 - 2 * std::cos(std::numbers::pi / 50);
  EXPECT_LE(r.lower_bound, l2 / 2 + 1e-12);
  EXPECT_GE(r.lower_bound, 0.99 * l2 / 2);
  std::printf("50x30 grid (Lanczos + Cholesky): %.6f <= h <= %.5f (exact 0.04, lambda2/2 %.6f) in %.0f ms\n",
              r.lower_bound, r.value, l2 / 2, ms);
  IsoperimetricOptions o;
  o.certify_max_nodes = 0;  // only |∂U| ≥ 1
  EXPECT_NEAR(checked(1500, grid(50, 30), o).lower_bound, 1.0 / 750, 1e-15);
  // Forced on small graphs.
  o = {};
  o.dense_max_nodes = 0;
  EXPECT_NEAR(checked(60, cycle(60), o).value, 2.0 / 30, 1e-12);
  r = checked(120, grid(12, 10), o);
  EXPECT_NEAR(r.value, 10.0 / 60, 1e-12);
  EXPECT_NEAR(r.lower_bound, (2 - 2 * std::cos(std::numbers::pi / 12)) / 2, 1e-3 * r.lower_bound);
  r = checked(30, complete(30), o);
  EXPECT_DOUBLE_EQ(r.value, 15.0);
  EXPECT_TRUE(r.exact);  // λ2 = 30 certified within 1e-6: 15 is within 1/15² of the bound
}

TEST(Isoperimetric, MoharBoundsOnClosedForms) {
  // λ2/2 ≤ h ≤ sqrt(λ2 (2Δ − λ2)) with closed-form λ2 and h (Mohar 1989; not K1, K2, K3).
  struct Case {
    const char* name;
    double lambda2, h;
    int max_degree;
  };
  std::vector<Case> cases = {{"Petersen", 2, 1, 3}, {"Q3", 2, 1, 3}, {"Q4", 2, 1, 4}};
  for (int n = 4; n <= 30; ++n) {
    cases.push_back({"K", double(n), double((n + 1) / 2), n - 1});
    cases.push_back({"C", 2 - 2 * std::cos(2 * std::numbers::pi / n), 2.0 / (n / 2), 2});
    cases.push_back({"P", 2 - 2 * std::cos(std::numbers::pi / n), 1.0 / (n / 2), 2});
  }
  for (const Case& c : cases) {
    EXPECT_LE(c.lambda2 / 2, c.h + 1e-12) << c.name;
    EXPECT_LE(c.h, std::sqrt(c.lambda2 * (2 * c.max_degree - c.lambda2)) + 1e-12) << c.name;
  }
  // Hypercubes meet the lower bound: h = λ2/2 = 1.
  EXPECT_NEAR(lambda2(16, hypercube(4)) / 2, 1.0, 1e-12);
}

TEST(Isoperimetric, RandomGraphsExactAgainstBruteForceAndHeuristic) {
  std::mt19937_64 rng(5);
  int hits = 0, total = 0, exact_cert = 0;
  double worst = 1;
  for (int n = 14; n <= 20; ++n)
    for (int trial = 0; trial < 4; ++trial) {
      // A cycle with random chords, G(n, 0.3), and two random clusters joined by a few edges (a
      // real bottleneck).
      Edges e = trial < 2 ? cycle_with_chords(n, trial == 0 ? n / 2 : n, rng) : random_connected(n, 0.3, rng);
      if (trial == 3) {
        const int a = n / 2;
        e.clear();
        for (const auto& [u, v] : random_connected(a, 0.6, rng)) e.push_back({u, v});
        for (const auto& [u, v] : random_connected(n - a, 0.6, rng)) e.push_back({u + a, v + a});
        for (int k = 0; k < 3; ++k) e.push_back({static_cast<int>(rng() % a), a + static_cast<int>(rng() % (n - a))});
      }
      const double h = brute_force(n, e);
      const auto exact = checked(n, e);
      EXPECT_TRUE(exact.exact);
      EXPECT_NEAR(exact.value, h, 1e-12) << "n=" << n;
      const auto heur = checked(n, e, heuristic_only());
      EXPECT_GE(heur.value, h - 1e-12);
      EXPECT_LE(heur.lower_bound, h + 1e-12);
      if (heur.exact) {
        EXPECT_NEAR(heur.value, h, 1e-12);
      }
      // Mohar's bounds with λ2 from an independent eigen-decomposition (simple graphs only:
      // drop parallel edges, which the generators may produce for the clusters' joints).
      std::set<std::array<int, 2>> simple;
      for (auto [u, v] : e) simple.insert({std::min(u, v), std::max(u, v)});
      if (simple.size() == e.size()) {
        const double l2 = lambda2(n, e);
        EXPECT_LE(l2 / 2, h + 1e-9);
        EXPECT_LE(h, std::sqrt(l2 * (2 * max_degree(n, e) - l2)) + 1e-9);
      }
      ++total;
      exact_cert += heur.exact;
      hits += std::abs(heur.value - h) < 1e-12;
      worst = std::min(worst, h / heur.value);
    }
  std::printf("random graphs n=14..20: heuristic = h on %d / %d (certified on %d), worst h/heuristic %.3f\n", hits,
              total, exact_cert, worst);
}

TEST(Isoperimetric, Timing) {
  std::mt19937_64 rng(9);
  for (const auto& [name, e] : {std::pair{"random n=22", random_connected(22, 0.2, rng)},
                                std::pair{"K22", complete(22)}}) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = isoperimetric_number(22, e);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_TRUE(r.exact);
    std::printf("exact %s (%zu edges): h = %.4f in %.1f ms\n", name, e.size(), r.value, ms);
  }
  for (const int n : {200, 500, 1000}) {  // dense eigen-decomposition at 200, Lanczos above
    const Edges e = cycle_with_chords(n, n, rng);  // mean degree 4
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = checked(n, e);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::printf("heuristic n=%d (%zu edges): %.4f <= h <= %.4f in %.1f ms\n", n, e.size(), r.lower_bound, r.value, ms);
  }
}

}  // namespace
}  // namespace fabkit::joinery
