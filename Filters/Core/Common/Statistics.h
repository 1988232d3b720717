/**
 * @file Statistics.h
 * @brief Small statistics helpers shared by the stages and their tests, VTK-free.
 */
#ifndef FoldRemoval_Statistics_h
#define FoldRemoval_Statistics_h

#include <algorithm>
#include <cmath>
#include <vector>

namespace foldremoval
{

/// Standard normal cumulative distribution function, Phi(x).
inline double NormalCdf(double x)
{
  return 0.5 * std::erfc(-x / std::sqrt(2.0));
}

/// The upper median (element size / 2 of the sorted values); 0 for no values.
inline double Median(std::vector<double> values)
{
  if (values.empty())
  {
    return 0.0;
  }
  const std::size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  return values[mid];
}

} // namespace foldremoval

#endif
