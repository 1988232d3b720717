// libFuzzer target: FlattenTube (cut a tube open and lay it out). Bad surfaces or centerlines
// must throw std::invalid_argument; an accepted one must give a valid sheet whose per-vertex
// arrays and sources are consistent and in range.
#include "Flatten.h"
#include "FuzzMesh.h"

#include <stdexcept>

using namespace foldremoval;
using namespace foldremoval::fuzz;

namespace
{
/// The trailer: 0 a straight line along z through the mesh's mean (x, y), past both ends
/// (the axis of the tube kinds), with some wobble; 1 raw points; optionally frames and arc
/// lengths, right or wrong in number.
FlattenCenterline DecodeCenterline(ByteReader& in, const TriangleMesh& mesh)
{
  FlattenCenterline line;
  const std::uint8_t mode = in.U8();
  const int count = mode & 0x80 ? static_cast<int>(in.U8() % 17) : 2 + in.U8() % 12;
  if ((mode & 1) == 0)
  {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300),
                    mean = Eigen::Vector3d::Zero();
    int finite = 0;
    for (Eigen::Index i = 0; i < mesh.NumberOfPoints(); ++i)
    {
      if (mesh.Points.row(i).allFinite())
      {
        lo = lo.cwiseMin(mesh.Points.row(i).transpose());
        hi = hi.cwiseMax(mesh.Points.row(i).transpose());
        mean += mesh.Points.row(i).transpose();
        ++finite;
      }
    }
    if (finite == 0)
    {
      lo.setZero();
      hi.setOnes();
    }
    else
    {
      mean /= finite;
    }
    const double margin = 0.1 * (hi.z() - lo.z()) + 0.01 * in.U8();
    const double wobble = 0.01 * static_cast<std::int8_t>(in.U8());
    for (int j = 0; j < count; ++j)
    {
      const double f = count > 1 ? static_cast<double>(j) / (count - 1) : 0.0;
      line.Points.emplace_back(mean.x() + wobble * std::sin(3.0 * f), mean.y(),
        lo.z() - margin + f * (hi.z() - lo.z() + 2.0 * margin));
    }
  }
  else
  {
    for (int j = 0; j < count; ++j)
    {
      const double x = in.Value(), y = in.Value(), z = in.Value();
      line.Points.emplace_back(x, y, z);
    }
  }
  const std::uint8_t extras = in.U8();
  if (extras & 3)
  {
    const int frames = (extras & 3) == 1 ? count : count + static_cast<int>(in.U8() % 3) - 1;
    for (int j = 0; j < frames; ++j)
    {
      Frame f;
      if (extras & 0x10)
      {
        f.Tangent = Eigen::Vector3d(in.Value(), in.Value(), in.Value());
        f.Normal = Eigen::Vector3d(in.Value(), in.Value(), in.Value());
      }
      else
      {
        f.Tangent = Eigen::Vector3d::UnitZ();
        f.Normal = Eigen::Vector3d::UnitX();
      }
      f.Binormal = f.Tangent.cross(f.Normal);
      line.Frames.push_back(f);
    }
  }
  if (extras & 0x0C)
  {
    const int values = (extras & 0x0C) == 4 ? count : count + static_cast<int>(in.U8() % 3) - 1;
    double s = 0.0;
    for (int j = 0; j < values; ++j)
    {
      s += extras & 0x20 ? in.Value() : 1.0;
      line.ArcLength.push_back(s);
    }
  }
  return line;
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  ByteReader in(data, size);
  FlattenOptions options;
  int abortAfter = -1;
  DecodeTweaks(in,
    [&](std::uint8_t which, ByteReader& r)
    {
      switch (which % 3)
      {
        case 0:
          options.CutAngle = r.Value();
          break;
        case 1:
          options.ReferenceRadius = r.Value();
          break;
        default:
          abortAfter = r.U8() % 4;
          break;
      }
    });
  int calls = 0;
  options.Progress = AbortingProgress(abortAfter, calls);
  const MeshLimits limits{ 800, 1600, 12 };
  TriangleMesh surface = DecodeMesh(in, limits);
  Mutate(in, surface, limits);
  const FlattenCenterline centerline = DecodeCenterline(in, surface);

  FlattenResult result;
  try
  {
    result = FlattenTube(surface, centerline, options);
  }
  catch (const std::invalid_argument& error)
  {
    Report(surface, std::string("rejected: ") + error.what());
    FOLDREMOVAL_FUZZ_CHECK(error.what()[0] != '\0', "a rejection says why");
    return 0;
  }
  Report(surface,
    result.Aborted
      ? "aborted"
      : "accepted, sheet of " + std::to_string(result.Sheet.NumberOfPoints()) + " points");
  if (result.Aborted)
  {
    return 0;
  }
  const TriangleMesh& sheet = result.Sheet;
  const Eigen::Index m = sheet.NumberOfPoints();
  const MeshCheck sheetCheck = ValidateTriangleMesh(sheet);
  Report(sheet, "the sheet: " + (sheetCheck.Ok ? std::string("valid") : sheetCheck.Problem));
  FOLDREMOVAL_FUZZ_CHECK(sheetCheck.Ok, "the sheet is a valid mesh (finite, indices in range)");
  FOLDREMOVAL_FUZZ_CHECK(static_cast<Eigen::Index>(result.Sources.size()) == m &&
      static_cast<Eigen::Index>(result.ArcLength.size()) == m &&
      static_cast<Eigen::Index>(result.Angle.size()) == m &&
      static_cast<Eigen::Index>(result.Radius.size()) == m &&
      result.OriginalCoordinates.rows() == m,
    "one value per sheet point");
  const int n = static_cast<int>(surface.NumberOfPoints());
  for (Eigen::Index i = 0; i < m; ++i)
  {
    const FlattenSource& s = result.Sources[i];
    FOLDREMOVAL_FUZZ_CHECK(
      s.A >= 0 && s.A < n && s.B >= 0 && s.B < n && s.Weight >= 0.0 && s.Weight <= 1.0,
      "sources are input points with a weight in [0, 1]");
    FOLDREMOVAL_FUZZ_CHECK(
      result.Angle[i] >= 0.0 && result.Angle[i] <= 2.0 * 3.14159265358979324 + 1e-12,
      "angle in [0, 2 pi]");
  }
  FOLDREMOVAL_FUZZ_CHECK(
    result.ReferenceRadius > 0.0 && std::isfinite(result.Width), "a positive reference radius");
  return 0;
}
