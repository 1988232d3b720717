/**
 * @file StretchMultilevel.h
 * @brief Internal to the stretch: the multilevel preconditioner of a fine level's stiffness
 * for conjugate gradients, a symmetric V-cycle over the coarser simulation levels, VTK-free.
 *
 * On each level: Chebyshev smoothing (degree 3 in D^-1 A over [lambda_max / 30,
 * 1.2 lambda_max], D the 3x3 point blocks of A), a coarse correction with the Galerkin matrix
 * P^T A P (P: linear interpolation from the coarser level's free dofs), the same smoothing
 * again; the coarsest Galerkin matrix is solved with CHOLMOD. The smoothing products use the
 * matrix in 3x3 point blocks, single precision off the diagonal (BlockSymmetricMatrix.h). The
 * Galerkin matrices are recomputed, and the coarsest refactorized, only after a solve that
 * needed many iterations. See Documentation/Design/Stretch.md, "Linear solves".
 *
 * @sa StretchNewton.h, MeshCoarsening.h, BlockSymmetricMatrix.h
 */
#ifndef FoldRemoval_StretchMultilevel_h
#define FoldRemoval_StretchMultilevel_h

#include "BlockSymmetricMatrix.h"
#include "SparseCholesky.h"
#include "StretchProblem.h"

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace foldremoval
{
struct MeshCoarsening;

namespace stretch
{

/// The prolongation of one level of the multilevel preconditioner from the next coarser level,
/// and the level's smoother blocks; a level passes its list on to the next finer one.
struct ProlongationLevel
{
  SparseMatrixType Prolongation; ///< this level's free dofs x the next coarser level's
  DofBlocks Blocks;              ///< of this level's free dofs, for the smoother
};

/// One smoothing level of the multilevel preconditioner: its matrix (the stiffness on the
/// finest level, a Galerkin product below), Chebyshev smoothing with 3x3 block Jacobi, and the
/// prolongation from the next coarser level. The products use the matrix in 3x3 blocks rounded
/// to single precision (BlockSymmetricMatrix), on padded vectors (three entries per block).
/// The block inverses are single precision too, and each Chebyshev update is one pass over the
/// blocks (on two threads where the products are), as the whole smoother is bound by memory
/// traffic.
struct SmoothingLevel
{
  ProlongationLevel Transfer;
  SparseMatrixType Restriction;        ///< the prolongation's transpose
  SparseMatrixType Galerkin;           ///< lower triangle, below the finest level
  const SparseMatrixType* A = nullptr; ///< the level's matrix (lower triangle)
  BlockSymmetricMatrix Blocks;         ///< A in blocks, single precision
  std::vector<float> BlockInverse;     ///< of A's diagonal blocks, 9 per block; zero where padded
  double LargestEigenvalue = 0.0;
  Eigen::VectorXd TopEigenvector;
  // Work vectors, kept so that no cycle allocates them again.
  mutable Eigen::VectorXd Direction, SmootherResidual, CycleResidual, PaddedResidual,
    PaddedSolution, Free;
  mutable Eigen::VectorXd CoarseResidual, CoarseCorrection, Correction;

  static constexpr int ChebyshevDegree = 3;
  static constexpr double ChebyshevRange = 30.0;

  /// Takes the level's matrix (kept by pointer): its blocks, block inverses and eigenvalue.
  void SetMatrix(const SparseMatrixType& matrix);

  /// The next coarser level's Galerkin matrix P^T A P (lower triangle). With A = L + L^T - D, L
  /// the lower triangle and D the diagonal, it is M + M^T - P^T D P with M = P^T L P: the
  /// products run on half of A's entries, and neither the whole A nor a copy of L is formed.
  SparseMatrixType CoarseMatrix() const;

  /// d = keep d + scale D^-1 r, then z += d when z is given (padded vectors; keep == 0 sets d
  /// without reading it).
  void JacobiUpdate(const Eigen::VectorXd& r, double keep, double scale, Eigen::VectorXd& d,
    Eigen::VectorXd* z) const;

  /// Power iteration for the largest eigenvalue of D^-1 A: 30 iterations from a rough start,
  /// then (the next Newton iterations' matrices differ little) 10 from the last eigenvector.
  void EstimateLargestEigenvalue();

  /// z += Chebyshev smoothing of the residual r (padded vectors).
  void Smooth(const Eigen::VectorXd& r, Eigen::VectorXd& z) const;
};

/// The V-cycle over the smoothing levels and the coarsest factorization (see the file note).
struct MultilevelPreconditioner
{
  std::vector<SmoothingLevel> Levels; ///< [0]: the fine level
  SparseMatrixType CoarsestMatrix;
  SparseCholesky Coarse;
  bool RefreshCoarse = true;
  int Factorizations = 0;
  double FactorizationSeconds = 0.0;

  /// CG iterations after which the next solve recomputes the coarse matrices.
  static constexpr int RefreshAfterIterations = 50;

  /// Prepares the smoothers for the matrix (and the coarse levels when due); false when the
  /// coarsest Galerkin matrix is not positive definite.
  bool SetMatrix(const SparseMatrixType& matrix);

  /// z = one V-cycle from level k on the residual r (free dofs of level k).
  void Cycle(std::size_t k, const Eigen::VectorXd& r, Eigen::VectorXd& z) const;

  void operator()(const Eigen::VectorXd& r, Eigen::VectorXd& z) const { this->Cycle(0, r, z); }
};

/// The multilevel preconditioner of P's stiffness: this level over the coarser level (its free
/// dof numbering coarseFreeIndex, its points those of coarsening.Coarse), then the coarser
/// level's own preconditioner levels, which are moved out of coarseHierarchy.
void MakeMultilevel(const Problem& P, const MeshCoarsening& coarsening,
  const std::vector<int>& coarseFreeIndex, std::vector<ProlongationLevel>& coarseHierarchy,
  MultilevelPreconditioner& preconditioner);

} // namespace stretch
} // namespace foldremoval

#endif
