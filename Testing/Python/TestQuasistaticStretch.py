"""The Quasistatic Stretch filter in pvbatch: on the paper's Fold Phantom presets (Fig. 2a and
2d, on a coarser mesh than the presets' 0.4 mm to keep the test fast) the default run (end
forces, automatic force and stop) flattens the fold at least as much as the paper reports while
the flat-wall polyp keeps its width and curvature (measured with Fold Metrics against the
phantom); the output keeps the input's points, order and arrays and adds Displacement and the
stretch fields; the converged load steps are published as time steps t <= 0 (0 = final) and an
earlier time gives an earlier, less stretched state; the field-data log; progress and abort; an
unconverged step's warning; a clear error with an empty output for each kind of bad input; Fold
Growth on the issue's partial-fold study sheet, and its Polyp Stiffness Factor keeping the
polyps' shape."""
import math
import time

import numpy as np

import foldremoval_testing as ft

simple = ft.load_plugin()
from foldremoval_job.paper import (FLAT_POLYP, FOLD, FOLD_POLYP, PAPER, crest_line_curvature,  # noqa: E402
                                   partial_fold_study_sheet)
from paraview import servermanager  # noqa: E402
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402
from vtkmodules.vtkCommonDataModel import vtkDataObject, vtkPolyData  # noqa: E402

# The presets mesh at 0.4 mm (about 20k points); 0.8 mm (5.4k points) keeps each solve to a few
# seconds while the fold (20 mm wide) and polyps (4 mm radius) are still well resolved. The
# curvature fit radius grows with it (Fold Metrics' default 1.5 mm is meant for finer meshes).
SPACING = 0.8
CURVATURE_RADIUS = 2.0


def field_array(data, name):
    array = data.GetFieldData().GetAbstractArray(name)
    if array is None:
        ft.fail("field array %r missing" % name)
    if hasattr(array, "GetNumberOfComponents") and array.IsNumeric():
        return vtk_to_numpy(array).copy()
    return [array.GetValue(i) for i in range(array.GetNumberOfValues())]


def output_at(proxy, t):
    """The filter's own output after an update at time t (pvbatch runs built-in, so the
    client-side object is the algorithm); a deep copy."""
    proxy.UpdatePipeline(time=t)
    copy = vtkPolyData()
    copy.DeepCopy(proxy.GetClientSideObject().GetOutputDataObject(0))
    copy.GetInformation().Set(vtkDataObject.DATA_TIME_STEP(),
                              proxy.GetClientSideObject().GetOutputDataObject(0).GetInformation().Get(
                                  vtkDataObject.DATA_TIME_STEP()))
    return copy


def fold_height(data, feature_id):
    z = ft.points(data)[:, 2]
    return z[feature_id == FOLD].max() - z[feature_id == 0].mean()


@ft.shared
def stretched_preset(preset):
    """A paper preset meshed at SPACING, stretched with the defaults: (phantom, its surface, the
    stretch, its output, seconds the solve took)."""
    phantom = simple.FoldPhantom(Preset=preset, MeshSpacing=SPACING)
    rest = ft.fetch(phantom)
    start = time.time()
    # Creating the proxy already solves (its time steps are published with its information).
    stretch = simple.QuasistaticStretch(Input=phantom)
    out = ft.fetch(stretch)
    return phantom, rest, stretch, out, time.time() - start


def check_preset(preset):
    """The default stop on a paper preset: the fold comes down at least as much as the paper
    reports, the flat-wall polyp keeps its width and curvature."""
    phantom, rest, stretch, out, seconds = stretched_preset(preset)
    # The default base: a quadric for the polyps (the crest polyp measured from the fold), a
    # plane for the fold (its base ring, two strips across the sheet, cannot pin a quadric down).
    metrics = simple.FoldMetrics(Input=stretch, Reference=phantom, CurvatureRadius=CURVATURE_RADIUS)
    table = ft.feature_table(metrics, 1)
    before = simple.FoldMetrics(Input=phantom, CurvatureRadius=CURVATURE_RADIUS, FeatureSource="Curvature Only")
    crest_before = crest_line_curvature(ft.fetch(before), rest, preset, SPACING)
    crest_after = crest_line_curvature(servermanager.Fetch(metrics), rest, preset, SPACING)
    row = {fid: k for k, fid in enumerate(table["FeatureId"])}
    ft.check(sorted(row) == [FOLD, FLAT_POLYP, FOLD_POLYP], "%s: Fold Metrics measured the fold and both polyps" % preset)

    steps = list(stretch.TimestepValues)
    print("%s, mesh spacing %g mm: %d points, solved in %.1f s, %d time steps, log:"
          % (preset, SPACING, rest.GetNumberOfPoints(), seconds, len(steps)))
    for name in ("LoadStep", "LoadFraction", "Load", "StretchPercentile", "Iterations", "Residual", "Converged",
                 "Accepted", "TimeValue"):
        print("  %-18s %s" % (name, np.array2string(field_array(out, name), precision=4, max_line_width=200)))
    print("  status: %s; %s" % (field_array(out, "Status")[0], field_array(out, "StatusMessage")[0]))

    height_drop = -table["HeightChange_percent"][row[FOLD]]
    curvature_drop = 100.0 * (1.0 - crest_after / crest_before)
    feature_curvature_drop = -table["MaxCurvatureChange_percent"][row[FOLD]]
    flat_width = table["WidthAlongAxisChange_percent"][row[FLAT_POLYP]]
    flat_curvature = table["MaxCurvatureChange_percent"][row[FLAT_POLYP]]
    flat_height = table["HeightChange_percent"][row[FLAT_POLYP]]
    fold_polyp_width = table["WidthAlongAxisChange_percent"][row[FOLD_POLYP]]
    fold_polyp_curvature = table["MaxCurvatureChange_percent"][row[FOLD_POLYP]]
    # The paper's reductions, in percent.
    paper_height, paper_curvature = -PAPER[preset]["fold height"], -PAPER[preset]["fold curvature"]
    print("%s: fold height -%.1f %% (paper -%.1f %%; default base), crest curvature %.4f -> "
          "%.4f /mm: -%.1f %% (paper -%.1f %%; Fold Metrics' feature-wide maximum, which the membrane's bend "
          "around the polyp on it sets: -%.1f %%); flat polyp width %+.2f %%, curvature %+.2f %%, height %+.2f %%; "
          "polyp on the fold width %+.1f %% (paper, Fig. 2a crest: +16 %%), curvature %+.1f %%"
          % (preset, height_drop, paper_height, crest_before,
             crest_after, curvature_drop, paper_curvature, feature_curvature_drop, flat_width, flat_curvature,
             flat_height, fold_polyp_width, fold_polyp_curvature))
    ft.check(height_drop >= paper_height, "%s: fold height reduced by %.1f %% >= %.1f %% (paper)"
             % (preset, height_drop, paper_height))
    ft.check(curvature_drop >= paper_curvature, "%s: crest curvature reduced by %.1f %% >= %.1f %% (paper)"
             % (preset, curvature_drop, paper_curvature))
    ft.check(abs(flat_width) <= 2.0, "%s: flat polyp width changed by %+.2f %% (limit 2 %%)" % (preset, flat_width))
    ft.check(abs(flat_curvature) <= 5.0,
             "%s: flat polyp curvature changed by %+.2f %% (limit 5 %%)" % (preset, flat_curvature))
    ft.check(math.isfinite(fold_polyp_width), "%s: the fold polyp's width change is measured" % preset)
    ft.check(feature_curvature_drop >= 70.0, "%s: the fold's own maximum curvature reduced by %.1f %% >= 70 %%"
             % (preset, feature_curvature_drop))
    for proxy in (before, metrics):
        simple.Delete(proxy)


GRID = """
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import vtkCellArray
nx, ny = 21, 6
pts = vtkPoints()
pts.SetDataTypeToDouble()
for j in range(ny):
    for i in range(nx):
        pts.InsertNextPoint(float(i), float(j), 0.0)
tris = []
for j in range(ny - 1):
    for i in range(nx - 1):
        a = j * nx + i
        tris += [(a, a + 1, a + nx + 1), (a, a + nx + 1, a + nx)]
%s
cells = vtkCellArray()
for t in tris:
    cells.InsertNextCell(3, list(t))
output = self.GetOutput()
output.SetPoints(pts)
output.SetPolys(cells)
"""


def grid(modification=""):
    return simple.ProgrammableSource(OutputDataSetType="vtkPolyData", Script=GRID % modification)


@ft.section
def fig_2a_default_stop():
    """Fig. 2a at the default stop."""
    check_preset("Paper Fig. 2a")


@ft.section
def output_structure():
    """Fig. 2a's output: the input's points, cells and arrays, Displacement and the stretch fields."""
    _, rest, _, out, _ = stretched_preset("Paper Fig. 2a")
    n = rest.GetNumberOfPoints()
    ft.check(out.GetNumberOfPoints() == n and out.GetNumberOfCells() == rest.GetNumberOfCells(),
             "same number of points (%d) and cells (%d) as the input" % (n, rest.GetNumberOfCells()))
    ft.check(np.array_equal(vtk_to_numpy(out.GetPolys().GetConnectivityArray()),
                            vtk_to_numpy(rest.GetPolys().GetConnectivityArray())), "the same cells, in the same order")
    pd = rest.GetPointData()
    for a in range(pd.GetNumberOfArrays()):
        name = pd.GetArrayName(a)
        ft.check(np.array_equal(ft.point_array(out, name), ft.point_array(rest, name)),
                 "input point array %s passed through unchanged" % name)
    displacement = ft.point_array(out, "Displacement")
    ft.check(np.abs(displacement - (ft.points(out) - ft.points(rest))).max() <= 1e-12,
             "Displacement = output - input points (the same order)")
    ft.check(np.abs(displacement).max() > 1.0, "the surface moved (largest displacement %.2f mm)" % np.abs(displacement).max())
    max_stretch = ft.point_array(out, "MaxPrincipalStretch")
    min_stretch = ft.point_array(out, "MinPrincipalStretch")
    energy = ft.point_array(out, "StrainEnergyDensity")
    ft.check(np.all(max_stretch >= min_stretch - 1e-12) and np.all(np.isfinite(energy)) and energy.min() >= 0.0,
             "MaxPrincipalStretch >= MinPrincipalStretch, energy density finite and >= 0 (max %.3g J/m^3)" % energy.max())
    ft.check(1.004 <= np.median(max_stretch) <= 1.02,
             "median point MaxPrincipalStretch %.5f near the stop stretch 1.005" % np.median(max_stretch))


@ft.section
def field_data_log():
    """Fig. 2a's field-data log."""
    _, _, stretch, out, _ = stretched_preset("Paper Fig. 2a")
    accepted = field_array(out, "Accepted")
    converged = field_array(out, "Converged")
    residual = field_array(out, "Residual")
    ft.check(accepted.sum() >= 2 and np.all(converged[accepted == 1] == 1),
             "the log has %d accepted load steps, all converged" % accepted.sum())
    ft.check(np.all(residual[accepted == 1] <= stretch.Tolerance * (1 + 1e-9)),
             "accepted steps' residuals (max %.2g) within the tolerance" % residual[accepted == 1].max())
    ft.check(len(field_array(out, "Iterations")) == len(accepted) == len(field_array(out, "Energy"))
             == len(field_array(out, "Load")) == len(field_array(out, "LoadStep")), "log columns of equal length")
    iterations = field_array(out, "Iterations")
    krylov, projected = field_array(out, "KrylovIterations"), field_array(out, "ProjectedIterations")
    failures, truncated = field_array(out, "FactorizationFailures"), field_array(out, "TruncatedSolves")
    ft.check(all(len(a) == len(accepted) for a in (krylov, projected, failures, truncated)),
             "the solver counts (CG, projected, failed and truncated solves) per attempt")
    ft.check(np.all(projected <= iterations) and np.all(krylov >= 0) and np.all(failures >= 0)
             and np.all(truncated >= 0) and krylov.sum() > 0,
             "solver counts plausible: %d CG iterations, %d of %d Newton iterations projected"
             % (krylov.sum(), projected.sum(), iterations.sum()))
    seconds = field_array(out, "Seconds")
    ft.check(len(seconds) == len(accepted) and np.all(seconds > 0) and np.all(np.isfinite(seconds)),
             "every attempt's wall time is logged (%.3g s in all)" % seconds.sum())
    ft.check(field_array(out, "BendingLength")[0] == 0.1 and field_array(out, "BendingRigidity")[0] > 0,
             "the bending length used (0.1 mm) and rigidity are reported")
    ft.check(field_array(out, "StoppedAutomatically")[0] == 1 and field_array(out, "Status")[0] == "ok",
             "stopped automatically, status ok")


@ft.section
def time_steps():
    """Fig. 2a's load steps as time steps; a time request solves nothing, a property change solves
    again; abort; an unconverged step."""
    phantom, rest, stretch, out, _ = stretched_preset("Paper Fig. 2a")
    n, feature_id = rest.GetNumberOfPoints(), ft.point_array(rest, "FeatureId")
    max_stretch = ft.point_array(out, "MaxPrincipalStretch")
    accepted = field_array(out, "Accepted")
    steps = np.array(stretch.TimestepValues)
    K = len(steps) - 1
    ft.check(K == accepted.sum() and np.array_equal(steps, np.arange(-K, 1)),
             "time steps t = k - K for k = 0..%d: %s" % (K, steps))
    final = output_at(stretch, 0.0)
    ft.check(np.array_equal(ft.points(final), ft.points(out)), "t = 0 is the final state (the output without a time)")
    ft.check(final.GetInformation().Get(vtkDataObject.DATA_TIME_STEP()) == 0.0, "its DATA_TIME_STEP is 0")
    restState = output_at(stretch, -K)
    ft.check(np.abs(ft.points(restState) - ft.points(rest)).max() == 0.0
             and np.abs(ft.point_array(restState, "MaxPrincipalStretch") - 1.0).max() < 1e-12,
             "t = -K is the rest state (no displacement, stretch 1)")
    previous = output_at(stretch, -1.0)
    between = output_at(stretch, -1.5)
    ft.check(np.array_equal(ft.points(between), ft.points(output_at(stretch, -2.0))), "t = -1.5 snaps to the step t = -2")
    h_final, h_previous = fold_height(final, feature_id), fold_height(previous, feature_id)
    x_extent = lambda d: np.ptp(ft.points(d)[:, 0])
    ft.check(x_extent(previous) < x_extent(final) and h_previous > h_final
             and np.median(ft.point_array(previous, "MaxPrincipalStretch")) < np.median(max_stretch),
             "t = -1 is less stretched: length %.3f < %.3f mm, fold height %.3f > %.3f mm, median stretch %.5f < %.5f"
             % (x_extent(previous), x_extent(final), h_previous, h_final,
                np.median(ft.point_array(previous, "MaxPrincipalStretch")), np.median(max_stretch)))
    ft.check(field_array(previous, "TimeValue")[accepted == 1][-1] == 0.0, "the log's TimeValue of the last step is 0")

    # A time request only picks a stored step: no new solve (no progress events).
    algorithm = stretch.GetClientSideObject()
    progress = []
    tag = algorithm.AddObserver("ProgressEvent", lambda o, e: progress.append(o.GetProgress()))
    source_output = phantom.GetClientSideObject().GetOutputDataObject(0)
    mtimes = (algorithm.GetMTime(), source_output.GetMTime())
    output_at(stretch, -3.0)
    mtimes += (algorithm.GetMTime(), phantom.GetClientSideObject().GetOutputDataObject(0).GetMTime())
    # The executive itself reports 0 and 1 around RequestData; a solve reports every step.
    ft.check(len(progress) <= 2, "a time request does not solve again (%d progress events; MTimes %s)"
             % (len(progress), mtimes))
    stretch.NumberOfLoadSteps = 10
    output_at(stretch, 0.0)
    ft.check(len(progress) > 2 and max(progress) == 1.0, "a property change solves again, with %d progress events"
             % len(progress))

    # Abort: the first progress event aborts; the run stops with a warning and is solved again later.
    algorithm.RemoveObserver(tag)
    tag = algorithm.AddObserver("ProgressEvent", lambda o, e: o.SetAbortExecute(1))
    stretch.NumberOfLoadSteps = 20
    with ft.CapturedMessages() as messages:
        stretch.UpdatePipeline()
    algorithm.RemoveObserver(tag)
    algorithm.SetAbortExecute(0)
    ft.check("aborted" in messages.text, "abort stops the solve with a warning (%s)" % " ".join(messages.text.split())[:160])
    again = output_at(stretch, 0.0)
    ft.check(np.array_equal(ft.points(again), ft.points(out)), "after an abort the next update solves again: same result")

    # An unconverged step: warning naming the step and residual; the last good (here rest) state.
    with ft.CapturedMessages() as messages:
        strict = simple.QuasistaticStretch(Input=phantom, MaximumIterations=1, Tolerance=1e-14)
        strict.UpdatePipeline()
        strict_out = servermanager.Fetch(strict)
    ft.check("warning" in messages.text.lower() and "load step 1" in messages.text and "did not converge" in messages.text
             and "residual" in messages.text,
             "unconverged step warning (%s)" % " ".join(messages.text.split())[:200])
    ft.check(strict_out.GetNumberOfPoints() == n and np.array_equal(ft.points(strict_out), ft.points(rest))
             and list(strict.TimestepValues) == [0.0], "the output is the last converged state (the rest state)")
    ft.check(field_array(strict_out, "Status")[0] == "unconverged step", "status 'unconverged step' in the field data")
    simple.Delete(strict)


@ft.section
def fig_2d_default_stop():
    """Fig. 2d at the default stop."""
    check_preset("Paper Fig. 2d")


@ft.section
def noisy_ct_sheet():
    """A noisy CT sheet, Testing/Data/NoisyCTSheetCrop.vtp: 60 mm of the Colon CT Phantom's
    benchmark sheet (flattened, trimmed; 11,478 points). Its force residual cannot be computed
    more finely than the round-off of the summed element forces, above the tolerance: its load
    steps must converge to that floor."""
    noisy = simple.XMLPolyDataReader(FileName=[ft.test_data("NoisyCTSheetCrop.vtp")])
    noisy_stretch = simple.QuasistaticStretch(Input=noisy, NumberOfLoadSteps=20, EndBandWidth=2.0,
                                              Mechanism="End Pull (paper)")
    noisy_log = ft.fetch(noisy_stretch).GetFieldData()
    noisy_message = noisy_log.GetAbstractArray("StatusMessage").GetValue(0)
    print("  noisy CT sheet: " + noisy_message)
    ft.check(noisy_log.GetAbstractArray("Status").GetValue(0) == "ok", "the noisy CT sheet stretches without an unconverged step")
    ft.check(noisy_log.GetArray("StoppedAutomatically").GetValue(0) == 1, "and stops automatically")
    ft.check("round-off of the forces" in noisy_message, "its steps converge to the round-off of the forces")
    accepted = noisy_log.GetArray("Accepted")
    residual = noisy_log.GetArray("Residual")
    accepted_residuals = [residual.GetValue(i) for i in range(accepted.GetNumberOfTuples()) if accepted.GetValue(i)]
    ft.check(len(accepted_residuals) >= 5 and max(accepted_residuals) <= 100 * 1e-8,
             "at least 5 accepted steps, each within 100 x the tolerance (largest %.2g)" % max(accepted_residuals or [1.0]))
    simple.Delete(noisy_stretch)


@ft.section
def bad_input():
    """Bad input: a clear error and an empty output, no time steps."""
    good = grid()
    ft.check(ft.fetch(simple.QuasistaticStretch(Input=good, EndBandWidth=1.5)).GetNumberOfPoints() == 126,
             "the 126-point test grid itself stretches")
    cases = [
        (simple.Plane(XResolution=10, YResolution=4), {}, "apply Triangulate"),
        (grid("pts.SetPoint(30, float('nan'), 1.0, 0.0)"), {}, "NaN"),
        (grid("tris.append((0, 1, 2))"), {}, "zero area"),
        (grid("tris.append(tris[17])"), {}, "duplicate"),
        (grid("p = pts.InsertNextPoint(5.5, 2.5, 1.0)\ntris.append((2 * nx + 5, 2 * nx + 6, p))"), {}, "non-manifold"),
        (good, {"StretchAxis": [1, 1, 0], "EndBandWidth": 0.05}, "increase End Band Width"),
        (good, {"StretchAxis": [0, 0, 0]}, "zero length"),
        (good, {"StretchAxis": [0, 0, 1]}, "perpendicular to the surface"),
        (simple.TriangleStrips(Input=simple.Triangulate(Input=simple.Plane(XResolution=10, YResolution=4))), {},
         "triangle strips"),
        (good, {"EndForce": 1e4}, "elements would degenerate"),
        (good, {"LoadMode": "Prescribed Stretch", "StretchRatio": 20}, "too large"),
        (good, {"EndBandWidth": 12}, "end bands overlap"),
        (good, {"SolverMaximumTriangleAngle": 45.0}, "maximum triangle angle must be 0 degrees"),
        (good, {"Mechanism": "Fold Growth + End Pull", "GrowthShare": 0.0}, "growth share must lie in (0, 1)"),
        (good, {"Mechanism": "Fold Growth + End Pull", "MaximumFoldWidth": -1.0}, "maximum fold width"),
        (good, {"Mechanism": "Fold Growth + End Pull", "MaximumPolypDiameter": 0.0}, "maximum polyp diameter"),
        (good, {"Mechanism": "Fold Growth + End Pull", "PolypMargin": -1.0}, "polyp margin must be >= 0"),
        (good, {"Mechanism": "Fold Growth + End Pull", "PolypStiffnessFactor": 0.5},
         "Polyp Stiffness Factor must be a finite number >= 1"),
        (good, {"Mechanism": "Fold Growth + End Pull", "InertialMode": 1}, 'set Mechanism to "End Pull (paper)"'),
        (simple.Sphere(Radius=10.0, ThetaResolution=32, PhiResolution=32), {"Mechanism": "Fold Growth + End Pull"},
         "no common side"),
    ]
    # The stretch's own checks come first under either mechanism.
    both = [(source, dict(properties, Mechanism=mechanism), fragment)
            for source, properties, fragment in cases if "Mechanism" not in properties
            for mechanism in ("End Pull (paper)", "Fold Growth + End Pull")]
    for source, properties, fragment in both + [case for case in cases if "Mechanism" in case[1]]:
        bad = simple.QuasistaticStretch(Input=source, **properties)
        text = ft.expect_error(bad, fragment)
        ft.check(list(bad.TimestepValues) == [], "no time steps published after the error (%s)" % fragment)
        print("     message: " + " ".join(text.split())[:240])
        simple.Delete(bad)


@ft.section
def partial_fold_growth():
    """Fold Growth + End Pull on the issue's study sheet (120 x 60 mm, a fold over the middle
    third of the width, polyps on the flat wall and on the fold's side): the partial fold comes
    down where the paper's end pull leaves it, and both polyps keep their own shape."""
    phantom = simple.FoldPhantom(**partial_fold_study_sheet(55))
    columns = ("HeightChange_percent", "RimPlaneWidthChange_percent", "GeodesicDiameterChange_percent",
               "PolypAreaChange_percent")
    changes = {}
    for mechanism in ("End Pull (paper)", "Fold Growth + End Pull"):
        stretch = simple.QuasistaticStretch(Input=phantom, Mechanism=mechanism)
        table = ft.feature_table(simple.FoldMetrics(Input=stretch, Reference=phantom, CurvatureRadius=2.5), 1)
        changes[mechanism] = {int(fid): [table[c][k] for c in columns] for k, fid in enumerate(table["FeatureId"])}
        print("     %s: %s" % (mechanism, {f: ["%+.1f" % x for x in v] for f, v in changes[mechanism].items()}))
    out = ft.fetch(simple.QuasistaticStretch(Input=phantom, Mechanism="Fold Growth + End Pull"))
    region, feature = ft.point_array(out, "PolypRegion"), ft.point_array(out, "FeatureType")
    ft.check(len(set(region[region > 0])) == 2 and np.all(region[feature == 2] > 0),
             "both polyps found as polyp regions, every polyp point inside one")
    ft.check(abs(ft.point_array(out, "FoldGrowthHeight").max() - 5.0) <= 0.3, "the fold's 5 mm height found")
    growth_log = field_array(out, "GrowthFraction")
    ft.check(growth_log.max() == 1.0, "the log's GrowthFraction reaches 1")
    pull, growth = changes["End Pull (paper)"], changes["Fold Growth + End Pull"]
    ft.check(pull[1][0] > -15.0, "the paper's end pull leaves the partial fold (%+.1f %%)" % pull[1][0])
    ft.check(growth[1][0] <= -75.0, "fold growth brings the partial fold down by %.1f %% (>= 75 %%)" % -growth[1][0])
    for polyp in (2, 3):
        ft.check(all(abs(x) <= 2.0 for x in growth[polyp][1:]),
                 "polyp %d keeps its own shape: rim-plane width, geodesic diameter, area %s %%"
                 % (polyp, ", ".join("%+.1f" % x for x in growth[polyp][1:])))


@ft.section
def polyp_stiffness_factor():
    """Polyp Stiffness Factor on the issue's study sheet: with the polyp regions 30 times stiffer
    the flat-wall polyp widens (in its rim plane) by less than half as much as with 1, and the
    partial fold still comes down."""
    phantom = simple.FoldPhantom(**partial_fold_study_sheet(55))
    columns = ("HeightChange_percent", "RimPlaneWidthChange_percent", "MaxCurvatureChange_percent")
    changes = {}
    for factor in (1.0, 30.0):
        stretch = simple.QuasistaticStretch(Input=phantom, Mechanism="Fold Growth + End Pull",
                                            PolypStiffnessFactor=factor)
        table = ft.feature_table(simple.FoldMetrics(Input=stretch, Reference=phantom, CurvatureRadius=2.5), 1)
        changes[factor] = {int(fid): [table[c][k] for c in columns] for k, fid in enumerate(table["FeatureId"])}
        print("     factor %g: %s" % (factor, {f: ["%+.2f" % x for x in v] for f, v in changes[factor].items()}))
    soft, stiff = changes[1.0], changes[30.0]
    ft.check(abs(stiff[2][1]) < 0.5 * abs(soft[2][1]) and abs(soft[2][1]) > 0.5,
             "the stiff wall polyp's rim-plane width changes by %+.2f %% (factor 1: %+.2f %%)"
             % (stiff[2][1], soft[2][1]))
    ft.check(abs(stiff[2][2]) < 0.5 * abs(soft[2][2]),
             "and its maximum curvature by %+.2f %% (factor 1: %+.2f %%)" % (stiff[2][2], soft[2][2]))
    ft.check(stiff[1][0] <= -75.0, "the partial fold comes down by %.1f %% (>= 75 %%)" % -stiff[1][0])
    ft.check(abs(stiff[3][2]) <= 15.0, "the polyp on the fold's side keeps its curvature within 15 %% (%+.2f %%)"
             % stiff[3][2])

ft.run_sections()
