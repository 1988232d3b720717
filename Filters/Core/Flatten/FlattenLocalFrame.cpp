#include "FlattenLocalFrame.h"

#include "ParallelFor.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>

namespace foldremoval
{
namespace flatten
{
namespace
{
constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
/// Directions around an apex in the cap test, and the drop (mm) a cap shows in each of them.
constexpr int kCapSectors = 8;
constexpr double kCapDrop = 1.0;
/// Within kBlendIn FrameRadius of an apex the reference angle is the apex's, blended out to
/// kBlendOut FrameRadius.
constexpr double kBlendIn = 1.4;
constexpr double kBlendOut = 2.0;
/// mm along the sheet from the cut where phi0 = phi; blended in over FrameRadius / 2 beyond.
constexpr double kCutGap = 1.0;

double Smooth(double t)
{
  return t * t * (3.0 - 2.0 * t);
}

double Wrap(double a)
{
  a = std::fmod(a, kTwoPi);
  if (a > kPi)
  {
    a -= kTwoPi;
  }
  else if (a <= -kPi)
  {
    a += kTwoPi;
  }
  return a;
}

/// Vertices binned in cubes of a given size, for the neighbours within that distance.
class VertexBins
{
public:
  VertexBins(const TriangleMesh& mesh, double size)
    : Mesh(mesh)
    , Size(size)
  {
    for (Eigen::Index v = 0; v < mesh.NumberOfPoints(); ++v)
    {
      this->Bins[this->Key(this->Cell(v, 0), this->Cell(v, 1), this->Cell(v, 2))].push_back(
        static_cast<int>(v));
    }
  }

  /// Calls f(u, squared distance) for every vertex u within Size of vertex v (v included).
  template <typename F>
  void ForNeighbours(int v, const F& f) const
  {
    const Eigen::Vector3d p = this->Mesh.Points.row(v).transpose();
    const double size2 = this->Size * this->Size;
    const std::int64_t ci = this->Cell(v, 0), cj = this->Cell(v, 1), ck = this->Cell(v, 2);
    for (std::int64_t i = ci - 1; i <= ci + 1; ++i)
    {
      for (std::int64_t j = cj - 1; j <= cj + 1; ++j)
      {
        for (std::int64_t k = ck - 1; k <= ck + 1; ++k)
        {
          const auto it = this->Bins.find(this->Key(i, j, k));
          if (it == this->Bins.end())
          {
            continue;
          }
          for (int u : it->second)
          {
            const double d2 = (this->Mesh.Points.row(u).transpose() - p).squaredNorm();
            if (d2 < size2)
            {
              f(u, d2);
            }
          }
        }
      }
    }
  }

private:
  std::int64_t Cell(Eigen::Index v, int axis) const
  {
    return static_cast<std::int64_t>(std::floor(this->Mesh.Points(v, axis) / this->Size));
  }
  static std::int64_t Key(std::int64_t i, std::int64_t j, std::int64_t k)
  {
    // 21 bits per axis: cubes of a few mm cover +-4 km.
    const std::int64_t m = (std::int64_t(1) << 21) - 1;
    return ((i & m) << 42) | ((j & m) << 21) | (k & m);
  }

  const TriangleMesh& Mesh;
  const double Size;
  std::unordered_map<std::int64_t, std::vector<int>> Bins;
};

/// Per vertex, 1 on a corner of a triangle whose angles, unwrapped to within pi of its
/// first corner's, reach across the cut (0 or 2 pi).
std::vector<char> CutCorners(const TriangleMesh& surface, const std::vector<double>& phi)
{
  std::vector<char> onCut(phi.size(), 0);
  for (Eigen::Index t = 0; t < surface.NumberOfTriangles(); ++t)
  {
    const int a = surface.Triangles(t, 0);
    double lo = phi[a], hi = phi[a];
    for (int c = 1; c < 3; ++c)
    {
      const double u = phi[a] + Wrap(phi[surface.Triangles(t, c)] - phi[a]);
      lo = std::min(lo, u);
      hi = std::max(hi, u);
    }
    if (lo <= 0.0 || hi >= kTwoPi)
    {
      for (int c = 0; c < 3; ++c)
      {
        onCut[surface.Triangles(t, c)] = 1;
      }
    }
  }
  return onCut;
}

} // namespace

std::vector<int> CapApexes(const TriangleMesh& surface, const TubePoints& tube, double frameRadius)
{
  const int nv = static_cast<int>(surface.NumberOfPoints());
  std::vector<int> apexes;
  if (!(frameRadius > 0.0) || nv == 0)
  {
    return apexes;
  }
  const std::vector<double>&s = tube.S, &phi = tube.Phi, &rho = tube.Rho;
  // Local maxima of the height towards the axis (rho no larger than at any edge neighbour).
  std::vector<char> peak(nv, 1);
  for (Eigen::Index t = 0; t < surface.NumberOfTriangles(); ++t)
  {
    for (int c = 0; c < 3; ++c)
    {
      const int a = surface.Triangles(t, c), b = surface.Triangles(t, (c + 1) % 3);
      peak[rho[a] < rho[b] ? b : a] &= rho[a] == rho[b] ? 1 : 0;
    }
  }
  const VertexBins bins(surface, frameRadius);
  const double inner2 = 0.25 * frameRadius * frameRadius;
  for (int m = 0; m < nv; ++m)
  {
    if (!peak[m])
    {
      continue;
    }
    // A cap drops by at least kCapDrop in every direction between frameRadius / 2 and
    // frameRadius from its apex; a ridge (a fold's crest) does not along itself. Of a cap
    // found more than once, the highest apex within frameRadius is kept.
    double highest[kCapSectors];
    std::fill(highest, highest + kCapSectors, std::numeric_limits<double>::infinity());
    bool highestNear = true;
    bins.ForNeighbours(m,
      [&](int u, double d2)
      {
        if (rho[u] < rho[m] || (rho[u] == rho[m] && u < m))
        {
          highestNear = false;
        }
        if (d2 < inner2)
        {
          return;
        }
        const double direction = std::atan2(s[u] - s[m], rho[m] * Wrap(phi[u] - phi[m]));
        int sector = static_cast<int>(std::floor((direction + kPi) / kTwoPi * kCapSectors));
        sector = std::min(kCapSectors - 1, std::max(0, sector));
        highest[sector] = std::min(highest[sector], rho[u]);
      });
    bool cap = highestNear;
    for (int k = 0; k < kCapSectors && cap; ++k)
    {
      cap = highest[k] - rho[m] >= kCapDrop; // an empty sector (the surface's end) is +inf
    }
    if (cap)
    {
      apexes.push_back(m);
    }
  }
  return apexes;
}

std::vector<double> LocalFrameOffsets(const TriangleMesh& surface, const TubePoints& tube,
  double frameRadius, double rRef, std::vector<int>* apexesOut)
{
  const int nv = static_cast<int>(surface.NumberOfPoints());
  std::vector<double> delta(nv, 0.0);
  const std::vector<int> apexes = CapApexes(surface, tube, frameRadius);
  if (apexesOut)
  {
    *apexesOut = apexes;
  }
  if (apexes.empty())
  {
    return delta;
  }
  const std::vector<double>& phi = tube.Phi;
  const double outer = kBlendOut * frameRadius, inner = kBlendIn * frameRadius;
  // Each vertex within outer of apexes (3-D distance) takes their angles, each in full within
  // inner, blended out to outer (weights summing to more than 1 are normalised).
  std::vector<double> weight(nv, 0.0), offset(nv, 0.0);
  const VertexBins bins(surface, outer);
  for (int a : apexes)
  {
    bins.ForNeighbours(a,
      [&](int u, double d2)
      {
        // Angles measured without crossing the cut: the sheet's two halves of a bump that
        // the cut divides each keep to their own side (y stays within 0 and W).
        const double turn = phi[u] - phi[a];
        if (std::abs(turn) >= kPi)
        {
          return;
        }
        const double w =
          Smooth(std::min(1.0, std::max(0.0, (outer - std::sqrt(d2)) / (outer - inner))));
        weight[u] += w;
        offset[u] += w * turn;
      });
  }
  const std::vector<char> onCut = CutCorners(surface, phi);
  for (int v = 0; v < nv; ++v)
  {
    // Distance from the cut along the sheet; phi0 = phi on and next to it.
    const double fromCut = rRef * std::min(phi[v], kTwoPi - phi[v]) - kCutGap;
    // Beyond R_ref (the wall bulging outwards) the offset would push y the other way, past
    // the sheet's edges near the cut; there y = R_ref phi, which it tends to at rho = R_ref.
    if (!(weight[v] > 0.0) || onCut[v] || fromCut <= 0.0 || !(tube.Rho[v] < rRef))
    {
      continue;
    }
    const double cut = Smooth(std::min(1.0, fromCut / (0.5 * frameRadius)));
    delta[v] = cut * offset[v] / std::max(1.0, weight[v]);
  }
  return delta;
}

} // namespace flatten
} // namespace foldremoval
