#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstring>
#include <random>
#include <thread>

#include "core/error.h"
#include "core/sparse.h"

namespace fabkit {
namespace {

// 1D Dirichlet Laplacian: its inverse is known in closed form,
// (A^-1)_ij = min(i,j) (n+1-max(i,j)) / (n+1) for the tridiagonal [-1 2 -1] (1-based).
SparseMatrix laplacian_1d(int n) {
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, 2.0);
    if (i + 1 < n) {
      t.emplace_back(i + 1, i, -1.0);
      t.emplace_back(i, i + 1, -1.0);
    }
  }
  SparseMatrix a(n, n);
  a.setFromTriplets(t.begin(), t.end());
  return a;
}

TEST(SparseCholesky, MatchesTheClosedFormInverseOfThe1dLaplacian) {
  const int n = 200;
  SparseCholesky solver(laplacian_1d(n));
  for (int j : {0, 57, 199}) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
    e[j] = 1.0;
    const Eigen::VectorXd x = solver.solve(e);
    for (int i = 0; i < n; ++i) {
      const double ii = i + 1, jj = j + 1;
      EXPECT_NEAR(x[i], std::min(ii, jj) * (n + 1 - std::max(ii, jj)) / (n + 1), 1e-9);
    }
  }
}

TEST(SparseCholesky, ManyRightHandSidesFromOneFactorization) {
  const int n = 300;
  const SparseMatrix a = laplacian_1d(n);
  SparseCholesky solver(a);
  std::mt19937 rng(1);
  std::normal_distribution<double> g;
  Eigen::MatrixXd b(n, 5);
  for (int i = 0; i < b.size(); ++i) b.data()[i] = g(rng);
  const Eigen::MatrixXd x = solver.solve(b);
  EXPECT_LT((a * x - b).norm() / b.norm(), 1e-10);
}

TEST(SparseCholesky, RejectsIndefiniteMatrices) {
  SparseMatrix a = laplacian_1d(10);
  a.coeffRef(3, 3) = -5.0;
  EXPECT_THROW(SparseCholesky{a}, InternalError);
}

// A 3-D grid Laplacian (7-point stencil, slightly perturbed so that no two runs can agree by
// symmetry): large enough that CHOLMOD orders it with METIS rather than AMD.
SparseMatrix laplacian_3d(int n) {
  std::vector<Eigen::Triplet<double>> t;
  auto id = [n](int i, int j, int k) { return (i * n + j) * n + k; };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const int r = id(i, j, k);
        t.emplace_back(r, r, 6.1 + 0.001 * (r * 7919 % 13));
        for (const auto& [c, w] : {std::pair{i > 0 ? id(i - 1, j, k) : -1, -1.0 - 0.01 * (r % 3)},
                                   std::pair{j > 0 ? id(i, j - 1, k) : -1, -1.0},
                                   std::pair{k > 0 ? id(i, j, k - 1) : -1, -1.0 + 0.003 * (r % 5)}})
          if (c >= 0) {
            t.emplace_back(r, c, w);
            t.emplace_back(c, r, w);
          }
      }
  SparseMatrix a(n * n * n, n * n * n);
  a.setFromTriplets(t.begin(), t.end());
  return a;
}

// Factorizations on several threads at once (the octant's two cases, parallel simulations,
// library workers) must give the bits a lone one gives: METIS orders with the C library's shared
// rand() state, so two orderings at once used to interleave their draws and permute differently
// (about 8 of 20 solutions differed in the last bits before the ordering was serialized).
TEST(SparseCholesky, ConcurrentFactorizationsAreBitIdentical) {
  const SparseMatrix a = laplacian_3d(24), b = laplacian_3d(24);
  const Eigen::VectorXd rhs = Eigen::VectorXd::LinSpaced(a.rows(), -1.0, 2.0);
  const ScopedBlasThreads one(1);
  const Eigen::VectorXd ref = SparseCholesky(a).solve(rhs);
  EXPECT_LT((a * ref - rhs).norm(), 1e-10 * rhs.norm());
  int differ = 0;
  for (int round = 0; round < 10; ++round) {
    Eigen::VectorXd x, y;
    std::thread other([&] { y = SparseCholesky(b).solve(rhs); });
    x = SparseCholesky(a).solve(rhs);
    other.join();
    for (const Eigen::VectorXd* v : {&x, &y})
      differ += std::memcmp(v->data(), ref.data(), sizeof(double) * ref.size()) != 0;
  }
  EXPECT_EQ(differ, 0) << "of 20 concurrent solutions";
}

TEST(SparseCholesky, ReportsTheBlas) { EXPECT_FALSE(blas_description().empty()); }

}  // namespace
}  // namespace fabkit
