"""What the cohort tests share (TestMainJobCohort.py serially, TestMainJobCohortMPI.py on 2
ranks): the four small studies (three Colon CT Phantom volumes written to .vti, one broken
file), the single runs they are compared with, and the checks of a cohort.csv."""
import contextlib
import csv
import io
import math
import os
import shutil

import foldremoval_testing as ft

simple = ft.load_plugin()
import main_job  # noqa: E402
from foldremoval_job import cohort  # noqa: E402
from vtkmodules.vtkIOXML import vtkXMLImageDataWriter, vtkXMLPolyDataReader  # noqa: E402

WORK = os.path.join(ft.output_dir(), "main_job_cohort")
STUDIES = os.path.join(WORK, "studies")
SERIAL = os.path.join(WORK, "serial")
PLUGIN = os.environ["FOLDREMOVAL_PLUGIN"]
# Small studies and a short stretch keep each study to a few seconds.
OPTIONS = ["--no-images", "--load-steps", "4", "--no-auto-stop", "--curvature-radius", "2.5"]
PHANTOM = dict(Preset="Custom", Dimensions=[48, 48, 60], Spacing=[1.4, 1.4, 1.7], LumenRadius=9.0,
               NumberOfFolds=2, PolypRadius=3.0)
GOOD = {"study_a": {}, "study_b": dict(PartialFolds=1, RandomSeed=7), "study_d": dict(NumberOfFolds=3, RandomSeed=3)}
BROKEN = "study_c"
ORDER = ["study_a", "study_b", "study_c", "study_d"]


@ft.shared
def studies():
    """Writes the four studies (once per process; the files are the same every time)."""
    os.makedirs(STUDIES, exist_ok=True)
    for name, extra in GOOD.items():
        path = os.path.join(STUDIES, name + ".vti")
        writer = vtkXMLImageDataWriter()
        writer.SetInputData(ft.fetch(simple.ColonCTPhantom(**dict(PHANTOM, **extra))))
        writer.SetDataModeToBinary()  # appended XML cannot be read back by this ParaView
        # Each process writes its own part file: the cohort tests run in parallel and all write
        # the same studies, and the replace is atomic.
        part = "%s.%d.part" % (path, os.getpid())  # not a study: the cohort skips it
        writer.SetFileName(part)
        writer.Write()
        os.replace(part, path)
    with open(os.path.join(STUDIES, BROKEN + ".vti"), "w") as f:
        f.write("<VTKFile type=\"ImageData\" this is not a volume")
    with open(os.path.join(STUDIES, "notes.txt"), "w") as f:
        f.write("not a study: ignored\n")
    return STUDIES


def run_job(*arguments):
    """main_job.main(arguments + plugin); returns (status, printed text)."""
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed), contextlib.redirect_stderr(printed):
        status = main_job.main(list(arguments) + ["--plugin", PLUGIN])
    print(printed.getvalue())
    return status, printed.getvalue()


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def number(text):
    return float(text) if text != "" else float("nan")


def same(a, b, relative=1e-5, absolute=0.0):
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return abs(a - b) <= max(absolute, relative * max(1.0, abs(a), abs(b)))


@ft.shared
def single_runs():
    """Each good study run alone (main_job.py --input): {name: (metrics rows, sheet points,
    sheet width)}."""
    results = {}
    for name in GOOD:
        # Each process its own folder: ctest runs this module's sections at the same time.
        out = os.path.join(WORK, "single-%d" % os.getpid(), name)
        shutil.rmtree(out, ignore_errors=True)
        status, _ = run_job("--input", os.path.join(studies(), name + ".vti"), "--output", out, *OPTIONS)
        ft.check(status == 0, "the single run of %s succeeds" % name)
        reader = vtkXMLPolyDataReader()
        reader.SetFileName(os.path.join(out, "sheet.vtp"))
        reader.Update()
        bounds = reader.GetOutput().GetBounds()
        results[name] = (read_csv(os.path.join(out, "metrics.csv")), reader.GetOutput().GetNumberOfPoints(),
                         bounds[3] - bounds[2])
    return results


def expected_row(name):
    """cohort.csv's numbers of a study, computed from its single run's results."""
    metrics, points, width = single_runs()[name]
    full, partial, polyps, polyp_widths = [], [], [], []
    for r in metrics:
        kind, change = int(float(r["FeatureType"])), float(r["HeightChange_percent"])
        if kind == 2:
            polyps.append(change)
            polyp_widths.append(float(r["WidthAlongAxisChange_percent"]))
        elif kind == 1:
            is_partial = float(r["WidthAcrossAxisBefore_mm"]) < cohort.FULL_RING_FRACTION * width
            (partial if is_partial else full).append(change)

    def mean(values):
        return sum(values) / len(values) if values else float("nan")
    return dict(sheet_points=points, folds=len(full) + len(partial), full_folds=len(full), partial_folds=len(partial),
                polyps=len(polyps), full_fold_height_change_percent=mean(full),
                partial_fold_height_change_percent=mean(partial), polyp_height_change_percent=mean(polyps),
                polyp_width_along_axis_change_percent=mean(polyp_widths))


def check_against_single_runs(rows, output, label):
    """The ok rows' numbers and each study's metrics.csv equal the single runs'."""
    for row in rows:
        if row["study"] == BROKEN:
            continue
        # The expected means come from metrics.csv's rounded values (5 significant digits).
        for column, value in expected_row(row["study"]).items():
            ft.check(same(number(row[column]), float(value), absolute=1e-3),
                     "%s %s: cohort.csv %s = %s, as its single run (%s)" % (label, row["study"], column, row[column], value))
        mine = read_csv(os.path.join(output, row["study"], "metrics.csv"))
        single = single_runs()[row["study"]][0]
        ft.check(len(mine) == len(single) and all(
            same(number(a[c]), number(b[c]), 1e-9) for a, b in zip(mine, single) for c in a),
            "%s %s: metrics.csv equals the single run's (%d rows)" % (label, row["study"], len(mine)))


def check_cohort_csv(output, label, resumed, ranks=None):
    """The cohort.csv of a run over the four studies; returns its rows."""
    rows = read_csv(os.path.join(output, cohort.COHORT_FILE))
    ft.check([r["study"] for r in rows] == ORDER, "%s: cohort.csv has one row per study, in order (%s)"
             % (label, [r["study"] for r in rows]))
    ft.check(list(rows[0].keys()) == list(cohort.COLUMNS), "%s: cohort.csv has the documented columns" % label)
    for row in rows:
        ok = row["study"] != BROKEN
        ft.check(row["status"] == ("ok" if ok else "failed"), "%s %s: status %s" % (label, row["study"], row["status"]))
        ft.check(row["resumed"] == (resumed if ok else "no"), "%s %s: resumed %s" % (label, row["study"], row["resumed"]))
        done = os.path.join(output, row["study"], cohort.DONE_FILE)
        ft.check(os.path.isfile(done) == ok, "%s %s: the done marker %s" % (label, row["study"], "exists" if ok else "is absent"))
        if ok:
            ft.check(row["message"] == "" and float(row["stretch_s"]) > 0.0 and float(row["total_s"]) >= float(row["stretch_s"])
                     and float(row["peak_memory_mb"]) > 50.0 and float(row["resident_after_mb"]) > 50.0
                     and "stretch:" in row["stretch_log"],
                     "%s %s: times, memory and the stretch's log are filled in" % (label, row["study"]))
        else:
            ft.check("cannot be read" in row["message"] and row["sheet_points"] == "",
                     "%s: the broken study's row says why (%s)" % (label, row["message"]))
    if ranks is not None:
        ft.check([int(r["rank"]) for r in rows] == ranks, "%s: the studies ran on ranks %s (got %s)"
                 % (label, ranks, [r["rank"] for r in rows]))
    return rows


