// Times foldremoval::ComputeCenterline on a synthetic CT volume of about 512 x 512 x 400
// voxels (0.7 x 0.7 x 1.0 mm): an S-shaped colon segment of radius 12 mm with 16 haustral
// folds (every third a partial fold over a third of the circumference), partial-volume
// blur, 25 HU noise, in an elliptic body with air outside it. Prints the time per stage,
// the accuracy against the true axis and the peak resident memory (getrusage).
//
// Usage: BenchmarkCenterline [nx ny nz] [threads]   (defaults 512 512 400, 2)

#include "../Core/Centerline/FoldedTubeWall.h"
#include "Centerline.h"
#include "Statistics.h"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <thread>
#include <vector>

using namespace foldremoval;
using foldremoval_testing::Fold;

namespace
{

/// Lines and circular arcs in a plane (u, v) placed in 3-D as Origin + u E1 + v E2.
class PlanarPath
{
public:
  PlanarPath(const Eigen::Vector3d& origin, const Eigen::Vector3d& e1, const Eigen::Vector3d& e2)
    : Origin(origin)
    , E1(e1.normalized())
    , E2(e2.normalized())
    , E3(E1.cross(E2))
  {
  }
  void AddLine(const Eigen::Vector2d& a, const Eigen::Vector2d& b)
  {
    Piece p;
    p.A = a;
    p.B = b;
    p.S0 = this->Length;
    p.Length = (b - a).norm();
    this->Pieces.push_back(p);
    this->Length += p.Length;
    this->End = b;
  }
  /// Continues from the current end with an arc of radius r turning by `turn` (rad, + left).
  void AddTurn(double r, double turn)
  {
    const Piece& last = this->Pieces.back();
    const Eigen::Vector2d t = last.Arc ? this->ArcTangent(last, last.Length)
                                       : Eigen::Vector2d((last.B - last.A).normalized());
    const Eigen::Vector2d left(-t.y(), t.x());
    const double side = turn > 0 ? 1.0 : -1.0;
    Piece p;
    p.Arc = true;
    p.Centre = this->End + side * r * left;
    p.Radius = r;
    const Eigen::Vector2d fromCentre = this->End - p.Centre;
    p.Angle0 = std::atan2(fromCentre.y(), fromCentre.x());
    p.Sweep = turn;
    p.S0 = this->Length;
    p.Length = r * std::abs(turn);
    this->Pieces.push_back(p);
    this->Length += p.Length;
    this->End = this->PlanePoint(p, p.Length);
  }
  void AddStraight(double length)
  {
    const Piece& last = this->Pieces.back();
    const Eigen::Vector2d t = last.Arc ? this->ArcTangent(last, last.Length)
                                       : Eigen::Vector2d((last.B - last.A).normalized());
    this->AddLine(this->End, this->End + length * t);
  }

  struct Nearest
  {
    double S, Distance, Angle;
  };
  /// Nearest path point; Distance is +inf (and the rest unset) beyond `cutoff` from the plane.
  Nearest Query(const Eigen::Vector3d& x, double cutoff) const
  {
    const Eigen::Vector3d d = x - this->Origin;
    const double w = d.dot(this->E3);
    Nearest best{ 0, std::numeric_limits<double>::infinity(), 0 };
    if (std::abs(w) > cutoff)
    {
      return best;
    }
    const Eigen::Vector2d q(d.dot(this->E1), d.dot(this->E2));
    const Piece* bestPiece = nullptr;
    double bestLocal = 0.0;
    for (const Piece& p : this->Pieces)
    {
      double local;
      if (p.Arc)
      {
        const Eigen::Vector2d r = q - p.Centre;
        double da = std::atan2(r.y(), r.x()) - p.Angle0;
        if (p.Sweep > 0)
        {
          while (da < -M_PI)
            da += 2 * M_PI;
          while (da > M_PI + p.Sweep)
            da -= 2 * M_PI;
        }
        else
        {
          while (da > M_PI)
            da -= 2 * M_PI;
          while (da < -M_PI + p.Sweep)
            da += 2 * M_PI;
        }
        local = std::min(1.0, std::max(0.0, da / p.Sweep)) * p.Length;
      }
      else
      {
        const Eigen::Vector2d ab = p.B - p.A;
        local = std::min(p.Length, std::max(0.0, (q - p.A).dot(ab) / ab.squaredNorm() * p.Length));
      }
      const double dist = std::sqrt((q - this->PlanePoint(p, local)).squaredNorm() + w * w);
      if (dist < best.Distance)
      {
        best.Distance = dist;
        best.S = p.S0 + local;
        bestPiece = &p;
        bestLocal = local;
      }
    }
    const Eigen::Vector2d c = this->PlanePoint(*bestPiece, bestLocal);
    const Eigen::Vector2d t = bestPiece->Arc
      ? this->ArcTangent(*bestPiece, bestLocal)
      : Eigen::Vector2d((bestPiece->B - bestPiece->A).normalized());
    const Eigen::Vector2d inPlane = q - c;
    // Angle from E3 towards T x E3 (T x E3 lies in the plane: (t.y, -t.x)).
    best.Angle = std::atan2(inPlane.dot(Eigen::Vector2d(t.y(), -t.x())), w);
    return best;
  }
  Eigen::Vector3d Point(double s) const
  {
    for (const Piece& p : this->Pieces)
    {
      if (s <= p.S0 + p.Length || &p == &this->Pieces.back())
      {
        const Eigen::Vector2d q = this->PlanePoint(p, std::min(p.Length, std::max(0.0, s - p.S0)));
        return this->Origin + q.x() * this->E1 + q.y() * this->E2;
      }
    }
    return this->Origin;
  }
  double TotalLength() const { return this->Length; }

private:
  struct Piece
  {
    bool Arc = false;
    Eigen::Vector2d A, B, Centre;
    double Radius = 0, Angle0 = 0, Sweep = 0, S0 = 0, Length = 0;
  };
  Eigen::Vector2d PlanePoint(const Piece& p, double local) const
  {
    if (p.Arc)
    {
      const double a = p.Angle0 + p.Sweep * local / p.Length;
      return p.Centre + p.Radius * Eigen::Vector2d(std::cos(a), std::sin(a));
    }
    return p.A + (p.B - p.A) * (local / p.Length);
  }
  Eigen::Vector2d ArcTangent(const Piece& p, double local) const
  {
    const double a = p.Angle0 + p.Sweep * local / p.Length;
    return (p.Sweep > 0 ? 1.0 : -1.0) * Eigen::Vector2d(-std::sin(a), std::cos(a));
  }

  Eigen::Vector3d Origin, E1, E2, E3;
  std::vector<Piece> Pieces;
  double Length = 0.0;
  Eigen::Vector2d End = Eigen::Vector2d::Zero();
};

double PeakRssMiB()
{
  struct rusage usage;
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0; // Linux: kilobytes
}

/// The benchmark's colon segment: its axis and the wall's radius with folds.
struct Segment
{
  PlanarPath Path;
  double Radius = 12.0;
  std::vector<Fold> Folds;
  double WallRadius(double s, double angle) const
  {
    return foldremoval_testing::FoldedWallRadius(this->Radius, this->Folds, s, angle);
  }
};

/// An S-curve along z in a plane tilted 20 degrees about z (straight, left turn, right turn,
/// straight) with 16 folds, every third a partial fold over a third of the circumference.
Segment MakeSegment(const double extent[3])
{
  const Eigen::Vector3d e1(std::cos(0.35), std::sin(0.35), 0.0), e2(0, 0, 1);
  const double turnRadius = 0.4 * extent[2], turn = 50.0 * M_PI / 180.0;
  const double lateral = 2.0 * turnRadius * (1.0 - std::cos(turn));
  const Eigen::Vector3d centre(0.5 * extent[0], 0.5 * extent[1], 0.0);
  Segment segment{ PlanarPath(centre - 0.5 * lateral * e1, e1, e2), 12.0, {} };
  PlanarPath& path = segment.Path;
  const double straight = std::max(10.0, 0.5 * (extent[2] - 2.0 * turnRadius * std::sin(turn)));
  path.AddLine({ 0.0, -20.0 }, { 0.0, straight });
  path.AddTurn(turnRadius, -turn);
  path.AddTurn(turnRadius, turn);
  path.AddStraight(straight + 40.0);
  const double s0 = 20.0 + 20.0, s1 = path.TotalLength() - 60.0;
  for (int k = 0; k < 16; ++k)
  {
    const double s = s0 + (s1 - s0) * (k + 0.5) / 16.0;
    segment.Folds.push_back({ s, 8.0, 4.0, k % 3 == 1 ? 1.0 / 3.0 : 1.0, 2.0 * M_PI * k / 7.0 });
  }
  return segment;
} // MakeSegment

/// The CT volume (HU): tissue at 40 HU, the lumen's air and the air outside an elliptic
/// body at -1000 HU, partial-volume blur, Gaussian noise. Slices are drawn on `threads`
/// threads, each slice's noise from its own seed.
std::vector<float> MakeVolume(
  const VolumeGrid& grid, const double extent[3], const Segment& segment, int threads)
{
  const double blur = 0.6, noiseSigma = 25.0;
  const int nx = grid.Dimensions[0], ny = grid.Dimensions[1], nz = grid.Dimensions[2];
  std::vector<float> hu(static_cast<std::size_t>(nx) * ny * nz);
  std::vector<std::thread> workers;
  for (int t = 0; t < threads; ++t)
  {
    workers.emplace_back(
      [&, t]()
      {
        for (int z = t; z < nz; z += threads)
        {
          std::mt19937 rng(1234u + z);
          std::normal_distribution<float> noise(0.0f, static_cast<float>(noiseSigma));
          for (int y = 0; y < ny; ++y)
          {
            for (int x = 0; x < nx; ++x)
            {
              const Eigen::Vector3d p(
                x * grid.Spacing[0], y * grid.Spacing[1], z * grid.Spacing[2]);
              double value = 40.0;
              const auto q = segment.Path.Query(p, segment.Radius + 5.0 * blur + 1.0);
              if (std::isfinite(q.Distance) && q.Distance < segment.Radius + 5.0 * blur + 1.0)
              {
                value +=
                  -1040.0 * NormalCdf(-(q.Distance - segment.WallRadius(q.S, q.Angle)) / blur);
              }
              const double u0 = (p.x() - 0.5 * extent[0]) / (0.47 * extent[0]);
              const double u1 = (p.y() - 0.5 * extent[1]) / (0.47 * extent[1]);
              const double body =
                (1.0 - std::sqrt(u0 * u0 + u1 * u1)) * 0.47 * std::min(extent[0], extent[1]);
              value += -1040.0 * NormalCdf(-body / blur);
              hu[x + static_cast<std::size_t>(nx) * (y + static_cast<std::size_t>(ny) * z)] =
                static_cast<float>(value) + noise(rng);
            }
          }
        }
      });
  }
  for (auto& w : workers)
  {
    w.join();
  }
  return hu;
} // MakeVolume

/// Prints the times per stage, what was found and the accuracy against the true axis.
void PrintCenterline(
  const CenterlineResult& r, double seconds, const PlanarPath& path, const VolumeGrid& grid)
{
  double mean = 0.0, worst = 0.0;
  for (const auto& p : r.Points)
  {
    const double e = path.Query(p, 1e30).Distance;
    mean += e;
    worst = std::max(worst, e);
  }
  mean /= std::max<std::size_t>(1, r.Points.size());
  const double voxel = std::min({ grid.Spacing[0], grid.Spacing[1], grid.Spacing[2] });
  std::printf("centerline: %.2f s total (mask+components %.2f, distance transform %.2f, end "
              "points+path %.2f, "
              "smoothing+recentring+radius+frames %.2f)\n",
    seconds, r.StageSeconds[0], r.StageSeconds[1], r.StageSeconds[2], r.StageSeconds[3]);
  std::printf("lumen voxels %lld of %d air components; %zu points over %.1f mm; end points: %s; "
              "recentred %d\n",
    static_cast<long long>(r.LumenVoxels), r.NumberOfAirComponents, r.Points.size(),
    r.ArcLength.empty() ? 0.0 : r.ArcLength.back(), r.EndPointMethod.c_str(), r.RecenteredSamples);
  std::printf("accuracy against the true axis: mean %.3f voxel, max %.3f voxel (voxel = %.2f mm)\n",
    mean / voxel, worst / voxel, voxel);
} // PrintCenterline

} // namespace

int main(int argc, char** argv)
{
  VolumeGrid grid;
  grid.Dimensions = { { 512, 512, 400 } };
  grid.Spacing = { { 0.7, 0.7, 1.0 } };
  int threads = 2;
  if (argc >= 4)
  {
    for (int a = 0; a < 3; ++a)
    {
      grid.Dimensions[a] = std::atoi(argv[1 + a]);
    }
  }
  if (argc >= 5)
  {
    threads = std::atoi(argv[4]);
  }
  double extent[3];
  for (int a = 0; a < 3; ++a)
  {
    extent[a] = (grid.Dimensions[a] - 1) * grid.Spacing[a];
  }
  const Segment segment = MakeSegment(extent);

  std::printf(
    "volume %d x %d x %d voxels, spacing %.2f x %.2f x %.2f mm, path length %.0f mm, %d threads\n",
    grid.Dimensions[0], grid.Dimensions[1], grid.Dimensions[2], grid.Spacing[0], grid.Spacing[1],
    grid.Spacing[2], segment.Path.TotalLength(), threads);
  const auto genStart = std::chrono::steady_clock::now();
  const std::vector<float> hu = MakeVolume(grid, extent, segment, threads);
  const double genSeconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - genStart).count();
  const double rssVolume = PeakRssMiB();
  std::printf("generated in %.1f s; peak RSS with the volume: %.0f MiB (volume %.0f MiB)\n",
    genSeconds, rssVolume, hu.size() * sizeof(float) / 1048576.0);

  CenterlineOptions options;
  options.NumberOfThreads = threads;
  const auto start = std::chrono::steady_clock::now();
  const CenterlineResult r = ComputeCenterline(grid, hu.data(), options);
  const double seconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  PrintCenterline(r, seconds, segment.Path, grid);
  std::printf("peak RSS: %.0f MiB (%.0f MiB above the volume alone)\n", PeakRssMiB(),
    PeakRssMiB() - rssVolume);
  return 0;
}
