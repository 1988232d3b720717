#include "SparseCholesky.h"

#include <Eigen/CholmodSupport>

#include <dlfcn.h>

#include <stdexcept>

namespace foldremoval
{
namespace
{
/// Rows from which a factorization or solve may use the BLAS's threads (see BlasThreadLimit).
constexpr Eigen::Index ThreadedFactorizationRows = 100000;

using GetThreads = int (*)();
using SetThreads = void (*)(int);

/// OpenBLAS's thread-count functions when OpenBLAS is the BLAS loaded, else null.
GetThreads OpenBlasGetThreads()
{
  static const auto get =
    reinterpret_cast<GetThreads>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
  return get;
}
SetThreads OpenBlasSetThreads()
{
  static const auto set =
    reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
  return set;
}

} // namespace

struct SparseCholesky::Impl
{
  Eigen::CholmodSupernodalLLT<Matrix, Eigen::Lower> Solver;
};

BlasThreadLimit::BlasThreadLimit(bool active)
{
  const GetThreads get = OpenBlasGetThreads();
  const SetThreads set = OpenBlasSetThreads();
  if (active && get && set)
  {
    this->Previous = get();
    if (this->Previous > 1)
    {
      this->Limited = true;
      set(1);
    }
  }
}

BlasThreadLimit::~BlasThreadLimit()
{
  if (this->Limited)
  {
    OpenBlasSetThreads()(this->Previous);
  }
}

int BlasThreadCount()
{
  const GetThreads get = OpenBlasGetThreads();
  return get ? get() : 0;
}

void SetBlasThreadCount(int threads)
{
  const SetThreads set = OpenBlasSetThreads();
  if (set && threads > 0)
  {
    set(threads);
  }
}

SparseCholesky::SparseCholesky()
  : Internal(new Impl)
{
  // A matrix that is not positive definite is an expected outcome the caller handles (more
  // damping, projection); CHOLMOD must not also print it to stderr.
  this->Internal->Solver.cholmod().print = 0;
}

SparseCholesky::~SparseCholesky() = default;

void SparseCholesky::analyzePattern(const Matrix& A)
{
  // CHOLMOD's default tries AMD and, when its fill is high, METIS as well, keeping the better.
  // On the large stiffness matrices (2-D meshes, 3 dofs per point) METIS wins, so trying AMD
  // first only costs time there (Documentation/Design/Stretch.md, "Linear solves").
  constexpr Eigen::Index MetisOnlyRows = 100000;
  cholmod_common& common = this->Internal->Solver.cholmod();
  if (A.rows() >= MetisOnlyRows)
  {
    common.nmethods = 1;
    common.method[0].ordering = CHOLMOD_METIS;
  }
  else
  {
    common.nmethods = 0;
  }
  this->Internal->Solver.analyzePattern(A);
  this->Analyzed = this->Internal->Solver.info() == Eigen::Success;
  this->Factorized = false;
}

bool SparseCholesky::factorize(const Matrix& A)
{
  if (!this->Analyzed)
  {
    this->analyzePattern(A);
    if (!this->Analyzed)
    {
      return false;
    }
  }
  const BlasThreadLimit limit(A.rows() < ThreadedFactorizationRows);
  this->LastCallBlasThreads = BlasThreadCount();
  this->Internal->Solver.factorize(A);
  this->Factorized = this->Internal->Solver.info() == Eigen::Success;
  return this->Factorized;
}

Eigen::VectorXd SparseCholesky::solve(const Eigen::VectorXd& b) const
{
  if (!this->Factorized)
  {
    throw std::logic_error("SparseCholesky::solve called without a successful factorization");
  }
  // The same rule as the factorization's: large systems (CT sheets solved alone) keep the
  // BLAS's threads.
  const BlasThreadLimit limit(b.size() < ThreadedFactorizationRows);
  this->LastCallBlasThreads = BlasThreadCount();
  return this->Internal->Solver.solve(b);
}

} // namespace foldremoval
