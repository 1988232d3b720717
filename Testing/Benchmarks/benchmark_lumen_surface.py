"""Benchmark (not a test) of Colon Lumen Surface on the Colon CT Phantom's benchmark preset
(512 x 512 x 400 voxels of 0.7 x 0.7 x 1.0 mm).

In one run: the time of Colon Lumen Surface with its defaults (labelling of the air
components, selection of the lumen, flying edges, normals, labels onto the surface; no
smoothing), the time of ParaView's plain Contour filter at the same isovalue (its defaults:
point normals and scalars on), their ratio (goal <= 1.5), the extra time of the default
smoothing and of decimation, and the process's peak memory (resource.getrusage) after each
step. Each filter runs twice (fresh proxies) and the faster run counts.

Run:  pvbatch Testing/Benchmarks/benchmark_lumen_surface.py [path/to/FoldRemoval.so]
(or set FOLDREMOVAL_PLUGIN). VTK's SMP backend can be chosen with VTK_SMP_BACKEND_IN_USE
(Sequential or STDThread); both filters use the same one.
"""
import os
import resource
import sys
import time

from paraview import simple


def peak_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def timed(make, runs=2):
    """Builds a fresh proxy with make(), updates it and returns the best time and its cell count."""
    best, cells, times = None, 0, []
    for _ in range(runs):
        proxy = make()
        start = time.perf_counter()
        proxy.UpdatePipeline()
        elapsed = time.perf_counter() - start
        cells = proxy.GetDataInformation().GetNumberOfCells()
        simple.Delete(proxy)
        times.append("%.3f" % elapsed)
        best = elapsed if best is None else min(best, elapsed)
    print("  runs: %s s" % ", ".join(times))
    return best, cells


def main():
    plugin = sys.argv[1] if len(sys.argv) > 1 else os.environ.get("FOLDREMOVAL_PLUGIN")
    if not plugin:
        sys.exit("give the path of FoldRemoval.so as argument or in FOLDREMOVAL_PLUGIN")
    simple.LoadPlugin(plugin, remote=False, ns=simple.__dict__)
    from vtkmodules.vtkCommonCore import vtkSMPTools

    print("VTK SMP backend: %s, %d threads" % (vtkSMPTools.GetBackend(),
                                               vtkSMPTools.GetEstimatedNumberOfThreads()))
    baseline = peak_mb()
    phantom = simple.ColonCTPhantom(Preset=1)
    start = time.perf_counter()
    phantom.UpdatePipeline()
    info = phantom.GetDataInformation()
    print("phantom: %d voxels (%s) in %.2f s; peak memory %.0f MB (%.0f MB before)"
          % (info.GetNumberOfPoints(), " x ".join(str(e - b + 1) for b, e in
             zip(info.GetExtent()[0::2], info.GetExtent()[1::2])), time.perf_counter() - start,
             peak_mb(), baseline))
    after_phantom = peak_mb()

    iso = -500.0
    lumen_time, lumen_cells = timed(lambda: simple.ColonLumenSurface(
        Input=phantom, Scalars=["POINTS", "HU"], IsoValue=iso))
    after_lumen = peak_mb()
    print("Colon Lumen Surface (defaults: components + flying edges + normals + labels): "
          "%.3f s, %d triangles; peak memory %.0f MB (+%.0f MB over the phantom)"
          % (lumen_time, lumen_cells, after_lumen, after_lumen - after_phantom))

    contour_time, contour_cells = timed(lambda: simple.Contour(
        Input=phantom, ContourBy=["POINTS", "HU"], Isosurfaces=[iso]))
    after_contour = peak_mb()
    print("plain Contour at %g HU (ParaView defaults): %.3f s, %d triangles (all air-tissue "
          "boundaries); peak memory %.0f MB" % (iso, contour_time, contour_cells, after_contour))
    print("ratio Colon Lumen Surface / Contour: %.2f (goal <= 1.5)" % (lumen_time / contour_time))

    smooth_time, _ = timed(lambda: simple.ColonLumenSurface(
        Input=phantom, Scalars=["POINTS", "HU"], IsoValue=iso, Smoothing=1), runs=1)
    print("with Smoothing on (10 iterations, pass band 0.1): %.3f s, smoothing adds %.3f s"
          % (smooth_time, smooth_time - lumen_time))
    decimate_time, decimate_cells = timed(lambda: simple.ColonLumenSurface(
        Input=phantom, Scalars=["POINTS", "HU"], IsoValue=iso, Decimation=1), runs=1)
    print("with Decimation on (target reduction 0.5): %.3f s (%d triangles), decimation adds %.3f s"
          % (decimate_time, decimate_cells, decimate_time - lumen_time))
    print("peak memory of the whole run: %.0f MB" % peak_mb())


if __name__ == "__main__":
    main()
