/**
 * @file FuzzMesh.h
 * @brief Turns a fuzzer's bytes into triangle meshes and option values for the fuzz targets of
 * the VTK-free Core entry points (Testing/Fuzz/Fuzz*.cpp).
 *
 * Byte layout, read front to back (missing bytes read as 0, so every input decodes):
 *   [option tweaks: count byte, then per tweak a selector byte and its value(s)]
 *   [mesh: kind byte, then that kind's fields]
 *   [mutations: a count byte, then one selector byte and its fields each]
 *   [target-specific trailer (Flatten's centerline, Fold Metrics' labels and reference)]
 * Mesh kinds: 0 raw (point count, coordinates, triangle count, indices: anything, including
 * NaN, infinite, negative or out-of-range values); 1 a grid sheet with heights (a fold-phantom-like
 * sheet); 2 a cylinder around the z axis (a colon-like tube). Mutations make a valid mesh bad in
 * one way each: a NaN/Inf/huge coordinate, an out-of-range or repeated index, a duplicated or
 * flipped triangle, a fin on an edge (non-manifold), a collapsed vertex (zero area), a needle
 * triangle, a removed triangle, a huge or tiny scale, a far translation, unreferenced points.
 * MakeFuzzSeeds.cpp writes the same layout (raw meshes from the fold phantoms).
 *
 * Sizes are capped by the caller (MeshLimits) so each run takes milliseconds.
 */
#ifndef FoldRemoval_FuzzMesh_h
#define FoldRemoval_FuzzMesh_h

#include "TriangleMesh.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace foldremoval
{
namespace fuzz
{

/// Sequential reader; reading past the end gives zeros (and Exhausted() becomes true).
class ByteReader
{
public:
  ByteReader(const std::uint8_t* data, std::size_t size)
    : Data(data)
    , Size(size)
  {
  }

  bool Exhausted() const { return this->Position >= this->Size; }

  std::uint8_t U8()
  {
    return this->Position < this->Size ? this->Data[this->Position++]
                                       : (++this->Position, std::uint8_t(0));
  }

  std::uint16_t U16()
  {
    const std::uint16_t lo = this->U8();
    return static_cast<std::uint16_t>(lo | (this->U8() << 8));
  }

  std::uint32_t U32()
  {
    const std::uint32_t lo = this->U16();
    return lo | (static_cast<std::uint32_t>(this->U16()) << 16);
  }

  double RawDouble()
  {
    std::uint64_t bits = this->U32();
    bits |= static_cast<std::uint64_t>(this->U32()) << 32;
    double value;
    std::memcpy(&value, &bits, sizeof value);
    return value;
  }

  /// A real number: tags 0-7 are special values or an exact double, others a 16-bit
  /// fixed-point value in about [-1640, 1640] with a 0.05 step (the sizes meshes have).
  double Value()
  {
    const std::uint8_t tag = this->U8();
    switch (tag)
    {
      case 0:
        return std::numeric_limits<double>::quiet_NaN();
      case 1:
        return std::numeric_limits<double>::infinity();
      case 2:
        return -std::numeric_limits<double>::infinity();
      case 3:
        return 1e300;
      case 4:
        return -1e300;
      case 5:
        return std::numeric_limits<double>::denorm_min();
      case 6:
        return 0.0;
      case 7:
        return this->RawDouble();
      default:
        break;
    }
    const int fixed = (tag - 8) + 248 * this->U8(); // 0 .. 63487
    return (fixed - 31744) * 0.05 + 0.0125 * (tag & 3);
  }

private:
  const std::uint8_t* Data;
  std::size_t Size;
  std::size_t Position = 0;
};

/// Encoding helpers for seed writers (the inverse of ByteReader).
struct ByteWriter
{
  std::vector<std::uint8_t> Bytes;
  void U8(std::uint8_t v) { this->Bytes.push_back(v); }
  void U16(std::uint16_t v)
  {
    this->U8(static_cast<std::uint8_t>(v & 0xFF));
    this->U8(static_cast<std::uint8_t>(v >> 8));
  }
  void U32(std::uint32_t v)
  {
    this->U16(static_cast<std::uint16_t>(v & 0xFFFF));
    this->U16(static_cast<std::uint16_t>(v >> 16));
  }
  void ExactValue(double v)
  {
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    this->U8(7);
    this->U32(static_cast<std::uint32_t>(bits & 0xFFFFFFFFu));
    this->U32(static_cast<std::uint32_t>(bits >> 32));
  }
  /// A raw mesh (kind 0) with exact coordinates.
  void RawMesh(const TriangleMesh& mesh)
  {
    this->U8(0);
    this->U16(static_cast<std::uint16_t>(mesh.NumberOfPoints()));
    for (Eigen::Index i = 0; i < mesh.NumberOfPoints(); ++i)
    {
      for (int c = 0; c < 3; ++c)
      {
        this->ExactValue(mesh.Points(i, c));
      }
    }
    this->U16(static_cast<std::uint16_t>(mesh.NumberOfTriangles()));
    for (Eigen::Index t = 0; t < mesh.NumberOfTriangles(); ++t)
    {
      for (int c = 0; c < 3; ++c)
      {
        this->U16(static_cast<std::uint16_t>(mesh.Triangles(t, c) + 2));
      }
    }
  }
};

struct MeshLimits
{
  int MaximumPoints = 600;
  int MaximumTriangles = 1200;
  int MaximumMutations = 12;
};

/// A scale factor 10^k, k in [-300, 300] (huge and tiny meshes), or 1 most of the time.
inline double DecodeScale(ByteReader& in)
{
  const std::uint8_t mode = in.U8();
  if (mode < 192)
  {
    return 1.0;
  }
  const int exponent = static_cast<int>(in.U16() % 601) - 300;
  return std::pow(10.0, exponent);
}

inline TriangleMesh DecodeRawMesh(ByteReader& in, const MeshLimits& limits)
{
  TriangleMesh mesh;
  const int n = std::min<int>(in.U16(), limits.MaximumPoints);
  mesh.Points.resize(n, 3);
  for (int i = 0; i < n; ++i)
  {
    for (int c = 0; c < 3; ++c)
    {
      mesh.Points(i, c) = in.Value();
    }
  }
  const int nt = std::min<int>(in.U16(), limits.MaximumTriangles);
  mesh.Triangles.resize(nt, 3);
  for (int t = 0; t < nt; ++t)
  {
    for (int c = 0; c < 3; ++c)
    {
      mesh.Triangles(t, c) = static_cast<int>(in.U16()) - 2; // -2 .. 65533
    }
  }
  return mesh;
}

/// nx x ny vertices, spacing h, heights z from the bytes (a bumpy sheet); cells split along
/// alternating diagonals.
inline TriangleMesh DecodeGridSheet(ByteReader& in, const MeshLimits& limits)
{
  int nx = 2 + in.U8() % 23, ny = 2 + in.U8() % 15;
  while (nx * ny > limits.MaximumPoints || 2 * (nx - 1) * (ny - 1) > limits.MaximumTriangles)
  {
    nx = std::max(2, nx - 1);
    ny = std::max(2, ny - 1);
    if (nx == 2 && ny == 2)
    {
      break;
    }
  }
  const double h = 0.1 + 0.05 * in.U8();
  const double foldHeight = 0.05 * static_cast<std::int8_t>(in.U8());
  const double foldWidth = 1.0 + 0.1 * in.U8();
  const double scale = DecodeScale(in);
  TriangleMesh mesh;
  mesh.Points.resize(nx * ny, 3);
  for (int j = 0; j < ny; ++j)
  {
    for (int i = 0; i < nx; ++i)
    {
      const double x = i * h, y = j * h;
      const double centre = 0.5 * (nx - 1) * h;
      const double d = std::abs(x - centre) / foldWidth;
      const double z = d < 1.0 ? foldHeight * std::cos(0.5 * 3.14159265358979 * d) : 0.0;
      mesh.Points.row(j * nx + i) << scale * x, scale * y, scale * z;
    }
  }
  mesh.Triangles.resize(2 * (nx - 1) * (ny - 1), 3);
  int t = 0;
  for (int j = 0; j + 1 < ny; ++j)
  {
    for (int i = 0; i + 1 < nx; ++i)
    {
      const int a = j * nx + i, b = a + 1, c = a + nx + 1, d = a + nx;
      if ((i + j) % 2 == 0)
      {
        mesh.Triangles.row(t++) << a, b, c;
        mesh.Triangles.row(t++) << a, c, d;
      }
      else
      {
        mesh.Triangles.row(t++) << a, b, d;
        mesh.Triangles.row(t++) << b, c, d;
      }
    }
  }
  return mesh;
}

/// A cylinder of radius r around the z axis, na around and nz along, open at both ends,
/// with a ring-shaped fold (radius change) in the middle; triangles oriented inwards.
inline TriangleMesh DecodeTube(ByteReader& in, const MeshLimits& limits)
{
  int na = 3 + in.U8() % 30, nz = 2 + in.U8() % 20;
  while (na * nz > limits.MaximumPoints || 2 * na * (nz - 1) > limits.MaximumTriangles)
  {
    na = std::max(3, na - 1);
    nz = std::max(2, nz - 1);
    if (na == 3 && nz == 2)
    {
      break;
    }
  }
  const double r = 0.5 + 0.1 * in.U8();
  const double dz = 0.1 + 0.05 * in.U8();
  const double fold = 0.02 * static_cast<std::int8_t>(in.U8());
  const double twist = 0.01 * static_cast<std::int8_t>(in.U8());
  const double scale = DecodeScale(in);
  TriangleMesh mesh;
  mesh.Points.resize(na * nz, 3);
  for (int k = 0; k < nz; ++k)
  {
    const double z = k * dz;
    const double radius = r * (1.0 - fold * std::exp(-std::pow((k - 0.5 * (nz - 1)) / 1.5, 2)));
    for (int a = 0; a < na; ++a)
    {
      const double angle = 2.0 * 3.14159265358979 * a / na + twist * k;
      mesh.Points.row(k * na + a) << scale * radius * std::cos(angle),
        scale * radius * std::sin(angle), scale * z;
    }
  }
  mesh.Triangles.resize(2 * na * (nz - 1), 3);
  int t = 0;
  for (int k = 0; k + 1 < nz; ++k)
  {
    for (int a = 0; a < na; ++a)
    {
      const int p = k * na + a, q = k * na + (a + 1) % na, pu = p + na, qu = q + na;
      mesh.Triangles.row(t++) << p, pu, q;
      mesh.Triangles.row(t++) << q, pu, qu;
    }
  }
  return mesh;
}

inline double SpecialCoordinate(std::uint8_t which)
{
  static const double values[] = { std::numeric_limits<double>::quiet_NaN(),
    std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(), 1e308,
    -1e308, 1e-308, std::numeric_limits<double>::denorm_min(), 0.0, 1e154, 1e-154 };
  return values[which % (sizeof values / sizeof values[0])];
}

/// Reads a mutation count (at most limits.MaximumMutations) and applies that many.
inline void Mutate(ByteReader& in, TriangleMesh& mesh, const MeshLimits& limits)
{
  const int count = in.U8() % (limits.MaximumMutations + 1);
  for (int m = 0; m < count && !in.Exhausted(); ++m)
  {
    const int n = static_cast<int>(mesh.NumberOfPoints());
    const int nt = static_cast<int>(mesh.NumberOfTriangles());
    const std::uint8_t op = in.U8() % 12;
    const int v = n > 0 ? in.U16() % n : 0;
    const int t = nt > 0 ? in.U16() % nt : 0;
    switch (op)
    {
      case 0: // a special coordinate (NaN, Inf, huge, tiny)
      {
        const int axis = in.U8() % 3;
        if (n > 0)
        {
          mesh.Points(v, axis) = SpecialCoordinate(in.U8());
        }
        break;
      }
      case 1: // a bad index: out of range, negative, extreme, or repeating a corner
      {
        const int corner = in.U8() % 3;
        const std::uint8_t kind = in.U8() % 6;
        if (nt > 0)
        {
          const int values[] = { -1, n, n + 1, std::numeric_limits<int>::max(),
            std::numeric_limits<int>::min(), mesh.Triangles(t, (corner + 1) % 3) };
          mesh.Triangles(t, corner) = values[kind];
        }
        break;
      }
      case 2: // a duplicated triangle, same or opposite orientation
        if (nt > 0 && nt < limits.MaximumTriangles)
        {
          mesh.Triangles.conservativeResize(nt + 1, 3);
          mesh.Triangles.row(nt) = mesh.Triangles.row(t);
          if (in.U8() & 1)
          {
            std::swap(mesh.Triangles(nt, 0), mesh.Triangles(nt, 1));
          }
        }
        break;
      case 3: // a fin: a new point and triangle on an existing edge (non-manifold)
        if (nt > 0 && nt < limits.MaximumTriangles && n < limits.MaximumPoints)
        {
          const int a = mesh.Triangles(t, 0), b = mesh.Triangles(t, 1);
          mesh.Points.conservativeResize(n + 1, 3);
          if (a >= 0 && a < n && b >= 0 && b < n)
          {
            mesh.Points.row(n) = 0.5 * (mesh.Points.row(a) + mesh.Points.row(b));
            mesh.Points(n, 2) += 0.05 * (1 + in.U8());
          }
          else
          {
            mesh.Points.row(n).setZero();
          }
          mesh.Triangles.conservativeResize(nt + 1, 3);
          mesh.Triangles.row(nt) << a, b, n;
        }
        break;
      case 4: // collapse a point onto another (zero-area triangles)
        if (n > 1)
        {
          mesh.Points.row(v) = mesh.Points.row(in.U16() % n);
        }
        break;
      case 5: // a needle: a triangle's corner onto (almost) the line of the other two
        if (nt > 0)
        {
          const int a = mesh.Triangles(t, 0), b = mesh.Triangles(t, 1), c = mesh.Triangles(t, 2);
          if (a >= 0 && a < n && b >= 0 && b < n && c >= 0 && c < n)
          {
            const double f = in.U8() / 255.0;
            const double eps = std::pow(10.0, -static_cast<double>(in.U8() % 17));
            mesh.Points.row(c) = (1 - f) * mesh.Points.row(a) + f * mesh.Points.row(b);
            mesh.Points(c, 2) += eps;
          }
        }
        break;
      case 6: // flip a triangle
        if (nt > 0)
        {
          std::swap(mesh.Triangles(t, 1), mesh.Triangles(t, 2));
        }
        break;
      case 7: // remove a triangle (a hole)
        if (nt > 0)
        {
          mesh.Triangles.row(t) = mesh.Triangles.row(nt - 1);
          mesh.Triangles.conservativeResize(nt - 1, 3);
        }
        break;
      case 8: // scale everything (huge or tiny meshes)
      {
        const double factor = std::pow(10.0, static_cast<int>(in.U16() % 601) - 300);
        if (n > 0) // Eigen's blocks of an empty matrix offset a null pointer
        {
          mesh.Points *= factor;
        }
        break;
      }
      case 9: // translate far away (large coordinates, small differences)
      {
        const double offset = std::pow(10.0, in.U8() % 20);
        const int axis = in.U8() % 3;
        if (n > 0)
        {
          mesh.Points.col(axis).array() += offset;
        }
        break;
      }
      case 10: // unreferenced points
        if (n < limits.MaximumPoints)
        {
          mesh.Points.conservativeResize(n + 1, 3);
          mesh.Points.row(n) << in.Value(), in.Value(), in.Value();
        }
        break;
      default: // move a point by a small amount (a noisy surface)
        if (n > 0)
        {
          mesh.Points(v, in.U8() % 3) += 0.01 * static_cast<std::int8_t>(in.U8());
        }
        break;
    }
  }
}

/// Mesh of any kind (see the file comment), without the mutations.
inline TriangleMesh DecodeMesh(ByteReader& in, const MeshLimits& limits)
{
  switch (in.U8() % 3)
  {
    case 1:
      return DecodeGridSheet(in, limits);
    case 2:
      return DecodeTube(in, limits);
    default:
      return DecodeRawMesh(in, limits);
  }
}

/// Reads the option tweaks: a count (0-7), then per tweak a selector byte, handed to apply
/// with the reader so that it reads the tweak's value(s). No tweaks: the options' defaults.
template <class Apply>
void DecodeTweaks(ByteReader& in, Apply apply)
{
  const int count = in.U8() % 8;
  for (int k = 0; k < count; ++k)
  {
    apply(in.U8(), in);
  }
}

/// An integer option: usually a valid value in [lo, hi], sometimes anything (to be rejected).
inline int DecodeCount(ByteReader& in, int lo, int hi)
{
  const std::uint8_t mode = in.U8();
  if (mode >= 240)
  {
    return static_cast<int>(in.U32());
  }
  return lo + mode % (hi - lo + 1);
}

/// With FOLDREMOVAL_FUZZ_VERBOSE set, the targets say what each input did (to read a
/// reproducer, or check that the seeds are accepted): printed with Report(). With
/// FOLDREMOVAL_FUZZ_VERBOSE=2 the decoded mesh is printed too (up to 40 points and triangles).
inline int VerboseLevel()
{
  static const int level = []
  {
    const char* value = std::getenv("FOLDREMOVAL_FUZZ_VERBOSE");
    return value == nullptr ? 0 : std::max(1, std::atoi(value));
  }();
  return level;
}

inline void Report(const TriangleMesh& mesh, const std::string& outcome)
{
  if (VerboseLevel() == 0)
  {
    return;
  }
  std::fprintf(stderr, "%ld points, %ld triangles: %s\n", static_cast<long>(mesh.NumberOfPoints()),
    static_cast<long>(mesh.NumberOfTriangles()), outcome.c_str());
  if (VerboseLevel() < 2)
  {
    return;
  }
  for (Eigen::Index i = 0; i < std::min<Eigen::Index>(mesh.NumberOfPoints(), 40); ++i)
  {
    std::fprintf(stderr, "  point %ld: %.17g %.17g %.17g\n", static_cast<long>(i),
      mesh.Points(i, 0), mesh.Points(i, 1), mesh.Points(i, 2));
  }
  for (Eigen::Index t = 0; t < std::min<Eigen::Index>(mesh.NumberOfTriangles(), 40); ++t)
  {
    std::fprintf(stderr, "  triangle %ld: %d %d %d\n", static_cast<long>(t), mesh.Triangles(t, 0),
      mesh.Triangles(t, 1), mesh.Triangles(t, 2));
  }
}

/// Aborts (a finding for libFuzzer) with a message when an invariant does not hold.
#define FOLDREMOVAL_FUZZ_CHECK(condition, what)                                                    \
  do                                                                                               \
  {                                                                                                \
    if (!(condition))                                                                              \
    {                                                                                              \
      std::fprintf(stderr, "fuzz invariant failed: %s (%s) at %s:%d\n", what, #condition,          \
        __FILE__, __LINE__);                                                                       \
      std::abort();                                                                                \
    }                                                                                              \
  } while (0)

/// A progress callback that checks each fraction lies in [0, 1 + slack] and asks to abort after
/// abortAfter calls (counted in calls); none (empty) when abortAfter < 0.
inline std::function<bool(double)> AbortingProgress(int abortAfter, int& calls, double slack = 0.0)
{
  if (abortAfter < 0)
  {
    return {};
  }
  return [abortAfter, &calls, slack](double fraction)
  {
    FOLDREMOVAL_FUZZ_CHECK(
      fraction >= 0.0 && fraction <= 1.0 + slack, "progress fraction in [0, 1]");
    return calls++ < abortAfter;
  };
}

} // namespace fuzz
} // namespace foldremoval

#endif
