"""The main job (Scripts/main_job.py) on the built-in Colon CT Phantom: every stage runs, every
promised result is written and reads back with the pipeline's numbers, the full-ring folds come
down while the flat polyp keeps its size, the per-step fold heights agree with the metrics
table, and the images are real pictures. Its results are the fixture of MainJobState."""
import contextlib
import csv
import io
import os
import re
import shutil

import numpy as np

import foldremoval_testing as ft

simple = ft.load_plugin()
import main_job  # noqa: E402
from foldremoval_job import candidates, options, pipeline, report, volumes  # noqa: E402
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader  # noqa: E402
from vtkmodules.vtkIOImage import vtkPNGReader  # noqa: E402
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402

out = os.path.join(ft.output_dir(), "main_job")
shutil.rmtree(out, ignore_errors=True)
printed = io.StringIO()
with contextlib.redirect_stdout(printed):
    status = main_job.main(["--output", out, "--plugin", os.environ["FOLDREMOVAL_PLUGIN"]])
print(printed.getvalue())
ft.check(status == 0, "main job exits with status 0 (got %s)" % status)

# The stretch's stage line shows the stretch's own time (it solves when its proxy is created,
# before the update the line used to time alone), the same as the summary's stage times.
line_time = float(re.search(r"^stretch\s+([0-9.]+) s", printed.getvalue(), re.M).group(1))
summary_time = float(re.search(r"stage times:.*stretch ([0-9.]+) s", printed.getvalue()).group(1))
ft.check(abs(line_time - summary_time) <= 0.051 + 0.01 * summary_time,
         "the stretch's stage line (%.2f s) shows the summary's stretch time (%.1f s)" % (line_time, summary_time))

# Every stage line shows its own work: each stage's proxy is updated inside its own timing, so
# the stretch (which solves when its proxy is created) has the biggest line on this phantom, and
# the lines add up to the job's own time from the volume to the wall stage, but for the
# bookkeeping between stages.
stage_lines = re.findall(r"^(\w+)\s+([0-9.]+) s\s+([0-9.]+) s CPU\s+(\d+) MB peak", printed.getvalue(), re.M)
ft.check([name for name, _, _, _ in stage_lines] ==
         ["volume", "lumen", "centerline", "flatten", "stretch", "metrics", "distortion", "distortion", "wall"],
         "one stage line per stage, with its time, CPU time and peak memory (%s)" % [s[0] for s in stage_lines])
by_time = max(stage_lines, key=lambda line: float(line[1]))
by_cpu = max(stage_lines, key=lambda line: float(line[2]))
ft.check(by_time[0] == "stretch" and by_cpu[0] == "stretch",
         "the stretch's line is the biggest, in time and CPU time (the biggest: %s %s s, %s %s s CPU)"
         % (by_time[0], by_time[1], by_cpu[0], by_cpu[2]))
job_time = float(re.search(r"the job from the volume to the wall stage: ([0-9.]+) s", printed.getvalue()).group(1))
line_sum = sum(float(line[1]) for line in stage_lines)
ft.check(abs(job_time - line_sum) <= 0.3 + 0.02 * job_time,
         "the stage lines add up to the job's time (%.2f s against %.2f s)" % (line_sum, job_time))

# A line per load step while the stretch runs, the last one at the step the stretch stopped at.
load_lines = re.findall(r"^stretch: load step (\d+) \((\d+) requested\), (\d+) % of the load, ([0-9.]+) s$",
                        printed.getvalue(), re.M)
stopped_at = int(re.search(r"after (\d+) load steps", printed.getvalue()).group(1))
ft.check([int(s) for s, _, _, _ in load_lines] == list(range(1, stopped_at + 1)) and
         all(int(n) == 20 for _, n, _, _ in load_lines),
         "the job prints each of the stretch's %d load steps as it reaches it (%d lines)" % (stopped_at, len(load_lines)))
ft.check(all(float(a[3]) <= float(b[3]) and int(a[2]) < int(b[2]) for a, b in zip(load_lines, load_lines[1:])) and
         float(load_lines[-1][3]) <= line_time + 0.05,  # the load-step lines round to 0.1 s
         "the load-step lines' load and time rise, within the stretch's %.2f s" % line_time)
ft.check(printed.getvalue().index("stretch: load step 1 ") < printed.getvalue().index("\nstretch "),
         "the load-step lines come while the stretch runs, before its stage line")

# The summary prints both sheets' distortion and the wall's HU (numbers: TestMainJobDistortion).
for line in ("distortion of the flattened sheet against the 3-D wall", "distortion of the stretched sheet against the 3-D wall",
             "wall HU in the slab 0.0-2.0 mm under the stretched sheet"):
    ft.check(line in printed.getvalue(), "the summary prints %r" % line)

# The reader's pictures: the dissection and one close-up per row of candidates.csv.
with open(os.path.join(out, candidates.CANDIDATES_FILE)) as f:
    candidate_ids = [int(r["CandidateId"]) for r in csv.DictReader(f)]
expected = (list(report.DATA_FILES) + list(report.PICTURES) + [report.STATE_FILE, candidates.DISSECTION_FILE] +
            [candidates.candidate_picture_name(i) for i in candidate_ids])
ft.check(sorted(os.listdir(out)) == sorted(expected),
         "the results folder holds exactly the promised files (%s)" % sorted(os.listdir(out)))


def read(path):
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(path)
    reader.Update()
    return reader.GetOutput()


# The written lumen surface is the filter's own output (built as the job builds it).
defaults = options.parse_args([])

# --circumferential-map reaches Colon Flatten: Radial (the paper's) by default.
flat_proxy = simple.FindSource(pipeline.SOURCE_NAMES["flatten"])
local = options.parse_args(["--circumferential-map", "local-frame"])
ft.check(flat_proxy is not None and flat_proxy.SMProxy.GetProperty("CircumferentialMap").GetElement(0) == 0
         and options.CIRCUMFERENTIAL_MAPS[defaults.circumferential_map] == 0
         and options.CIRCUMFERENTIAL_MAPS[local.circumferential_map] == 1,
         "the job's Colon Flatten uses the Radial map by default; --circumferential-map local-frame is 1")
phantom, _ = volumes.phantom_volume(defaults.phantom)
lumen = ft.fetch(pipeline.lumen_and_centerline(phantom, "HU", defaults)[0])
back = read(os.path.join(out, "lumen_surface.vtp"))
ft.check(back.GetNumberOfPoints() == lumen.GetNumberOfPoints() > 1000 and
         back.GetNumberOfCells() == lumen.GetNumberOfCells(),
         "lumen_surface.vtp reads back with the filter's %d points" % back.GetNumberOfPoints())
ft.check(abs(ft.points(back) - ft.points(lumen)).max() < 1e-5, "lumen_surface.vtp keeps the coordinates")

centerline = read(os.path.join(out, "centerline.vtp"))
arc = ft.point_array(centerline, "ArcLength")
ft.check((arc[1:] > arc[:-1]).all() and arc[-1] > 80.0,
         "centerline.vtp: ArcLength increases along the line to %.1f mm" % arc[-1])

sheet = read(os.path.join(out, "sheet.vtp"))
stretched = read(os.path.join(out, "sheet_stretched.vtp"))
ft.check(stretched.GetNumberOfPoints() == sheet.GetNumberOfPoints() > 1000,
         "sheet_stretched.vtp has the sheet's %d points" % sheet.GetNumberOfPoints())
ft.check((ft.point_array(stretched, "FeatureId") == ft.point_array(sheet, "FeatureId")).all(),
         "FeatureId travels through the stretch point by point")
ft.check(abs(ft.point_array(stretched, "OriginalCoordinates") - ft.point_array(sheet, "OriginalCoordinates")).max() == 0.0,
         "OriginalCoordinates (the 3-D colon position) travels through the stretch")
x_before, x_after = ft.points(sheet)[:, 0].ptp(), ft.points(stretched)[:, 0].ptp()
# Fold Growth grows the folds flat where they stand; the end pull then adds about 0.5 %.
ft.check(x_after > 1.003 * x_before, "the sheet is stretched along x: %.1f -> %.1f mm" % (x_before, x_after))
displacement = ft.point_array(stretched, "Displacement")
ft.check(abs(ft.points(sheet) + displacement - ft.points(stretched)).max() < 1e-6,
         "Displacement = stretched - sheet coordinates")

# Fold Growth's grown rest shape (the sheet plus GrowthDisplacement): the foot of a polyp that
# sinks with its fold below the wall is squeezed onto it, not crushed. Cut flat at the wall, a
# triangle of polyp region 3's steep foot kept 0.7 % of its area (four below 10 %); squeezed,
# the smallest keeps 9.8 %.
corners = ft.triangles(sheet, "sheet.vtp")
in_regions = (ft.point_array(stretched, "PolypRegion")[corners] > 0).all(axis=1)


def doubled_areas(points):
    p = points[corners[in_regions]]
    return np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)


kept = doubled_areas(ft.points(sheet) + ft.point_array(stretched, "GrowthDisplacement")) / doubled_areas(ft.points(sheet))
ft.check(in_regions.sum() > 1000 and kept.min() > 0.05,
         "the grown rest shape's %d polyp-region triangles keep at least 5 %% of their area (the smallest %.1f %%)"
         % (in_regions.sum(), 100.0 * kept.min()))

# The trimmed ends are straight (to one triangle), so the end bands clamp the whole width.
ends = pipeline.open_ends(simple.XMLPolyDataReader(FileName=[os.path.join(out, "sheet.vtp")]))
for name, side in zip(("first", "last"), (np.asarray(end) for end in ends)):
    ft.check(len(side) > 10 and side[:, 0].ptp() < 3.0,
             "the sheet's %s end is cut straight (x spread %.2f mm)" % (name, side[:, 0].ptp()))


def read_csv(name):
    with open(os.path.join(out, name)) as f:
        rows = list(csv.DictReader(f))
    return rows


metrics = read_csv(report.METRICS_FILE)
features = ft.feature_table(phantom, 2)
ft.check(len(metrics) == len(features["FeatureId"]) - 1,
         "metrics.csv has one row per fold and polyp of the phantom (%d)" % len(metrics))
extent = {int(i): float(e) for i, e in zip(features["FeatureId"], features["AngularExtent"])}
placement = {int(i): int(h) for i, h in zip(features["FeatureId"], features["HostFeatureId"])}
full_folds = [r for r in metrics if int(float(r["FeatureType"])) == 1 and extent[int(float(r["FeatureId"]))] >= 0.999]
changes = [float(r["HeightChange_percent"]) for r in full_folds]
ft.check(len(full_folds) >= 2 and max(changes) <= -90.0,
         "the full-ring folds come down at least 90 %% (issue 17's target): %s" % changes)
flat_polyps = [r for r in metrics if int(float(r["FeatureType"])) == 2 and placement[int(float(r["FeatureId"]))] <= 0]
ft.check(len(flat_polyps) >= 1, "the phantom has a polyp on the flat wall")
for r in flat_polyps:
    for column in ("HeightChange_percent", "WidthAcrossAxisChange_percent"):
        ft.check(abs(float(r[column])) < 5.0, "flat polyp %s: %s %.2f %% within 5 %%" % (r["FeatureId"], column, float(r[column])))

steps = read_csv(report.HEIGHTS_FILE)
ft.check(len(steps) >= 3, "fold_height_per_step.csv has %d load steps" % len(steps))
for r in metrics:
    if int(float(r["FeatureType"])) != 1:
        continue
    column = "Fold%d_Height_mm" % int(float(r["FeatureId"]))
    first, last = float(steps[0][column]), float(steps[-1][column])
    ft.check(abs(first - float(r["HeightBefore_mm"])) < 1e-4 * float(r["HeightBefore_mm"]) and
             abs(last - float(r["HeightAfter_mm"])) < 1e-4 * float(r["HeightBefore_mm"]),
             "%s: step 0 %.4f and the last step %.4f equal metrics.csv's before / after" % (column, first, last))
fold = "Fold%d_Height_mm" % int(float(full_folds[0]["FeatureId"]))
heights = [float(r[fold]) for r in steps]
# It falls while it grows flat; the end pull then moves the measured height by a few microns.
ft.check(all(b <= a + 0.01 for a, b in zip(heights, heights[1:])) and heights[-1] < 0.1 * heights[0],
         "%s falls at every load step (%s)" % (fold, ["%.4f" % h for h in heights]))

for name, size in report.PICTURES.items():
    png = vtkPNGReader()
    png.SetFileName(os.path.join(out, name))
    png.Update()
    image = png.GetOutput()
    dims = image.GetDimensions()[:2]
    pixels = vtk_to_numpy(image.GetPointData().GetScalars())
    colours = len({tuple(p) for p in pixels[::97, :3]})
    ft.check(dims == size and colours > 50, "%s is a %dx%d picture with %d sampled colours" % (name, dims[0], dims[1], colours))

with open(os.path.join(out, report.STATE_FILE)) as f:
    state = f.read()
for proxy in ("ColonCTPhantom", "ColonLumenSurface", "ColonCenterline", "ColonFlatten", "QuasistaticStretch",
              "FoldMetrics", "XYChartView"):
    ft.check('type="%s"' % proxy in state, "main_job.pvsm holds the %s proxy" % proxy)
