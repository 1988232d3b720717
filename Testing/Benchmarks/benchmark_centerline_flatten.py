"""Benchmark (not a test) of Colon Centerline and Colon Flatten on the Colon CT Phantom's
benchmark preset (512 x 512 x 400 voxels of 0.7 x 0.7 x 1.0 mm, 16 folds, 12 polyps).

In one run: the centerline's time (goal under 5 s on 2 cores) and its distance to the
phantom's true centerline (both ways, in voxels of 0.7 mm); the lumen surface (Colon Lumen
Surface, timed for reference); the flattening's time with the computed and with the true
centerline, and the sheet's area and edge-length distortion (sheet / 3-D ratios: median,
5th and 95th percentiles, extremes), its AxialStretch (x per mm along the centerline's
direction: the length distortion a bent tube cannot avoid) and CircumferentialStretch,
fold-overs (the map reversing a triangle; should be 0), inverted slivers, overhangs (all, and
those off the polyps, whose rims curve back over their base), the sweep ratio and the planes
tilted, and the reference radius. Each timed filter runs twice on fresh proxies and the
faster run counts.

Run:  pvbatch Testing/Benchmarks/benchmark_centerline_flatten.py [path/to/FoldRemoval.so]
      [--preset N] [--runs N]
(or set FOLDREMOVAL_PLUGIN). It needs about 2.5 GB of memory. --preset: the Colon CT Phantom's
Preset number (default 1, Benchmark; 7 is the Whole colon: about 1.5 m with sharp flexures,
which also prints where along the true centerline the computed one strays most, and needs about
6 GB); --runs: runs per timed filter (default 2).
"""
import argparse
import os
import resource
import sys
import time

import numpy as np
from paraview import simple


def peak_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


RUNS = [2]


def timed(make, runs=None):
    """Builds a fresh proxy with make(), updates it; returns the best time and the last proxy."""
    best, times, proxy = None, [], None
    for run in range(runs or RUNS[0]):
        if proxy is not None:
            simple.Delete(proxy)
        proxy = make()
        start = time.perf_counter()
        proxy.UpdatePipeline()
        elapsed = time.perf_counter() - start
        times.append("%.3f" % elapsed)
        best = elapsed if best is None else min(best, elapsed)
    print("  runs: %s s" % ", ".join(times))
    return best, proxy


def distance_to_polyline(points, line, chunk=512):
    a, b = line[:-1], line[1:]
    ab = b - a
    out = []
    for i in range(0, len(points), chunk):
        ap = points[i:i + chunk, None, :] - a[None]
        t = np.clip((ap * ab[None]).sum(axis=2) / (ab ** 2).sum(axis=1)[None], 0.0, 1.0)
        out.append(np.linalg.norm(ap - t[..., None] * ab[None], axis=2).min(axis=1))
    return np.concatenate(out)


def field(data, name):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    array = data.GetFieldData().GetArray(name)
    values = vtk_to_numpy(array)
    if array.GetNumberOfComponents() == 1:
        return values[0]
    return {array.GetComponentName(c): values[0][c] for c in range(array.GetNumberOfComponents())}


def report_sheet(what, sheet, seconds):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    T = vtk_to_numpy(sheet.GetPolys().GetConnectivityArray()).reshape(-1, 3)
    overhang = vtk_to_numpy(sheet.GetCellData().GetArray("Overhang")).astype(bool)
    polyp = (vtk_to_numpy(sheet.GetPointData().GetArray("FeatureType"))[T] == 2).any(axis=1)
    area, edge = field(sheet, "AreaRatio"), field(sheet, "EdgeLengthRatio")
    print("%s: %.3f s; %d points, %d triangles (%d cut at the cut line); R_ref %.3f mm, width %.2f mm"
          % (what, seconds, sheet.GetNumberOfPoints(), len(T), int(field(sheet, "CutTriangles")),
             field(sheet, "ReferenceRadius"), field(sheet, "SheetWidth")))
    for name, st in (("area ratio", area), ("edge length ratio", edge)):
        print("  %s (sheet / 3-D): median %.3f, p5 %.3f, p95 %.3f, mean %.3f +- %.3f, min %.3f, max %.2f"
              % (name, st["Median"], st["Percentile5"], st["Percentile95"], st["Mean"],
                 st["StandardDeviation"], st["Minimum"], st["Maximum"]))
    for name in ("AxialStretch", "CircumferentialStretch"):
        v = vtk_to_numpy(sheet.GetPointData().GetArray(name))
        print("  %s (length distortion): median %.3f, p5 %.3f, p95 %.3f, min %.3f, max %.3f"
              % (name, np.median(v), np.percentile(v, 5), np.percentile(v, 95), v.min(), v.max()))
    print("  folded over: %d; inverted slivers: %d; overhanging: %d (%d off the polyps); degenerate %d"
          % (int(field(sheet, "FoldedTriangles")), int(field(sheet, "InvertedSlivers")),
             int(field(sheet, "OverhangingTriangles")), int((overhang & ~polyp).sum()),
             int(field(sheet, "DegenerateTriangles"))))
    print("  sweep ratio %.3f (the map folds at 1); %d centerline samples' planes tilted (max %.2f deg; ratio "
          "used %.3f)" % (field(sheet, "SweepRatio"), int(field(sheet, "RegularisedCenterlineSamples")),
                          field(sheet, "MaximumPlaneTilt"), field(sheet, "SweepRatioUsed")))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("plugin", nargs="?", default=os.environ.get("FOLDREMOVAL_PLUGIN"))
    parser.add_argument("--preset", type=int, default=1)
    parser.add_argument("--runs", type=int, default=2)
    args = parser.parse_args()
    plugin = args.plugin
    RUNS[0] = args.runs
    if not plugin:
        sys.exit("give the path of FoldRemoval.so as argument or in FOLDREMOVAL_PLUGIN")
    simple.LoadPlugin(plugin, remote=False, ns=simple.__dict__)
    from vtkmodules.util.numpy_support import vtk_to_numpy

    phantom = simple.ColonCTPhantom(Preset=args.preset)
    start = time.perf_counter()
    phantom.UpdatePipeline()
    info = phantom.GetDataInformation()
    print("phantom: %d voxels in %.2f s; peak memory %.0f MB"
          % (info.GetNumberOfPoints(), time.perf_counter() - start, peak_mb()))
    voxel = 0.7  # mm, the preset's smallest spacing
    truth = simple.servermanager.Fetch(phantom, idx=1)
    Q = vtk_to_numpy(truth.GetPoints().GetData()).astype(float)

    seconds, centerline = timed(lambda: simple.ColonCenterline(Input=phantom, Scalars=["POINTS", "HU"]))
    line = simple.servermanager.Fetch(centerline)
    P = vtk_to_numpy(line.GetPoints().GetData()).astype(float)
    to_true, to_line = distance_to_polyline(P, Q) / voxel, distance_to_polyline(Q, P) / voxel
    length = vtk_to_numpy(line.GetPointData().GetArray("ArcLength"))[-1]
    true_length = vtk_to_numpy(truth.GetPointData().GetArray("ArcLength"))[-1]
    print("Colon Centerline: %.3f s (goal < 5 s); %d points, length %.2f mm (true %.2f); computed->true "
          "mean %.3f max %.3f voxel, true->computed mean %.3f max %.3f voxel; peak memory %.0f MB"
          % (seconds, len(P), length, true_length, to_true.mean(), to_true.max(), to_line.mean(),
             to_line.max(), peak_mb()))
    true_s = vtk_to_numpy(truth.GetPointData().GetArray("ArcLength"))
    worst = np.argsort(-to_line)[:1]
    print("  where the computed centerline strays most: true s = %.0f mm (%.3f voxel); per 100 mm of the "
          "true centerline, the largest true->computed distance (voxel): %s"
          % (true_s[worst[0]], to_line[worst[0]], ", ".join(
              "%.0f: %.2f" % (s0, to_line[(true_s >= s0) & (true_s < s0 + 100.0)].max())
              for s0 in np.arange(0.0, true_s[-1], 100.0))))

    seconds, surface = timed(lambda: simple.ColonLumenSurface(Input=phantom, Scalars=["POINTS", "HU"]), runs=1)
    print("Colon Lumen Surface (reference): %.3f s, %d triangles"
          % (seconds, surface.GetDataInformation().GetNumberOfCells()))

    for what, source in (("Colon Flatten, computed centerline", centerline),
                         ("Colon Flatten, true centerline", simple.OutputPort(phantom, 1))):
        seconds, flat = timed(lambda: simple.ColonFlatten(Input=surface, Centerline=source))
        report_sheet(what, simple.servermanager.Fetch(flat), seconds)
        simple.Delete(flat)
    print("peak memory %.0f MB" % peak_mb())


main()
