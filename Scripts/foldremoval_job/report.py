"""The main job's results: the data files, the pictures and the ParaView state (the list is in
Scripts/main_job.py's documentation), written to a scratch folder and moved into the output
folder only when all of them are written; and the summary printed at the end."""
import csv
import os
import shutil
import tempfile

from paraview import servermanager, simple

from . import candidates as polyp_candidates
from .pipeline import table_columns
from .messages import local_output

# The surfaces written, with the job's proxy each comes from.
# The sheets are written with Sheet Distortion's arrays and summary (field data), the stretched
# one also with Wall Intensity's WallMeanHU and WallMaxHU.
POLYDATA_FILES = (("lumen_surface.vtp", "lumen"), ("centerline.vtp", "centerline"), ("sheet.vtp", "sheet_distortion"),
                  ("sheet_stretched.vtp", "wall"))
METRICS_FILE = "metrics.csv"
HEIGHTS_FILE = "fold_height_per_step.csv"
DISTORTION_FILE = "distortion.csv"
DATA_FILES = tuple(name for name, _ in POLYDATA_FILES) + (METRICS_FILE, HEIGHTS_FILE, DISTORTION_FILE,
                                                        polyp_candidates.CANDIDATES_FILE)
# The pictures (with --no-images none of them, nor the state file), with their sizes in pixels.
PICTURES = {"colon_3d.png": (900, 700), "sheet_before_after.png": (1200, 900), "fold_height_per_step.png": (900, 500),
            "distortion.png": (1200, 500)}
STATE_FILE = "main_job.pvsm"
# The state file's views, by the name the GUI shows (and the state test looks them up by).
VIEW_NAMES = ("Colon in 3-D", "Sheet before and after", "Fold height per load step")
FEATURE_NAMES = {0: "wall", 1: "fold", 2: "polyp"}
# The state file's reading views (a layout of their own): the stretched sheet, the colon in
# 3-D and the CT slice, tied by a pick on the sheet (Extract Selection > Map To Colon).
READING_VIEW_NAMES = ("Reading: stretched sheet", "Reading: colon in 3-D", "Reading: CT slice")
READING_SOURCE_NAMES = {"pick": "Picked on sheet", "map": "Map To Colon"}
PICK_COLOUR = [0.1, 0.9, 0.1]


def segment_parts(job):
    """The job's colon segments (pipeline.run's job["segments"]; one for a job that predates
    them or processed one lumen)."""
    return job.get("segments") or [dict(segment=0, metrics=job["metrics"], per_step=job["per_step"],
                                        sheet=job["sheet"], stretch=job["stretch"], stretch_log=job["stretch_log"])]


def combined_metrics(job):
    """Fold Metrics' table of every segment, concatenated in segment order, with the column
    Segment."""
    import numpy as np
    tables = [(part["segment"], table_columns(part["metrics"], 1)) for part in segment_parts(job)]
    names = [n for n in tables[0][1] if all(n in t for _, t in tables)]
    combined = {n: np.concatenate([t[n] for _, t in tables]) for n in names}
    combined["Segment"] = np.concatenate([np.full(len(t[names[0]]) if names else 0, k, dtype=int)
                                          for k, t in tables])
    return combined


def feature_kinds(job):
    """FeatureId -> description. With automatic detection on a sheet (the table has IsFullRing)
    the detector's own ids and kinds ('full-ring fold (detected)', 'partial fold (detected, 30 %
    of the circumference)'); the phantom's descriptions belong to its labels' ids, which the
    detected ids are not. Otherwise the phantom's descriptions (none for a CT volume)."""
    table = combined_metrics(job)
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


def append_column(lines, name, value):
    """CSV lines (with their line ends) with the column `name` added at the end: the header gets
    it quoted as the header's first name is, every data line `value`; the rest of each line is
    left byte for byte."""
    out = []
    for number, line in enumerate(lines):
        body = line.rstrip("\r\n")
        end = line[len(body):]
        if number == 0:
            quoted = body.startswith('"')
            out.append(body + (',"%s"' % name if quoted else ",%s" % name) + end)
        elif body:
            out.append(body + ",%s" % value + end)
    return out


def write_segment_tables(job, path):
    """metrics.csv: Fold Metrics' table (as the CSV writer writes it) of each segment, one after
    the other, with the column Segment at the end."""
    lines = []
    for part in segment_parts(job):
        single = path + ".segment%d" % part["segment"]
        write_table(part["metrics"], single, 1)
        with open(single, newline="") as f:
            rows = append_column(f.readlines(), "Segment", part["segment"])
        os.remove(single)
        lines.extend(rows if not lines else rows[1:])
    with open(path, "w", newline="") as f:
        f.writelines(lines)


def merged_heights(job):
    """The per-step fold heights of every segment as one list of rows: step i holds each
    segment's heights at its step i (or its last step, for a segment that stopped earlier)."""
    parts = segment_parts(job)
    if len(parts) == 1:
        return parts[0]["per_step"]
    steps = max(len(part["per_step"]) for part in parts)
    rows = []
    for i in range(steps):
        heights = {}
        for part in parts:
            heights.update(part["per_step"][min(i, len(part["per_step"]) - 1)][2])
        rows.append((i, float(i), heights))
    return rows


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


def distortion_picture(stretched, path, size=PICTURES["distortion.png"], ratio_range=(0.5, 2.0)):
    """distortion.png: the stretched sheet seen from above, each triangle coloured by its area
    ratio against the 3-D lumen surface (log scale, white at 1: blue compressed, red
    expanded), with a colour legend. The view is not kept in the state file."""
    view = simple.CreateRenderView(ViewSize=list(size))
    view.OrientationAxesVisibility = 0
    display = simple.Show(stretched, view)
    simple.ColorBy(display, ("CELLS", "AreaRatio"))
    lut = simple.GetColorTransferFunction("AreaRatio")
    lut.ApplyPreset("Cool to Warm", True)
    lut.UseLogScale = 1
    lut.RescaleTransferFunction(*ratio_range)
    lut.AutomaticRescaleRangeMode = "Never"
    display.SetScalarBarVisibility(view, True)
    bar = simple.GetScalarBar(lut, view)
    bar.Title = "area ratio (sheet / 3-D)"
    bar.ComponentTitle = ""
    bar.Orientation = "Horizontal"
    bar.AutomaticLabelFormat = 0
    bar.LabelFormat = "%-#6.2g"
    bar.RangeLabelFormat = "%-#6.2g"
    bar.WindowLocation = "Lower Center"
    text = simple.Text(Text="Stretched sheet: area distortion against the 3-D colon wall (flatten and stretch)")
    text_display = simple.Show(text, view)
    text_display.WindowLocation = "Upper Center"
    text_display.FontSize = 14
    # Top-down, the sheet filling the width or about 60 % of the height (room for the
    # title above and the legend below).
    x0, x1, y0, y1, _, _ = stretched.GetDataInformation().GetBounds()
    cx, cy, half_height = 0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (y1 - y0)
    scale = max(half_height / 0.6, 0.5 * (x1 - x0) * size[1] / size[0] / 0.95)
    view.CameraParallelProjection = 1
    view.CameraFocalPoint = [cx, cy - 0.1 * scale, 0.0]
    view.CameraPosition = [cx, cy - 0.1 * scale, 1000.0]
    view.CameraViewUp = [0.0, 1.0, 0.0]
    view.CameraParallelScale = scale
    simple.SaveScreenshot(path, view, ImageResolution=list(size))
    simple.Delete(text_display)
    simple.Delete(display)
    simple.Delete(view)
    simple.Delete(text)


# Sheet Distortion's summary (field data), as distortion.csv's columns and the summary's numbers.
DISTORTION_FIELDS = tuple("AreaRatio" + s for s in ("Minimum", "Percentile5", "Median", "Percentile95", "Maximum",
                                                   "Mean")) + \
    ("AreaRatioOutsideFraction",) + \
    tuple("AngleDistortion" + s for s in ("Minimum", "Percentile5", "Median", "Percentile95", "Maximum", "Mean")) + \
    ("AngleDistortionAboveFraction", "DistortionLowerAreaRatio", "DistortionUpperAreaRatio",
     "DistortionUpperAngleDistortion", "DistortionSurfaceArea", "DistortionSheetArea",
     "DistortionDegenerateTriangles", "DistortionCollapsedTriangles")
DISTORTION_SHEETS = (("flattened", "sheet_distortion"), ("stretched", "stretch_distortion"))


def distortion_rows(job):
    """[(segment, sheet name, {field: value})]: the flattened and the stretched sheet of every
    colon segment, in segment order (segment 0 alone for one lumen)."""
    from paraview import servermanager
    rows = []
    for part in segment_parts(job):
        for name, key in DISTORTION_SHEETS:
            fields = servermanager.Fetch(part.get(key) or job[key]).GetFieldData()
            rows.append((part["segment"], name, {f: fields.GetArray(f).GetValue(0) for f in DISTORTION_FIELDS}))
    return rows


def write_distortion_csv(job, path):
    """distortion.csv: a row per sheet (flattened, stretched) of every segment, the segment the
    last column, as in metrics.csv."""
    with open(path, "w", newline="") as f:
        out = csv.writer(f)
        out.writerow(("Sheet",) + DISTORTION_FIELDS + ("Segment",))
        for segment, name, values in distortion_rows(job):
            out.writerow([name] + ["%.9g" % values[c] for c in DISTORTION_FIELDS] + [segment])


def wall_intensity_summary(job, part=None):
    """(median WallMeanHU, 99th percentile of WallMaxHU, slab start, slab depth) of the
    stretched sheet's points (of segment part, default the job's, segment 0's)."""
    import numpy as np
    from paraview import servermanager
    from vtkmodules.util.numpy_support import vtk_to_numpy
    data = servermanager.Fetch((part or {}).get("wall") or job["wall"])
    mean = vtk_to_numpy(data.GetPointData().GetArray("WallMeanHU"))
    top = vtk_to_numpy(data.GetPointData().GetArray("WallMaxHU"))
    fields = data.GetFieldData()
    return (float(np.nanmedian(mean)), float(np.nanpercentile(top, 99)), fields.GetArray("WallSlabStart").GetValue(0),
            fields.GetArray("WallSlabDepth").GetValue(0))


def print_distortion_summary(job):
    """Two lines per sheet (area ratio, angle distortion) and one of the wall's HU, for every
    segment (named when there are several)."""
    parts = segment_parts(job)
    rows = distortion_rows(job)
    for part in parts:
        owner = "segment %d's" % part["segment"] if len(parts) > 1 else "the"
        for segment, name, v in rows:
            if segment != part["segment"]:
                continue
            print("  distortion of %s %s sheet against the 3-D wall (area-weighted): area ratio median %.3f, "
                  "5-95 %% %.3f .. %.3f, max %.3f, mean %.3f; %.1f %% of the wall outside [%.2f, %.2f]" % (
                      owner, name, v["AreaRatioMedian"], v["AreaRatioPercentile5"], v["AreaRatioPercentile95"],
                      v["AreaRatioMaximum"], v["AreaRatioMean"], 100.0 * v["AreaRatioOutsideFraction"],
                      v["DistortionLowerAreaRatio"], v["DistortionUpperAreaRatio"]))
            print("    angle distortion median %.3f, 95 %% %.3f, max %.3f; %.1f %% of the wall above %.2f" % (
                v["AngleDistortionMedian"], v["AngleDistortionPercentile95"], v["AngleDistortionMaximum"],
                100.0 * v["AngleDistortionAboveFraction"], v["DistortionUpperAngleDistortion"]))
        median, top, start, depth = wall_intensity_summary(job, part)
        print("  wall HU in the slab %.1f-%.1f mm under %s stretched sheet: WallMeanHU median %.0f, WallMaxHU 99th "
              "percentile %.0f" % (start, start + depth, owner, median, top))


def sheet_centre_point(stretched):
    """The id of the stretched sheet's point nearest the centre of its bounds: the state's
    first pick, so that its views show something before the reader picks."""
    import numpy as np
    from vtkmodules.util.numpy_support import vtk_to_numpy
    data = servermanager.Fetch(stretched)
    points = vtk_to_numpy(data.GetPoints().GetData())
    bounds = np.array(data.GetBounds()).reshape(3, 2)
    return int(np.argmin(np.linalg.norm(points - bounds.mean(axis=1), axis=1)))


def solid_colour(display, colour):
    """Colours a display with one colour (no array)."""
    display.ColorArrayName = ["POINTS", ""]
    display.AmbientColor = display.DiffuseColor = colour


def picked_points_display(source, view, size, spheres=True):
    """Picked points (Map To Colon's output, Extract Selection's) in a view as big green points,
    drawn as spheres or (in parallel projection, where spheres' depth is wrong and a slice in
    front hides them) as squares."""
    display = simple.Show(simple.OutputPort(source, 0), view)
    solid_colour(display, PICK_COLOUR)
    display.SetRepresentationType("Points")
    display.PointSize = size
    display.RenderPointsAsSpheres = 1 if spheres else 0
    return display


def reading_views(job):
    """The reader's three views in a layout "Reading", saved in the state file: the stretched
    sheet (where the reader picks), the lumen surface in 3-D with the picked points as big
    green spheres, and the CT slice through them (Map To Colon's second output) with the same
    points. The pick reaches them through Extract Selection ("Picked on sheet", first a
    point near the sheet's centre) and Map To Colon; Documentation/MainJob.md ("Reading a
    case") says how a reader re-picks. Returns (Extract Selection, Map To Colon)."""
    stretched, volume, lumen = job["stretch"], job["volume"], job["lumen"]
    layout = simple.CreateLayout("Reading")
    selection = simple.IDSelectionSource(IDs=[0, sheet_centre_point(stretched)], FieldType="POINT")
    pick = simple.ExtractSelection(Input=stretched, Selection=selection)
    simple.RenameSource(READING_SOURCE_NAMES["pick"], pick)
    mapped = simple.MapToColon(Input=pick, Volume=volume)
    simple.RenameSource(READING_SOURCE_NAMES["map"], mapped)
    feature_lut = simple.GetColorTransferFunction("FeatureType")

    sheet_view = simple.CreateRenderView()
    simple.RenameView(READING_VIEW_NAMES[0], sheet_view)
    simple.AssignViewToLayout(view=sheet_view, layout=layout, hint=0)
    sheet_display = simple.Show(stretched, sheet_view)
    if "FeatureType" in stretched.PointData.keys():
        simple.ColorBy(sheet_display, ("POINTS", "FeatureType"))
        sheet_display.LookupTable = feature_lut
    picked_points_display(pick, sheet_view, 8, spheres=False)
    # Cameras from the data's bounds (not ResetCamera, which needs rendered representations).
    sb = stretched.GetDataInformation().GetBounds()
    middle = [0.5 * (sb[2 * a] + sb[2 * a + 1]) for a in range(3)]
    sheet_view.CameraParallelProjection = 1
    sheet_view.CameraFocalPoint = middle
    sheet_view.CameraPosition = [middle[0], middle[1], middle[2] + 2.0 * max(sb[1] - sb[0], sb[3] - sb[2], 1.0)]
    sheet_view.CameraViewUp = [0.0, 1.0, 0.0]
    sheet_view.CameraParallelScale = 0.55 * max(sb[3] - sb[2], 0.6 * (sb[1] - sb[0]), 1.0)

    colon = simple.CreateRenderView()
    simple.RenameView(READING_VIEW_NAMES[1], colon)
    simple.AssignViewToLayout(view=colon, layout=layout, hint=0)
    lumen_display = simple.Show(lumen, colon)
    solid_colour(lumen_display, [0.95, 0.8, 0.7])
    lumen_display.Opacity = 0.35
    picked_points_display(mapped, colon, 12)
    lb = lumen.GetDataInformation().GetBounds()
    middle = [0.5 * (lb[2 * a] + lb[2 * a + 1]) for a in range(3)]
    diagonal = max(sum((lb[2 * a + 1] - lb[2 * a]) ** 2 for a in range(3)) ** 0.5, 1.0)
    towards = [1.0 / 2.05, -1.6 / 2.05, 0.8 / 2.05]  # the direction colon_view looks from
    colon.CameraFocalPoint = middle
    colon.CameraPosition = [m + 2.0 * diagonal * t for m, t in zip(middle, towards)]
    colon.CameraViewUp = [0.0, 0.0, 1.0]

    slice_view = simple.CreateRenderView()
    simple.RenameView(READING_VIEW_NAMES[2], slice_view)
    simple.AssignViewToLayout(view=slice_view, layout=layout, hint=0)
    slice_display = simple.Show(simple.OutputPort(mapped, 1), slice_view)
    mapped.UpdatePipeline()
    slice_arrays = mapped.GetDataInformation(1).GetPointDataInformation()
    slice_array = slice_arrays.GetArrayInformation(0).GetName() if slice_arrays.GetNumberOfArrays() else "HU"
    simple.ColorBy(slice_display, ("POINTS", slice_array))
    slice_lut = simple.GetColorTransferFunction("CTSlice")
    slice_lut.ApplyPreset("Grayscale", True)
    slice_lut.AutomaticRescaleRangeMode = "Never"
    slice_lut.RescaleTransferFunction(-1000.0, 400.0)
    slice_display.LookupTable = slice_lut
    picked_points_display(mapped, slice_view, 8, spheres=False)
    # Looking down z (the default Slice Axis k of a volume that is not rotated), the whole
    # volume in view, so that every k plane the pick may move the slice to is seen.
    image = local_output(volume)  # (not the data information: every array's range, messages.local_output)
    bounds = image.GetBounds() if image is not None else volume.GetDataInformation().GetBounds()
    centre = [0.5 * (bounds[2 * a] + bounds[2 * a + 1]) for a in range(3)]
    slice_view.OrientationAxesVisibility = 1
    slice_view.CameraParallelProjection = 1
    slice_view.CameraFocalPoint = centre
    slice_view.CameraPosition = [centre[0], centre[1], centre[2] + 2.0 * (bounds[5] - bounds[4]) + 1.0]
    slice_view.CameraViewUp = [0.0, 1.0, 0.0]
    slice_view.CameraParallelScale = 0.55 * max(bounds[1] - bounds[0], bounds[3] - bounds[2], 1.0)
    simple.SetActiveView(sheet_view)
    simple.SetActiveSource(pick)
    return pick, mapped


def write_results(job, scratch, images):
    """Writes every result file into scratch; returns the chart's CSV reader (None without
    images)."""
    for name, stage in POLYDATA_FILES:
        write_polydata(job[stage], os.path.join(scratch, name))
    for part in segment_parts(job)[1:]:
        for name, stage in POLYDATA_FILES[2:]:
            write_polydata(part[stage], os.path.join(scratch, name.replace(".vtp", "_segment%d.vtp" % part["segment"])))
    write_segment_tables(job, os.path.join(scratch, METRICS_FILE))
    heights_csv = os.path.join(scratch, HEIGHTS_FILE)
    folds = write_heights_csv(merged_heights(job), heights_csv)
    write_distortion_csv(job, os.path.join(scratch, DISTORTION_FILE))
    write_candidates(job, scratch, images)
    if images:
        distortion_picture(job["wall"], os.path.join(scratch, "distortion.png"))
        width = job["sheet"].GetDataInformation().GetBounds()[3]
        table = build_views(job["lumen"], job["centerline"], job["sheet"], job["stretch"], heights_csv,
                            folds, feature_kinds(job), scratch, width)
        reading_views(job)
        return table
    return None


def write_candidates(job, scratch, images):
    """candidates.csv (kept in job["candidates"] for the summary) and, with images, the
    dissection picture and one close-up per candidate."""
    candidates, per_segment = [], []
    for part in segment_parts(job):
        found = polyp_candidates.polyp_candidates(part["metrics"], job["volume"])
        for c in found:
            c["Segment"] = part["segment"]
        candidates.extend(found)
        per_segment.append((part, found))
    # Numbered 1.. over the segments in colon order (each segment's along its sheet's x).
    for number, c in enumerate(candidates, start=1):
        c["CandidateId"] = number
    job["candidates"] = candidates
    polyp_candidates.write_candidates_csv(candidates, os.path.join(scratch, polyp_candidates.CANDIDATES_FILE))
    if images:
        # The dissection picture of segment 0's sheet with its close-ups; every other
        # segment's close-ups on its own sheet.
        polyp_candidates.write_pictures(job["stretch"], per_segment[0][1], scratch)
        for part, found in per_segment[1:]:
            if found:
                scene = polyp_candidates.SheetScene(part["stretch"], found, (polyp_candidates.DISSECTION_WIDTH, 400))
                try:
                    polyp_candidates.candidate_pictures(scene, found, scratch)
                finally:
                    scene.close()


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
    metrics_table, features = combined_metrics(job), feature_kinds(job)
    times = job["times"]
    print()
    print("Summary")
    print_segments(job)
    print("  stage times: " + ", ".join("%s %.1f s" % t for t in times) + "; total %.1f s" % sum(t[1] for t in times))
    if "stage_lines" in job:
        lines = job["stage_lines"]
        print("  stage lines: %.1f s, %.1f s CPU; the job from the volume to the wall stage: %.1f s, %.1f s CPU "
              "(%.1f s outside the stage lines), peak %.0f MB" % (
                  sum(line[1] for line in lines), sum(line[2] for line in lines), job["elapsed"], job["cpu"],
                  job["elapsed"] - sum(line[1] for line in lines), max(line[3] for line in lines)))
    header = ("  %-8s %-42s %9s %9s %9s %11s %11s %7s" %
              ("feature", "kind", "height", "height", "height", "max curv.", "width along", "segment"))
    print(header)
    print("  %-8s %-42s %9s %9s %9s %11s %11s" % ("", "", "before mm", "after mm", "change %", "change %", "axis ch. %"))
    groups = {}
    for r in range(len(metrics_table["FeatureId"])):
        fid, ftype = int(metrics_table["FeatureId"][r]), int(metrics_table["FeatureType"][r])
        kind = features.get(fid, FEATURE_NAMES.get(ftype, "?"))
        values = [metrics_table[c][r] for c in ("HeightBefore_mm", "HeightAfter_mm", "HeightChange_percent",
                                              "MaxCurvatureChange_percent", "WidthAlongAxisChange_percent")]
        print("  %-8s %-42s %9.2f %9.2f %9.1f %11.1f %11.1f %7d" % (("%s %d" % (FEATURE_NAMES.get(ftype, "?"), fid)),
                                                                 kind[:42], *values, metrics_table["Segment"][r]))
        group = ("partial folds" if "partial" in kind else "full-ring folds" if "full-ring" in kind
                 else FEATURE_NAMES.get(ftype, "?") + "s")
        groups.setdefault(group, []).append(values)
    for group, rows in sorted(groups.items()):
        n = len(rows)
        print("  mean over %d %s: height %+.1f %%, max curvature %+.1f %%, width along axis %+.1f %%" % (
            n, group, sum(r[2] for r in rows) / n, sum(r[3] for r in rows) / n, sum(r[4] for r in rows) / n))
    print_polyp_summary(metrics_table)
    print_distortion_summary(job)
    print_candidates(job.get("candidates"))


def print_segments(job):
    """The stretch's log of the one lumen; with several colon segments a line per segment
    (its length and start along the colon, sheet, folds, stretch) and the coverage."""
    parts = segment_parts(job)
    cover = job.get("coverage")
    if not cover:
        print("  %s" % job["stretch_log"])
        return
    for part in parts:
        k = part["segment"]
        table = table_columns(part["metrics"], 1)
        folds = sum(1 for t in table.get("FeatureType", []) if int(t) == 1)
        print("  segment %d: %.1f mm of colon from %.1f mm along it, sheet %.1f .. %.1f mm, %d folds; %s" % (
            k, cover["SegmentLength"][k], cover["SegmentStart"][k], part["kept"][0], part["kept"][1], folds,
            part["stretch_log"]))
    print("  coverage: %d segments cover %.1f mm of colon; gaps between them %s mm (straight, between the "
          "lines' facing ends)" % (len(parts), cover["CoveredLength"],
                                   ", ".join("%.1f" % g for g in cover["GapLength"])))
    fields = job["volume"].FieldData
    if "CollapseClosedInterval_mm" in fields.keys():
        closed = fields["CollapseClosedInterval_mm"]
        low, high = closed.GetRange(0)[0], closed.GetRange(1)[0]
        print("  the phantom's collapse closes the lumen over %.1f mm (arc length %.1f .. %.1f mm of its "
              "centerline)" % (high - low, low, high))


# The polyps' measures on themselves (metrics.csv has every column of the table; these are printed).
POLYP_CHANGES = (("RimPlaneWidthChange_percent", "rim-plane width"), ("RimPlaneHeightChange_percent", "rim-plane height"),
                 ("GeodesicDiameterChange_percent", "geodesic diameter"), ("PolypAreaChange_percent", "area"),
                 ("SupportedMaxCurvatureChange_percent", "supported curv."))


def print_polyp_summary(metrics_table):
    """The polyps' changes measured on the polyps themselves (in their rim planes, geodesic,
    area) and their supported maximum curvature (Fold Metrics: the largest curvature two
    neighbouring points both reach), one row per polyp, when the table has them."""
    polyps = [r for r in range(len(metrics_table["FeatureId"])) if int(metrics_table["FeatureType"][r]) == 2]
    if not polyps or any(c not in metrics_table for c, _ in POLYP_CHANGES):
        return
    print("  %-8s " % "polyp" + " ".join("%18s" % label for _, label in POLYP_CHANGES) + "  (change %, on the polyp itself)")
    for r in polyps:
        print("  %-8s " % ("polyp %d" % int(metrics_table["FeatureId"][r])) +
              " ".join("%18.1f" % metrics_table[c][r] for c, _ in POLYP_CHANGES))


def print_candidates(candidates):
    """The polyp candidates of candidates.csv: number, size, apex in 3-D and its voxel."""
    if candidates is None:
        return
    if not candidates:
        print("  polyp candidates: none")
        return
    print("  %-9s %7s %9s %9s %-26s %-16s %s" % ("candidate", "polyp", "3-D mm", "height mm", "apex x, y, z (mm)",
                                                 "voxel i, j, k", "on sheet x, y (mm)"))
    for c in candidates:
        print("  %-9d %7d %9.1f %9.1f %-26s %-16s %.1f, %.1f%s" % (
            c["CandidateId"], c["FeatureId"], c["Extent3D_mm"], c["Height_mm"],
            "%.1f, %.1f, %.1f" % (c["ApexX_mm"], c["ApexY_mm"], c["ApexZ_mm"]),
            "%d, %d, %d" % (c["VoxelI"], c["VoxelJ"], c["VoxelK"]), c["SheetX_mm"], c["SheetY_mm"],
            ("" if c["InsideVolume"] else " (outside the volume)") + (" (across the cut)" if c["AtCut"] else "")))
