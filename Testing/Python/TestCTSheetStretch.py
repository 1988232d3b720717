"""The pipeline on the benchmark Colon CT Phantom (512 x 512 x 400 voxels) up to a 125 mm piece
of its sheet, which the Quasistatic Stretch must stretch to the automatic stop with every load
step converged. The piece holds no needle triangles (Colon Lumen Surface collapses short edges,
Colon Flatten snaps vertices onto the cut): needles there keep the first load step from
converging. The stretch solves on a copy whose sliver caps are flipped (Solver Maximum Triangle
Angle): the output keeps the piece's triangles, and the solve on the piece's own triangles
reaches nearly the same state with more Newton iterations."""
import numpy as np

import foldremoval_testing as ft

simple = ft.load_plugin()
from vtkmodules.util.numpy_support import vtk_to_numpy

volume = simple.ColonCTPhantom(Preset="Benchmark 512x512x400")
lumen = simple.ColonLumenSurface(Input=volume, Scalars=["POINTS", "HU"])
centerline = simple.ColonCenterline(Input=volume, Scalars=["POINTS", "HU"])
flat = simple.ColonFlatten(Input=lumen, Centerline=centerline)
# The piece of arc length 245..370 mm: three folds, polyps, and the part of the cut where the
# needles were.
piece = simple.Threshold(Input=flat, Scalars=["POINTS", "ArcLength"], LowerThreshold=245.0, UpperThreshold=370.0,
                         AllScalars=1)
sheet = simple.ExtractSurface(Input=piece)
sheet_data = ft.fetch(sheet)
P = ft.points(sheet_data).astype(float)
T = vtk_to_numpy(sheet_data.GetPolys().GetConnectivityArray()).reshape(-1, 3)
area = 0.5 * np.linalg.norm(np.cross(P[T[:, 1]] - P[T[:, 0]], P[T[:, 2]] - P[T[:, 0]]), axis=1)
squares = sum(np.sum((P[T[:, (k + 1) % 3]] - P[T[:, k]]) ** 2, axis=1) for k in range(3))
quality = 4.0 * np.sqrt(3.0) * area / squares
print("piece: %d points, %d triangles; smallest area %.2e mm^2, %d triangles of quality below 0.01"
      % (len(P), len(T), area.min(), np.sum(quality < 0.01)))
ft.check(area.min() > 1e-5, "no needle triangle in the piece (smallest area %.2e mm^2 > 1e-5)" % area.min())

stretch = simple.QuasistaticStretch(Input=sheet)
log = ft.fetch(stretch).GetFieldData()
status = log.GetAbstractArray("Status").GetValue(0)
message = log.GetAbstractArray("StatusMessage").GetValue(0)
print("stretch: %s; %s" % (status, message))
converged = vtk_to_numpy(log.GetArray("Converged"))
accepted = vtk_to_numpy(log.GetArray("Accepted"))
iterations = vtk_to_numpy(log.GetArray("Iterations"))
residual = vtk_to_numpy(log.GetArray("Residual"))
print("load steps: %d attempts, iterations %s, final residuals %s"
      % (len(converged), iterations.tolist(), ["%.1e" % r for r in residual]))
ft.check(status == "ok" and log.GetArray("StoppedAutomatically").GetValue(0) == 1,
         "the piece stretches to the automatic stop (status %s)" % status)
# Nested iteration: the coarse level's steps from the input mesh's start on are superseded by
# the input mesh's own (not accepted, but converged).
superseded = (accepted == 0) & (vtk_to_numpy(log.GetArray("MeshLevel")) > 0)
ft.check(np.all(converged == 1) and np.all((accepted == 1) | superseded),
         "every load step converged at its first attempt (%d attempts, %d coarse steps superseded)"
         % (len(converged), np.sum(superseded)))
ft.check(iterations.max() <= 25 and residual.max() <= 1e-6,
         "at most 25 Newton iterations per step (%d) and residuals within 100 x Tolerance (%.1e)"
         % (iterations.max(), residual.max()))

# Solver Maximum Triangle Angle (default 160): the solve ran on a copy of the piece whose sliver
# caps had their long edge flipped. The output keeps the piece's points and triangles, and the
# solve on the piece's own triangles (0) reaches nearly the same state with more Newton
# iterations on the piece itself.
flips = int(log.GetArray("SolverCapFlips").GetValue(0))
out = ft.fetch(stretch)
out_triangles = vtk_to_numpy(out.GetPolys().GetConnectivityArray()).reshape(-1, 3)
level = vtk_to_numpy(log.GetArray("MeshLevel"))
fine_iterations = int(iterations[level == 0].sum())
own = simple.QuasistaticStretch(Input=sheet, SolverMaximumTriangleAngle=0.0)
own_log = ft.fetch(own).GetFieldData()
own_iterations = int(vtk_to_numpy(own_log.GetArray("Iterations"))[vtk_to_numpy(own_log.GetArray("MeshLevel")) == 0].sum())
moved = np.linalg.norm(ft.points(ft.fetch(own)).astype(float) - ft.points(out).astype(float), axis=1)
print("solver copy: %d cap edges flipped; Newton iterations on the piece %d (its own triangles: %d); the two "
      "final states %.4f mm apart at most (median %.4f mm)" % (flips, fine_iterations, own_iterations, moved.max(),
                                                              np.median(moved)))
ft.check(flips > 0, "the piece's sliver caps were flipped in the solver's copy (%d)" % flips)
ft.check(np.array_equal(out_triangles, T) and out.GetNumberOfPoints() == len(P),
         "the stretched piece keeps the piece's points and triangles")
ft.check(all(np.all(np.isfinite(ft.point_array(out, name))) for name in ("MaxPrincipalStretch", "StrainEnergyDensity")),
         "the stretch and energy arrays, measured on the piece's triangles, are finite")
ft.check(int(own_log.GetArray("SolverCapFlips").GetValue(0)) == 0 and
         own_log.GetAbstractArray("Status").GetValue(0) == "ok",
         "Solver Maximum Triangle Angle 0 solves on the piece's own triangles")
ft.check(own_iterations > fine_iterations,
         "the copy needs fewer Newton iterations on the piece (%d) than its own triangles (%d)"
         % (fine_iterations, own_iterations))
ft.check(np.median(moved) < 0.005 and moved.max() < 0.1,
         "the two triangulations' final states agree (median %.4f mm, at most %.3f mm apart)"
         % (np.median(moved), moved.max()))
print("TestCTSheetStretch passed")
