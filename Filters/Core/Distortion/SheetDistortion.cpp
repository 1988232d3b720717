#include "SheetDistortion.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace foldremoval
{
namespace
{

/// The triangle (a, b, c) in an orthonormal basis of its own plane, first axis along b - a:
/// the upper triangular 2x2 matrix whose columns are b - a and c - a. Its determinant (>= 0)
/// is twice the area. When b = a the first axis is along c - a.
Eigen::Matrix2d InPlaneEdges(
  const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c)
{
  const Eigen::Vector3d e1 = b - a, e2 = c - a;
  Eigen::Matrix2d m = Eigen::Matrix2d::Zero();
  const double l1 = e1.norm();
  if (l1 > 0.0)
  {
    const Eigen::Vector3d u = e1 / l1;
    m(0, 0) = l1;
    m(0, 1) = e2.dot(u);
    m(1, 1) = e2.cross(u).norm();
  }
  else
  {
    m(0, 1) = e2.norm();
  }
  return m;
}

/// Singular values s1 >= s2 >= 0 of a 2x2 matrix, in closed form (no cancellation for s1).
void SingularValues2(const Eigen::Matrix2d& j, double& s1, double& s2)
{
  const double e = 0.5 * (j(0, 0) + j(1, 1)), f = 0.5 * (j(0, 0) - j(1, 1));
  const double g = 0.5 * (j(1, 0) + j(0, 1)), h = 0.5 * (j(1, 0) - j(0, 1));
  const double q = std::hypot(e, h), r = std::hypot(f, g);
  s1 = q + r;
  s2 = std::abs(q - r);
}

std::string DescribeIndex(Eigen::Index t, int corner, int value)
{
  std::ostringstream msg;
  msg << "triangle " << t << " corner " << corner << " is point " << value;
  return msg.str();
}

void Validate(
  const PointMatrix& original, const PointMatrix& sheet, const TriangleMatrix& triangles)
{
  if (original.rows() != sheet.rows())
  {
    std::ostringstream msg;
    msg << "The sheet has " << sheet.rows() << " points but " << original.rows()
        << " original coordinates; give the OriginalCoordinates of exactly the sheet's points "
           "(the array Colon Flatten writes, kept by Quasistatic Stretch).";
    throw std::invalid_argument(msg.str());
  }
  if (triangles.rows() == 0)
  {
    throw std::invalid_argument("The sheet has no triangles; connect a flattened or stretched "
                                "sheet (Colon Flatten, Quasistatic Stretch).");
  }
  for (Eigen::Index t = 0; t < triangles.rows(); ++t)
  {
    for (int k = 0; k < 3; ++k)
    {
      const int v = triangles(t, k);
      if (v < 0 || v >= sheet.rows())
      {
        throw std::invalid_argument("Sheet distortion: " + DescribeIndex(t, k, v) +
          ", out of range; the triangles must index the sheet's points.");
      }
    }
  }
  for (Eigen::Index v = 0; v < sheet.rows(); ++v)
  {
    if (!original.row(v).allFinite() || !sheet.row(v).allFinite())
    {
      std::ostringstream msg;
      msg << "Point " << v << " has a non-finite "
          << (sheet.row(v).allFinite() ? "original " : "sheet ")
          << "coordinate; remove NaN or infinite points before measuring the distortion.";
      throw std::invalid_argument(msg.str());
    }
  }
}

} // namespace

bool TriangleMapSingularValues(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
  const Eigen::Vector3d& c, const Eigen::Vector3d& p, const Eigen::Vector3d& q,
  const Eigen::Vector3d& r, double& s1, double& s2)
{
  const Eigen::Matrix2d source = InPlaneEdges(a, b, c);
  if (!(source(0, 0) > 0.0 && source(1, 1) > 0.0))
  {
    s1 = s2 = 0.0;
    return false;
  }
  const Eigen::Matrix2d target = InPlaneEdges(p, q, r);
  // source is upper triangular: its inverse in closed form.
  Eigen::Matrix2d inverse;
  inverse << 1.0 / source(0, 0), -source(0, 1) / (source(0, 0) * source(1, 1)), 0.0,
    1.0 / source(1, 1);
  SingularValues2(target * inverse, s1, s2);
  return true;
}

DistortionSummary SummarizeWeighted(const Eigen::VectorXd& values, const Eigen::VectorXd& weights)
{
  std::vector<std::pair<double, double>> entries;
  entries.reserve(static_cast<std::size_t>(values.size()));
  double total = 0.0, weighted = 0.0;
  for (Eigen::Index i = 0; i < values.size(); ++i)
  {
    if (weights[i] > 0.0)
    {
      entries.emplace_back(values[i], weights[i]);
      total += weights[i];
      weighted += weights[i] * values[i];
    }
  }
  DistortionSummary summary;
  if (entries.empty())
  {
    return summary;
  }
  std::sort(entries.begin(), entries.end());
  auto quantile = [&](double q)
  {
    const double target = q * total;
    double cumulative = 0.0;
    for (const auto& entry : entries)
    {
      cumulative += entry.second;
      if (cumulative >= target)
      {
        return entry.first;
      }
    }
    return entries.back().first;
  };
  summary.Minimum = entries.front().first;
  summary.Maximum = entries.back().first;
  summary.Percentile5 = quantile(0.05);
  summary.Median = quantile(0.5);
  summary.Percentile95 = quantile(0.95);
  summary.Mean = weighted / total;
  return summary;
}

SheetDistortionResult ComputeSheetDistortion(const PointMatrix& original, const PointMatrix& sheet,
  const TriangleMatrix& triangles, const SheetDistortionOptions& options)
{
  Validate(original, sheet, triangles);
  const Eigen::Index nt = triangles.rows(), np = sheet.rows();
  const double cap = std::max(options.MaximumAngleDistortion, 1.0);

  // 3-D areas, and the degenerate threshold from their mean.
  Eigen::VectorXd area3(nt), areaSheet(nt);
  for (Eigen::Index t = 0; t < nt; ++t)
  {
    const Eigen::Vector3d a = original.row(triangles(t, 0)), b = original.row(triangles(t, 1)),
                          c = original.row(triangles(t, 2));
    const Eigen::Vector3d p = sheet.row(triangles(t, 0)), q = sheet.row(triangles(t, 1)),
                          r = sheet.row(triangles(t, 2));
    area3[t] = 0.5 * (b - a).cross(c - a).norm();
    areaSheet[t] = 0.5 * (q - p).cross(r - p).norm();
  }
  const double threshold = std::max(options.DegenerateAreaFraction, 0.0) * area3.mean();

  SheetDistortionResult result;
  result.AreaRatio.setOnes(nt);
  result.AngleDistortion.setOnes(nt);
  result.ConformalEnergy.setOnes(nt);
  result.Degenerate.assign(static_cast<std::size_t>(nt), 0);
  Eigen::VectorXd weight = Eigen::VectorXd::Zero(nt);
  for (Eigen::Index t = 0; t < nt; ++t)
  {
    double s1 = 0.0, s2 = 0.0;
    if (!(area3[t] > threshold) ||
      !TriangleMapSingularValues(original.row(triangles(t, 0)), original.row(triangles(t, 1)),
        original.row(triangles(t, 2)), sheet.row(triangles(t, 0)), sheet.row(triangles(t, 1)),
        sheet.row(triangles(t, 2)), s1, s2))
    {
      result.Degenerate[static_cast<std::size_t>(t)] = 1;
      ++result.DegenerateTriangles;
      continue;
    }
    weight[t] = area3[t];
    // The ratio of the areas themselves (s1 s2 up to rounding).
    result.AreaRatio[t] = areaSheet[t] / area3[t];
    if (s2 * cap > s1)
    {
      result.AngleDistortion[t] = s1 / s2;
      result.ConformalEnergy[t] = 0.5 * (s1 / s2 + s2 / s1);
    }
    else
    {
      result.AngleDistortion[t] = cap;
      result.ConformalEnergy[t] = cap;
      if (!(areaSheet[t] > 0.0) || result.AreaRatio[t] < options.DegenerateAreaFraction)
      {
        ++result.CollapsedTriangles;
      }
    }
    result.SurfaceArea += area3[t];
    result.SheetArea += areaSheet[t];
  }
  if (result.DegenerateTriangles == nt)
  {
    throw std::invalid_argument("Every triangle of the sheet has zero area in its original "
                                "coordinates; the OriginalCoordinates do not describe a surface "
                                "(connect a sheet made by Colon Flatten).");
  }

  // Per-point area-weighted means over the non-degenerate triangles.
  Eigen::VectorXd pointWeight = Eigen::VectorXd::Zero(np);
  result.PointAreaRatio.setZero(np);
  result.PointAngleDistortion.setZero(np);
  for (Eigen::Index t = 0; t < nt; ++t)
  {
    for (int k = 0; k < 3; ++k)
    {
      const int v = triangles(t, k);
      pointWeight[v] += weight[t];
      result.PointAreaRatio[v] += weight[t] * result.AreaRatio[t];
      result.PointAngleDistortion[v] += weight[t] * result.AngleDistortion[t];
    }
  }
  for (Eigen::Index v = 0; v < np; ++v)
  {
    if (pointWeight[v] > 0.0)
    {
      result.PointAreaRatio[v] /= pointWeight[v];
      result.PointAngleDistortion[v] /= pointWeight[v];
    }
    else
    {
      result.PointAreaRatio[v] = 1.0;
      result.PointAngleDistortion[v] = 1.0;
    }
  }
  // Degenerate triangles: the mean of their corners' averages.
  for (Eigen::Index t = 0; t < nt; ++t)
  {
    if (result.Degenerate[static_cast<std::size_t>(t)])
    {
      double area = 0.0, angle = 0.0;
      for (int k = 0; k < 3; ++k)
      {
        area += result.PointAreaRatio[triangles(t, k)] / 3.0;
        angle += result.PointAngleDistortion[triangles(t, k)] / 3.0;
      }
      result.AreaRatio[t] = area;
      result.AngleDistortion[t] = angle;
      result.ConformalEnergy[t] = 0.5 * (angle + 1.0 / angle);
    }
  }

  result.AreaRatioSummary = SummarizeWeighted(result.AreaRatio, weight);
  result.AngleDistortionSummary = SummarizeWeighted(result.AngleDistortion, weight);
  double outside = 0.0, above = 0.0;
  for (Eigen::Index t = 0; t < nt; ++t)
  {
    if (result.AreaRatio[t] < options.LowerAreaRatio ||
      result.AreaRatio[t] > options.UpperAreaRatio)
    {
      outside += weight[t];
    }
    if (result.AngleDistortion[t] > options.UpperAngleDistortion)
    {
      above += weight[t];
    }
  }
  result.AreaOutsideFraction = outside / result.SurfaceArea;
  result.AngleAboveFraction = above / result.SurfaceArea;
  return result;
}

} // namespace foldremoval
