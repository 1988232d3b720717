"""The main job's cohort mode (main_job.py --cohort), serially: four small studies in a folder
(three Colon CT Phantom volumes written to .vti, one broken file) each run once into
OUTPUT/<study>/ with the same numbers as a single run of main_job.py --input; cohort.csv has one
row per study, the broken one failed with its reason, the exit status is 1; a second run skips
the finished studies; a list file (comments, blank lines, relative paths) works the same; bad
cohorts give one error line. The serial cohort's results are the reference of the 2-rank run
(TestMainJobCohortMPI.py)."""
import os
import shutil

import foldremoval_testing as ft
from cohort_testing import (BROKEN, GOOD, OPTIONS, SERIAL, STUDIES, WORK, check_against_single_runs,
                            check_cohort_csv, cohort, read_csv, run_job, studies)


@ft.shared
def serial_cohort():
    """The cohort run once from scratch into SERIAL: (status, printed)."""
    shutil.rmtree(SERIAL, ignore_errors=True)
    return run_job("--cohort", studies(), "--output", SERIAL, *OPTIONS)


@ft.section
def cohort_folder_serially():
    status, printed = serial_cohort()
    ft.check(status == 1, "a cohort with a failed study exits with status 1 (got %s)" % status)
    ft.check(sorted(os.listdir(SERIAL)) == sorted(list(GOOD) + [cohort.COHORT_FILE]),
             "a folder per finished study and cohort.csv, nothing else (%s)" % sorted(os.listdir(SERIAL)))
    for name in GOOD:
        files = sorted(os.listdir(os.path.join(SERIAL, name)))
        ft.check("metrics.csv" in files and "sheet_stretched.vtp" in files and cohort.DONE_FILE in files,
                 "%s's folder holds its results and the done marker (%s)" % (name, files))
    ft.check("main_job: error: study %s: input" % BROKEN in printed,
             "the broken study's failure is printed as one error line")
    steps = [line for line in printed.splitlines() if "stretch: load step" in line]
    ft.check(len(steps) == 4 * len(GOOD), "every study prints its 4 load steps (%d lines)" % len(steps))
    rows = check_cohort_csv(SERIAL, "serial", "no", ranks=[0, 0, 0, 0])
    check_against_single_runs(rows, SERIAL, "serial")
    ft.check(any(int(r["partial_folds"] or 0) > 0 for r in rows) and all(int(r["full_folds"] or 1) > 0 for r in rows),
             "the studies have both full-ring and partial folds")


@ft.section
def second_run_skips_done_studies():
    if not os.path.isfile(os.path.join(SERIAL, cohort.COHORT_FILE)):
        serial_cohort()  # run alone: section 1's first run has not left its results
    before = read_csv(os.path.join(SERIAL, cohort.COHORT_FILE))
    status, printed = run_job("--cohort", studies(), "--output", SERIAL, *OPTIONS)
    ft.check(status == 1, "the second run still reports the failed study (status %s)" % status)
    for name in GOOD:
        ft.check("study %s: skipped, done already" % name in printed, "the second run skips %s and says so" % name)
    ft.check("stretch: load step" not in printed, "no study is stretched again")
    ft.check("main_job: error: study %s" % BROKEN in printed, "the failed study is tried again")
    after = check_cohort_csv(SERIAL, "second run", "yes", ranks=[0, 0, 0, 0])
    for old, new in zip(before, after):
        if old["status"] == "ok":
            ft.check({k: v for k, v in old.items() if k != "resumed"} == {k: v for k, v in new.items() if k != "resumed"},
                     "%s's row is the first run's" % old["study"])
    # Other options make a study run again.
    listing = os.path.join(WORK, "one_study.txt")
    with open(listing, "w") as f:
        f.write("studies/study_a.vti\n")
    first = os.path.join(WORK, "other_options")
    shutil.rmtree(first, ignore_errors=True)
    shutil.copytree(os.path.join(SERIAL, "study_a"), os.path.join(first, "study_a"))
    status, printed = run_job("--cohort", listing, "--output", first, *(OPTIONS[:-1] + ["3.0"]))
    ft.check(status == 0 and "study study_a: runs again: it was done with other options" in printed,
             "a study done with other options runs again (status %s)" % status)


@ft.section
def cohort_list_file():
    studies()
    listing = os.path.join(WORK, "studies.txt")
    with open(listing, "w") as f:
        f.write("# two studies of the cohort\n\nstudies/study_d.vti\n   \n%s\n# the end\n"
                % os.path.join(STUDIES, "study_a.vti"))
    ft.check(cohort.list_studies(listing) == [("study_d", os.path.join(STUDIES, "study_d.vti")),
                                              ("study_a", os.path.join(STUDIES, "study_a.vti"))],
             "the list's studies, in its order, relative paths from the list's folder")
    out = os.path.join(WORK, "from_list")
    shutil.rmtree(out, ignore_errors=True)
    status, _ = run_job("--cohort", listing, "--output", out, *OPTIONS)
    ft.check(status == 0, "a cohort whose studies all succeed exits with status 0 (got %s)" % status)
    rows = read_csv(os.path.join(out, cohort.COHORT_FILE))
    ft.check([r["study"] for r in rows] == ["study_d", "study_a"] and all(r["status"] == "ok" for r in rows),
             "cohort.csv has the list's two studies, ok")
    check_against_single_runs(rows, out, "list")


@ft.section
def cohort_errors():
    studies()
    empty = os.path.join(WORK, "empty")
    shutil.rmtree(empty, ignore_errors=True)
    os.makedirs(os.path.join(empty, ".hidden"))
    with open(os.path.join(empty, "readme.txt"), "w") as f:
        f.write("no studies here\n")
    twice = os.path.join(WORK, "twice.txt")
    with open(twice, "w") as f:
        f.write("studies/study_a.vti\n%s\n" % os.path.join(WORK, "elsewhere", "study_a.vti"))
    out = os.path.join(WORK, "errors")
    for arguments, fragment in (
            (["--cohort", os.path.join(WORK, "missing")], "does not exist"),
            (["--cohort", empty], "has no studies"),
            (["--cohort", twice], "the same name 'study_a'"),
            (["--cohort", studies(), "--input", os.path.join(STUDIES, "study_a.vti")], "not both")):
        status, printed = run_job(*(arguments + ["--output", out] + OPTIONS))
        errors = [line for line in printed.splitlines() if line.startswith("main_job: error:")]
        ft.check(status == 1 and len(errors) == 1 and fragment in errors[0],
                 "%s: status 1 and one error line with %r (%s)" % (" ".join(arguments[:2]), fragment, errors))
    ft.check(cohort.study_name("/data/p7/scan.nii.gz") == "scan" and cohort.study_name("/data/p7/dicom/") == "dicom",
             "a study's name is its file name without the extension, or its folder's name")


ft.run_sections()
