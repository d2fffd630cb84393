// Sparse symmetric positive-definite solves over CHOLMOD, behind one small interface that every
// pipeline reuses: factor once, solve many right-hand sides (geometry-central's
// PositiveDefiniteSolver shape).
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <string>

namespace fabkit {

using SparseMatrix = Eigen::SparseMatrix<double>;  // column-major, int indices

class SparseCholesky {
 public:
  SparseCholesky();
  ~SparseCholesky();
  SparseCholesky(SparseCholesky&&) noexcept;
  SparseCholesky& operator=(SparseCholesky&&) noexcept;

  //! Fill-reducing ordering. kAuto: CHOLMOD's choice (AMD, then METIS where AMD fills in much;
  //! METIS orderings run one at a time in the process, see sparse.cpp). kAmd: AMD alone, which
  //! never waits for another thread's ordering; as fast or faster on 3-D meshes up to ~30 000
  //! dofs (measured on the octant cell problems), slower far above that.
  enum class Ordering { kAuto, kAmd };

  //! Factors the symmetric matrix A (only its lower triangle is read).
  //! Throws InternalError if A is not positive definite.
  explicit SparseCholesky(const SparseMatrix& a, Ordering ordering = Ordering::kAuto);
  void factor(const SparseMatrix& a, Ordering ordering = Ordering::kAuto);

  //! x = A^-1 b for one or several right-hand sides (#rows x k).
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
  Eigen::MatrixXd solve(const Eigen::MatrixXd& b) const;

  int rows() const;
  bool factored() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

//! Which BLAS the process runs CHOLMOD with, e.g. "OpenBLAS 0.3.21 ... Haswell" or
//! "reference BLAS" (benchmarks record this, since supernodal speed depends on it).
std::string blas_description();

//! Limits OpenBLAS to `threads` threads for the scope (no-op on other BLAS): for callers that run
//! several factorizations on their own threads, where BLAS threads would oversubscribe the cores.
//! Process-wide: scopes may overlap (the count before the first is restored after the last), and
//! while any is open other BLAS work in the process runs with the latest count.
class ScopedBlasThreads {
 public:
  explicit ScopedBlasThreads(int threads);
  ~ScopedBlasThreads();
  ScopedBlasThreads(const ScopedBlasThreads&) = delete;
  ScopedBlasThreads& operator=(const ScopedBlasThreads&) = delete;

 private:
  bool active_ = false;
};

}  // namespace fabkit
