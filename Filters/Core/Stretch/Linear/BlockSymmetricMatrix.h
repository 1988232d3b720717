/**
 * @file BlockSymmetricMatrix.h
 * @brief Symmetric sparse products on two threads for the stretch's conjugate gradients: a
 * matrix stored in 3x3 blocks, single-precision off the diagonal, for the products y -= A x of
 * the multilevel preconditioner, and y = A x on a scalar lower triangle, VTK-free.
 *
 * Why: a surface stiffness couples vertices of 3 dofs each. In blocks, one row index serves
 * nine values and a fixed-size 3x3 product replaces the per-entry diagonal test of a scalar
 * symmetric product; in single precision a product reads about 4.4 instead of 12 bytes per
 * entry. BenchmarkStretch compares its time with Eigen's double-precision product.
 *
 * The dofs are grouped into blocks of one to three (VertexDofBlocks: a vertex's free dofs);
 * vectors are padded, three entries per block, and the entries of a block that no dof fills
 * stay zero under the product. Only the lower triangle of the scalar matrix is read, in any
 * dof order: each pair of blocks is stored once. The diagonal blocks stay in double precision,
 * so that their inverses (block Jacobi) are those of the matrix itself.
 *
 * Both products run on two threads for large matrices. The (block) columns are split into two
 * halves of about equal work; each half writes only its own rows, and the few entries of the
 * first half whose rows lie in the second (the "deferred" entries, as many as the ordering's
 * bandwidth) are applied after both halves. The split does not depend on the threads, so the
 * result is the same, bit for bit, on one thread or two.
 */
#ifndef FoldRemoval_BlockSymmetricMatrix_h
#define FoldRemoval_BlockSymmetricMatrix_h

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <vector>

namespace foldremoval
{

/// Columns [0, Split) and [Split, n) of a lower-triangular pattern, of about equal work, and the
/// entries of the first part whose rows are >= Split (Deferred, with their columns).
struct ColumnSplit
{
  int Split = 0;
  std::vector<int> Deferred, DeferredColumns;
  bool Threaded = false; ///< large enough for a second thread, and the machine has one
};

/// The split of a pattern with `columns` columns: column j holds rows[start[j] .. start[j+1]),
/// all >= j. `diagonalInColumns`: whether the diagonal is among those entries (else each column
/// also does the work of one diagonal entry).
ColumnSplit SplitColumns(const int* start, const int* rows, int columns, bool diagonalInColumns);

/// y = A x for a symmetric matrix given by its lower triangle (column-major and compressed,
/// rows sorted within each column as Eigen leaves them; each column's diagonal entry included
/// when it is not zero), on two threads when it is large. SetPattern throws
/// std::invalid_argument for any other matrix, Multiply for a matrix of another pattern.
class LowerSymmetricProduct
{
public:
  using Matrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
  /// Takes the pattern (square); Multiply then needs a matrix with this pattern.
  void SetPattern(const Matrix& lower);
  void Multiply(const Matrix& lower, const Eigen::VectorXd& x, Eigen::VectorXd& y) const;
  /// Runs the product on the calling thread only (the result is the same either way).
  void SetSingleThreaded(bool single) { this->SingleThreaded = single; }
  /// Whether Multiply uses a second thread (large matrix, two or more hardware threads).
  bool IsThreaded() const { return this->Columns.Threaded && !this->SingleThreaded; }
  /// Entries applied after the two halves (see the file note).
  int NumberOfDeferredEntries() const { return static_cast<int>(this->Columns.Deferred.size()); }

private:
  ColumnSplit Columns;
  Eigen::Index NonZeros = -1;
  bool SingleThreaded = false;
};

/// The block (0..NumberOfBlocks-1) and slot (0..2) of every dof.
struct DofBlocks
{
  std::vector<int> Block, Slot;
  int NumberOfBlocks = 0;
};

/// Blocks of a mesh's free dofs: a vertex's three dofs when all are free and numbered
/// consecutively, every other free dof alone. freeIndex: per mesh dof (3 per vertex, x y z), its
/// free dof in [0, numberOfFree) or -1; several mesh dofs may share one free dof (a clamp; it
/// joins a vertex's block when numbered just before that vertex's y and z). Throws
/// std::invalid_argument for an index outside [-1, numberOfFree).
DofBlocks VertexDofBlocks(const std::vector<int>& freeIndex, int numberOfFree);

class BlockSymmetricMatrix
{
public:
  using Matrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

  /// Takes the pattern of the lower triangle `lower` (square, column-major) and the dofs'
  /// blocks (no two dofs in one block and slot). The values are zero until SetValues.
  void SetPattern(const Matrix& lower, const DofBlocks& blocks);
  /// Copies the values of a matrix with the pattern given to SetPattern.
  void SetValues(const Matrix& lower);

  /// y -= A x on padded vectors (size 3 x NumberOfBlocks()).
  void SubtractProduct(const Eigen::VectorXd& x, Eigen::VectorXd& y) const;
  /// Runs the product on the calling thread only (the result is the same either way).
  void SetSingleThreaded(bool single) { this->SingleThreaded = single; }
  /// Whether SubtractProduct uses a second thread (large matrix, two or more hardware threads).
  bool IsThreaded() const { return this->Columns.Threaded && !this->SingleThreaded; }
  /// Off-diagonal blocks applied after the two halves (see the file note).
  int NumberOfDeferredBlocks() const { return static_cast<int>(this->Columns.Deferred.size()); }
  /// The inverse of diagonal block b restricted to its filled slots, zero elsewhere.
  Eigen::Matrix3d DiagonalBlockInverse(int b) const;

  int NumberOfBlocks() const { return static_cast<int>(this->ColumnStart.size()) - 1; }
  int NumberOfDofs() const { return static_cast<int>(this->DofPadded.size()); }
  /// Position of dof f in a padded vector.
  int PaddedIndex(int f) const { return this->DofPadded[f]; }
  void Pad(const Eigen::VectorXd& free, Eigen::VectorXd& padded) const;
  void Unpad(const Eigen::VectorXd& padded, Eigen::VectorXd& free) const;

private:
  // Block pair (hi, lo) with hi != lo stored under column lo: row Rows[k], values Off[9k..9k+8]
  // (row-major, rows in block hi, columns in block lo); diagonal blocks full, Diagonal[9b..].
  std::vector<int> ColumnStart;
  std::vector<int> Rows;
  std::vector<float> Off;
  std::vector<double> Diagonal;
  std::vector<int> DofPadded;
  std::vector<unsigned char> FilledSlots; ///< per block: bit s set when slot s holds a dof
  ColumnSplit Columns;                    ///< of the block columns (Off's blocks)
  bool SingleThreaded = false;
  // Per scalar entry of the pattern: >= 0, its place in Off; < 0, -1 - its place in Diagonal.
  std::vector<int> EntrySlot;
};

} // namespace foldremoval

#endif
