/**
 * @file GalerkinProduct.h
 * @brief The Galerkin coarse matrix P^T A P of a symmetric sparse matrix given by its lower
 * triangle, formed on several threads, VTK-free.
 *
 * With A = L + L^T - D (L the lower triangle with the diagonal D), P^T A P = M + M^T - P^T D P
 * with M = P^T L P: the products read half of A's entries, and neither the whole A nor a copy
 * of L is formed. M and P^T D P are formed in chunks of P's columns, shared out over the
 * threads; each chunk is Eigen's sparse product of the same operands, whose every column
 * depends only on that column of P, so the result is the same, bit for bit, for any number of
 * chunks and threads (and the same as the unchunked products). A chunk's intermediate L P_c is
 * freed before the thread takes its next chunk, so the peak memory holds a few chunks' worth of
 * L P instead of all of it. The sum and the lower triangle are formed per column, on the
 * threads too.
 */
#ifndef FoldRemoval_GalerkinProduct_h
#define FoldRemoval_GalerkinProduct_h

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace foldremoval
{

using GalerkinMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

/// The lower triangle of P^T A P, A symmetric given by its lower triangle `lower` (square,
/// compressed), P = `prolongation` (lower.rows() x coarse), `restriction` its transpose
/// (compressed). `threads` <= 0: the machine's hardware threads, at most 2; `chunks` <= 0: a
/// number of column chunks chosen from the size. The result does not depend on either.
GalerkinMatrix GalerkinLowerProduct(const GalerkinMatrix& lower, const GalerkinMatrix& prolongation,
  const GalerkinMatrix& restriction, int threads = 0, int chunks = 0);

/// y = B^T x, B compressed: each entry of y is the dot product of a column of B with x, summed
/// in B's row order (the order of Eigen's serial product with B^T stored column-major), on two
/// threads when B has many columns; the same result on one thread or two. The multilevel
/// cycle's transfers: the restriction P^T r from P, the prolongation P e from P^T.
void TransposedProduct(
  const GalerkinMatrix& b, const Eigen::VectorXd& x, Eigen::VectorXd& y, int threads = 0);

} // namespace foldremoval

#endif
