#include "BendingEnergy.h"

#include "ParallelFor.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>

namespace foldremoval
{

namespace
{
constexpr double Infinity = std::numeric_limits<double>::infinity();
/// From this many half-edges BuildEdgeAdjacency sorts them on two threads.
constexpr std::size_t ThreadedHalfEdges = 100000;
using Vector9d = Eigen::Matrix<double, 9, 1>;
using Matrix9d = Eigen::Matrix<double, 9, 9>;

Eigen::Matrix3d Cross(const Eigen::Vector3d& v)
{
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

/// The two atan2 arguments s = -|e| det[e a b] and c = (e.a)(e.b) - |e|^2 (a.b).
struct AngleArguments
{
  double S, C;
};

AngleArguments Arguments(
  const Eigen::Vector3d& e, const Eigen::Vector3d& a, const Eigen::Vector3d& b)
{
  const double L = e.norm();
  return { -L * e.dot(a.cross(b)), e.dot(a) * e.dot(b) - e.squaredNorm() * a.dot(b) };
}

/// A hinge whose atan2 arguments are this small relative to |e|^4 |a| |b| has a collapsed
/// triangle: its angle (and energy) is undefined.
bool Collapsed(const AngleArguments& arg, const Eigen::Vector3d& e, const Eigen::Vector3d& a,
  const Eigen::Vector3d& b)
{
  const double scale = e.squaredNorm() * e.squaredNorm() * a.squaredNorm() * b.squaredNorm();
  const double r2 = arg.S * arg.S + arg.C * arg.C;
  return !(r2 > 1e-24 * scale) || !std::isfinite(r2);
}

/// Gradient (and Hessian) of theta with respect to (e, a, b).
void AngleDerivatives(const Eigen::Vector3d& e, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
  const AngleArguments& arg, Vector9d& grad, Matrix9d* hess)
{
  const double L = e.norm();
  const double T = e.dot(a.cross(b));
  const double ea = e.dot(a), eb = e.dot(b), ab = a.dot(b), ee = e.squaredNorm();
  const Eigen::Vector3d axb = a.cross(b), bxe = b.cross(e), exa = e.cross(a);

  Vector9d gradT, gradL = Vector9d::Zero(), gradS, gradC;
  gradT << axb, bxe, exa;
  gradL.head<3>() = e / L;
  gradS = -(T * gradL + L * gradT);
  gradC << a * eb + b * ea - 2.0 * e * ab, e * eb - b * ee, e * ea - a * ee;

  const double r2 = arg.S * arg.S + arg.C * arg.C;
  const double thetaS = arg.C / r2, thetaC = -arg.S / r2;
  grad = thetaS * gradS + thetaC * gradC;
  if (!hess)
  {
    return;
  }
  // The Hessian by 3x3 blocks (e, a, b): T's Hessian has only the cross-product blocks
  // (e,a) = -[b]x, (e,b) = [a]x, (a,b) = -[e]x, L's only the (e,e) block, C's none on the
  // (a,a) and (b,b) diagonal; so the products are formed block by block, not as full 9x9 ones.
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const double r4 = r2 * r2;
  const double thetaSS = -2.0 * arg.S * arg.C / r4; // thetaCC = -thetaSS
  const double thetaSC = (arg.S * arg.S - arg.C * arg.C) / r4;
  const Eigen::Vector3d gS[3] = { gradS.segment<3>(0), gradS.segment<3>(3), gradS.segment<3>(6) };
  const Eigen::Vector3d gC[3] = { gradC.segment<3>(0), gradC.segment<3>(3), gradC.segment<3>(6) };
  const Eigen::Vector3d gT[3] = { axb, bxe, exa };
  const Eigen::Vector3d gL0 = e / L;
  auto outer = [&](int i, int j) -> Eigen::Matrix3d
  {
    return thetaSS * (gS[i] * gS[j].transpose() - gC[i] * gC[j].transpose()) +
      thetaSC * (gS[i] * gC[j].transpose() + gC[i] * gS[j].transpose());
  };
  Eigen::Matrix3d blocks[3][3];
  blocks[0][0] = outer(0, 0) -
    thetaS *
      (gL0 * gT[0].transpose() + gT[0] * gL0.transpose() + (T / L) * (I - e * e.transpose() / ee)) +
    thetaC * (a * b.transpose() + b * a.transpose() - 2.0 * ab * I);
  blocks[0][1] = outer(0, 1) - thetaS * (gL0 * gT[1].transpose() - L * Cross(b)) +
    thetaC * (eb * I + b * e.transpose() - 2.0 * e * b.transpose());
  blocks[0][2] = outer(0, 2) - thetaS * (gL0 * gT[2].transpose() + L * Cross(a)) +
    thetaC * (a * e.transpose() + ea * I - 2.0 * e * a.transpose());
  blocks[1][1] = outer(1, 1);
  blocks[1][2] = outer(1, 2) + thetaS * L * Cross(e) + thetaC * (e * e.transpose() - ee * I);
  blocks[2][2] = outer(2, 2);
  for (int i = 0; i < 3; ++i)
  {
    for (int j = i; j < 3; ++j)
    {
      hess->block<3, 3>(3 * i, 3 * j) = blocks[i][j];
      if (j != i)
      {
        hess->block<3, 3>(3 * j, 3 * i) = blocks[i][j].transpose();
      }
    }
  }
}

void RelativeCoordinates(
  const Matrix34d& x, Eigen::Vector3d& e, Eigen::Vector3d& a, Eigen::Vector3d& b)
{
  e = x.col(1) - x.col(0);
  a = x.col(2) - x.col(0);
  b = x.col(3) - x.col(0);
}
} // namespace

EdgeAdjacency BuildEdgeAdjacency(const TriangleMesh& mesh)
{
  struct HalfEdge
  {
    long long Key;
    int From, To, Opposite, Triangle;
  };
  const long long n = mesh.NumberOfPoints();
  std::vector<HalfEdge> halfEdges;
  halfEdges.reserve(3 * mesh.NumberOfTriangles());
  for (Eigen::Index t = 0; t < mesh.NumberOfTriangles(); ++t)
  {
    for (int k = 0; k < 3; ++k)
    {
      const int from = mesh.Triangles(t, k), to = mesh.Triangles(t, (k + 1) % 3);
      const int opposite = mesh.Triangles(t, (k + 2) % 3);
      const long long key = std::min(from, to) * n + std::max(from, to);
      halfEdges.push_back({ key, from, to, opposite, static_cast<int>(t) });
    }
  }
  // A total order (a triangle has an edge once), so sorting the halves on two threads and
  // merging them gives the one sorted order.
  const auto before = [](const HalfEdge& l, const HalfEdge& r)
  { return l.Key < r.Key || (l.Key == r.Key && l.Triangle < r.Triangle); };
  if (halfEdges.size() >= ThreadedHalfEdges && ThreadCount() > 1)
  {
    const auto middle = halfEdges.begin() + static_cast<std::ptrdiff_t>(halfEdges.size() / 2);
    std::thread second([&] { std::sort(middle, halfEdges.end(), before); });
    std::sort(halfEdges.begin(), middle, before);
    second.join();
    std::inplace_merge(halfEdges.begin(), middle, halfEdges.end(), before);
  }
  else
  {
    std::sort(halfEdges.begin(), halfEdges.end(), before);
  }

  EdgeAdjacency adjacency;
  adjacency.Hinges.reserve(halfEdges.size() / 2);
  for (std::size_t i = 0; i < halfEdges.size();)
  {
    std::size_t j = i + 1;
    while (j < halfEdges.size() && halfEdges[j].Key == halfEdges[i].Key)
    {
      ++j;
    }
    const HalfEdge& first = halfEdges[i];
    if (j - i == 1)
    {
      adjacency.BoundaryEdges.push_back({ first.From, first.To });
    }
    else if (j - i == 2)
    {
      const HalfEdge& second = halfEdges[i + 1];
      adjacency.Hinges.push_back({ { first.From, first.To, first.Opposite, second.Opposite },
        { first.Triangle, second.Triangle } });
    }
    else
    {
      adjacency.NonManifoldEdges.push_back(
        { std::min(first.From, first.To), std::max(first.From, first.To) });
    }
    i = j;
  }
  return adjacency;
}

double DihedralAngle(const Matrix34d& x)
{
  Eigen::Vector3d e, a, b;
  RelativeCoordinates(x, e, a, b);
  const AngleArguments arg = Arguments(e, a, b);
  return std::atan2(arg.S, arg.C);
}

double WrappedAngleDifference(double theta, double restAngle)
{
  double d = theta - restAngle;
  if (d > M_PI)
  {
    d -= 2.0 * M_PI;
  }
  else if (d <= -M_PI)
  {
    d += 2.0 * M_PI;
  }
  return d;
}

BendingElement MakeBendingElement(const Matrix34d& X)
{
  BendingElement element;
  Eigen::Vector3d e, a, b;
  RelativeCoordinates(X, e, a, b);
  const double areas = 0.5 * (e.cross(a).norm() + b.cross(e).norm());
  const AngleArguments arg = Arguments(e, a, b);
  if (!(areas > 0.0) || Collapsed(arg, e, a, b))
  {
    return element;
  }
  element.RestAngle = std::atan2(arg.S, arg.C);
  element.Weight = e.squaredNorm() / areas;
  return element;
}

double BendingEnergy(const BendingElement& element, double rigidity, const Matrix34d& x)
{
  Eigen::Vector3d e, a, b;
  RelativeCoordinates(x, e, a, b);
  const AngleArguments arg = Arguments(e, a, b);
  if (Collapsed(arg, e, a, b))
  {
    return Infinity;
  }
  const double delta = WrappedAngleDifference(std::atan2(arg.S, arg.C), element.RestAngle);
  return 0.5 * rigidity * element.Weight * delta * delta;
}

double BendingEnergyDerivatives(const BendingElement& element, double rigidity, const Matrix34d& x,
  Vector12d* gradient, Matrix12d* hessian, HessianMode mode)
{
  Eigen::Vector3d e, a, b;
  RelativeCoordinates(x, e, a, b);
  const AngleArguments arg = Arguments(e, a, b);
  if (Collapsed(arg, e, a, b))
  {
    return Infinity;
  }
  const double delta = WrappedAngleDifference(std::atan2(arg.S, arg.C), element.RestAngle);
  const double k = 0.5 * rigidity * element.Weight;
  const double energy = k * delta * delta;
  if (!gradient && !hessian)
  {
    return energy;
  }
  // Only the relative coordinates enter: derivatives in (e, a, b), then x0 = -(sum).
  Vector9d gradTheta;
  Matrix9d hessTheta;
  const bool needAngleHessian = hessian && (mode == HessianMode::Exact || delta != 0.0);
  AngleDerivatives(e, a, b, arg, gradTheta, needAngleHessian ? &hessTheta : nullptr);
  if (gradient)
  {
    const Vector9d g = 2.0 * k * delta * gradTheta;
    gradient->segment<3>(0) = -(g.segment<3>(0) + g.segment<3>(3) + g.segment<3>(6));
    gradient->segment<9>(3) = g;
  }
  if (hessian)
  {
    Matrix9d H = 2.0 * k * gradTheta * gradTheta.transpose();
    if (needAngleHessian)
    {
      H += 2.0 * k * delta * hessTheta;
      if (mode == HessianMode::Projected)
      {
        Eigen::SelfAdjointEigenSolver<Matrix9d> solver(H);
        H = solver.eigenvectors() * solver.eigenvalues().cwiseMax(0.0).asDiagonal() *
          solver.eigenvectors().transpose();
      }
    }
    // H12 = D^T H D with D = [-I I 0 0; -I 0 I 0; -I 0 0 I].
    Eigen::Matrix<double, 3, 9> columnSums =
      H.block<3, 9>(0, 0) + H.block<3, 9>(3, 0) + H.block<3, 9>(6, 0);
    hessian->block<9, 9>(3, 3) = H;
    hessian->block<3, 9>(0, 3) = -columnSums;
    hessian->block<9, 3>(3, 0) = -columnSums.transpose();
    hessian->block<3, 3>(0, 0) =
      columnSums.block<3, 3>(0, 0) + columnSums.block<3, 3>(0, 3) + columnSums.block<3, 3>(0, 6);
  }
  return energy;
}

} // namespace foldremoval
