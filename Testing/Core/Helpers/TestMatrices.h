/**
 * @file TestMatrices.h
 * @brief Small sparse test matrices shared by the linear-solver unit tests.
 */
#ifndef FoldRemoval_Testing_TestMatrices_h
#define FoldRemoval_Testing_TestMatrices_h

#include <Eigen/SparseCore>

#include <vector>

namespace foldremoval
{
namespace testmatrices
{

/// The 1-D Laplacian plus a diagonal shift, tridiagonal (SPD for shift > -2 + 2 cos(pi / (n + 1))).
inline Eigen::SparseMatrix<double, Eigen::ColMajor, int> Laplacian(int n, double shift)
{
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i)
  {
    t.emplace_back(i, i, 2.0 + shift);
    if (i + 1 < n)
    {
      t.emplace_back(i + 1, i, -1.0);
      t.emplace_back(i, i + 1, -1.0);
    }
  }
  Eigen::SparseMatrix<double, Eigen::ColMajor, int> A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  return A;
}

} // namespace testmatrices
} // namespace foldremoval

#endif
