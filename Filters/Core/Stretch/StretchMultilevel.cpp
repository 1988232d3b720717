#include "StretchMultilevel.h"

#include "MeshCoarsening.h"
#include "ParallelFor.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/QR>

#include <algorithm>
#include <array>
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
void SmoothingLevel::SmoothProlongation()
{
  if (this->Tentative.size() == 0)
  {
    return;
  }
  // P = (I - omega D^-1 A) T, D the 3x3 point blocks of A, omega = 4 / (3 lambda_max(D^-1 A)).
  SparseMatrixType half = *this->A;
  for (Eigen::Index j = 0; j < half.outerSize(); ++j)
  {
    for (SparseMatrixType::InnerIterator it(half, j); it; ++it)
    {
      if (it.row() == j)
      {
        it.valueRef() *= 0.5;
      }
    }
  }
  const SparseMatrixType full = half + SparseMatrixType(half.transpose());
  const DofBlocks& blocks = this->Transfer.Blocks;
  const int dofs = static_cast<int>(blocks.Block.size());
  std::vector<std::array<int, 3>> members(
    blocks.NumberOfBlocks, std::array<int, 3>{ { -1, -1, -1 } });
  for (int f = 0; f < dofs; ++f)
  {
    members[blocks.Block[f]][blocks.Slot[f]] = f;
  }
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(9 * static_cast<std::size_t>(blocks.NumberOfBlocks));
  for (int b = 0; b < blocks.NumberOfBlocks; ++b)
  {
    const Eigen::Matrix3d inverse = this->Blocks.DiagonalBlockInverse(b);
    for (int p = 0; p < 3; ++p)
    {
      for (int q = 0; q < 3; ++q)
      {
        if (members[b][p] >= 0 && members[b][q] >= 0 && inverse(p, q) != 0.0)
        {
          entries.emplace_back(members[b][p], members[b][q], inverse(p, q));
        }
      }
    }
  }
  SparseMatrixType blockInverse(dofs, dofs);
  blockInverse.setFromTriplets(entries.begin(), entries.end());
  const double omega = 4.0 / (3.0 * this->LargestEigenvalue);
  const SparseMatrixType correction = blockInverse * (full * this->Tentative);
  this->Transfer.Prolongation = this->Tentative - omega * correction;
  this->Transfer.Prolongation.prune(0.0);
  this->Restriction = this->Transfer.Prolongation.transpose();
}

//------------------------------------------------------------------------------
SparseMatrixType SmoothingLevel::CoarseMatrix() const
{
  SparseMatrixType half = *this->A;
  for (Eigen::Index j = 0; j < half.outerSize(); ++j)
  {
    for (SparseMatrixType::InnerIterator it(half, j); it; ++it)
    {
      if (it.row() == j)
      {
        it.valueRef() *= 0.5;
      }
    }
  }
  const SparseMatrixType m = this->Restriction * (half * this->Transfer.Prolongation);
  const SparseMatrixType sum = m + SparseMatrixType(m.transpose());
  return sum.triangularView<Eigen::Lower>();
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
      this->Levels[k - 1].SmoothProlongation();
      this->Levels[k].Galerkin = this->Levels[k - 1].CoarseMatrix();
      this->Levels[k].SetMatrix(this->Levels[k].Galerkin);
    }
    this->Levels.back().SmoothProlongation();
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
  level.CoarseResidual.noalias() = level.Restriction * level.Free;
  this->Cycle(k + 1, level.CoarseResidual, level.CoarseCorrection);
  level.Correction.noalias() = level.Transfer.Prolongation * level.CoarseCorrection;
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
namespace
{
/// The cross-product matrix: Cross(v) y = v x y.
Eigen::Matrix3d Cross(const Eigen::Vector3d& v)
{
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

/// The 3x3 blocks d(position)/d(x_k) of a fine point carried rigidly by its host triangle:
/// position = sum_k w_k x_k + a e1 + b e2 + c n, with the rest offset (a, b, c) in the frame of
/// the host's edges e1 = x1 - x0, e2 = x2 - x0 and unit normal n, linearised at the rest state.
/// A rigid motion of the host's points moves the fine point rigidly with them.
std::array<Eigen::Matrix3d, 3> TurningWeights(const Eigen::Vector3d& fine,
  const std::array<Eigen::Vector3d, 3>& x, const Eigen::Vector3d& weights)
{
  const Eigen::Vector3d e1 = x[1] - x[0], e2 = x[2] - x[0], m = e1.cross(e2);
  std::array<Eigen::Matrix3d, 3> blocks;
  for (int k = 0; k < 3; ++k)
  {
    blocks[k] = weights[k] * Eigen::Matrix3d::Identity();
  }
  const double twiceArea = m.norm();
  if (!(twiceArea > 0.0))
  {
    return blocks;
  }
  const Eigen::Vector3d n = m / twiceArea;
  Eigen::Matrix3d frame;
  frame << e1, e2, n;
  const Eigen::Vector3d offset =
    frame.fullPivLu().solve(fine - weights[0] * x[0] - weights[1] * x[1] - weights[2] * x[2]);
  const Eigen::Matrix3d q =
    (Eigen::Matrix3d::Identity() - n * n.transpose()) * (offset[2] / twiceArea);
  blocks[0] += -(offset[0] + offset[1]) * Eigen::Matrix3d::Identity() + q * (Cross(e2) - Cross(e1));
  blocks[1] += offset[0] * Eigen::Matrix3d::Identity() - q * Cross(e2);
  blocks[2] += offset[1] * Eigen::Matrix3d::Identity() + q * Cross(e1);
  return blocks;
}
} // namespace

//------------------------------------------------------------------------------
SparseMatrixType CoarseInterpolation(const std::vector<int>& fineFreeIndex, int fineFree,
  const MeshCoarsening& coarsening, const std::vector<int>& coarseFreeIndex, int coarseFree,
  const PointMatrix* finePoints)
{
  // A clamp's free dof stands for several vertices: its row is their mean.
  std::vector<int> rowCount(fineFree, 0);
  for (int f : fineFreeIndex)
  {
    if (f >= 0)
    {
      ++rowCount[f];
    }
  }
  const int points = static_cast<int>(coarsening.FineToCoarse.size());
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve((finePoints ? 27 : 9) * static_cast<std::size_t>(points));
  for (int i = 0; i < points; ++i)
  {
    const int host = coarsening.HostTriangle[i];
    const int self = coarsening.FineToCoarse[i];
    if (self < 0 && host < 0)
    {
      continue;
    }
    std::array<int, 3> vertices = { self, -1, -1 };
    std::array<Eigen::Matrix3d, 3> blocks;
    blocks[0] = Eigen::Matrix3d::Identity();
    const int hostVertices = self >= 0 ? 1 : 3;
    if (self < 0)
    {
      std::array<Eigen::Vector3d, 3> x;
      for (int k = 0; k < 3; ++k)
      {
        vertices[k] = coarsening.Coarse.Triangles(host, k);
        x[k] = coarsening.Coarse.Points.row(vertices[k]).transpose();
        blocks[k] = coarsening.Weights[i][k] * Eigen::Matrix3d::Identity();
      }
      if (finePoints)
      {
        blocks = TurningWeights(finePoints->row(i).transpose(), x, coarsening.Weights[i]);
      }
    }
    for (int c = 0; c < 3; ++c)
    {
      const int f = fineFreeIndex[3 * i + c];
      if (f < 0)
      {
        continue;
      }
      const double share = 1.0 / rowCount[f];
      for (int k = 0; k < hostVertices; ++k)
      {
        for (int d = 0; d < 3; ++d)
        {
          const int g = coarseFreeIndex[3 * vertices[k] + d];
          const double weight = blocks[k](c, d);
          if (g >= 0 && weight != 0.0)
          {
            entries.emplace_back(f, g, share * weight);
          }
        }
      }
    }
  }
  SparseMatrixType interpolation(fineFree, coarseFree);
  interpolation.setFromTriplets(entries.begin(), entries.end());
  return interpolation;
} // CoarseInterpolation

//------------------------------------------------------------------------------
std::vector<int> PreconditioningFreeIndex(
  const std::vector<int>& fineFreeIndex, const MeshCoarsening& coarsening, int& numberOfFree)
{
  int fineFree = 0;
  for (int f : fineFreeIndex)
  {
    fineFree = std::max(fineFree, f + 1);
  }
  std::vector<int> rowCount(fineFree, 0);
  for (int f : fineFreeIndex)
  {
    if (f >= 0)
    {
      ++rowCount[f];
    }
  }
  // A coarse point's dof follows its fine point's: constrained stays constrained, a shared
  // (clamp) dof is shared by every coarse point on it. Otherwise two coarse points of a clamp
  // whose neighbours all lie in the clamp would have the same column, and the Galerkin matrix
  // would be singular.
  std::vector<int> sharedIndex(fineFree, -1);
  std::vector<int> freeIndex(3 * static_cast<std::size_t>(coarsening.Coarse.NumberOfPoints()), -1);
  numberOfFree = 0;
  for (std::size_t v = 0; v < coarsening.CoarseToFine.size(); ++v)
  {
    for (int c = 0; c < 3; ++c)
    {
      const int f = fineFreeIndex[3 * static_cast<std::size_t>(coarsening.CoarseToFine[v]) + c];
      if (f < 0)
      {
        continue;
      }
      int& index = rowCount[f] > 1 ? sharedIndex[f] : freeIndex[3 * v + c];
      if (index < 0)
      {
        index = numberOfFree++;
      }
      freeIndex[3 * v + c] = index;
    }
  }
  return freeIndex;
} // PreconditioningFreeIndex

//------------------------------------------------------------------------------
void MakeMultilevel(const Problem& P, const MeshCoarsening& coarsening,
  const std::vector<int>& coarseFreeIndex, std::vector<ProlongationLevel>& coarseHierarchy,
  MultilevelPreconditioner& preconditioner)
{
  preconditioner.Levels.resize(1 + coarseHierarchy.size());
  ProlongationLevel& fine = preconditioner.Levels[0].Transfer;
  const int coarseFree = coarseFreeIndex.empty()
    ? 0
    : 1 + *std::max_element(coarseFreeIndex.begin(), coarseFreeIndex.end());
  fine.Prolongation = CoarseInterpolation(
    P.FreeIndex, P.NumberOfFree, coarsening, coarseFreeIndex, coarseFree, nullptr);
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

//------------------------------------------------------------------------------
namespace
{
/// The aggregate of every point of a coarsening's fine mesh: its coarse point when kept, else
/// the vertex of its host triangle with the largest weight (-1 for points of no triangle).
std::vector<int> Aggregates(const MeshCoarsening& coarsening)
{
  std::vector<int> aggregate(coarsening.FineToCoarse.size(), -1);
  for (std::size_t i = 0; i < aggregate.size(); ++i)
  {
    const int host = coarsening.HostTriangle[i];
    if (coarsening.FineToCoarse[i] >= 0)
    {
      aggregate[i] = coarsening.FineToCoarse[i];
    }
    else if (host >= 0)
    {
      int k = 0;
      coarsening.Weights[i].maxCoeff(&k);
      aggregate[i] = coarsening.Coarse.Triangles(host, k);
    }
  }
  return aggregate;
}

/// The coefficients (t, w) of a rigid motion about an aggregate's centre c_A mapped to those
/// about a node's centre c_n = c_A + d.
Eigen::Matrix<double, 6, 6> ShiftRigidModes(const Eigen::Vector3d& d)
{
  // A mode (t, w) about c_A moves a point at c_n + r by t + w x (c_n - c_A) + w x r: about c_n
  // its translation is t - [d]x w with d = c_n - c_A.
  Eigen::Matrix<double, 6, 6> shift = Eigen::Matrix<double, 6, 6>::Identity();
  shift.topRightCorner<3, 3>() = -Cross(d);
  return shift;
}
} // namespace

//------------------------------------------------------------------------------
void MakeAggregationHierarchy(const std::vector<int>& freeIndex, int numberOfFree,
  const PointMatrix& restPoints, MeshCoarsening coarsening, int minimumPoints, int coarseningFactor,
  MultilevelPreconditioner& preconditioner, double& coarseningSeconds)
{
  preconditioner.Levels.clear();
  // Per dof of the current level: its node, and the values of the six rigid modes about the
  // node's centre (the near null space of the stiffness).
  const int fineFree = numberOfFree;
  std::vector<int> node(fineFree, -1);
  std::vector<Eigen::Matrix<double, 1, 6>> modes(fineFree, Eigen::Matrix<double, 1, 6>::Zero());
  std::vector<int> count(fineFree, 0);
  const int points = static_cast<int>(restPoints.rows());
  for (int i = 0; i < points; ++i)
  {
    for (int c = 0; c < 3; ++c)
    {
      const int f = freeIndex[3 * static_cast<std::size_t>(i) + c];
      if (f >= 0 && node[f] < 0)
      {
        node[f] = i;
      }
    }
  }
  // A clamp's dof moves with the mean of its points.
  for (int i = 0; i < points; ++i)
  {
    for (int c = 0; c < 3; ++c)
    {
      const int f = freeIndex[3 * static_cast<std::size_t>(i) + c];
      if (f < 0)
      {
        continue;
      }
      const Eigen::Vector3d r = (restPoints.row(i) - restPoints.row(node[f])).transpose();
      Eigen::Matrix<double, 1, 6> row = Eigen::Matrix<double, 1, 6>::Zero();
      row[c] = 1.0;
      row.tail<3>() = -Eigen::RowVector3d::Unit(c) * Cross(r);
      modes[f] += row;
      ++count[f];
    }
  }
  for (int f = 0; f < fineFree; ++f)
  {
    modes[f] /= std::max(1, count[f]);
  }
  PointMatrix centres = restPoints;
  DofBlocks blocks = VertexDofBlocks(freeIndex, numberOfFree);
  int levelFree = numberOfFree;
  for (;;)
  {
    const std::vector<int> aggregateOfNode = Aggregates(coarsening);
    const int aggregates = static_cast<int>(coarsening.Coarse.NumberOfPoints());
    std::vector<std::vector<int>> members(aggregates);
    for (int f = 0; f < levelFree; ++f)
    {
      const int a = node[f] >= 0 ? aggregateOfNode[node[f]] : -1;
      if (a >= 0)
      {
        members[a].push_back(f);
      }
    }
    std::vector<Eigen::Triplet<double>> entries;
    std::vector<int> coarseNode;
    std::vector<Eigen::Matrix<double, 1, 6>> coarseModes;
    DofBlocks coarseBlocks;
    for (int a = 0; a < aggregates; ++a)
    {
      const int m = static_cast<int>(members[a].size());
      if (m == 0)
      {
        continue;
      }
      const Eigen::Vector3d centre = coarsening.Coarse.Points.row(a).transpose();
      Eigen::MatrixXd local(m, 6);
      for (int r = 0; r < m; ++r)
      {
        const int f = members[a][r];
        local.row(r) = modes[f] * ShiftRigidModes(centres.row(node[f]).transpose() - centre);
      }
      const double scale = local.cwiseAbs().maxCoeff();
      Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(local);
      qr.setThreshold(1e-6);
      const int rank = scale > 0.0 ? static_cast<int>(qr.rank()) : 0;
      const Eigen::MatrixXd q = Eigen::MatrixXd(qr.householderQ()).leftCols(rank);
      const Eigen::MatrixXd rFactor = (q.transpose() * local);
      const int base = static_cast<int>(coarseNode.size());
      for (int j = 0; j < rank; ++j)
      {
        for (int r = 0; r < m; ++r)
        {
          if (q(r, j) != 0.0)
          {
            entries.emplace_back(members[a][r], base + j, q(r, j));
          }
        }
        coarseNode.push_back(a);
        coarseModes.push_back(rFactor.row(j));
        coarseBlocks.Block.push_back(coarseBlocks.NumberOfBlocks + j / 3);
        coarseBlocks.Slot.push_back(j % 3);
      }
      coarseBlocks.NumberOfBlocks += (rank + 2) / 3;
    }
    const int coarseFree = static_cast<int>(coarseNode.size());
    preconditioner.Levels.emplace_back();
    SmoothingLevel& level = preconditioner.Levels.back();
    level.Tentative.resize(levelFree, coarseFree);
    level.Tentative.setFromTriplets(entries.begin(), entries.end());
    level.Transfer.Prolongation = level.Tentative;
    level.Transfer.Blocks = blocks;
    level.Restriction = level.Transfer.Prolongation.transpose();
    const Eigen::Index coarsePoints = coarsening.Coarse.NumberOfPoints();
    if (coarsePoints < minimumPoints)
    {
      return;
    }
    const Clock::time_point t0 = Clock::now();
    MeshCoarsening next = CoarsenTriangleMesh(coarsening.Coarse, coarsePoints / coarseningFactor);
    coarseningSeconds += SecondsSince(t0);
    if (next.Coarse.NumberOfPoints() >= coarsePoints / 2)
    {
      return;
    }
    node = std::move(coarseNode);
    modes = std::move(coarseModes);
    blocks = std::move(coarseBlocks);
    levelFree = coarseFree;
    centres = coarsening.Coarse.Points;
    coarsening = std::move(next);
  }
} // MakeAggregationHierarchy

//------------------------------------------------------------------------------
void MakePreconditioningHierarchy(const std::vector<int>& freeIndex, int numberOfFree,
  const PointMatrix& restPoints, MeshCoarsening coarsening, int minimumPoints, int coarseningFactor,
  bool turning, MultilevelPreconditioner& preconditioner, double& coarseningSeconds)
{
  preconditioner.Levels.clear();
  PointMatrix finePoints = restPoints;
  std::vector<int> fineIndex = freeIndex;
  int fineFree = numberOfFree;
  for (;;)
  {
    int coarseFree = 0;
    std::vector<int> coarseIndex = PreconditioningFreeIndex(fineIndex, coarsening, coarseFree);
    preconditioner.Levels.emplace_back();
    SmoothingLevel& level = preconditioner.Levels.back();
    level.Transfer.Prolongation = CoarseInterpolation(
      fineIndex, fineFree, coarsening, coarseIndex, coarseFree, turning ? &finePoints : nullptr);
    level.Transfer.Blocks = VertexDofBlocks(fineIndex, fineFree);
    level.Restriction = level.Transfer.Prolongation.transpose();
    const Eigen::Index points = coarsening.Coarse.NumberOfPoints();
    if (points < minimumPoints)
    {
      return;
    }
    const Clock::time_point t0 = Clock::now();
    MeshCoarsening next = CoarsenTriangleMesh(coarsening.Coarse, points / coarseningFactor);
    coarseningSeconds += SecondsSince(t0);
    if (next.Coarse.NumberOfPoints() >= points / 2)
    {
      return; // the coarsening is stuck: this coarse level is factorized
    }
    fineIndex = std::move(coarseIndex);
    fineFree = coarseFree;
    finePoints = coarsening.Coarse.Points;
    coarsening = std::move(next);
  }
} // MakePreconditioningHierarchy

} // namespace stretch
} // namespace foldremoval
