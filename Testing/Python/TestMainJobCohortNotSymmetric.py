"""The main job's cohort mode refuses to run under mpiexec without pvbatch --symmetric (ctest
MainJobCohortNotSymmetric: mpiexec -n 2 pvbatch): the script then runs on rank 0 alone while
ParaView splits every filter over the ranks, so the studies could not be shared out. One error
line naming the fix, status 1, nothing run."""
import contextlib
import io
import os
import shutil

import foldremoval_testing as ft

simple = ft.load_plugin()
import main_job  # noqa: E402

studies = os.path.join(ft.output_dir(), "main_job_cohort_not_symmetric")
shutil.rmtree(studies, ignore_errors=True)
os.makedirs(studies)
with open(os.path.join(studies, "a.vti"), "w") as f:
    f.write("never read")
out = os.path.join(studies, "results")
printed = io.StringIO()
with contextlib.redirect_stdout(printed), contextlib.redirect_stderr(printed):
    status = main_job.main(["--cohort", studies, "--output", out, "--plugin", os.environ["FOLDREMOVAL_PLUGIN"]])
print(printed.getvalue())
errors = [line for line in printed.getvalue().splitlines() if line.startswith("main_job: error:")]
ft.check(status == 1 and len(errors) == 1 and "pvbatch --symmetric" in errors[0],
         "without --symmetric: status 1 and one error line naming pvbatch --symmetric (%s)" % errors)
ft.check(not os.path.exists(os.path.join(out, "a")) and not os.path.exists(os.path.join(out, "cohort.csv")),
         "no study ran")
