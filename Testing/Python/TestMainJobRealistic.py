"""The main job on the Colon CT Phantom's Realistic preset (tagged fluid, a collapsed segment,
small bowel, a rectal catheter): --tagged-fluid reaches the lumen surface; by default both colon
segments that the collapse leaves are processed, each feature on its segment in metrics.csv's
Segment column, the full-ring folds beside the collapse come down; with --segments largest the
one segment before the collapse, clipped open where the lumen narrows."""
import contextlib
import csv
import io
import os
import shutil

import foldremoval_testing as ft

simple = ft.load_plugin()
import main_job  # noqa: E402
from foldremoval_job import options, report  # noqa: E402
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader  # noqa: E402

plugin = os.environ["FOLDREMOVAL_PLUGIN"]


@ft.section
def tagged_fluid_option():
    """--tagged-fluid: off when absent, 200 HU without a value, the value given."""
    ft.check(options.parse_args([]).tagged_fluid is None, "absent: off for the Test preset")
    ft.check(options.parse_args(["--phantom", "realistic"]).tagged_fluid == 200.0,
             "absent: on at 200 HU for the Realistic preset, which holds tagged fluid")
    ft.check(options.parse_args(["--phantom", "realistic", "--no-tagged-fluid"]).tagged_fluid is None,
             "--no-tagged-fluid: off")
    ft.check(options.parse_args(["--phantom", "realistic", "--input", "x.vti"]).tagged_fluid is None,
             "absent with --input: off (the user's volume)")
    ft.check(options.parse_args(["--tagged-fluid"]).tagged_fluid == 200.0, "no value: 200 HU")
    ft.check(options.parse_args(["--tagged-fluid", "350"]).tagged_fluid == 350.0, "a value: that value")


def run_job(name, extra):
    """Runs the main job on the Realistic preset (8 load steps, no images); returns (output
    folder, log)."""
    out = os.path.join(ft.output_dir(), name)
    shutil.rmtree(out, ignore_errors=True)
    stdout = io.StringIO()
    with contextlib.redirect_stdout(stdout):
        status = main_job.main(["--phantom", "realistic", "--output", out, "--plugin", plugin,
                                "--no-images", "--load-steps", "8"] + extra)
    ft.check(status == 0, "main job on the Realistic preset %s exits with status 0" % " ".join(extra))
    return out, stdout.getvalue()


def read_sheet(path):
    """{points: [(xyz, FeatureId)], TrimStart, TrimEnd} of a sheet written by the job."""
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(path)
    reader.Update()
    sheet = reader.GetOutput()
    ids = sheet.GetPointData().GetArray("FeatureId")
    return dict(points=[(sheet.GetPoint(i), int(ids.GetValue(i))) for i in range(sheet.GetNumberOfPoints())],
                **{name: sheet.GetFieldData().GetArray(name).GetValue(0) for name in ("TrimStart", "TrimEnd")})


def read_rows(out, name):
    with open(os.path.join(out, name)) as f:
        return list(csv.DictReader(f))


@ft.section
def realistic_end_to_end():
    """The Realistic preset on the default command line (tagged fluid on for it) runs end to end
    on both colon segments: the one before the collapse and the one after it."""
    out, log = run_job("main_job_realistic", [])
    ft.check("2 colon segments" in log and "coverage: 2 segments cover" in log,
             "the log names the two segments and their coverage")
    ft.check("segment 0:" in log and "segment 1:" in log, "the summary has a line per segment")
    ft.check("the phantom's collapse closes the lumen over 4.4 mm" in log,
             "the coverage is compared with the phantom's analytic collapse")
    extra = ["sheet_segment1.vtp", "sheet_stretched_segment1.vtp"]
    ft.check(sorted(os.listdir(out)) == sorted(list(report.DATA_FILES) + extra),
             "every data result written, and segment 1's sheets")
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(os.path.join(out, "lumen_surface.vtp"))
    reader.Update()
    lumen = reader.GetOutput()
    ft.check(lumen.GetNumberOfPoints() > 10000, "the lumen surface read back (%d points)" % lumen.GetNumberOfPoints())
    ft.check(lumen.GetPointData().GetArray("Tagged") is not None, "the lumen surface has the Tagged array")
    ft.check(lumen.GetPointData().GetArray("SegmentId") is not None, "the lumen surface has SegmentId")
    rows = {int(r["FeatureId"]): r for r in read_rows(out, report.METRICS_FILE)}
    segments = {fid: int(r["Segment"]) for fid, r in rows.items()}
    # Folds 1-3 and polyps 5, 6 lie before the collapse; fold 4 and polyp 7 beyond it.
    ft.check(segments == {1: 0, 2: 0, 3: 0, 5: 0, 6: 0, 4: 1, 7: 1},
             "every feature on its segment (FeatureId: Segment %s)" % segments)
    with open(os.path.join(out, report.METRICS_FILE)) as f:
        header = f.readline()
    ft.check(header.rstrip().endswith(',"Segment"'), "Segment is metrics.csv's last column")
    # The full rings come down as on the Test preset (-92 to -97 % with the default Fold Growth),
    # also fold 3 at segment 0's closed end and fold 4 at segment 1's, where End Pull leaves
    # them at -60 % (the end band clamped on the narrowing's ramp; Design/Flatten.md, "Several
    # colon segments").
    for fold in (1, 3, 4):
        change = float(rows[fold]["HeightChange_percent"])
        ft.check(change <= -90.0, "full-ring fold %d (segment %s) comes down by %.1f %% (Test preset: -92 to -97 %%)" % (
            fold, rows[fold]["Segment"], -change))
    # Segment 0's end band (the stretch's 2 mm at the sheet's closed end) lies beyond fold 3,
    # segment 1's start band at least 2 mm before fold 4 (the half-radius rule's sheet began 2.0 mm later).
    sheet = read_sheet(os.path.join(out, "sheet.vtp"))
    fold3 = max(p[0] for p, f in sheet["points"] if f == 3)
    band = sheet["TrimEnd"] - 2.0
    ft.check(fold3 < band, "segment 0's end band (from %.2f mm) lies beyond fold 3 (to %.2f mm)" % (band, fold3))
    sheet = read_sheet(os.path.join(out, "sheet_segment1.vtp"))
    fold4 = min(p[0] for p, f in sheet["points"] if f == 4)
    band = sheet["TrimStart"] + 2.0
    ft.check(fold4 - band >= 2.0, "segment 1's start band (to %.2f mm) lies %.2f mm before fold 4 (from %.2f mm)" % (
        band, fold4 - band, fold4))
    # distortion.csv: the flattened and the stretched sheet of each segment, the segment last,
    # each row the field data of that segment's sheet file.
    distortion = read_rows(out, report.DISTORTION_FILE)
    ft.check([(r["Sheet"], r["Segment"]) for r in distortion] ==
             [("flattened", "0"), ("stretched", "0"), ("flattened", "1"), ("stretched", "1")],
             "distortion.csv has both sheets of both segments")
    for row, name in zip(distortion, ("sheet.vtp", "sheet_stretched.vtp", "sheet_segment1.vtp",
                                      "sheet_stretched_segment1.vtp")):
        reader = vtkXMLPolyDataReader()
        reader.SetFileName(os.path.join(out, name))
        reader.Update()
        median = reader.GetOutput().GetFieldData().GetArray("AreaRatioMedian").GetValue(0)
        ft.check(abs(float(row["AreaRatioMedian"]) - median) <= 1e-8 * max(1.0, abs(median)),
                 "distortion.csv's %s row of segment %s is %s's (area ratio median %.4f)" % (
                     row["Sheet"], row["Segment"], name, median))
    ft.check("distortion of segment 1's stretched sheet" in log and "under segment 1's stretched sheet" in log,
             "the summary gives segment 1's distortion and wall HU")
    candidates = {int(r["FeatureId"]): int(r["Segment"]) for r in read_rows(out, "candidates.csv")}
    ft.check(candidates == {5: 0, 6: 0, 7: 1}, "the polyp candidates' segments %s" % candidates)


@ft.section
def realistic_largest_segment_only():
    """--segments largest: the one-component rule, as before: the segment before the collapse
    only, clipped open at the collapse."""
    out, log = run_job("main_job_realistic_largest", ["--segments", "largest"])
    ft.check("clipped open" in log, "the lumen closed by the collapse is clipped open")
    ft.check(sorted(os.listdir(out)) == sorted(report.DATA_FILES), "every data result written")
    rows = read_rows(out, report.METRICS_FILE)
    ids = sorted(int(r["FeatureId"]) for r in rows)
    ft.check(ids == [1, 2, 3, 5, 6], "the features of the segment before the collapse (%s)" % ids)
    ft.check({r["Segment"] for r in rows} == {"0"}, "all on segment 0")
    # Clipped where the lumen narrows (as Colon Flatten opens a segment), not 2 mm before the
    # line's end: fold 3, beside the collapse, comes down.
    ft.check("typical radius" in log, "the clip is placed from the lumen's radius")
    change = float({int(r["FeatureId"]): r for r in rows}[3]["HeightChange_percent"])
    ft.check(change <= -45.0, "fold 3, beside the collapse, comes down by %.1f %%" % -change)


@ft.section
def segments_option():
    """--segments: auto by default; all, largest."""
    ft.check(options.parse_args([]).segments == "auto", "auto by default")
    ft.check(options.parse_args(["--segments", "all"]).segments == "all", "all")


@ft.section
def phantom_seed_option():
    """--phantom-seed: the phantom's Random Seed (its noise); absent, the preset's (1)."""
    from foldremoval_job import volumes
    ft.check(options.parse_args([]).phantom_seed is None, "absent: the preset's seed")
    ft.check(options.parse_args(["--phantom-seed", "3"]).phantom_seed == 3, "--phantom-seed 3")
    hu = {}
    for seed in (None, 1, 3):
        source = volumes.phantom_source("test", seed)
        ft.check(int(source.RandomSeed) == (seed or 1), "seed %s: Random Seed %s" % (seed, source.RandomSeed))
        hu[seed] = ft.point_array(ft.fetch(source, 0), "HU").copy()
    ft.check((hu[None] == hu[1]).all(), "no seed: the same noise as seed 1")
    ft.check((hu[3] != hu[1]).mean() > 0.5, "seed 3: other noise (%.0f %% of the voxels differ)"
             % (100.0 * (hu[3] != hu[1]).mean()))


@ft.section
def realistic_fold_growth_end_bands():
    """Fold Growth on noise seed 2: the full-ring folds come down at least 90 %, fold 4 beside
    segment 1's closed end too, since nothing grows in the stretch's clamped end bands."""
    out, log = run_job("main_job_realistic_fold_growth", ["--phantom-seed", "2", "--mechanism", "fold-growth"])
    rows = {int(r["FeatureId"]): r for r in read_rows(out, report.METRICS_FILE)}
    # Fold 4 came down -89.1 % (-89.6, -88.8 on seeds 3, 4; 20 load steps) while the narrowing
    # in segment 1's start band was grown: the clamp held it up, and the wall beside it with
    # it (PartialFolds.md, "Fifth round").
    for fold in (1, 3, 4):
        change = float(rows[fold]["HeightChange_percent"])
        ft.check(change <= -90.0, "full-ring fold %d (segment %s) comes down by %.1f %% (issue 17: 90 %%)" % (
            fold, rows[fold]["Segment"], -change))
    for name in ("sheet_stretched.vtp", "sheet_stretched_segment1.vtp"):
        reader = vtkXMLPolyDataReader()
        reader.SetFileName(os.path.join(out, name))
        reader.Update()
        sheet = reader.GetOutput()
        grown = sheet.GetPointData().GetArray("FoldGrowthHeight")
        moved = sheet.GetPointData().GetArray("Displacement")
        x = [sheet.GetPoint(i)[0] - moved.GetTuple3(i)[0] for i in range(sheet.GetNumberOfPoints())]
        lo, hi = min(x), max(x)
        band = [grown.GetValue(i) for i in range(len(x)) if min(x[i] - lo, hi - x[i]) <= 2.0]
        inside = max(grown.GetValue(i) for i in range(len(x)) if min(x[i] - lo, hi - x[i]) > 4.0)
        ft.check(len(band) > 100 and max(band) == 0.0,
                 "%s: no growth in the 2 mm end bands (%d points, largest %.3f mm)" % (name, len(band), max(band)))
        ft.check(inside > 3.0, "%s: the folds grow (largest fold part %.2f mm)" % (name, inside))


@ft.section
def realistic_fold_growth_side_polyp_held_whole():
    """Fold Growth on noise seed 1: polyp 7, on the near flank of fold 4 at segment 1's closed
    end, is held by the polyp finders (its points in PolypRegion) and not grown flat with the
    fold (issue 17: a fold-selective mechanism must never flatten a polyp)."""
    out, log = run_job("main_job_realistic_fold_growth_seed1", ["--phantom-seed", "1", "--mechanism", "fold-growth"])
    rows = {int(r["FeatureId"]): r for r in read_rows(out, report.METRICS_FILE)}
    polyp = rows[7]
    ft.check(polyp["Segment"] == "1", "polyp 7 lies on segment 1 (got %s)" % polyp["Segment"])
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(os.path.join(out, "sheet_stretched_segment1.vtp"))
    reader.Update()
    sheet = reader.GetOutput()
    ids = sheet.GetPointData().GetArray("FeatureId")
    region = sheet.GetPointData().GetArray("PolypRegion")
    points = [i for i in range(sheet.GetNumberOfPoints()) if int(ids.GetValue(i)) == 7]
    held = sum(1 for i in points if region.GetValue(i) > 0)
    # Before: 150 of its 274 points (the caps, domes and the sheet detection's trimmed region
    # held its top only; the fill under them read its flanks as fold), area -24 %, geodesic
    # diameter -15 %, rim-plane height -54 % (PartialFolds.md, "Sixth round").
    ft.check(held >= 0.85 * len(points), "polyp 7: %d of its %d points in a polyp region" % (held, len(points)))
    for measure, limit in (("PolypAreaChange_percent", 15.0), ("GeodesicDiameterChange_percent", 10.0),
                           ("RimPlaneHeightChange_percent", 30.0), ("RimPlaneWidthChange_percent", 10.0)):
        change = float(polyp[measure])
        ft.check(abs(change) <= limit, "polyp 7: %s %+.1f %% (within %.0f %%)" % (measure, change, limit))
    for fold in (1, 3, 4):
        change = float(rows[fold]["HeightChange_percent"])
        ft.check(change <= -90.0, "full-ring fold %d comes down by %.1f %%" % (fold, -change))


@ft.section
def realistic_fold_growth_crest_polyp_keeps_its_curvature():
    """Fold Growth on noise seed 4: polyp 6, on the crest of fold 3 and as wide along the axis as
    the fold, keeps its maximum and supported maximum curvature within 15 % (issue 17). Its flank
    falls steeply onto the fold's flanks in one column of Fold Growth's 0.447 mm grid; that cliff
    is marked (a cliff of at least PolypFlankLength, 0.44 mm). With 0.45 mm it was left, the
    flank was grown with the fold beside the rigid top: maximum curvature +186 %, supported
    maximum +174 % (PartialFolds.md, "Ninth round")."""
    out, log = run_job("main_job_realistic_fold_growth_seed4", ["--phantom-seed", "4", "--mechanism", "fold-growth"])
    rows = {int(r["FeatureId"]): r for r in read_rows(out, report.METRICS_FILE)}
    polyp = rows[6]
    for side in ("Before", "After"):
        supported = float(polyp["SupportedMaxCurvature%s_per_mm" % side])
        maximum = float(polyp["MaxCurvature%s_per_mm" % side])
        ft.check(0.0 < supported <= maximum, "polyp 6 %s: supported maximum %.3f /mm within (0, maximum %.3f]"
                 % (side.lower(), supported, maximum))
    for measure in ("MaxCurvatureChange_percent", "SupportedMaxCurvatureChange_percent", "RimPlaneWidthChange_percent"):
        change = float(polyp[measure])
        limit = 10.0 if measure.startswith("RimPlane") else 15.0
        ft.check(abs(change) <= limit, "polyp 6: %s %+.1f %% (within %.0f %%)" % (measure, change, limit))
    change = float(rows[3]["HeightChange_percent"])
    ft.check(change <= -90.0, "fold 3, under the polyp, comes down by %.1f %%" % -change)


ft.run_sections()
