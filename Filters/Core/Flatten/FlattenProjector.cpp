#include "FlattenProjector.h"

#include <algorithm>
#include <cmath>

namespace foldremoval
{
namespace flatten
{
namespace
{

/// Real roots of a0 + a1 t + a2 t^2 (linear when a2 is negligible; a slightly negative
/// discriminant counts as a double root), by the cancellation-free formula. Returns how many.
int QuadraticRoots(double a0, double a1, double a2, double roots[2])
{
  int count = 0;
  const double scale = std::abs(a1) + std::abs(a0) + 1e-300;
  if (std::abs(a2) < 1e-12 * scale)
  {
    if (a1 != 0.0)
    {
      roots[count++] = -a0 / a1;
    }
  }
  else
  {
    double disc = a1 * a1 - 4.0 * a2 * a0;
    if (disc < 0.0 && disc > -1e-12 * a1 * a1)
    {
      disc = 0.0;
    }
    if (disc >= 0.0)
    {
      const double q = -0.5 * (a1 + std::copysign(std::sqrt(disc), a1));
      roots[count++] = q / a2;
      if (q != 0.0)
      {
        roots[count++] = a0 / q;
      }
    }
  }
  return count;
} // QuadraticRoots

} // namespace

CenterlineProjector::CenterlineProjector(const std::vector<Eigen::Vector3d>& points,
  const std::vector<Frame>& frames, const std::vector<double>& arcLength)
  : C(points)
  , S(arcLength)
{
  const std::size_t n = points.size();
  this->T.resize(n);
  this->N.resize(n);
  for (std::size_t j = 0; j < n; ++j)
  {
    this->T[j] = frames[j].Tangent.normalized();
    Eigen::Vector3d normal = frames[j].Normal - frames[j].Normal.dot(this->T[j]) * this->T[j];
    this->N[j] = normal.normalized();
  }
  this->MaxSegment = 0.0;
  for (std::size_t j = 0; j + 1 < n; ++j)
  {
    this->MaxSegment = std::max(this->MaxSegment, (points[j + 1] - points[j]).norm());
  }
}

double CenterlineProjector::Jacobian(
  const Projection& pr, double rRef, Eigen::Matrix3d& J, double& axialStretch) const
{
  const int n = this->Count();
  Eigen::Vector3d d, e, tau, normalGuess;
  double length;
  if (pr.Segment <= -1 || pr.Segment >= n - 1)
  {
    const int k = pr.Segment <= -1 ? 0 : n - 1;
    d = this->T[k];
    e.setZero();
    tau = this->T[k];
    normalGuess = this->N[k];
    length = 1.0;
  }
  else
  {
    const int j = pr.Segment;
    d = this->C[j + 1] - this->C[j];
    e = this->T[j + 1] - this->T[j];
    tau = (1.0 - pr.T) * this->T[j] + pr.T * this->T[j + 1];
    normalGuess = (1.0 - pr.T) * this->N[j] + pr.T * this->N[j + 1];
    length = this->S[j + 1] - this->S[j];
  }
  const Eigen::Vector3d& o = pr.Offset;
  const double D = d.dot(tau) - o.dot(e);
  const Eigen::Vector3d tauHat = tau.normalized();
  Eigen::Vector3d nHat = normalGuess - normalGuess.dot(tauHat) * tauHat;
  const double nLength = nHat.norm();
  nHat /= nLength;
  const Eigen::Vector3d bHat = tauHat.cross(nHat);
  const double rho = std::max(pr.Distance, 1e-300);
  const Eigen::Vector3d oHat = o / rho;
  const Eigen::Vector3d thetaHat = tauHat.cross(oHat);
  // Rotation of the frame about the tangent per unit t (b . dn/dt).
  const Eigen::Vector3d dN = pr.Segment <= -1 || pr.Segment >= n - 1
    ? Eigen::Vector3d::Zero()
    : Eigen::Vector3d(this->N[pr.Segment + 1] - this->N[pr.Segment]);
  const double omega = bHat.dot(dN) / nLength;
  const Eigen::Vector3d gradT = tau / D;
  J.row(0) = length * gradT.transpose();
  J.row(1) = rRef * ((thetaHat - thetaHat.dot(d) * gradT) / rho - omega * gradT).transpose();
  J.row(2) = -(oHat - oHat.dot(d) * gradT).transpose();
  axialStretch = length * tau.norm() / D; // (J tau_hat)_x
  return D;
}

double CenterlineProjector::SegmentSweep(int j, const Eigen::Vector3d& p) const
{
  const Eigen::Vector3d d = this->C[j + 1] - this->C[j];
  const Eigen::Vector3d e = this->T[j + 1] - this->T[j];
  return std::min(d.dot(this->T[j]) - (p - this->C[j]).dot(e),
    d.dot(this->T[j + 1]) - (p - this->C[j + 1]).dot(e));
}

Projection CenterlineProjector::Search(const Eigen::Vector3d& p, int first, int last) const
{
  Projection best;
  const int n = this->Count();
  first = std::max(first, -1);
  last = std::min(last, n - 1);
  for (int j = first; j <= last; ++j)
  {
    this->Candidates(p, j, best);
  }
  return best;
}

Projection CenterlineProjector::SearchNear(const Eigen::Vector3d& p, double s, double window) const
{
  const int n = this->Count();
  for (int attempt = 0; attempt < 12; ++attempt)
  {
    const int first = this->SegmentAt(s - window);
    const int last = this->SegmentAt(s + window);
    Projection hit = this->Search(p, first, last);
    if (hit.Segment > -2)
    {
      return hit;
    }
    if (first <= -1 && last >= n - 1)
    {
      break;
    }
    window *= 4.0;
  }
  return this->Search(p, -1, n - 1);
}

int CenterlineProjector::SegmentAt(double s) const
{
  const int n = this->Count();
  if (s < this->S.front())
  {
    return -1;
  }
  if (s > this->S.back())
  {
    return n - 1;
  }
  const auto it = std::upper_bound(this->S.begin(), this->S.end(), s);
  return std::min(n - 2, static_cast<int>(it - this->S.begin()) - 1);
}

void CenterlineProjector::Accept(const Eigen::Vector3d& p, int j, double t, double s,
  const Eigen::Vector3d& c, const Eigen::Vector3d& tangent, const Eigen::Vector3d& normalGuess,
  Projection& best) const
{
  const Eigen::Vector3d offset = p - c;
  const double distance = offset.norm();
  if (!(distance < best.Distance))
  {
    return;
  }
  Eigen::Vector3d normal = normalGuess - normalGuess.dot(tangent) * tangent;
  normal.normalize();
  const Eigen::Vector3d binormal = tangent.cross(normal);
  best.Segment = j;
  best.T = t;
  best.S = s;
  best.Distance = distance;
  best.Offset = offset;
  best.Theta = std::atan2(offset.dot(binormal), offset.dot(normal));
}

void CenterlineProjector::Candidates(const Eigen::Vector3d& p, int j, Projection& best) const
{
  const int n = this->Count();
  if (j == -1 || j == n - 1)
  {
    const int k = j == -1 ? 0 : n - 1;
    const double along = (p - this->C[k]).dot(this->T[k]);
    if ((j == -1 && along <= 0.0) || (j == n - 1 && along >= 0.0))
    {
      this->Accept(p, j, along, this->S[k] + along, this->C[k] + along * this->T[k], this->T[k],
        this->N[k], best);
    }
    return;
  }
  // (P - A - t d) . (T_A + t e) = 0: a quadratic a0 + a1 t + a2 t^2 in t.
  const Eigen::Vector3d& a = this->C[j];
  const Eigen::Vector3d d = this->C[j + 1] - a;
  const Eigen::Vector3d e = this->T[j + 1] - this->T[j];
  const Eigen::Vector3d w = p - a;
  const double a0 = w.dot(this->T[j]);
  const double a1 = w.dot(e) - d.dot(this->T[j]);
  const double a2 = -d.dot(e);
  double roots[2];
  const int count = QuadraticRoots(a0, a1, a2, roots);
  for (int r = 0; r < count; ++r)
  {
    double t = roots[r];
    if (!(t >= -1e-9 && t <= 1.0 + 1e-9))
    {
      continue;
    }
    t = std::min(1.0, std::max(0.0, t));
    const Eigen::Vector3d tangent = ((1.0 - t) * this->T[j] + t * this->T[j + 1]).normalized();
    const Eigen::Vector3d normal = (1.0 - t) * this->N[j] + t * this->N[j + 1];
    this->Accept(
      p, j, t, this->S[j] + t * (this->S[j + 1] - this->S[j]), a + t * d, tangent, normal, best);
  }
}

double SweepRatio(const std::vector<Eigen::Vector3d>& points,
  const std::vector<Eigen::Vector3d>& tangents, const std::vector<double>& rho, std::size_t j)
{
  const Eigen::Vector3d d = points[j + 1] - points[j];
  const Eigen::Vector3d e = tangents[j + 1] - tangents[j];
  const Eigen::Vector3d mid = (tangents[j] + tangents[j + 1]).normalized();
  const double along = d.dot(mid);
  if (!(along > 0.0) || !mid.allFinite())
  {
    return std::numeric_limits<double>::infinity();
  }
  const std::size_t n = points.size();
  double reach = 0.0;
  for (std::size_t k = j > 0 ? j - 1 : 0; k <= std::min(n - 1, j + 2); ++k)
  {
    reach = std::max(reach, rho[k]);
  }
  return reach * (e - e.dot(mid) * mid).norm() / along;
}

namespace
{

/// The largest sweep ratio over the centerline's segments.
double WorstSweepRatio(const std::vector<Eigen::Vector3d>& points,
  const std::vector<Eigen::Vector3d>& tangents, const std::vector<double>& rho)
{
  const std::size_t n = points.size();
  double w = 0.0;
  for (std::size_t j = 0; j + 1 < n; ++j)
  {
    w = std::max(w, SweepRatio(points, tangents, rho, j));
  }
  return w;
} // WorstSweepRatio

/// Diffuses the tangents around every segment whose sweep ratio exceeds limit, at most 500
/// times, until none does: T_i <- normalize(T_(i-1) + 2 T_i + T_(i+1)) for the interior
/// samples from two before to three after the segment. The end samples keep theirs.
void DiffuseTangents(const std::vector<Eigen::Vector3d>& points, const std::vector<double>& rho,
  double limit, std::vector<Eigen::Vector3d>& tangents)
{
  const std::size_t n = points.size();
  std::vector<char> marked(n, 0);
  std::vector<Eigen::Vector3d> next = tangents;
  const int maxIterations = 500;
  for (int iteration = 0; iteration < maxIterations; ++iteration)
  {
    std::fill(marked.begin(), marked.end(), 0);
    bool any = false;
    for (std::size_t j = 0; j + 1 < n; ++j)
    {
      if (SweepRatio(points, tangents, rho, j) > limit)
      {
        any = true;
        for (std::size_t i = j > 2 ? j - 2 : 1; i <= std::min(n - 2, j + 3); ++i)
        {
          marked[i] = 1;
        }
      }
    }
    if (!any)
    {
      break;
    }
    for (std::size_t i = 1; i + 1 < n; ++i)
    {
      if (marked[i])
      {
        const Eigen::Vector3d sum = tangents[i - 1] + 2.0 * tangents[i] + tangents[i + 1];
        next[i] = sum.norm() > 1e-12 ? Eigen::Vector3d(sum.normalized()) : tangents[i];
      }
    }
    for (std::size_t i = 1; i + 1 < n; ++i)
    {
      tangents[i] = next[i];
    }
  }
} // DiffuseTangents

/// Gives the frames whose tangent changed the new tangent, their Normal re-projected normal
/// to it; counts them and the largest tilt in out.
void ApplyTangents(const std::vector<Eigen::Vector3d>& original,
  const std::vector<Eigen::Vector3d>& tangents, std::vector<Frame>& frames,
  PlaneRegularisation& out)
{
  for (std::size_t i = 0; i < tangents.size(); ++i)
  {
    const double angle =
      std::atan2(original[i].cross(tangents[i]).norm(), original[i].dot(tangents[i]));
    if (angle > 1e-12)
    {
      ++out.ChangedSamples;
      out.MaximumTilt = std::max(out.MaximumTilt, angle * 180.0 / M_PI);
      Frame& f = frames[i];
      Eigen::Vector3d normal = f.Normal - f.Normal.dot(tangents[i]) * tangents[i];
      if (normal.norm() < 1e-9)
      {
        normal = f.Binormal.cross(tangents[i]);
      }
      f.Tangent = tangents[i];
      f.Normal = normal.normalized();
      f.Binormal = f.Tangent.cross(f.Normal);
    }
  }
} // ApplyTangents

} // namespace

PlaneRegularisation RegulariseTangents(const std::vector<Eigen::Vector3d>& points,
  const std::vector<double>& rho, double limit, std::vector<Frame>& frames)
{
  PlaneRegularisation out;
  const std::size_t n = points.size();
  std::vector<Eigen::Vector3d> tangents(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    tangents[i] = frames[i].Tangent.normalized();
  }
  out.WorstBefore = WorstSweepRatio(points, tangents, rho);
  out.WorstAfter = out.WorstBefore;
  if (!(limit > 0.0) || !std::isfinite(limit) || out.WorstBefore <= limit || n < 3)
  {
    return out;
  }
  const std::vector<Eigen::Vector3d> original = tangents;
  DiffuseTangents(points, rho, limit, tangents);
  out.WorstAfter = WorstSweepRatio(points, tangents, rho);
  ApplyTangents(original, tangents, frames, out);
  return out;
}

} // namespace flatten
} // namespace foldremoval
