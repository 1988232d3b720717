"""The main job (Scripts/main_job.py) writes every promised result into its output folder,
and every VTK XML file it writes reads back with the same numbers."""
import os
import shutil
import sys

import foldremoval_testing as ft

simple = ft.load_plugin()
repo = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(repo, "Scripts"))
import main_job  # noqa: E402

out = os.path.join(ft.output_dir(), "main_job")
shutil.rmtree(out, ignore_errors=True)
# A coarser Fold Phantom than the presets' 0.4 mm keeps the two stretches quick.
spacing = 0.8
main_job.main(["--output", out, "--plugin", os.environ["FOLDREMOVAL_PLUGIN"], "--fold-spacing", str(spacing)])

expected = [
    "fold_phantom_fig2a.vtp", "fold_phantom_fig2a.png", "fold_phantom_fig2a_features.csv",
    "fold_phantom_fig2a_stretched.vtp", "fold_phantom_fig2a_stretched.png", "fold_phantom_fig2a_metrics.csv",
    "fold_phantom_fig2d.vtp", "fold_phantom_fig2d.png", "fold_phantom_fig2d_features.csv",
    "fold_phantom_fig2d_stretched.vtp", "fold_phantom_fig2d_stretched.png", "fold_phantom_fig2d_metrics.csv",
    "colon_ct_phantom.vti", "colon_ct_centerline.vtp", "colon_ct_phantom.png", "colon_ct_features.csv",
]
for name in expected:
    ft.check(os.path.isfile(os.path.join(out, name)), "main job wrote %s" % name)
leftovers = [n for n in os.listdir(out) if n.startswith(".main_job.")]
ft.check(not leftovers, "no scratch folder left behind (%s)" % leftovers)

from vtkmodules.vtkIOXML import vtkXMLPolyDataReader, vtkXMLImageDataReader  # noqa: E402


def read(reader_type, path):
    reader = reader_type()
    reader.SetFileName(path)
    reader.Update()
    return reader.GetOutput()


for preset, stem in (("Paper Fig. 2a", "fold_phantom_fig2a"), ("Paper Fig. 2d", "fold_phantom_fig2d")):
    original = ft.fetch(simple.FoldPhantom(Preset=preset, MeshSpacing=spacing))
    back = read(vtkXMLPolyDataReader, os.path.join(out, stem + ".vtp"))
    ft.check(back.GetNumberOfPoints() == original.GetNumberOfPoints() > 0,
             "%s.vtp reads back with %d points" % (stem, back.GetNumberOfPoints()))
    ft.check(back.GetNumberOfCells() == original.GetNumberOfCells(), "%s.vtp has all cells" % stem)
    for name in ("FeatureId", "FeatureType"):
        ft.check((ft.point_array(back, name) == ft.point_array(original, name)).all(),
                 "%s.vtp keeps %s" % (stem, name))
    with open(os.path.join(out, stem + "_features.csv")) as f:
        rows = [line for line in f.read().splitlines() if line.strip()]
    table = ft.fetch(simple.FoldPhantom(Preset=preset, MeshSpacing=spacing), 1)
    ft.check(len(rows) == table.GetNumberOfRows() + 1, "%s_features.csv has a header and one row per feature" % stem)
    stretched = read(vtkXMLPolyDataReader, os.path.join(out, stem + "_stretched.vtp"))
    ft.check(stretched.GetNumberOfPoints() == original.GetNumberOfPoints(),
             "%s_stretched.vtp has the phantom's points" % stem)
    length = ft.points(stretched)[:, 0].ptp()
    ft.check(length > ft.points(original)[:, 0].ptp() * 1.01, "%s_stretched.vtp is stretched along x (%.1f mm)" % (stem, length))
    with open(os.path.join(out, stem + "_metrics.csv")) as f:
        header = f.readline().strip().replace('"', "").split(",")
        metrics_rows = [line.split(",") for line in f.read().splitlines() if line.strip()]
    ft.check("HeightChange_percent" in header and len(metrics_rows) == 3,
             "%s_metrics.csv has the change columns and one row per fold and polyp" % stem)
    fold = [r for r in metrics_rows if int(float(r[header.index("FeatureType")])) == 1][0]
    ft.check(float(fold[header.index("HeightChange_percent")]) < -50.0,
             "%s_metrics.csv: the fold's height dropped (%s %%)" % (stem, fold[header.index("HeightChange_percent")]))

volume = read(vtkXMLImageDataReader, os.path.join(out, "colon_ct_phantom.vti"))
original = ft.fetch(simple.ColonCTPhantom())
ft.check(volume.GetNumberOfPoints() == original.GetNumberOfPoints() > 0,
         "colon_ct_phantom.vti reads back with %d voxels" % volume.GetNumberOfPoints())
ft.check(abs(float(ft.point_array(volume, "HU").mean()) - float(ft.point_array(original, "HU").mean())) < 1e-3,
         "colon_ct_phantom.vti keeps the HU values")
centerline = read(vtkXMLPolyDataReader, os.path.join(out, "colon_ct_centerline.vtp"))
ft.check(centerline.GetNumberOfPoints() > 10, "colon_ct_centerline.vtp reads back (%d points)" % centerline.GetNumberOfPoints())
