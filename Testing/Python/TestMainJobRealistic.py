"""The main job on the Colon CT Phantom's Realistic preset (tagged fluid, a collapsed segment,
small bowel, a rectal catheter): --tagged-fluid reaches the lumen surface, the lumen that the
collapse closes is clipped open so that it can be flattened, and the run writes every result
with the features of the chosen segment only."""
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


@ft.section
def realistic_end_to_end():
    """The Realistic preset on the default command line (tagged fluid on for it) runs end to end
    on the segment before the collapse."""
    out = os.path.join(ft.output_dir(), "main_job_realistic")
    shutil.rmtree(out, ignore_errors=True)
    stdout = io.StringIO()
    with contextlib.redirect_stdout(stdout):
        status = main_job.main(["--phantom", "realistic", "--output", out, "--plugin", plugin,
                                "--no-images", "--load-steps", "8"])
    log = stdout.getvalue()
    ft.check(status == 0, "main job on the Realistic preset exits with status 0")
    ft.check("clipped open" in log, "the lumen closed by the collapse is clipped open")
    ft.check(sorted(os.listdir(out)) == sorted(report.DATA_FILES), "every data result written")
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(os.path.join(out, "lumen_surface.vtp"))
    reader.Update()
    lumen = reader.GetOutput()
    ft.check(lumen.GetNumberOfPoints() > 10000, "the lumen surface read back (%d points)" % lumen.GetNumberOfPoints())
    ft.check(lumen.GetPointData().GetArray("Tagged") is not None, "the lumen surface has the Tagged array")
    with open(os.path.join(out, report.METRICS_FILE)) as f:
        ids = sorted(int(line.split(",")[0]) for line in f.read().splitlines()[1:] if line.strip())
    # Folds 1-3 and polyps 5, 6 lie before the collapse; fold 4 and polyp 7 beyond it.
    ft.check(ids == [1, 2, 3, 5, 6], "the features of the segment before the collapse (%s)" % ids)
    # Fold 1, the full ring wholly on this segment, comes down as on the Test preset (-73 %): the
    # centerline, like the surface, takes the fluid for lumen. Fold 3 is cut by the collapse and
    # lies in the clamped end band.
    with open(os.path.join(out, report.METRICS_FILE)) as f:
        rows = {int(r["FeatureId"]): r for r in csv.DictReader(f)}
    change = float(rows[1]["HeightChange_percent"])
    ft.check(change <= -65.0, "the full-ring fold on the segment comes down by %.1f %% (Test preset: -73 %%)" % -change)


ft.run_sections()
