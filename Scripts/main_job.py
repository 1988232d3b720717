"""FoldRemoval main job: CT volume in, fold-free flattened colon out (run with pvbatch).

Stages, each a filter of the plugin (or of ParaView), timed and printed one per line:

    volume        the built-in Colon CT Phantom, or --input (DICOM series folder, .mha/.mhd,
                  .nrrd/.nhdr, .nii/.nii.gz, .vti)
    lumen         Colon Lumen Surface   (air-mucosa isosurface of the lumen)
    centerline    Colon Centerline      (minimal path through the lumen's distance map)
    flatten       Colon Flatten         (cut open along the centerline, laid out as a sheet)
    trim          ParaView's Threshold on ArcLength: the sheet's ends are cut straight at the
                  arc lengths where the full circumference exists, so the stretch's end bands
                  clamp the whole width (a ragged end would be pulled at one corner only)
    stretch       Quasistatic Stretch   (neo-Hookean membrane, automatic stop)
    metrics       Fold Metrics          (fold/polyp height, curvature, width before vs after,
                  and the fold heights at every load step)

Results (in --output, default ./results; written to a scratch folder first and moved in only
when every stage succeeded, so a failure leaves nothing half-written):

    lumen_surface.vtp          the lumen surface (inline binary VTK XML)
    centerline.vtp             the centerline with ArcLength, Radius and its frame
    sheet.vtp                  the flattened, trimmed sheet before stretching
    sheet_stretched.vtp        the same points after the stretch (default stop)
    metrics.csv                Fold Metrics: one row per fold and polyp, before / after / change
    fold_height_per_step.csv   every fold's height (mm) at every load step
    colon_3d.png               the lumen surface in 3-D with its centerline
    sheet_before_after.png     the sheet before (top) and after (bottom), same scale, coloured
                               by height above the sheet
    fold_height_per_step.png   the fold heights against the load step
    main_job.pvsm              ParaView state: the whole pipeline with those three views

Usage:  pvbatch --force-offscreen-rendering Scripts/main_job.py [--input VOLUME] [--output DIR]
        [stage options; --help lists them]
The plugin is found from --plugin, else $FOLDREMOVAL_PLUGIN, else by name in PV_PLUGIN_PATH.
Any error prints one line "main_job: error: ..." and exits with status 1.
"""
import argparse
import csv
import os
import re
import shutil
import sys
import tempfile
import time

from paraview import simple, servermanager

FEATURE_NAMES = {0: "wall", 1: "fold", 2: "polyp"}
PHANTOM_PRESETS = {"test": "Test (small)", "sharp-bend": "Sharp bend", "benchmark": "Benchmark 512x512x400"}
# The state file's views, by the name the GUI shows (and the state test looks them up by).
VIEW_NAMES = ("Colon in 3-D", "Sheet before and after", "Fold height per load step")
VOLUME_EXTENSIONS = (".mha", ".mhd", ".nrrd", ".nhdr", ".nii", ".nii.gz", ".vti")


class JobError(Exception):
    """A failure the user can act on; printed as one line."""


def parse_args(argv):
    parser = argparse.ArgumentParser(
        prog="main_job.py", description="Removes haustral folds from a CT colonography volume "
        "(default: the built-in Colon CT Phantom) and measures the folds and polyps before and after.")
    parser.add_argument("--input", help="CT volume: a DICOM series folder, .mha/.mhd, .nrrd/.nhdr, "
                        ".nii/.nii.gz or .vti (default: the built-in Colon CT Phantom)")
    parser.add_argument("--output", default=os.path.join(os.getcwd(), "results"),
                        help="results folder (created; files of the same name are replaced)")
    parser.add_argument("--plugin", default=os.environ.get("FOLDREMOVAL_PLUGIN", ""),
                        help="path of FoldRemoval.so")
    parser.add_argument("--no-images", action="store_true", help="skip the PNG images and the state file")

    volume = parser.add_argument_group("volume")
    volume.add_argument("--phantom", choices=sorted(PHANTOM_PRESETS), default="test",
                        help="Colon CT Phantom preset when no --input is given (default test)")
    volume.add_argument("--scalars", help="point array in Hounsfield units (default: HU if present, "
                        "else the active scalars)")

    lumen = parser.add_argument_group("lumen surface")
    lumen.add_argument("--isovalue", type=float, default=-500.0, help="air-mucosa isovalue in HU (default -500)")
    lumen.add_argument("--seed", type=float, nargs=3, metavar=("X", "Y", "Z"),
                       help="a point in the lumen's air, in mm (default: the largest air component "
                       "touching no volume edge)")
    lumen.add_argument("--smoothing", action="store_true", help="windowed-sinc smoothing of the surface")
    lumen.add_argument("--decimate", type=float, default=0.0, metavar="FRACTION",
                       help="quadric decimation: fraction of triangles to remove (default 0 = off)")

    centerline = parser.add_argument_group("centerline")
    centerline.add_argument("--start", type=float, nargs=3, metavar=("X", "Y", "Z"),
                            help="first end point of the centerline in mm (with --end; default automatic)")
    centerline.add_argument("--end", type=float, nargs=3, metavar=("X", "Y", "Z"), help="second end point in mm")

    flatten = parser.add_argument_group("flatten")
    flatten.add_argument("--cut-angle", type=float, default=0.0,
                         help="angle of the cut around the centerline in degrees (default 0)")
    flatten.add_argument("--trim-margin", type=float, default=1.0,
                         help="extra length in mm cut off each straightened end (default 1)")

    stretch = parser.add_argument_group("stretch (material, load, stop rule)")
    stretch.add_argument("--youngs-modulus", type=float, default=50000.0, help="Pa (default 50000, the paper's)")
    stretch.add_argument("--poisson-ratio", type=float, default=1e-10, help="(default 1e-10, the paper's)")
    stretch.add_argument("--thickness", type=float, default=1.0, help="wall thickness in mm (default 1)")
    stretch.add_argument("--bending-length", type=float, default=0.1,
                         help="regularising bending length in mm (default 0.1)")
    stretch.add_argument("--load-steps", type=int, default=20, help="number of load steps (default 20)")
    stretch.add_argument("--end-force", type=float, default=0.0,
                         help="force in N on each end (default 0 = automatic)")
    stretch.add_argument("--stretch-ratio", type=float,
                         help="prescribe the end-to-end stretch instead of end forces (e.g. 1.2)")
    stretch.add_argument("--end-band", type=float, default=2.0, help="width of the clamped end bands in mm (default 2)")
    stretch.add_argument("--stop-stretch", type=float, default=1.005,
                         help="automatic stop when the median principal stretch reaches this (default 1.005)")
    stretch.add_argument("--no-auto-stop", action="store_true", help="apply the whole load (no automatic stop)")

    metrics = parser.add_argument_group("metrics")
    metrics.add_argument("--curvature-radius", type=float, default=1.5,
                         help="neighbourhood radius of the curvature fit in mm (default 1.5)")
    metrics.add_argument("--detect-features", action="store_true",
                         help="detect folds and polyps by shape even when the volume carries FeatureId labels")
    return parser.parse_args(argv)


def load_plugin(path):
    if hasattr(simple, "FoldPhantom"):
        return  # already loaded (by PV_PLUGIN_PATH, or by a calling script)
    if path:
        if not os.path.isfile(path):
            raise JobError("plugin %s not found; build first (bash Scripts/setup.sh)" % path)
        simple.LoadPlugin(path, remote=False, ns=simple.__dict__)
    if not hasattr(simple, "FoldPhantom"):
        raise JobError("the FoldRemoval plugin is not loaded; pass --plugin PATH/FoldRemoval.so "
                       "or set PV_PLUGIN_PATH to its folder")


class CapturedMessages:
    """Collects VTK's error and warning text while a stage runs, and keeps VTK's logger off
    the terminal meanwhile, so that a failure is reported once, by this script. (Python's
    print also goes through vtkOutputWindow in pvbatch, so the original window is restored
    before anything is printed.)"""

    def __enter__(self):
        from vtkmodules.vtkCommonCore import vtkLogger, vtkOutputWindow, vtkStringOutputWindow
        self._previous = vtkOutputWindow.GetInstance()
        self._window = vtkStringOutputWindow()
        vtkOutputWindow.SetInstance(self._window)
        self._verbosity = vtkLogger.GetCurrentVerbosityCutoff()
        vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_OFF)
        return self

    def __exit__(self, *exc):
        from vtkmodules.vtkCommonCore import vtkLogger, vtkOutputWindow
        vtkLogger.SetStderrVerbosity(self._verbosity)
        vtkOutputWindow.SetInstance(self._previous)
        self.text = self._window.GetOutput()
        return False

    def messages(self, kind):
        """The messages of one kind ('ERROR' or 'Warning'), without VTK's location prefix."""
        found = []
        lines = self.text.splitlines()
        for number, line in enumerate(lines):
            if not line.startswith(kind + ": In ") or number + 1 >= len(lines):
                continue
            message = re.sub(r"^\w+ \(0x[0-9a-f]+\): ", "", lines[number + 1]).strip()
            if message and "returned failure for request" not in message:
                found.append(message)
        return found


# Errors VTK reported while proxies were created or set up (ParaView may run a filter's
# RequestInformation then); the next stage reports them as its own.
pending_errors = []


def quietly(function, *args, **kwargs):
    """Calls function with VTK's messages captured; keeps its errors for the next stage."""
    with CapturedMessages() as captured:
        result = function(*args, **kwargs)
    pending_errors.extend(captured.messages("ERROR"))
    return result


def reset_peak_memory():
    """Starts a new stage's peak of resident memory (Linux: writing 5 to /proc/self/clear_refs
    resets VmHWM); elsewhere the peaks are the process's since its start."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
    except OSError:
        pass


def peak_memory_mb():
    """Peak resident memory (VmHWM) since the last reset_peak_memory(), in MB; 0 if unknown."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024.0
    except (OSError, ValueError, IndexError):
        pass
    return 0.0


def run_stage(label, proxy, expect_points=True, port=0, new_peak=True):
    """Updates proxy, prints the stage's time, peak resident memory and warnings; raises JobError
    with the filter's own first error message if it failed or produced nothing. new_peak=False:
    the stage began earlier (reset_peak_memory() was called when it did)."""
    if new_peak:
        reset_peak_memory()
    start = time.perf_counter()
    with CapturedMessages() as captured:
        proxy.UpdatePipeline()
        info = proxy.GetDataInformation(port)
    elapsed = time.perf_counter() - start
    errors = pending_errors + captured.messages("ERROR")
    del pending_errors[:]
    if errors or (expect_points and info.GetNumberOfPoints() == 0):
        reason = errors[0] if errors else "the output is empty"
        raise JobError("%s failed: %s" % (label, reason))
    print("%-12s %7.2f s %7.0f MB peak   %s" % (label, elapsed, peak_memory_mb(), describe(info)))
    for warning in captured.messages("Warning"):
        print("             warning: %s" % warning)
    sys.stdout.flush()
    return elapsed


def describe(info):
    if info.GetDataSetTypeAsString() == "vtkImageData":
        e = info.GetExtent()
        return "%d x %d x %d voxels" % (e[1] - e[0] + 1, e[3] - e[2] + 1, e[5] - e[4] + 1)
    return "%d points, %d cells" % (info.GetNumberOfPoints(), info.GetNumberOfCells())


def open_volume(path):
    """A reader proxy for the user's volume, or JobError naming what is wrong."""
    if not os.path.exists(path):
        raise JobError("input %s does not exist" % path)
    if os.path.isdir(path):
        files = [f for f in os.listdir(path) if os.path.isfile(os.path.join(path, f))]
        if not files:
            raise JobError("input folder %s is empty; give a DICOM series folder or a volume file" % path)
        return quietly(simple.DICOMReaderdirectory, FileName=path), "DICOM series"
    lower = path.lower()
    if not lower.endswith(VOLUME_EXTENSIONS):
        raise JobError("input %s: unsupported file type; give a DICOM series folder or a %s file"
                       % (path, "/".join(VOLUME_EXTENSIONS)))
    if lower.endswith((".nii", ".nii.gz")):
        # Debian's ParaView has no NIfTI reader proxy; the plugin declares one for VTK's.
        return quietly(simple.NIfTIImageReader, FileName=path), "NIfTI"
    with CapturedMessages():
        try:
            reader = simple.OpenDataFile(path)
        except RuntimeError:
            reader = None
    if reader is None:
        raise JobError("input %s cannot be read (not a valid %s file)" % (path, os.path.splitext(lower)[1]))
    return reader, reader.GetXMLLabel()


def hounsfield_source(reader, label, requested):
    """Returns (proxy, array name, seconds) giving the volume in HU: picks the array and applies
    a NIfTI header's scl_slope/scl_inter (VTK's NIfTI reader gives the stored values)."""
    elapsed = run_stage("volume", reader)
    info = reader.GetDataInformation()
    if info.GetDataSetTypeAsString() != "vtkImageData":
        raise JobError("input is a %s, not a volume (vtkImageData); give a CT volume"
                       % info.GetDataSetTypeAsString())
    arrays = [reader.PointData[i] for i in range(len(reader.PointData))]
    names = [a.Name for a in arrays if a.GetNumberOfComponents() == 1]
    if requested:
        if requested not in names:
            raise JobError("input has no single-component point array %r (it has: %s)"
                           % (requested, ", ".join(names) or "none"))
        name = requested
    elif "HU" in names:
        name = "HU"
    elif names:
        name = names[0]
    else:
        raise JobError("input has no single-component point array to read Hounsfield units from")
    if label == "NIfTI":
        # VTK's NIfTI reader gives the stored values and reports the header's scaling apart
        # (the DICOM reader applies RescaleSlope/Intercept itself).
        header = reader.GetClientSideObject()
        slope, intercept = header.GetRescaleSlope(), header.GetRescaleIntercept()
        if slope == 0.0:  # NIfTI: scl_slope 0 means "no scaling"
            slope, intercept = 1.0, 0.0
        if (slope, intercept) != (1.0, 0.0):
            reader = simple.Calculator(Input=reader, ResultArrayName="HU",
                                       Function="%r*%s+%r" % (slope, name, intercept))
            reader.ResultArrayType = "Float"
            name = "HU"
            print("             %s rescale applied: HU = %g x stored + %g" % (label, slope, intercept))
    return reader, name, elapsed


def sheet_trim_range(sheet, margin):
    """Arc-length range [a, b] in which the sheet spans the full circumference: a is past the
    farthest point of the first open end, b before the nearest point of the last one."""
    from vtkmodules.numpy_interface import dataset_adapter as dsa
    edges = simple.FeatureEdges(Input=sheet, BoundaryEdges=1, FeatureEdges=0, NonManifoldEdges=0, ManifoldEdges=0)
    points = dsa.WrapDataObject(servermanager.Fetch(edges)).Points
    simple.Delete(edges)
    width = sheet.GetDataInformation().GetBounds()[3]
    tolerance = 1e-6 * max(width, 1.0)
    ends = points[(points[:, 1] > tolerance) & (points[:, 1] < width - tolerance)]
    if len(ends) < 2:
        raise JobError("trim failed: the flattened sheet has no open ends (is the lumen closed?)")
    middle = 0.5 * (ends[:, 0].min() + ends[:, 0].max())
    first, last = ends[ends[:, 0] < middle], ends[ends[:, 0] >= middle]
    if len(first) == 0 or len(last) == 0:
        raise JobError("trim failed: the sheet has only one open end")
    a, b = float(first[:, 0].max()) + margin, float(last[:, 0].min()) - margin
    if b - a < 10.0:
        raise JobError("trim failed: less than 10 mm of the colon has its full circumference "
                       "(%.1f mm); the volume holds too little colon" % (b - a))
    return a, b


def trimmed(sheet, a, b):
    """The sheet's triangles whose three points all lie in [a, b] of ArcLength (whole
    triangles are kept, so every point keeps its exact arrays such as FeatureId)."""
    threshold = simple.Threshold(Input=sheet, Scalars=["POINTS", "ArcLength"],
                                 LowerThreshold=a, UpperThreshold=b, ThresholdMethod="Between")
    threshold.AllScalars = 1
    return simple.ExtractSurface(Input=threshold)


def fetch_table(proxy, port):
    from vtkmodules.numpy_interface import dataset_adapter as dsa
    return dsa.WrapDataObject(servermanager.Fetch(proxy, idx=port)).RowData


def fold_heights_per_step(metrics, stretch):
    """[(step, time, {fold id: height mm})] over every stored load step."""
    rows = []
    times = list(stretch.TimestepValues) if stretch.TimestepValues else [0.0]
    with CapturedMessages():  # the final step's warnings were printed by its stage already
        for step, t in enumerate(times):
            metrics.UpdatePipeline(time=t)
            table = fetch_table(metrics, 1)
            heights = {int(i): float(h) for i, ty, h in zip(table["FeatureId"], table["FeatureType"],
                                                          table["HeightAfter_mm"]) if int(ty) == 1}
            rows.append((step, t, heights))
        metrics.UpdatePipeline(time=times[-1])
    return rows


def write_polydata(proxy, path, port=0):
    writer = simple.XMLPolyDataWriter(Input=simple.OutputPort(proxy, port), FileName=path)
    writer.DataMode = "Binary"  # appended XML cannot be read back by this ParaView
    writer.UpdatePipeline()
    simple.Delete(writer)


def write_table(proxy, path, port):
    writer = simple.CSVWriter(Input=simple.OutputPort(proxy, port), FileName=path)
    writer.UpdatePipeline()
    simple.Delete(writer)


def write_heights_csv(rows, path):
    folds = sorted({i for _, _, h in rows for i in h})
    with open(path, "w", newline="") as f:
        out = csv.writer(f)
        out.writerow(["LoadStep", "TimeValue"] + ["Fold%d_Height_mm" % i for i in folds])
        for step, t, heights in rows:
            out.writerow([step, t] + ["%.6g" % heights.get(i, float("nan")) for i in folds])
    return folds


def before_after_view(sheet, stretched, sheet_width, name, size=(1200, 900), height_range=(-1.0, 6.0)):
    """A render view with the sheet before stretching above the sheet after, at the same
    scale (parallel projection, top-down), coloured by the height z above the sheet."""
    view = simple.CreateRenderView(ViewSize=list(size))
    simple.RenameView(name, view)
    view.OrientationAxesVisibility = 1
    height_lut = simple.GetColorTransferFunction("Height_mm")
    height_lut.ApplyPreset("Viridis (matplotlib)", True)
    displays = []
    offset = 0.0
    for proxy, label in ((sheet, "before"), (stretched, "after")):
        height = simple.Calculator(Input=proxy, ResultArrayName="Height_mm", Function="coordsZ")
        placed = simple.Transform(Input=height)
        placed.Transform.Translate = [0.0, offset, 0.0]
        display = simple.Show(placed, view)
        simple.ColorBy(display, ("POINTS", "Height_mm"))
        display.LookupTable = height_lut
        displays.append(display)
        text = simple.Text(Text="%s stretching" % label)
        text_display = simple.Show(text, view)
        text_display.WindowLocation = "Upper Left Corner" if label == "before" else "Lower Left Corner"
        text_display.FontSize = 14
        offset -= 1.25 * sheet_width
    height_lut.RescaleTransferFunction(*height_range)
    displays[0].SetScalarBarVisibility(view, True)
    view.CameraParallelProjection = 1
    view.CameraPosition = [0.0, -0.35, 1.0]
    view.CameraFocalPoint = [0.0, 0.0, 0.0]
    view.CameraViewUp = [0.0, 1.0, 0.0]
    view.ResetCamera()
    return view


def build_views(lumen, centerline, sheet, stretched, heights_csv, folds, kinds, scratch, sheet_width):
    """The three views of the results (also saved in the state file), rendered to PNG."""
    layout = simple.CreateLayout("Fold Removal")

    colon_view = simple.CreateRenderView(ViewSize=[900, 700])
    simple.RenameView(VIEW_NAMES[0], colon_view)
    simple.AssignViewToLayout(view=colon_view, layout=layout, hint=0)
    colon_view.OrientationAxesVisibility = 1
    lumen_display = simple.Show(lumen, colon_view)
    if "FeatureType" in lumen.PointData.keys():
        simple.ColorBy(lumen_display, ("POINTS", "FeatureType"))
        lumen_display.LookupTable = simple.GetColorTransferFunction("FeatureType")
        lumen_display.LookupTable.ApplyPreset("Rainbow Uniform", True)
        lumen_display.LookupTable.RescaleTransferFunction(0.0, 2.0)
    else:
        lumen_display.DiffuseColor = [0.95, 0.75, 0.65]
    lumen_display.Opacity = 0.5
    tube = simple.Tube(Input=centerline, Radius=0.6)
    tube_display = simple.Show(tube, colon_view)
    simple.ColorBy(tube_display, None)
    tube_display.DiffuseColor = [0.1, 0.2, 0.9]
    colon_view.CameraPosition = [1.0, -1.6, 0.8]
    colon_view.CameraFocalPoint = [0.0, 0.0, 0.0]
    colon_view.CameraViewUp = [0.0, 0.0, 1.0]
    colon_view.ResetCamera()

    sheet_view = before_after_view(sheet, stretched, sheet_width, VIEW_NAMES[1])
    simple.AssignViewToLayout(view=sheet_view, layout=layout, hint=0)

    chart_view = simple.CreateView("XYChartView", ViewSize=[900, 500])
    simple.RenameView(VIEW_NAMES[2], chart_view)
    simple.AssignViewToLayout(view=chart_view, layout=layout, hint=0)
    chart_view.LeftAxisTitle = "fold height (mm)"
    chart_view.BottomAxisTitle = "load step"
    chart_view.ChartTitle = "Fold height during the stretch"
    table = simple.CSVReader(FileName=[heights_csv])
    chart = simple.Show(table, chart_view)
    chart.UseIndexForXAxis = 0
    chart.XArrayName = "LoadStep"
    columns = ["Fold%d_Height_mm" % i for i in folds]
    chart.SeriesVisibility = columns
    chart.SeriesLabel = [label for i, c in zip(folds, columns)
                         for label in (c, "fold %d%s" % (i, " (partial)" if "partial" in kinds.get(i, "") else ""))]

    simple.SaveScreenshot(os.path.join(scratch, "colon_3d.png"), colon_view, ImageResolution=[900, 700])
    simple.SaveScreenshot(os.path.join(scratch, "sheet_before_after.png"), sheet_view, ImageResolution=[1200, 900])
    simple.SaveScreenshot(os.path.join(scratch, "fold_height_per_step.png"), chart_view, ImageResolution=[900, 500])
    return table


def print_summary(metrics_table, features, stretch_log, times):
    print()
    print("Summary")
    print("  %s" % stretch_log)
    print("  stage times: " + ", ".join("%s %.1f s" % t for t in times) + "; total %.1f s" % sum(t[1] for t in times))
    header = ("  %-8s %-30s %9s %9s %9s %11s %11s" %
              ("feature", "kind", "height", "height", "height", "max curv.", "width along"))
    print(header)
    print("  %-8s %-30s %9s %9s %9s %11s %11s" % ("", "", "before mm", "after mm", "change %", "change %", "axis ch. %"))
    groups = {}
    for r in range(len(metrics_table["FeatureId"])):
        fid, ftype = int(metrics_table["FeatureId"][r]), int(metrics_table["FeatureType"][r])
        kind = features.get(fid, FEATURE_NAMES.get(ftype, "?"))
        values = [metrics_table[c][r] for c in ("HeightBefore_mm", "HeightAfter_mm", "HeightChange_percent",
                                              "MaxCurvatureChange_percent", "WidthAlongAxisChange_percent")]
        print("  %-8s %-30s %9.2f %9.2f %9.1f %11.1f %11.1f" % (("%s %d" % (FEATURE_NAMES.get(ftype, "?"), fid)), kind[:30], *values))
        group = ("partial folds" if "partial" in kind else "full-ring folds" if "full-ring" in kind
                 else FEATURE_NAMES.get(ftype, "?") + "s")
        groups.setdefault(group, []).append(values)
    for group, rows in sorted(groups.items()):
        n = len(rows)
        print("  mean over %d %s: height %+.1f %%, max curvature %+.1f %%, width along axis %+.1f %%" % (
            n, group, sum(r[2] for r in rows) / n, sum(r[3] for r in rows) / n, sum(r[4] for r in rows) / n))


def phantom_feature_kinds(phantom):
    """FeatureId -> the phantom's own description ('full-ring fold', 'polyp on the crest of fold 3')."""
    table = servermanager.Fetch(phantom, idx=2)
    ids, descriptions = table.GetColumnByName("FeatureId"), table.GetColumnByName("Description")
    return {int(ids.GetValue(r)): descriptions.GetValue(r) for r in range(table.GetNumberOfRows())
            if int(ids.GetValue(r)) > 0}


def run(args):
    load_plugin(args.plugin)
    times = []
    if args.input:
        reader, label = open_volume(os.path.abspath(args.input))
        volume, scalars, elapsed = hounsfield_source(reader, label, args.scalars)
        times.append(("volume", elapsed))
        features = {}
    else:
        volume = quietly(simple.ColonCTPhantom, Preset=PHANTOM_PRESETS[args.phantom])
        times.append(("volume", run_stage("volume", volume)))
        scalars = args.scalars or "HU"
        features = phantom_feature_kinds(volume)

    lumen = quietly(simple.ColonLumenSurface, Input=volume, Scalars=["POINTS", scalars], IsoValue=args.isovalue)
    centerline = quietly(simple.ColonCenterline, Input=volume, Scalars=["POINTS", scalars], IsoValue=args.isovalue)
    if args.seed:
        for proxy in (lumen, centerline):
            proxy.UseSeedPoint = 1
            proxy.SeedPoint = args.seed
    if args.smoothing:
        lumen.Smoothing = 1
    if args.decimate > 0.0:
        lumen.Decimation = 1
        lumen.TargetReduction = args.decimate
    if (args.start is None) != (args.end is None):
        raise JobError("give both --start and --end, or neither")
    if args.start:
        centerline.UseEndPoints = 1
        centerline.StartPoint = args.start
        centerline.EndPoint = args.end
    for proxy, label in ((volume, "CT volume"), (lumen, "Lumen Surface"), (centerline, "Centerline")):
        simple.RenameSource(label, proxy)
    times.append(("lumen", run_stage("lumen", lumen)))
    times.append(("centerline", run_stage("centerline", centerline)))

    flat = quietly(simple.ColonFlatten, Input=lumen, Centerline=centerline, CutAngle=args.cut_angle)
    simple.RenameSource("Flattened Sheet", flat)
    times.append(("flatten", run_stage("flatten", flat)))
    reset_peak_memory()
    start = time.perf_counter()
    a, b = quietly(sheet_trim_range, flat, args.trim_margin)
    sheet = quietly(trimmed, flat, a, b)
    times.append(("trim", run_stage("trim", sheet, new_peak=False) + time.perf_counter() - start))
    simple.RenameSource("Trimmed Sheet", sheet)
    print("             kept arc length %.1f .. %.1f mm" % (a, b))

    # Timed from the proxy's creation: the stretch solves as soon as ParaView asks for its
    # time steps, which creating the proxy does.
    reset_peak_memory()
    start = time.perf_counter()
    with CapturedMessages() as captured:
        stretch = simple.QuasistaticStretch(
            Input=sheet, YoungsModulus=args.youngs_modulus, PoissonRatio=args.poisson_ratio,
            Thickness=args.thickness, BendingLength=args.bending_length, NumberOfLoadSteps=args.load_steps,
            EndForce=args.end_force, EndBandWidth=args.end_band, StopStretch=args.stop_stretch,
            AutomaticStop=0 if args.no_auto_stop else 1)
        if args.stretch_ratio:
            stretch.LoadMode = "Prescribed Stretch"
            stretch.StretchRatio = args.stretch_ratio
    if captured.messages("ERROR"):
        raise JobError("stretch failed: %s" % captured.messages("ERROR")[0])
    simple.RenameSource("Stretched Sheet", stretch)
    times.append(("stretch", run_stage("stretch", stretch, new_peak=False) + time.perf_counter() - start))
    # The solve ran when the proxy was created: its warnings (an unconverged load step) were
    # captured then.
    for warning in captured.messages("Warning"):
        print("             warning: %s" % warning)
    log = servermanager.Fetch(stretch).GetFieldData()
    steps = log.GetArray("LoadStep")
    final = steps.GetValue(steps.GetNumberOfTuples() - 1) if steps and steps.GetNumberOfTuples() else 0
    separation = log.GetArray("SeparationRatio")
    status = log.GetAbstractArray("Status").GetValue(0)
    if status != "ok":
        stop = "%s (%s)" % (status.upper(), log.GetAbstractArray("StatusMessage").GetValue(0))
    elif log.GetArray("StoppedAutomatically").GetValue(0):
        stop = "stopped automatically"
    else:
        stop = "whole load applied"
    stretch_log = "stretch: %d points, %s after %d load steps (%d requested; a step that does not converge is halved), end-to-end stretch %.3f" % (
        stretch.GetDataInformation().GetNumberOfPoints(), stop, final, args.load_steps,
        separation.GetValue(separation.GetNumberOfTuples() - 1) if separation else 1.0)

    metrics = quietly(simple.FoldMetrics, Input=stretch, Reference=sheet, CurvatureRadius=args.curvature_radius)
    if args.detect_features or "FeatureId" not in lumen.PointData.keys():
        metrics.FeatureSource = "Automatic Detection"
    start = time.perf_counter()
    run_stage("metrics", metrics)
    per_step = fold_heights_per_step(metrics, stretch)
    times.append(("metrics", time.perf_counter() - start))
    return dict(volume=volume, lumen=lumen, centerline=centerline, sheet=sheet, stretch=stretch,
                metrics=metrics, per_step=per_step, features=features, times=times, stretch_log=stretch_log)


def write_results(job, scratch, images):
    write_polydata(job["lumen"], os.path.join(scratch, "lumen_surface.vtp"))
    write_polydata(job["centerline"], os.path.join(scratch, "centerline.vtp"))
    write_polydata(job["sheet"], os.path.join(scratch, "sheet.vtp"))
    write_polydata(job["stretch"], os.path.join(scratch, "sheet_stretched.vtp"))
    write_table(job["metrics"], os.path.join(scratch, "metrics.csv"), 1)
    heights_csv = os.path.join(scratch, "fold_height_per_step.csv")
    folds = write_heights_csv(job["per_step"], heights_csv)
    if images:
        width = job["sheet"].GetDataInformation().GetBounds()[3]
        table = build_views(job["lumen"], job["centerline"], job["sheet"], job["stretch"], heights_csv,
                            folds, job["features"], scratch, width)
        return table
    return None


def main(argv):
    args = parse_args(argv)
    output = os.path.abspath(args.output)
    del pending_errors[:]
    try:
        job = run(args)
        os.makedirs(output, exist_ok=True)
        scratch = tempfile.mkdtemp(prefix=".main_job.", dir=output)
        try:
            table = write_results(job, scratch, not args.no_images)
            if table is not None:
                # The state's chart reads the CSV from where it ends up, not from the scratch folder.
                table.FileName = [os.path.join(output, "fold_height_per_step.csv")]
                simple.SaveState(os.path.join(scratch, "main_job.pvsm"))
            # Views hold OpenGL contexts that must go before pvbatch closes the X display.
            for view in list(simple.GetViews()):
                simple.Delete(view)
            for name in sorted(os.listdir(scratch)):
                shutil.move(os.path.join(scratch, name), os.path.join(output, name))
                print("wrote %s" % os.path.join(output, name))
        finally:
            shutil.rmtree(scratch, ignore_errors=True)
        print_summary(fetch_table(job["metrics"], 1), job["features"], job["stretch_log"], job["times"])
    except JobError as error:
        print("main_job: error: %s" % error, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
