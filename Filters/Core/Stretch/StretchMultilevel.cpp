#include "StretchMultilevel.h"

#include "GalerkinProduct.h"
#include "MeshCoarsening.h"
#include "ParallelFor.h"

#include <algorithm>
#include <utility>

namespace foldremoval
{
namespace stretch
{

//------------------------------------------------------------------------------
void SmoothingLevel::SetMatrix(const SparseMatrixType& matrix)
{
  this->A = &matrix;
  if (this->Blocks.NumberOfDofs() != matrix.rows())
  {
    this->Blocks.SetPattern(matrix, this->Transfer.Blocks);
  }
  this->Blocks.SetValues(matrix);
  this->BlockInverse.resize(9 * static_cast<std::size_t>(this->Blocks.NumberOfBlocks()));
  for (int b = 0; b < this->Blocks.NumberOfBlocks(); ++b)
  {
    const Eigen::Matrix3d inverse = this->Blocks.DiagonalBlockInverse(b);
    for (int q = 0; q < 9; ++q)
    {
      this->BlockInverse[9 * static_cast<std::size_t>(b) + q] =
        static_cast<float>(inverse(q / 3, q % 3));
    }
  }
  this->EstimateLargestEigenvalue();
}

//------------------------------------------------------------------------------
SparseMatrixType SmoothingLevel::CoarseMatrix() const
{
  return GalerkinLowerProduct(*this->A, this->Transfer.Prolongation, this->Restriction);
}

//------------------------------------------------------------------------------
void SmoothingLevel::JacobiUpdate(
  const Eigen::VectorXd& r, double keep, double scale, Eigen::VectorXd& d, Eigen::VectorXd* z) const
{
  const float* inverse = this->BlockInverse.data();
  const double* rp = r.data();
  double* dp = d.data();
  double* zp = z ? z->data() : nullptr;
  auto blocks = [=](int first, int last)
  {
    for (int b = first; b < last; ++b)
    {
      const float* m = inverse + 9 * static_cast<std::size_t>(b);
      const double* rb = rp + 3 * static_cast<std::size_t>(b);
      double* db = dp + 3 * static_cast<std::size_t>(b);
      const double j[3] = { m[0] * rb[0] + m[1] * rb[1] + m[2] * rb[2],
        m[3] * rb[0] + m[4] * rb[1] + m[5] * rb[2], m[6] * rb[0] + m[7] * rb[1] + m[8] * rb[2] };
      for (int q = 0; q < 3; ++q)
      {
        db[q] = (keep == 0.0 ? 0.0 : keep * db[q]) + scale * j[q];
      }
      if (zp)
      {
        double* zb = zp + 3 * static_cast<std::size_t>(b);
        zb[0] += db[0];
        zb[1] += db[1];
        zb[2] += db[2];
      }
    }
  };
  ParallelFor(0, this->Blocks.NumberOfBlocks(), this->Blocks.IsThreaded() ? 2 : 1, blocks);
}

//------------------------------------------------------------------------------
void SmoothingLevel::EstimateLargestEigenvalue()
{
  Eigen::VectorXd& x = this->TopEigenvector;
  int iterations = 10;
  if (x.size() != 3 * static_cast<Eigen::Index>(this->Blocks.NumberOfBlocks()))
  {
    Eigen::VectorXd start(this->A->rows());
    for (Eigen::Index i = 0; i < start.size(); ++i)
    {
      // Deterministic and rough (all frequencies present), so the iteration finds the top.
      start[i] =
        static_cast<double>((static_cast<unsigned long long>(i) * 2654435761ULL) % 1000ULL) /
          1000.0 -
        0.5;
    }
    this->Blocks.Pad(start, x);
    iterations = 30;
  }
  double lambda = 0.0;
  Eigen::VectorXd y(x.size()), z(x.size());
  for (int k = 0; k < iterations; ++k)
  {
    y.setZero();
    this->Blocks.SubtractProduct(-x, y);
    this->JacobiUpdate(y, 0.0, 1.0, z, nullptr);
    lambda = z.norm() / x.norm();
    x = z / z.norm();
  }
  this->LargestEigenvalue = lambda;
}

//------------------------------------------------------------------------------
void SmoothingLevel::Smooth(const Eigen::VectorXd& r, Eigen::VectorXd& z) const
{
  const double upper = 1.2 * this->LargestEigenvalue, lower = upper / ChebyshevRange;
  const double theta = 0.5 * (upper + lower), delta = 0.5 * (upper - lower), sigma = theta / delta;
  double rhoOld = 1.0 / sigma;
  Eigen::VectorXd& d = this->Direction;
  d.resize(r.size());
  this->JacobiUpdate(r, 0.0, 1.0 / theta, d, &z);
  Eigen::VectorXd& residual = this->SmootherResidual;
  residual = r;
  for (int k = 1; k < ChebyshevDegree; ++k)
  {
    this->Blocks.SubtractProduct(d, residual);
    const double rho = 1.0 / (2.0 * sigma - rhoOld);
    this->JacobiUpdate(residual, rho * rhoOld, 2.0 * rho / delta, d, &z);
    rhoOld = rho;
  }
}

//------------------------------------------------------------------------------
bool MultilevelPreconditioner::SetMatrix(const SparseMatrixType& matrix)
{
  this->Levels[0].SetMatrix(matrix);
  if (this->RefreshCoarse)
  {
    const Clock::time_point t0 = Clock::now();
    for (std::size_t k = 1; k < this->Levels.size(); ++k)
    {
      this->Levels[k].Galerkin = this->Levels[k - 1].CoarseMatrix();
      this->Levels[k].SetMatrix(this->Levels[k].Galerkin);
    }
    this->CoarsestMatrix = this->Levels.back().CoarseMatrix();
    if (!this->Coarse.isAnalyzed())
    {
      this->Coarse.analyzePattern(this->CoarsestMatrix);
    }
    const bool ok = this->Coarse.factorize(this->CoarsestMatrix);
    ++this->Factorizations;
    this->FactorizationSeconds += SecondsSince(t0);
    this->RefreshCoarse = false;
    return ok;
  }
  return this->Coarse.isFactorized();
}

//------------------------------------------------------------------------------
void MultilevelPreconditioner::Cycle(
  std::size_t k, const Eigen::VectorXd& r, Eigen::VectorXd& z) const
{
  if (k == this->Levels.size())
  {
    // The coarsest solve on one BLAS thread whatever its size (SparseCholesky keeps OpenBLAS's
    // threads from 100k rows on, for sheets solved alone): its triangular solves run between
    // the solver's own two-thread products, where OpenBLAS's idle thread would poll for work
    // (the whole colon's coarsest level has 114k rows; Documentation/Performance.md).
    const BlasThreadLimit limit(true);
    z = this->Coarse.solve(r);
    return;
  }
  const SmoothingLevel& level = this->Levels[k];
  Eigen::VectorXd& rp = level.PaddedResidual;
  Eigen::VectorXd& zp = level.PaddedSolution;
  Eigen::VectorXd& t = level.CycleResidual;
  level.Blocks.Pad(r, rp);
  zp.setZero(rp.size());
  level.Smooth(rp, zp);
  t = rp;
  level.Blocks.SubtractProduct(zp, t);
  level.Blocks.Unpad(t, level.Free);
  TransposedProduct(level.Transfer.Prolongation, level.Free, level.CoarseResidual);
  this->Cycle(k + 1, level.CoarseResidual, level.CoarseCorrection);
  TransposedProduct(level.Restriction, level.CoarseCorrection, level.Correction);
  for (Eigen::Index f = 0; f < level.Correction.size(); ++f)
  {
    zp[level.Blocks.PaddedIndex(static_cast<int>(f))] += level.Correction[f];
  }
  t = rp;
  level.Blocks.SubtractProduct(zp, t);
  level.Smooth(t, zp);
  level.Blocks.Unpad(zp, z);
}

//------------------------------------------------------------------------------
void MakeMultilevel(const Problem& P, const MeshCoarsening& coarsening,
  const std::vector<int>& coarseFreeIndex, std::vector<ProlongationLevel>& coarseHierarchy,
  MultilevelPreconditioner& preconditioner)
{
  preconditioner.Levels.resize(1 + coarseHierarchy.size());
  ProlongationLevel& fine = preconditioner.Levels[0].Transfer;
  // A clamp's free dof stands for several vertices: its row is their mean.
  std::vector<int> rowCount(P.NumberOfFree, 0);
  for (int f : P.FreeIndex)
  {
    if (f >= 0)
    {
      ++rowCount[f];
    }
  }
  const int coarseFree = coarseFreeIndex.empty()
    ? 0
    : 1 + *std::max_element(coarseFreeIndex.begin(), coarseFreeIndex.end());
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(9 * static_cast<std::size_t>(P.NumberOfPoints));
  for (int i = 0; i < P.NumberOfPoints; ++i)
  {
    const int host = coarsening.HostTriangle[i];
    const int self = coarsening.FineToCoarse[i];
    if (self < 0 && host < 0)
    {
      continue;
    }
    for (int c = 0; c < 3; ++c)
    {
      const int f = P.FreeIndex[3 * i + c];
      if (f < 0)
      {
        continue;
      }
      const double share = 1.0 / rowCount[f];
      for (int k = 0; k < (self >= 0 ? 1 : 3); ++k)
      {
        const int vertex = self >= 0 ? self : coarsening.Coarse.Triangles(host, k);
        const double weight = self >= 0 ? 1.0 : coarsening.Weights[i][k];
        const int g = coarseFreeIndex[3 * vertex + c];
        if (g >= 0 && weight != 0.0)
        {
          entries.emplace_back(f, g, share * weight);
        }
      }
    }
  }
  fine.Prolongation.resize(P.NumberOfFree, coarseFree);
  fine.Prolongation.setFromTriplets(entries.begin(), entries.end());
  fine.Blocks = VertexDofBlocks(P.FreeIndex, P.NumberOfFree);
  for (std::size_t k = 0; k < coarseHierarchy.size(); ++k)
  {
    preconditioner.Levels[k + 1].Transfer = std::move(coarseHierarchy[k]);
  }
  coarseHierarchy.clear();
  for (SmoothingLevel& level : preconditioner.Levels)
  {
    level.Restriction = level.Transfer.Prolongation.transpose();
  }
}

} // namespace stretch
} // namespace foldremoval
