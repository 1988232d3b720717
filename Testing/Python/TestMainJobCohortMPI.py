"""The main job's cohort mode on two MPI ranks (mpiexec -n 2 pvbatch --symmetric, ctest
MainJobCohortTwoRanks): both ranks run main_job.main(["--cohort", ...]) over the four studies
that the serial test (TestMainJobCohort.py, ctest MainJobCohort) wrote; the studies are shared
out (rank 0 the first and third, rank 1 the second and fourth), each runs once, rank 0 writes
cohort.csv with every row and the rank that ran it, the numbers equal the serial cohort's, the
exit status says a study failed; a second run skips every finished study."""
import contextlib
import io
import os
import shutil

import foldremoval_testing as ft
import cohort_testing as serial
from cohort_testing import cohort, main_job
from vtkmodules.vtkParallelCore import vtkMultiProcessController

CONTROLLER = vtkMultiProcessController.GetGlobalController()
RANK, RANKS = CONTROLLER.GetLocalProcessId(), CONTROLLER.GetNumberOfProcesses()
OUTPUT = os.path.join(serial.WORK, "two_ranks")
# Columns that depend on the run, not on the study's numbers.
RUN_COLUMNS = ("rank", "resumed", "stretch_s", "total_s", "peak_memory_mb", "resident_after_mb")


def run_cohort():
    """Both ranks run the cohort; returns (status, printed) of this rank."""
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed), contextlib.redirect_stderr(printed):
        status = main_job.main(["--cohort", serial.STUDIES, "--output", OUTPUT, "--plugin", serial.PLUGIN]
                               + serial.OPTIONS)
    print(printed.getvalue())
    return status, printed.getvalue()


@ft.shared
def first_run():
    ft.check(RANKS == 2, "the test runs on 2 ranks (got %d)" % RANKS)
    reference = os.path.join(serial.SERIAL, cohort.COHORT_FILE)
    ft.check(all(os.path.isfile(os.path.join(serial.STUDIES, n + ".vti")) for n in serial.ORDER) and
             os.path.isfile(reference), "the serial test's studies and cohort.csv exist (run ctest MainJobCohort first)")
    if RANK == 0:
        shutil.rmtree(OUTPUT, ignore_errors=True)
    CONTROLLER.Barrier()
    return run_cohort()


@ft.section
def two_ranks_share_the_studies():
    status, printed = first_run()
    mine = [n for k, n in enumerate(serial.ORDER) if k % RANKS == RANK]
    for name in serial.ORDER:
        ran = "[rank %d] study %s (" % (RANK, name) in printed
        ft.check(ran == (name in mine), "rank %d %s study %s" % (RANK, "ran" if ran else "did not run", name))
    ft.check(status == 1, "rank %d exits with status 1: a study failed (got %s)" % (RANK, status))
    if RANK != 0:
        return
    rows = serial.check_cohort_csv(OUTPUT, "2 ranks", "no", ranks=[0, 1, 0, 1])
    ft.check(not [f for f in os.listdir(OUTPUT) if f.startswith(".cohort_rows")],
             "the ranks' partial rows are gathered and removed")
    reference = serial.read_csv(os.path.join(serial.SERIAL, cohort.COHORT_FILE))
    for got, ref in zip(rows, reference):
        for column in cohort.COLUMNS:
            if column not in RUN_COLUMNS:
                ft.check(got[column] == ref[column], "%s: %s %r on 2 ranks, %r serially"
                         % (got["study"], column, got[column], ref[column]))
    for name in serial.GOOD:
        mine = serial.read_csv(os.path.join(OUTPUT, name, "metrics.csv"))
        single = serial.read_csv(os.path.join(serial.SERIAL, name, "metrics.csv"))
        ft.check(mine == single, "%s: metrics.csv equals the serial cohort's" % name)


@ft.section
def two_ranks_second_run_skips():
    first_run()
    status, printed = run_cohort()
    for k, name in enumerate(serial.ORDER):
        if k % RANKS == RANK and name in serial.GOOD:
            ft.check("study %s: skipped, done already" % name in printed, "rank %d skips %s" % (RANK, name))
    ft.check("stretch: load step" not in printed, "rank %d stretches nothing again" % RANK)
    ft.check(status == 1, "rank %d: the failed study is still reported (status %s)" % (RANK, status))
    if RANK == 0:
        serial.check_cohort_csv(OUTPUT, "2 ranks, second run", "yes", ranks=[0, 1, 0, 1])


ft.run_sections()
