#include "core/sparse.h"

#include <dlfcn.h>

#include <Eigen/CholmodSupport>
#include <mutex>

#include "core/error.h"

namespace fabkit {

struct SparseCholesky::Impl {
  Eigen::CholmodDecomposition<SparseMatrix, Eigen::Lower> llt;
  int n = 0;
};

SparseCholesky::SparseCholesky() : impl_(std::make_unique<Impl>()) {}
SparseCholesky::~SparseCholesky() = default;
SparseCholesky::SparseCholesky(SparseCholesky&&) noexcept = default;
SparseCholesky& SparseCholesky::operator=(SparseCholesky&&) noexcept = default;

SparseCholesky::SparseCholesky(const SparseMatrix& a, Ordering ordering) : SparseCholesky() { factor(a, ordering); }

void SparseCholesky::factor(const SparseMatrix& a, Ordering ordering) {
  FABKIT_ASSERT(a.rows() == a.cols(), "matrix must be square");
  impl_->llt.setMode(Eigen::CholmodAuto);  // supernodal when the fill makes it worthwhile
  // LL' also in simplicial mode, so an indefinite matrix is reported instead of silently
  // factored as LDL' with negative pivots.
  impl_->llt.cholmod().final_ll = 1;
  // Nothing on stderr: an indefinite matrix is reported by the throw below.
  impl_->llt.cholmod().print = 0;
  if (ordering == Ordering::kAmd) {
    impl_->llt.cholmod().nmethods = 1;
    impl_->llt.cholmod().method[0].ordering = CHOLMOD_AMD;
    impl_->llt.analyzePattern(a);
  } else {
    impl_->llt.cholmod().nmethods = 0;  // CHOLMOD's default strategy
    // The fill-reducing ordering runs one at a time in the process. CHOLMOD picks METIS for most
    // 3-D meshes, and METIS draws its random numbers from the C library's one rand() state:
    // two orderings computed at once (the octant's two cases, parallel simulations, library
    // workers) interleave their draws and get different, equally valid permutations, hence C^H
    // differing in the last bits from run to run (test
    // SparseCholesky.ConcurrentFactorizationsAreBitIdentical). Other std::rand users running at
    // the same time (CGAL's random VSA seeding, flexmold/patches_cgal.cpp) would still interfere.
    static std::mutex ordering_mutex;
    const std::lock_guard<std::mutex> lock(ordering_mutex);
    impl_->llt.analyzePattern(a);
  }
  if (impl_->llt.info() == Eigen::Success) impl_->llt.factorize(a);
  if (impl_->llt.info() != Eigen::Success)
    throw InternalError("sparse Cholesky failed: matrix is not positive definite");
  impl_->n = static_cast<int>(a.rows());
}

Eigen::VectorXd SparseCholesky::solve(const Eigen::VectorXd& b) const {
  FABKIT_ASSERT(factored() && b.size() == impl_->n, "solve before factor or size mismatch");
  Eigen::VectorXd x = impl_->llt.solve(b);
  return x;
}

Eigen::MatrixXd SparseCholesky::solve(const Eigen::MatrixXd& b) const {
  FABKIT_ASSERT(factored() && b.rows() == impl_->n, "solve before factor or size mismatch");
  Eigen::MatrixXd x = impl_->llt.solve(b);
  return x;
}

int SparseCholesky::rows() const { return impl_->n; }
bool SparseCholesky::factored() const { return impl_->n > 0; }

std::string blas_description() {
  // OpenBLAS exports openblas_get_config(); the reference BLAS has no such symbol.
  using ConfigFn = char* (*)();
  if (auto fn = reinterpret_cast<ConfigFn>(dlsym(RTLD_DEFAULT, "openblas_get_config"))) {
    std::string s = fn();  // "OpenBLAS 0.3.21 ... Haswell ..."
    using CoreFn = char* (*)();
    if (auto core = reinterpret_cast<CoreFn>(dlsym(RTLD_DEFAULT, "openblas_get_corename"))) {
      s += " core=";
      s += core();
    }
    return s;
  }
  if (dlsym(RTLD_DEFAULT, "MKL_Get_Version")) return "Intel MKL";
  return "reference BLAS (or unknown)";
}

namespace {

// Scopes may overlap (pipelines run from several Python threads): the count set before the
// first is restored when the last ends.
struct BlasThreadScopes {
  std::mutex mutex;
  int depth = 0;
  int original = 0;
};
BlasThreadScopes& blas_scopes() {
  static BlasThreadScopes scopes;
  return scopes;
}

}  // namespace

ScopedBlasThreads::ScopedBlasThreads(int threads) {
  using GetFn = int (*)();
  using SetFn = void (*)(int);
  auto get = reinterpret_cast<GetFn>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
  auto set = reinterpret_cast<SetFn>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
  if (!get || !set) return;
  std::lock_guard<std::mutex> lock(blas_scopes().mutex);
  if (blas_scopes().depth++ == 0) blas_scopes().original = get();
  set(threads);
  active_ = true;
}

ScopedBlasThreads::~ScopedBlasThreads() {
  if (!active_) return;
  using SetFn = void (*)(int);
  std::lock_guard<std::mutex> lock(blas_scopes().mutex);
  if (--blas_scopes().depth > 0) return;
  if (auto set = reinterpret_cast<SetFn>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads")))
    set(blas_scopes().original);
}

}  // namespace fabkit
