"""Cohort mode (main_job.py --cohort DIR_OR_LIST): the main job on every study of a folder or
of a list, one after the other, with the same options; resumable, and shared out over the ranks
of `mpiexec -n N pvbatch --symmetric`.

    studies     DIR: every entry of the folder that is a volume file of a supported type or a
                (non-empty) folder, taken as a DICOM series; other files and hidden entries are
                ignored. LIST: a text file with one study path per line (relative paths are
                relative to the list's folder; blank lines and lines starting with # ignored).
                A study's name is its file name without the extension (or its folder's name);
                two studies of the same name are an error.
    results     OUTPUT/<study name>/ holds the study's usual results; OUTPUT/<study name>/
                study_done.json, written last, marks it complete (its summary row and the
                options it ran with). A study with that file, run with the same options, is
                skipped and says so; a failed study has no such file and runs again next time.
    cohort.csv  OUTPUT/cohort.csv, one row per study (COLUMNS), written when every study is done
                (by rank 0 under MPI).
    MPI         under `mpiexec -n N pvbatch --symmetric main_job.py --cohort ...` every rank runs
                this script; study k goes to rank k mod N (a static split), and each rank runs
                its studies serially in a pipeline of its own: the global controller is swapped
                for a one-process controller, so ParaView and the plugin's filters see a serial
                run (no pieces, no gathers) on every rank. Without --symmetric only rank 0 would
                run the script while the filters split every study over the ranks: refused.

Each study's proxies are deleted when it ends (ok or failed), so that a rank's memory does not
grow with the number of studies.
"""
import contextlib
import copy
import csv
import json
import math
import os
import sys
import time

from paraview import servermanager, simple

from . import pipeline, report
from .messages import (JobError, forget_pending_errors, job_peak_memory_mb, print_error,
                       resident_memory_mb, start_job_peak)
from .volumes import VOLUME_EXTENSIONS

COHORT_FILE = "cohort.csv"
DONE_FILE = "study_done.json"
# The per-rank rows of this run, gathered by rank 0 into cohort.csv (then removed).
RANK_ROWS = ".cohort_rows.%d.json"
# cohort.csv's columns (documented in Documentation/MainJob.md).
COLUMNS = ("study", "input", "status", "message", "resumed", "rank", "sheet_points", "folds", "full_folds",
           "partial_folds", "polyps", "full_fold_height_change_percent", "partial_fold_height_change_percent",
           "polyp_height_change_percent", "polyp_width_along_axis_change_percent", "stretch_log", "stretch_s",
           "total_s", "peak_memory_mb", "resident_after_mb")
# Options that do not change a study's results (a study done with other values is still done).
NOT_SETTINGS = ("cohort", "output", "plugin", "input")
# Without the phantom's descriptions a fold counts as full-ring when it spans this fraction of
# the sheet's width (the flattened circumference) before the stretch.
FULL_RING_FRACTION = 0.9


def study_name(path):
    """A study's name: its file name without the volume extension, or its folder's name."""
    base = os.path.basename(os.path.normpath(path))
    lower = base.lower()
    for extension in sorted(VOLUME_EXTENSIONS, key=len, reverse=True):
        if lower.endswith(extension) and len(base) > len(extension):
            return base[:-len(extension)]
    return base


def list_studies(spec):
    """[(name, absolute path)] of a cohort folder or list file, in order (a folder's entries
    sorted by name); JobError when there are none, or two of the same name."""
    spec = os.path.abspath(spec)
    if os.path.isdir(spec):
        paths = []
        for entry in sorted(os.listdir(spec)):
            path = os.path.join(spec, entry)
            if entry.startswith("."):
                continue
            if os.path.isdir(path) or entry.lower().endswith(VOLUME_EXTENSIONS):
                paths.append(path)
    elif os.path.isfile(spec):
        folder = os.path.dirname(spec)
        with open(spec) as f:
            lines = [line.strip() for line in f]
        paths = [os.path.normpath(os.path.join(folder, os.path.expanduser(line)))
                 for line in lines if line and not line.startswith("#")]
    else:
        raise JobError("cohort %s does not exist; give a folder of studies or a text file listing them" % spec)
    if not paths:
        raise JobError("cohort %s has no studies (volume files %s or DICOM series folders)"
                       % (spec, "/".join(VOLUME_EXTENSIONS)))
    studies, seen = [], {}
    for path in paths:
        name = study_name(path)
        if name in seen:
            raise JobError("cohort %s: studies %s and %s have the same name %r (their results would share "
                           "a folder); rename one" % (spec, seen[name], path, name))
        seen[name] = path
        studies.append((name, path))
    return studies


def settings(args):
    """The options that decide a study's results, as a JSON-able dict."""
    return {k: v for k, v in sorted(vars(args).items()) if k not in NOT_SETTINGS}


def read_done(folder, path, args):
    """The summary row of a study completed earlier with the same input and options, or None
    (with the reason it must run, or None when it never completed)."""
    marker = os.path.join(folder, DONE_FILE)
    if not os.path.isfile(marker):
        return None, None
    try:
        with open(marker) as f:
            done = json.load(f)
    except (OSError, ValueError):
        return None, "its %s cannot be read" % DONE_FILE
    if done.get("input") != path:
        return None, "it was done from another input (%s)" % done.get("input")
    if done.get("settings") != settings(args):
        return None, "it was done with other options"
    return done["row"], None


def write_json(path, value):
    """Writes JSON so that the file appears whole or not at all."""
    scratch = path + ".part"
    with open(scratch, "w") as f:
        json.dump(value, f, indent=1, sort_keys=True)
    os.replace(scratch, path)


def mean(values):
    return sum(values) / len(values) if values else float("nan")


def study_row(job, name, path, rank):
    """The summary row of a finished study's job (COLUMNS)."""
    table, features = pipeline.table_columns(job["metrics"], 1), report.feature_kinds(job)
    width = job["sheet"].GetDataInformation().GetBounds()
    width = width[3] - width[2]
    full, partial, polyps, polyp_widths = [], [], [], []
    for r in range(len(table["FeatureId"])):
        fid, ftype = int(table["FeatureId"][r]), int(table["FeatureType"][r])
        change = float(table["HeightChange_percent"][r])
        if ftype == 2:
            polyps.append(change)
            polyp_widths.append(float(table["WidthAlongAxisChange_percent"][r]))
        elif ftype == 1:
            if "IsFullRing" in table:  # the sheet detector's own call
                is_partial = not table["IsFullRing"][r]
            elif fid in features:
                is_partial = "partial" in features[fid]
            else:
                is_partial = float(table["WidthAcrossAxisBefore_mm"][r]) < FULL_RING_FRACTION * width
            (partial if is_partial else full).append(change)
    times = dict(job["times"])
    return dict(study=name, input=path, status="ok", message="", resumed="no", rank=rank,
                sheet_points=job["sheet"].GetDataInformation().GetNumberOfPoints(),
                folds=len(full) + len(partial), full_folds=len(full), partial_folds=len(partial), polyps=len(polyps),
                full_fold_height_change_percent=mean(full), partial_fold_height_change_percent=mean(partial),
                polyp_height_change_percent=mean(polyps), polyp_width_along_axis_change_percent=mean(polyp_widths),
                stretch_log=job["stretch_log"], stretch_s=times.get("stretch", float("nan")))


def failed_row(name, path, rank, message):
    row = {column: "" for column in COLUMNS}
    row.update(study=name, input=path, status="failed", message=message, resumed="no", rank=rank)
    return row


def tear_down():
    """Deletes every proxy a study made (its pipeline, views, colour maps), newest first so
    that no filter outlives its consumers, and the session's memory of them."""
    for view in list(simple.GetViews()):
        simple.Delete(view)
    sources = sorted(simple.GetSources().values(), key=lambda p: p.GetGlobalID(), reverse=True)
    for proxy in sources:
        simple.Delete(proxy)
    manager = servermanager.ProxyManager()
    for group in ("lookup_tables", "piecewise_functions", "scalar_bars"):
        for proxy in list(manager.GetProxiesInGroup(group).values()):
            manager.UnRegisterProxy(group, manager.GetProxyName(group, proxy), proxy)
    simple.SetActiveSource(None)
    forget_pending_errors()
    import gc
    gc.collect()


class PrefixedLines:
    """A stdout that starts every line with a prefix (a study's lines on a shared terminal)."""

    def __init__(self, stream, prefix):
        self.stream, self.prefix, self.at_start = stream, prefix, True

    def write(self, text):
        for piece in text.splitlines(True):
            if self.at_start:
                self.stream.write(self.prefix)
            self.stream.write(piece)
            self.at_start = piece.endswith("\n")
        return len(text)

    def flush(self):
        self.stream.flush()


def run_study(args, name, path, output, rank, images):
    """Runs one study (or skips it when done); returns its row."""
    folder = os.path.join(output, name)
    row, reason = read_done(folder, path, args)
    if row is not None:
        row = dict(row, resumed="yes")
        print("study %s: skipped, done already (%s)" % (name, os.path.join(folder, DONE_FILE)))
        return row
    if reason:
        print("study %s: runs again: %s" % (name, reason))
    study_args = copy.copy(args)
    study_args.input, study_args.output, study_args.cohort = path, folder, None
    start = time.perf_counter()
    start_job_peak()
    forget_pending_errors()
    job = None
    try:
        job = pipeline.run(study_args)
        report.save_results(job, folder, images)
        report.print_summary(job)
        row = study_row(job, name, path, rank)
    except Exception as error:  # a study's failure, whatever it is, must not stop the cohort
        message = str(error) if isinstance(error, JobError) else "%s: %s" % (type(error).__name__, error)
        print_error("main_job", "study %s: %s" % (name, message))
        row = failed_row(name, path, rank, message)
    finally:
        job = None
        tear_down()
    row.update(total_s=time.perf_counter() - start, peak_memory_mb=job_peak_memory_mb(),
               resident_after_mb=resident_memory_mb())
    if row["status"] == "ok":
        write_json(os.path.join(folder, DONE_FILE), dict(input=path, settings=settings(args), row=row))
    print("study %s: %s in %.1f s, peak %.0f MB, %.0f MB resident after its proxies were deleted"
          % (name, row["status"], row["total_s"], row["peak_memory_mb"], row["resident_after_mb"]))
    return row


def format_value(value):
    if isinstance(value, float):
        return "" if math.isnan(value) else "%.6g" % value
    return value


def write_cohort_csv(rows, path):
    with open(path + ".part", "w", newline="") as f:
        out = csv.DictWriter(f, fieldnames=COLUMNS)
        out.writeheader()
        for row in rows:
            out.writerow({c: format_value(row.get(c, "")) for c in COLUMNS})
    os.replace(path + ".part", path)


# The one-process controller that stands in for the global (MPI) controller while a rank runs
# its studies.
LOCAL_CONTROLLER = []


def parallel_ranks():
    """(rank, ranks, MPI controller or None). Under mpiexec -n N pvbatch --symmetric: this
    process's rank, N and the MPI controller, after making the global controller a
    one-process one, so that every rank's pipelines run alone."""
    from vtkmodules.vtkParallelCore import vtkDummyController, vtkMultiProcessController
    process_module = servermanager.vtkProcessModule.GetProcessModule()
    if process_module.GetNumberOfLocalPartitions() <= 1:
        return 0, 1, None
    if not process_module.GetSymmetricMPIMode():
        raise JobError("--cohort under mpiexec needs pvbatch --symmetric (mpiexec -n N pvbatch --symmetric "
                       "main_job.py --cohort ...): without it only rank 0 runs the script while the filters "
                       "split every study over the ranks")
    controller = vtkMultiProcessController.GetGlobalController()
    # SetGlobalController keeps no reference: the one-process controller lives here.
    LOCAL_CONTROLLER[:] = [vtkDummyController()]
    vtkMultiProcessController.SetGlobalController(LOCAL_CONTROLLER[0])
    return controller.GetLocalProcessId(), controller.GetNumberOfProcesses(), controller


def run(args):
    """Runs the cohort; returns the exit status, on every rank: 1 if a study failed, else 0."""
    if args.input:
        raise JobError("give --cohort or --input, not both")
    studies = list_studies(args.cohort)
    output = os.path.abspath(args.output)
    pipeline.load_plugin(args.plugin)
    rank, ranks, controller = parallel_ranks()
    try:
        os.makedirs(output, exist_ok=True)
        mine = [(k, name, path) for k, (name, path) in enumerate(studies) if k % ranks == rank]
        rows = {}
        prefix = "[rank %d] " % rank if controller else ""
        for number, (k, name, path) in enumerate(mine, 1):
            print("%sstudy %s (%d of %d%s): %s" % (prefix, name, k + 1, len(studies),
                                                 ", %d of this rank's %d" % (number, len(mine)) if controller else "",
                                                 path))
            sys.stdout.flush()
            with contextlib.redirect_stdout(PrefixedLines(sys.stdout, prefix + "  ")):
                rows[k] = run_study(args, name, path, output, rank, not args.no_images)
            sys.stdout.flush()
        if controller:
            write_json(os.path.join(output, RANK_ROWS % rank), {str(k): row for k, row in rows.items()})
            controller.Barrier()
            if rank == 0:
                for other in range(ranks):
                    part = os.path.join(output, RANK_ROWS % other)
                    with open(part) as f:
                        rows.update({int(k): row for k, row in json.load(f).items()})
                    os.remove(part)
    finally:
        if controller:
            from vtkmodules.vtkParallelCore import vtkMultiProcessController
            vtkMultiProcessController.SetGlobalController(controller)
            del LOCAL_CONTROLLER[:]
    table = os.path.join(output, COHORT_FILE)
    if rank == 0:
        ordered = [rows[k] for k in range(len(studies))]
        write_cohort_csv(ordered, table)
        failed = [row["study"] for row in ordered if row["status"] != "ok"]
        print("cohort: %d studies, %d ok (%d done earlier), %d failed%s; wrote %s" % (
            len(ordered), len(ordered) - len(failed), sum(row["resumed"] == "yes" for row in ordered), len(failed),
            " (%s)" % ", ".join(failed) if failed else "", table))
    if controller:
        # Every rank waits for cohort.csv and returns the same status from it: ranks that end
        # together (a failed cohort's ranks all exit with status 1) are not stopped by mpiexec
        # while finishing, as a rank still running is when another exits with an error.
        controller.Barrier()
    with open(table) as f:
        return 1 if any(row["status"] != "ok" for row in csv.DictReader(f)) else 0
