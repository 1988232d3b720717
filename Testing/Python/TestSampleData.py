"""The files a newcomer starts from: the README's first example prints what the README says it
prints, Data/ColonCTPhantom.vti is the Colon CT Phantom's Test preset (so it stays in step with
the phantom; Scripts/make_sample_data.py rewrites it), and Data/FoldRemovalPipeline.pvsm loads
and runs the main job's pipeline, whose full-ring folds come down."""
import contextlib
import io
import os
import re

import numpy as np

import foldremoval_testing as ft

simple = ft.load_plugin()
from paraview import servermanager

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DATA = os.path.join(REPO, "Data")


def readme_code_and_output():
    """The README's first Python block and the lines the README says it prints."""
    with open(os.path.join(REPO, "README.md")) as f:
        text = f.read()
    match = re.search(r"```python\n(.*?)```\s*\n\s*It prints\s*\n\n((?:    [^\n]*\n)+)", text, re.S)
    ft.check(match is not None, "README.md has a Python example followed by what it prints")
    code, printed = match.group(1), [line[4:] for line in match.group(2).splitlines()]
    return code, printed


@ft.section
def readme_example_prints_what_it_says():
    code, expected = readme_code_and_output()
    # The example loads the plugin from the default build folder: point it at this build's.
    code = re.sub(r'LoadPlugin\("[^"]*"', 'LoadPlugin(%r' % os.environ["FOLDREMOVAL_PLUGIN"], code)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "README.md example", "exec"), {})
    got = out.getvalue().splitlines()
    print("README example printed:\n  " + "\n  ".join(got))
    ft.check(got == expected, "the README example prints what the README shows (%r)" % got)
    simple.ResetSession()
    ft.load_plugin()


@ft.section
def sample_volume():
    reader = simple.XMLImageDataReader(FileName=[os.path.join(DATA, "ColonCTPhantom.vti")])
    sample = servermanager.Fetch(reader)
    phantom = simple.ColonCTPhantom()
    truth = servermanager.Fetch(phantom)
    ft.check(sample.GetDimensions() == truth.GetDimensions(), "sample volume has the phantom's dimensions")
    for a, b, what in ((sample.GetSpacing(), truth.GetSpacing(), "spacing"),
                       (sample.GetOrigin(), truth.GetOrigin(), "origin")):
        ft.check(np.allclose(a, b, rtol=0, atol=1e-12), "sample volume has the phantom's %s" % what)
    hu = ft.point_array(sample, "HU")
    ft.check(hu.dtype == np.int16, "sample HU is stored as int16 (got %s)" % hu.dtype)
    ft.check(np.array_equal(hu, np.rint(ft.point_array(truth, "HU")).astype(np.int16)),
             "sample HU is the phantom's, rounded (rerun Scripts/make_sample_data.py after a phantom change)")
    for name in ("FeatureId", "FeatureType"):
        ft.check(np.array_equal(ft.point_array(sample, name), ft.point_array(truth, name)),
                 "sample %s is the phantom's" % name)
    simple.Delete(phantom)
    simple.Delete(reader)


@ft.section
def pipeline_state():
    simple.LoadState(os.path.join(DATA, "FoldRemovalPipeline.pvsm"))
    sources = {name: proxy for (name, _), proxy in simple.GetSources().items()}
    for name in ("CT volume", "Lumen Surface", "Centerline", "Flattened Sheet",
                 "Stretched Sheet", "Fold Metrics"):
        ft.check(name in sources, "the state has the main job's %r" % name)
    ft.check("Trimmed Sheet" not in sources, "the state trims in Colon Flatten, as the main job does (no Threshold)")
    metrics = sources["Fold Metrics"]
    ft.check(metrics.GetXMLName() == "FoldMetrics", "the state's Fold Metrics is a FoldMetrics filter")
    metrics.UpdatePipeline()
    table = servermanager.Fetch(metrics, idx=1)
    column = lambda name: np.array([table.GetValueByName(r, name).ToDouble() for r in range(table.GetNumberOfRows())])
    kinds, change = column("FeatureType"), column("HeightChange_percent")
    folds = change[kinds == 1]
    print("state: fold height changes %s %%" % np.round(folds, 1))
    stretch = sources["Stretched Sheet"]
    ft.check(stretch.Mechanism == simple.QuasistaticStretch(Input=None).Mechanism,
             "the state stretches with Quasistatic Stretch's default mechanism (%s)" % stretch.Mechanism)
    ft.check(len(folds) == 4 and np.all(folds < -75.0),
             "the state's four folds, the partial one too, come down by more than 75 %%: %s" % folds)
    # The reading views' pick (Scripts/make_sample_data.py adds the main job's reading views).
    ft.check("Map To Colon" in sources and "Picked on sheet" in sources, "the state has the reading views' pick")
    picked = ft.fetch(sources["Map To Colon"])
    ft.check(picked.GetNumberOfPoints() == 1 and picked.GetPointData().GetArray("VoxelIndex") is not None,
             "its Map To Colon maps the state's first pick into the volume")


ft.run_sections()
