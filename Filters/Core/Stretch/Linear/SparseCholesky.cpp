#include "SparseCholesky.h"

#include <Eigen/CholmodSupport>

#include <stdexcept>

namespace foldremoval
{

struct SparseCholesky::Impl
{
  Eigen::CholmodSupernodalLLT<Matrix, Eigen::Lower> Solver;
};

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
  return this->Internal->Solver.solve(b);
}

} // namespace foldremoval
