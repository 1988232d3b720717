/**
 * @file CurvatureTestMeshes.h
 * @brief Analytic test surfaces for the curvature and feature-metric tests: icosphere,
 * open cylinder, height fields (half-sine fold and the fold sheet, saddle, spherical-cap polyp),
 * and a hemispherical polyp on a disc meshed as a surface of revolution. All triangles are oriented
 * so their normals point outwards (sphere, cylinder, hemisphere) or towards +z (sheets).
 */
#ifndef FoldRemoval_CurvatureTestMeshes_h
#define FoldRemoval_CurvatureTestMeshes_h

#include "TriangleMesh.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <utility>
#include <vector>

namespace foldremoval
{
namespace testmeshes
{

constexpr double Pi = 3.14159265358979323846;

inline TriangleMesh FromVectors(
  const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3i>& triangles)
{
  TriangleMesh mesh;
  mesh.Points.resize(static_cast<Eigen::Index>(points.size()), 3);
  for (size_t i = 0; i < points.size(); ++i)
  {
    mesh.Points.row(static_cast<Eigen::Index>(i)) = points[i].transpose();
  }
  mesh.Triangles.resize(static_cast<Eigen::Index>(triangles.size()), 3);
  for (size_t t = 0; t < triangles.size(); ++t)
  {
    mesh.Triangles.row(static_cast<Eigen::Index>(t)) = triangles[t].transpose();
  }
  return mesh;
}

/// Swaps two corners of every triangle whose normal disagrees with expected(centroid).
inline void OrientTriangles(
  TriangleMesh& mesh, const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& expected)
{
  for (Eigen::Index t = 0; t < mesh.NumberOfTriangles(); ++t)
  {
    const Eigen::Vector3d a = mesh.Points.row(mesh.Triangles(t, 0)).transpose();
    const Eigen::Vector3d b = mesh.Points.row(mesh.Triangles(t, 1)).transpose();
    const Eigen::Vector3d c = mesh.Points.row(mesh.Triangles(t, 2)).transpose();
    if ((b - a).cross(c - a).dot(expected((a + b + c) / 3.0)) < 0.0)
    {
      std::swap(mesh.Triangles(t, 1), mesh.Triangles(t, 2));
    }
  }
}

inline TriangleMesh FlipTriangles(TriangleMesh mesh)
{
  mesh.Triangles.col(1).swap(mesh.Triangles.col(2));
  return mesh;
}

/// Icosahedron subdivided `levels` times and projected on the sphere; 10 * 4^levels + 2 points.
inline TriangleMesh Icosphere(
  double radius, int levels, const Eigen::Vector3d& centre = Eigen::Vector3d::Zero())
{
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> p = { { -1, g, 0 }, { 1, g, 0 }, { -1, -g, 0 }, { 1, -g, 0 },
    { 0, -1, g }, { 0, 1, g }, { 0, -1, -g }, { 0, 1, -g }, { g, 0, -1 }, { g, 0, 1 },
    { -g, 0, -1 }, { -g, 0, 1 } };
  for (auto& q : p)
  {
    q.normalize();
  }
  std::vector<Eigen::Vector3i> f = { { 0, 11, 5 }, { 0, 5, 1 }, { 0, 1, 7 }, { 0, 7, 10 },
    { 0, 10, 11 }, { 1, 5, 9 }, { 5, 11, 4 }, { 11, 10, 2 }, { 10, 7, 6 }, { 7, 1, 8 }, { 3, 9, 4 },
    { 3, 4, 2 }, { 3, 2, 6 }, { 3, 6, 8 }, { 3, 8, 9 }, { 4, 9, 5 }, { 2, 4, 11 }, { 6, 2, 10 },
    { 8, 6, 7 }, { 9, 8, 1 } };
  for (int level = 0; level < levels; ++level)
  {
    std::map<std::pair<int, int>, int> middle;
    auto mid = [&](int a, int b)
    {
      const std::pair<int, int> key(std::min(a, b), std::max(a, b));
      auto it = middle.find(key);
      if (it != middle.end())
      {
        return it->second;
      }
      p.push_back((p[a] + p[b]).normalized());
      const int id = static_cast<int>(p.size()) - 1;
      middle[key] = id;
      return id;
    };
    std::vector<Eigen::Vector3i> next;
    for (const auto& t : f)
    {
      const int ab = mid(t[0], t[1]), bc = mid(t[1], t[2]), ca = mid(t[2], t[0]);
      next.push_back({ t[0], ab, ca });
      next.push_back({ t[1], bc, ab });
      next.push_back({ t[2], ca, bc });
      next.push_back({ ab, bc, ca });
    }
    f.swap(next);
  }
  for (auto& q : p)
  {
    q = centre + radius * q;
  }
  TriangleMesh mesh = FromVectors(p, f);
  OrientTriangles(mesh, [&](const Eigen::Vector3d& c) { return Eigen::Vector3d(c - centre); });
  return mesh;
}

/// Open cylinder about the z axis, z in [0, length], rings staggered by half a step.
inline TriangleMesh Cylinder(double radius, double length, double spacing)
{
  const int around = std::max(8, static_cast<int>(std::lround(2.0 * Pi * radius / spacing)));
  const double dz = spacing * std::sqrt(3.0) / 2.0;
  const int rings = std::max(2, static_cast<int>(std::lround(length / dz)) + 1);
  std::vector<Eigen::Vector3d> p;
  std::vector<Eigen::Vector3i> f;
  for (int k = 0; k < rings; ++k)
  {
    for (int i = 0; i < around; ++i)
    {
      const double theta = 2.0 * Pi * (i + 0.5 * (k % 2)) / around;
      p.emplace_back(radius * std::cos(theta), radius * std::sin(theta), length * k / (rings - 1));
    }
  }
  for (int k = 0; k + 1 < rings; ++k)
  {
    for (int i = 0; i < around; ++i)
    {
      const int a = k * around + i, b = k * around + (i + 1) % around;
      const int c = (k + 1) * around + i, d = (k + 1) * around + (i + 1) % around;
      if (k % 2 == 0)
      {
        f.push_back({ a, b, c });
        f.push_back({ b, d, c });
      }
      else
      {
        f.push_back({ a, d, c });
        f.push_back({ a, b, d });
      }
    }
  }
  TriangleMesh mesh = FromVectors(p, f);
  OrientTriangles(
    mesh, [](const Eigen::Vector3d& c) { return Eigen::Vector3d(c.x(), c.y(), 0.0); });
  return mesh;
}

/// z = height(x, y) on a regular grid over [x0, x1] x [y0, y1], nx x ny points, normals +z.
/// Quads are split along alternating diagonals so the mesh has no preferred direction.
inline TriangleMesh HeightField(double x0, double x1, double y0, double y1, int nx, int ny,
  const std::function<double(double, double)>& height)
{
  std::vector<Eigen::Vector3d> p;
  std::vector<Eigen::Vector3i> f;
  for (int j = 0; j < ny; ++j)
  {
    for (int i = 0; i < nx; ++i)
    {
      const double x = x0 + (x1 - x0) * i / (nx - 1), y = y0 + (y1 - y0) * j / (ny - 1);
      p.emplace_back(x, y, height(x, y));
    }
  }
  for (int j = 0; j + 1 < ny; ++j)
  {
    for (int i = 0; i + 1 < nx; ++i)
    {
      const int a = j * nx + i, b = a + 1, c = a + nx, d = c + 1;
      if ((i + j) % 2 == 0)
      {
        f.push_back({ a, b, d });
        f.push_back({ a, d, c });
      }
      else
      {
        f.push_back({ a, b, c });
        f.push_back({ b, d, c });
      }
    }
  }
  return FromVectors(p, f);
}

/// The half-sine fold of the Fold Phantom: h sin(pi (x - x0) / w) on [x0, x0 + w], 0 elsewhere.
inline double HalfSineFold(double x, double x0, double w, double h)
{
  return (x >= x0 && x <= x0 + w) ? h * std::sin(Pi * (x - x0) / w) : 0.0;
}

/// The fold sheet of the curvature and feature-metric tests: a half-sine fold of height
/// FoldSheetHeight and width FoldSheetWidth starting at x0 = FoldSheetStart, on the sheet
/// [-20, 20] x [-10, 10] mm with spacing FoldSheetSpacing.
constexpr double FoldSheetHeight = 4.0, FoldSheetWidth = 16.0, FoldSheetStart = -8.0,
                 FoldSheetSpacing = 0.25;

inline TriangleMesh FoldSheet()
{
  return HeightField(-20, 20, -10, 10, 161, 81,
    [](double x, double)
    { return HalfSineFold(x, FoldSheetStart, FoldSheetWidth, FoldSheetHeight); });
}

/// A hemisphere of radius r centred at the origin resting on the disc z = 0 of outer radius
/// discRadius, meshed as a surface of revolution with edges of about `spacing`.
/// onPolyp (optional) receives 1 for the sphere's vertices (rim included), 0 for the disc's.
inline TriangleMesh HemisphereOnDisc(
  double r, double discRadius, double spacing, std::vector<int>* onPolyp = nullptr)
{
  // Profile rings: arc length from the apex, uniform on the sphere, then on the disc.
  std::vector<std::pair<double, double>> profile; // (rho, z)
  const int sphereSteps = std::max(2, static_cast<int>(std::lround(0.5 * Pi * r / spacing)));
  for (int k = 1; k <= sphereSteps; ++k)
  {
    const double phi = 0.5 * Pi * k / sphereSteps;
    profile.emplace_back(
      k == sphereSteps ? r : r * std::sin(phi), k == sphereSteps ? 0.0 : r * std::cos(phi));
  }
  const int discSteps = std::max(1, static_cast<int>(std::lround((discRadius - r) / spacing)));
  for (int k = 1; k <= discSteps; ++k)
  {
    profile.emplace_back(r + (discRadius - r) * k / discSteps, 0.0);
  }
  std::vector<Eigen::Vector3d> p = { Eigen::Vector3d(0.0, 0.0, r) };
  std::vector<int> label = { 1 };
  std::vector<std::vector<int>> ringIds;
  std::vector<std::vector<double>> ringAngles;
  for (size_t k = 0; k < profile.size(); ++k)
  {
    const int count =
      std::max(6, static_cast<int>(std::lround(2.0 * Pi * profile[k].first / spacing)));
    const double offset = 0.5 * (k % 2);
    std::vector<int> ids;
    std::vector<double> angles;
    for (int i = 0; i < count; ++i)
    {
      const double theta = 2.0 * Pi * (i + offset) / count;
      ids.push_back(static_cast<int>(p.size()));
      angles.push_back(theta);
      p.emplace_back(
        profile[k].first * std::cos(theta), profile[k].first * std::sin(theta), profile[k].second);
      label.push_back(static_cast<int>(k) < sphereSteps ? 1 : 0);
    }
    ringIds.push_back(ids);
    ringAngles.push_back(angles);
  }
  std::vector<Eigen::Vector3i> f;
  for (size_t i = 0; i < ringIds[0].size(); ++i)
  {
    f.push_back({ 0, ringIds[0][i], ringIds[0][(i + 1) % ringIds[0].size()] });
  }
  for (size_t k = 0; k + 1 < ringIds.size(); ++k)
  {
    // Zip two rings of different counts by always advancing the one whose next angle is smaller.
    const auto& a = ringIds[k];
    const auto& b = ringIds[k + 1];
    const size_t na = a.size(), nb = b.size();
    auto angleA = [&](size_t i) { return ringAngles[k][i % na] + (i >= na ? 2.0 * Pi : 0.0); };
    auto angleB = [&](size_t j) { return ringAngles[k + 1][j % nb] + (j >= nb ? 2.0 * Pi : 0.0); };
    size_t i = 0, j = 0;
    while (i < na || j < nb)
    {
      if (j >= nb || (i < na && angleA(i + 1) <= angleB(j + 1)))
      {
        f.push_back({ a[i % na], a[(i + 1) % na], b[j % nb] });
        ++i;
      }
      else
      {
        f.push_back({ a[i % na], b[(j + 1) % nb], b[j % nb] });
        ++j;
      }
    }
  }
  TriangleMesh mesh = FromVectors(p, f);
  OrientTriangles(mesh,
    [](const Eigen::Vector3d& c)
    { return c.z() > 1e-9 ? Eigen::Vector3d(c) : Eigen::Vector3d(0.0, 0.0, 1.0); });
  if (onPolyp)
  {
    *onPolyp = label;
  }
  return mesh;
}

/// The rigid motion used by the invariance tests: a rotation about a skew axis and a shift.
inline Eigen::Isometry3d SkewRigidMotion()
{
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  motion.rotate(Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()));
  motion.pretranslate(Eigen::Vector3d(12.5, -40.25, 7.75));
  return motion;
}

inline TriangleMesh Moved(TriangleMesh mesh, const Eigen::Isometry3d& motion)
{
  for (Eigen::Index i = 0; i < mesh.NumberOfPoints(); ++i)
  {
    mesh.Points.row(i) = (motion * Eigen::Vector3d(mesh.Points.row(i).transpose())).transpose();
  }
  return mesh;
}

} // namespace testmeshes
} // namespace foldremoval

#endif
