"""The main job's results: the data files, the pictures and the ParaView state (the list is in
Scripts/main_job.py's documentation), written to a scratch folder and moved into the output
folder only when all of them are written; and the summary printed at the end."""
import csv
import os
import shutil
import tempfile

from paraview import simple

from .pipeline import table_columns

# The surfaces written, with the job's proxy each comes from.
POLYDATA_FILES = (("lumen_surface.vtp", "lumen"), ("centerline.vtp", "centerline"), ("sheet.vtp", "sheet"),
                  ("sheet_stretched.vtp", "stretch"))
METRICS_FILE = "metrics.csv"
HEIGHTS_FILE = "fold_height_per_step.csv"
DATA_FILES = tuple(name for name, _ in POLYDATA_FILES) + (METRICS_FILE, HEIGHTS_FILE)
# The pictures (with --no-images none of them, nor the state file), with their sizes in pixels.
PICTURES = {"colon_3d.png": (900, 700), "sheet_before_after.png": (1200, 900), "fold_height_per_step.png": (900, 500)}
STATE_FILE = "main_job.pvsm"
# The state file's views, by the name the GUI shows (and the state test looks them up by).
VIEW_NAMES = ("Colon in 3-D", "Sheet before and after", "Fold height per load step")
FEATURE_NAMES = {0: "wall", 1: "fold", 2: "polyp"}


def feature_kinds(job):
    """FeatureId -> description. With automatic detection on a sheet (the table has IsFullRing)
    the detector's own ids and kinds ('full-ring fold (detected)', 'partial fold (detected, 30 %
    of the circumference)'); the phantom's descriptions belong to its labels' ids, which the
    detected ids are not. Otherwise the phantom's descriptions (none for a CT volume)."""
    table = table_columns(job["metrics"], 1)
    if "IsFullRing" not in table:
        return job["features"]
    kinds = {}
    for fid, ftype, full, fraction in zip(table["FeatureId"], table["FeatureType"], table["IsFullRing"],
                                          table["CircumferentialFraction"]):
        if int(ftype) != 1:
            kinds[int(fid)] = "polyp (detected)"
        elif int(full) == 1:
            kinds[int(fid)] = "full-ring fold (detected)"
        else:
            kinds[int(fid)] = "partial fold (detected, %.0f %% of the circumference)" % (100.0 * fraction)
    return kinds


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
    """Writes the per-step fold heights, one row per load step; returns the fold ids."""
    folds = sorted({i for _, _, h in rows for i in h})
    with open(path, "w", newline="") as f:
        out = csv.writer(f)
        out.writerow(["LoadStep", "TimeValue"] + ["Fold%d_Height_mm" % i for i in folds])
        for step, t, heights in rows:
            out.writerow([step, t] + ["%.6g" % heights.get(i, float("nan")) for i in folds])
    return folds


def before_after_view(sheet, stretched, sheet_width, name, size=PICTURES["sheet_before_after.png"],
                      height_range=(-1.0, 6.0)):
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


def colon_view(lumen, centerline, layout):
    """The lumen surface in 3-D, half transparent (coloured by FeatureType when it has labels),
    with the centerline as a tube."""
    view = simple.CreateRenderView(ViewSize=list(PICTURES["colon_3d.png"]))
    simple.RenameView(VIEW_NAMES[0], view)
    simple.AssignViewToLayout(view=view, layout=layout, hint=0)
    view.OrientationAxesVisibility = 1
    lumen_display = simple.Show(lumen, view)
    if "FeatureType" in lumen.PointData.keys():
        simple.ColorBy(lumen_display, ("POINTS", "FeatureType"))
        lumen_display.LookupTable = simple.GetColorTransferFunction("FeatureType")
        lumen_display.LookupTable.ApplyPreset("Rainbow Uniform", True)
        lumen_display.LookupTable.RescaleTransferFunction(0.0, 2.0)
    else:
        lumen_display.DiffuseColor = [0.95, 0.75, 0.65]
    lumen_display.Opacity = 0.5
    tube = simple.Tube(Input=centerline, Radius=0.6)
    tube_display = simple.Show(tube, view)
    simple.ColorBy(tube_display, None)
    tube_display.DiffuseColor = [0.1, 0.2, 0.9]
    view.CameraPosition = [1.0, -1.6, 0.8]
    view.CameraFocalPoint = [0.0, 0.0, 0.0]
    view.CameraViewUp = [0.0, 0.0, 1.0]
    view.ResetCamera()
    return view


def heights_chart_view(heights_csv, folds, kinds, layout):
    """A line chart of every fold's height against the load step, read from the per-step CSV.
    Returns (view, the CSV reader)."""
    view = simple.CreateView("XYChartView", ViewSize=list(PICTURES["fold_height_per_step.png"]))
    simple.RenameView(VIEW_NAMES[2], view)
    simple.AssignViewToLayout(view=view, layout=layout, hint=0)
    view.LeftAxisTitle = "fold height (mm)"
    view.BottomAxisTitle = "load step"
    view.ChartTitle = "Fold height during the stretch"
    table = simple.CSVReader(FileName=[heights_csv])
    chart = simple.Show(table, view)
    chart.UseIndexForXAxis = 0
    chart.XArrayName = "LoadStep"
    columns = ["Fold%d_Height_mm" % i for i in folds]
    chart.SeriesVisibility = columns
    chart.SeriesLabel = [label for i, c in zip(folds, columns)
                         for label in (c, "fold %d%s" % (i, " (partial)" if "partial" in kinds.get(i, "") else ""))]
    return view, table


def build_views(lumen, centerline, sheet, stretched, heights_csv, folds, kinds, scratch, sheet_width):
    """The three views of the results (also saved in the state file), rendered to PNG.
    Returns the chart's CSV reader."""
    layout = simple.CreateLayout("Fold Removal")
    colon = colon_view(lumen, centerline, layout)
    sheets = before_after_view(sheet, stretched, sheet_width, VIEW_NAMES[1])
    simple.AssignViewToLayout(view=sheets, layout=layout, hint=0)
    chart, table = heights_chart_view(heights_csv, folds, kinds, layout)
    for name, view in zip(PICTURES, (colon, sheets, chart)):
        simple.SaveScreenshot(os.path.join(scratch, name), view, ImageResolution=list(PICTURES[name]))
    return table


def write_results(job, scratch, images):
    """Writes every result file into scratch; returns the chart's CSV reader (None without
    images)."""
    for name, stage in POLYDATA_FILES:
        write_polydata(job[stage], os.path.join(scratch, name))
    write_table(job["metrics"], os.path.join(scratch, METRICS_FILE), 1)
    heights_csv = os.path.join(scratch, HEIGHTS_FILE)
    folds = write_heights_csv(job["per_step"], heights_csv)
    if images:
        width = job["sheet"].GetDataInformation().GetBounds()[3]
        return build_views(job["lumen"], job["centerline"], job["sheet"], job["stretch"], heights_csv,
                           folds, feature_kinds(job), scratch, width)
    return None


def save_results(job, output, images):
    """Writes the results into a scratch folder inside output and moves them into output once
    all are written, so that a failure leaves nothing half-written. Prints each file moved."""
    os.makedirs(output, exist_ok=True)
    scratch = tempfile.mkdtemp(prefix=".main_job.", dir=output)
    try:
        table = write_results(job, scratch, images)
        if table is not None:
            # The state's chart reads the CSV from where it ends up, not from the scratch folder.
            table.FileName = [os.path.join(output, HEIGHTS_FILE)]
            simple.SaveState(os.path.join(scratch, STATE_FILE))
        # Views hold OpenGL contexts that must go before pvbatch closes the X display.
        for view in list(simple.GetViews()):
            simple.Delete(view)
        for name in sorted(os.listdir(scratch)):
            shutil.move(os.path.join(scratch, name), os.path.join(output, name))
            print("wrote %s" % os.path.join(output, name))
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def print_summary(job):
    """The stretch's log, the stage times, one row per feature and the mean changes per group
    (full-ring folds, partial folds, polyps)."""
    metrics_table, features = table_columns(job["metrics"], 1), feature_kinds(job)
    times = job["times"]
    print()
    print("Summary")
    print("  %s" % job["stretch_log"])
    print("  stage times: " + ", ".join("%s %.1f s" % t for t in times) + "; total %.1f s" % sum(t[1] for t in times))
    header = ("  %-8s %-42s %9s %9s %9s %11s %11s" %
              ("feature", "kind", "height", "height", "height", "max curv.", "width along"))
    print(header)
    print("  %-8s %-42s %9s %9s %9s %11s %11s" % ("", "", "before mm", "after mm", "change %", "change %", "axis ch. %"))
    groups = {}
    for r in range(len(metrics_table["FeatureId"])):
        fid, ftype = int(metrics_table["FeatureId"][r]), int(metrics_table["FeatureType"][r])
        kind = features.get(fid, FEATURE_NAMES.get(ftype, "?"))
        values = [metrics_table[c][r] for c in ("HeightBefore_mm", "HeightAfter_mm", "HeightChange_percent",
                                              "MaxCurvatureChange_percent", "WidthAlongAxisChange_percent")]
        print("  %-8s %-42s %9.2f %9.2f %9.1f %11.1f %11.1f" % (("%s %d" % (FEATURE_NAMES.get(ftype, "?"), fid)), kind[:42], *values))
        group = ("partial folds" if "partial" in kind else "full-ring folds" if "full-ring" in kind
                 else FEATURE_NAMES.get(ftype, "?") + "s")
        groups.setdefault(group, []).append(values)
    for group, rows in sorted(groups.items()):
        n = len(rows)
        print("  mean over %d %s: height %+.1f %%, max curvature %+.1f %%, width along axis %+.1f %%" % (
            n, group, sum(r[2] for r in rows) / n, sum(r[3] for r in rows) / n, sum(r[4] for r in rows) / n))
    print_polyp_summary(metrics_table)


# The polyps' measures on themselves (metrics.csv has every column of the table; these are printed).
POLYP_CHANGES = (("RimPlaneWidthChange_percent", "rim-plane width"), ("RimPlaneHeightChange_percent", "rim-plane height"),
                 ("GeodesicDiameterChange_percent", "geodesic diameter"), ("PolypAreaChange_percent", "area"))


def print_polyp_summary(metrics_table):
    """The polyps' changes measured on the polyps themselves (in their rim planes, geodesic,
    area), one row per polyp, when the table has them."""
    polyps = [r for r in range(len(metrics_table["FeatureId"])) if int(metrics_table["FeatureType"][r]) == 2]
    if not polyps or any(c not in metrics_table for c, _ in POLYP_CHANGES):
        return
    print("  %-8s " % "polyp" + " ".join("%18s" % label for _, label in POLYP_CHANGES) + "  (change %, on the polyp itself)")
    for r in polyps:
        print("  %-8s " % ("polyp %d" % int(metrics_table["FeatureId"][r])) +
              " ".join("%18.1f" % metrics_table[c][r] for c, _ in POLYP_CHANGES))
