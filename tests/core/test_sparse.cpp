#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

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

TEST(SparseCholesky, ReportsTheBlas) { EXPECT_FALSE(blas_description().empty()); }

}  // namespace
}  // namespace fabkit
