#include "StretchAssembly.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>

namespace foldremoval
{
namespace stretch
{
namespace
{
/// The share of the hinges whose bending terms the assembly's second thread sums (the calling
/// thread sums the membranes and the other hinges), per stiffness mode: it balances the two
/// threads (a projected hinge's 9x9 eigen-decomposition costs far more than an exact one).
constexpr double ExactWorkerHingeShare = 0.85;
constexpr double ProjectedWorkerHingeShare = 0.53;
/// Meshes with fewer triangles are assembled on the calling thread alone.
constexpr Eigen::Index ThreadedMinimumTriangles = 20000;

/// Adds value to the matrix entry of an encoded slot (see AssignBlockSlots).
inline void AddToSlot(double* values, int slot, double value)
{
  if (slot >= 0)
  {
    values[slot] += value;
  }
  else if (slot <= -2)
  {
    values[-slot - 2] += 2.0 * value;
  }
}

/// Adds an element stiffness (NV vertices) to the matrix values through its block slots:
/// NV diagonal blocks, then the pairs (0,1), (0,2), ..., (NV-2, NV-1).
template <int NV>
void ScatterStiffness(const Eigen::Matrix<double, 3 * NV, 3 * NV>& H, const int* vertices,
  const int* blocks, const std::vector<std::array<int, 9>>& slots, double* values)
{
  for (int a = 0; a < NV; ++a)
  {
    const std::array<int, 9>& s = slots[blocks[a]];
    for (int r = 0; r < 3; ++r)
    {
      for (int q = 0; q <= r; ++q)
      {
        AddToSlot(values, s[3 * r + q], H(3 * a + r, 3 * a + q));
      }
    }
  }
  int pair = NV;
  for (int a = 0; a < NV; ++a)
  {
    for (int b = a + 1; b < NV; ++b, ++pair)
    {
      const std::array<int, 9>& s = slots[blocks[pair]];
      const int rowLocal = vertices[a] > vertices[b] ? a : b;
      const int colLocal = rowLocal == a ? b : a;
      for (int k = 0; k < 9; ++k)
      {
        AddToSlot(values, s[k], H(3 * rowLocal + k / 3, 3 * colLocal + k % 3));
      }
    }
  }
} // ScatterStiffness

/// Membrane terms: their energy (NaN if a triangle collapsed); gradient and values are added to
/// (v == nullptr: the gradient only).
double AssembleMembranes(const Problem& P, const Eigen::VectorXd& u, HessianMode mode,
  Eigen::VectorXd& gradient, double* v)
{
  double internal = 0.0;
  Vector9d ge;
  Matrix9d He;
  for (Eigen::Index t = 0; t < P.Triangles.rows(); ++t)
  {
    const double e = MembraneEnergyDerivatives(
      P.Membranes[t], P.Material, TriangleDisplacements(P, u, t), &ge, v ? &He : nullptr, mode);
    if (!std::isfinite(e))
    {
      return std::numeric_limits<double>::quiet_NaN();
    }
    const double k = TriangleStiffnessOf(P, t);
    if (k != 1.0)
    {
      ge *= k;
      if (v)
      {
        He *= k;
      }
    }
    internal += k * e;
    const int vertices[3] = { P.Triangles(t, 0), P.Triangles(t, 1), P.Triangles(t, 2) };
    for (int a = 0; a < 3; ++a)
    {
      gradient.segment<3>(3 * vertices[a]) += ge.segment<3>(3 * a);
    }
    if (v)
    {
      ScatterStiffness<3>(He, vertices, P.TriangleBlocks[t].data(), P.BlockSlots, v);
    }
  }
  return internal;
} // AssembleMembranes

/// Bending terms of hinges [first, last): their energy (NaN if one is not finite); gradient and
/// values are added to (v == nullptr: the gradient only).
double AssembleBending(const Problem& P, const Eigen::VectorXd& u, HessianMode mode,
  std::size_t first, std::size_t last, Eigen::VectorXd& gradient, double* v)
{
  double energy = 0.0;
  Vector12d gb;
  Matrix12d Hb;
  for (std::size_t h = first; h < last; ++h)
  {
    const Hinge& hinge = P.Hinges[h];
    const double e = BendingEnergyDerivatives(P.Bendings[h], HingeStiffnessOf(P, h) * P.Rigidity,
      HingePositions(P, u, hinge), &gb, v ? &Hb : nullptr, mode);
    if (!std::isfinite(e))
    {
      return std::numeric_limits<double>::quiet_NaN();
    }
    energy += e;
    for (int k = 0; k < 4; ++k)
    {
      gradient.segment<3>(3 * hinge.Vertices[k]) += gb.segment<3>(3 * k);
    }
    if (v)
    {
      ScatterStiffness<4>(Hb, hinge.Vertices.data(), P.HingeBlocks[h].data(), P.BlockSlots, v);
    }
  }
  return energy;
} // AssembleBending

/// The hinges [0, WorkerHinges) whose terms the second thread sums (ExactWorkerHingeShare and
/// ProjectedWorkerHingeShare). It depends only on the mesh and the mode, so that the sums and
/// their order, hence the result, are the same on one thread or two.
std::size_t WorkerHinges(const Problem& P, HessianMode mode)
{
  const double share =
    mode == HessianMode::Exact ? ExactWorkerHingeShare : ProjectedWorkerHingeShare;
  return static_cast<std::size_t>(share * static_cast<double>(P.Hinges.size()));
}

/// The membrane and bending terms: the first hinges' bending terms (WorkerHinges) and the
/// other terms are summed apart and then added, on two threads for large meshes. False (and
/// gradient and values partly summed) when a term is not finite.
bool SumInternalTerms(const Problem& P, const Eigen::VectorXd& u, HessianMode mode,
  Eigen::VectorXd& gradient, std::vector<double>* values, BendingAssembly& bending,
  double& internal)
{
  double* v = values ? values->data() : nullptr;
  if (!(P.Rigidity > 0.0 && !P.Hinges.empty()))
  {
    internal = AssembleMembranes(P, u, mode, gradient, v);
    return std::isfinite(internal);
  }
  // Sized here, so that the worker thread allocates nothing (and cannot throw).
  const std::size_t valueCount = values ? values->size() : 0;
  double* workerValues = nullptr;
  if (values && bending.ValuesScratch)
  {
    std::vector<double>().swap(bending.Values);
    workerValues = bending.ValuesScratch;
  }
  else if (values)
  {
    bending.Values.resize(valueCount);
    workerValues = bending.Values.data();
  }
  bending.Gradient.resize(3 * P.NumberOfPoints);
  const std::size_t split = WorkerHinges(P, values ? mode : HessianMode::Exact);
  auto workerShare = [&]
  {
    bending.Gradient.setZero();
    std::fill(workerValues, workerValues + valueCount, 0.0);
    bending.Energy = AssembleBending(P, u, mode, 0, split, bending.Gradient, workerValues);
  };
  auto ownShare = [&]
  {
    internal = AssembleMembranes(P, u, mode, gradient, v);
    if (std::isfinite(internal))
    {
      internal += AssembleBending(P, u, mode, split, P.Hinges.size(), gradient, v);
    }
  };
  if (P.Triangles.rows() >= ThreadedMinimumTriangles && std::thread::hardware_concurrency() > 1)
  {
    std::thread worker(workerShare);
    ownShare();
    worker.join();
  }
  else
  {
    ownShare();
    workerShare();
  }
  if (!std::isfinite(internal) || !std::isfinite(bending.Energy))
  {
    return false;
  }
  internal += bending.Energy;
  gradient += bending.Gradient;
  for (std::size_t k = 0; k < valueCount; ++k)
  {
    v[k] += workerValues[k];
  }
  return true;
} // SumInternalTerms

/// The inertial term sum m_i/(2 dt^2) |u_i - target_i|^2: adds its gradient and (v != nullptr)
/// its diagonal stiffness, returns its value.
double AddInertia(const Problem& P, const Eigen::VectorXd& u, const Inertia& inertia,
  Eigen::VectorXd& gradient, double* v)
{
  double kinetic = 0.0;
  const double invDt2 = 1.0 / (inertia.TimeStep * inertia.TimeStep);
  for (int i = 0; i < P.NumberOfPoints; ++i)
  {
    const Eigen::Vector3d d = u.segment<3>(3 * i) - inertia.Target.segment<3>(3 * i);
    kinetic += 0.5 * P.Mass[i] * invDt2 * d.squaredNorm();
    gradient.segment<3>(3 * i) += P.Mass[i] * invDt2 * d;
    for (int c = 0; c < 3; ++c)
    {
      const int f = P.FreeIndex[3 * i + c];
      if (f >= 0 && v)
      {
        v[P.DiagonalSlot[f]] += P.Mass[i] * invDt2;
      }
    }
  }
  return kinetic;
} // AddInertia
} // namespace

//------------------------------------------------------------------------------
EnergyValue EvaluatePotential(const Problem& P, const Eigen::VectorXd& u, double loadFraction,
  const Inertia* inertia, const std::vector<Eigen::Vector3d>* referenceNormals)
{
  EnergyValue value;
  double internal = 0.0;
  for (Eigen::Index t = 0; t < P.Triangles.rows(); ++t)
  {
    if (referenceNormals && TriangleNormal(P, u, t).dot((*referenceNormals)[t]) <= 0.0)
    {
      return value;
    }
    const double e = MembraneEnergy(P.Membranes[t], P.Material, TriangleDisplacements(P, u, t));
    if (!std::isfinite(e))
    {
      return value;
    }
    internal += TriangleStiffnessOf(P, t) * e;
  }
  if (P.Rigidity > 0.0)
  {
    for (std::size_t h = 0; h < P.Hinges.size(); ++h)
    {
      const double e = BendingEnergy(
        P.Bendings[h], HingeStiffnessOf(P, h) * P.Rigidity, HingePositions(P, u, P.Hinges[h]));
      if (!std::isfinite(e))
      {
        return value;
      }
      internal += e;
    }
  }
  const double work = loadFraction * P.ForceAtFullLoad.dot(u);
  double kinetic = 0.0;
  if (inertia)
  {
    for (int i = 0; i < P.NumberOfPoints; ++i)
    {
      kinetic += 0.5 * P.Mass[i] / (inertia->TimeStep * inertia->TimeStep) *
        (u.segment<3>(3 * i) - inertia->Target.segment<3>(3 * i)).squaredNorm();
    }
  }
  value.Total = internal - work + kinetic;
  value.Magnitude = internal + std::abs(work) + kinetic;
  return value;
}

//------------------------------------------------------------------------------
EnergyValue Assemble(const Problem& P, const Eigen::VectorXd& u, double loadFraction,
  const Inertia* inertia, HessianMode mode, Eigen::VectorXd& gradient, std::vector<double>* values,
  BendingAssembly& bending)
{
  EnergyValue value;
  gradient.setZero(3 * P.NumberOfPoints);
  if (values)
  {
    std::fill(values->begin(), values->end(), 0.0);
  }
  double internal = 0.0;
  if (!SumInternalTerms(P, u, mode, gradient, values, bending, internal))
  {
    return value;
  }
  const double work = loadFraction * P.ForceAtFullLoad.dot(u);
  gradient -= loadFraction * P.ForceAtFullLoad;
  double kinetic = 0.0;
  if (inertia)
  {
    kinetic = AddInertia(P, u, *inertia, gradient, values ? values->data() : nullptr);
  }
  value.Total = internal - work + kinetic;
  value.Magnitude = internal + std::abs(work) + kinetic;
  return value;
}

} // namespace stretch
} // namespace foldremoval
