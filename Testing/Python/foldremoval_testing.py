"""Shared helpers for the plugin's pvbatch / pvpython tests.

The test environment (set by Testing/Python/CMakeLists.txt) gives the plugin's path in
FOLDREMOVAL_PLUGIN, the baseline images in FOLDREMOVAL_BASELINES and a scratch folder in
FOLDREMOVAL_TEST_OUTPUT, and puts this folder and Scripts/ (the main job's package
foldremoval_job) on PYTHONPATH.

A test script made of sections marks each with @ft.section and ends with ft.run_sections():
run plainly it runs them all in order; with an argument "<n>_<name>" (as CTest runs it, test
<Test>.<n>_<name>) or "<n>" only that one. Set-up that several sections use is a function
marked @ft.shared: built once per process, so a section run alone builds what it needs itself.
"""
import functools
import math
import os
import sys

import numpy as np
from paraview import simple

from foldremoval_job.messages import CapturedMessages  # noqa: F401 (the tests' capture of VTK's messages)
from foldremoval_job.pipeline import table_columns

PROXY_LABELS = {
    "sources": ["Fold Phantom", "Colon CT Phantom"],
    "filters": ["Colon Lumen Surface", "Fold Metrics", "Colon Centerline", "Colon Flatten", "Quasistatic Stretch",
                "Sheet Distortion", "Wall Intensity", "Map To Colon"],
}


def load_plugin():
    """Loads the built plugin into paraview.simple and returns the simple module."""
    path = os.environ["FOLDREMOVAL_PLUGIN"]
    # Register the proxies' constructors in paraview.simple itself, so tests and users'
    # scripts spell them the same way: simple.FoldPhantom(...).
    simple.LoadPlugin(path, remote=False, ns=simple.__dict__)
    return simple


def output_dir():
    path = os.environ.get("FOLDREMOVAL_TEST_OUTPUT", os.getcwd())
    os.makedirs(path, exist_ok=True)
    return path


def baseline(name):
    return os.path.join(os.environ["FOLDREMOVAL_BASELINES"], name)


def test_data(name):
    """A file of Testing/Data (the folder above the baselines)."""
    return os.path.join(os.path.dirname(os.path.normpath(os.environ["FOLDREMOVAL_BASELINES"])), name)


def fetch(proxy, port=0):
    """Updates the proxy and returns its (local) output data object."""
    proxy.UpdatePipeline()
    return simple.servermanager.Fetch(proxy, idx=port)


def point_array(dataset, name):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    array = dataset.GetPointData().GetArray(name)
    if array is None:
        fail("point array %r missing" % name)
    return vtk_to_numpy(array)


def points(dataset):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    return vtk_to_numpy(dataset.GetPoints().GetData())


def triangles(data, what):
    """The triangles of a polydata as an (n, 3) int64 array of point ids; checks that it has
    cells and that every one is a triangle."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    polys = data.GetPolys()
    offsets = vtk_to_numpy(polys.GetOffsetsArray())
    check(data.GetNumberOfCells() == data.GetNumberOfPolys() and data.GetNumberOfCells() > 0
          and np.all(np.diff(offsets) == 3), "%s: triangles only (%d cells)" % (what, data.GetNumberOfCells()))
    return vtk_to_numpy(polys.GetConnectivityArray()).reshape(-1, 3).astype(np.int64)


def updated(proxy):
    """Updates proxy and returns it (so that its array domains see the arrays it produced)."""
    proxy.UpdatePipeline()
    return proxy


def colon_ct_phantom(**properties):
    """A Colon CT Phantom, updated (its HU array active)."""
    return updated(simple.ColonCTPhantom(**properties))


def feature_table(proxy, port):
    """A table output (a phantom's feature table, Fold Metrics' measures) after an update, as
    {column name: numpy array} of its numeric columns."""
    proxy.UpdatePipeline()
    return table_columns(proxy, port)


def fitted_sphere(points):
    """Least-squares sphere through points, refitted on the points within 0.15 mm of it (a
    polyp's label also covers a rim of wall or fold around it). Returns (centre, radius,
    number of points used)."""
    keep = np.ones(len(points), bool)
    for _ in range(10):
        a = np.c_[2 * points[keep], np.ones(keep.sum())]
        c = np.linalg.lstsq(a, (points[keep] ** 2).sum(axis=1), rcond=None)[0]
        radius = math.sqrt(c[3] + (c[:3] ** 2).sum())
        keep = np.abs(np.linalg.norm(points - c[:3], axis=1) - radius) < 0.15
    return c[:3], radius, int(keep.sum())


def check(condition, message):
    """Asserts with a message; prints it either way so the log shows what was checked."""
    print(("ok:   " if condition else "FAIL: ") + message)
    if not condition:
        fail(message)


def check_close(value, expected, tol, what):
    check(abs(value - expected) <= tol,
          "%s = %.6g, expected %.6g +- %.3g" % (what, value, expected, tol))


def fail(message):
    print("FOLDREMOVAL TEST FAILED: " + message)
    sys.stdout.flush()
    raise AssertionError(message)


def expect_error(proxy, fragment, port=0):
    """Updates proxy, asserts that VTK reported an error containing fragment (case-insensitive)
    and that the output of port is empty. Returns the error text."""
    with CapturedMessages() as messages:
        proxy.UpdatePipeline()
        data = simple.servermanager.Fetch(proxy, idx=port)
    text = messages.text
    check("ERROR" in text and fragment.lower() in text.lower(),
          "error mentioning %r reported (got: %s)" % (fragment, " ".join(text.split())[:300]))
    if data is not None:
        empty = (data.GetNumberOfPoints() == 0 and data.GetNumberOfCells() == 0) \
            if hasattr(data, "GetNumberOfPoints") else data.GetNumberOfRows() == 0
        check(empty, "output of %s is empty after the error" % proxy.GetXMLLabel())
    return text


def compare_with_baseline(image_path, baseline_name, threshold=10.0):
    """Compares a rendered PNG with Testing/Data/Baseline/<baseline_name> using
    vtkImageDifference (which tolerates one-pixel shifts and anti-aliasing differences), and
    fails when its thresholded error exceeds threshold (10, as in VTK's own regression tests). With
    FOLDREMOVAL_UPDATE_BASELINES=1 the baseline is (re)written from the image instead."""
    import shutil
    from vtkmodules.vtkIOImage import vtkPNGReader
    from vtkmodules.vtkImagingCore import vtkImageDifference
    from vtkmodules.util.numpy_support import vtk_to_numpy

    def read(path):
        reader = vtkPNGReader()
        reader.SetFileName(path)
        reader.Update()
        return reader.GetOutput()

    rendered = read(image_path)
    pixels = vtk_to_numpy(rendered.GetPointData().GetScalars()).astype(float)
    check(pixels.std() > 5.0, "rendered image %s is not blank (pixel std %.1f)" % (image_path, pixels.std()))
    reference = baseline(baseline_name)
    if os.environ.get("FOLDREMOVAL_UPDATE_BASELINES"):
        os.makedirs(os.path.dirname(reference), exist_ok=True)
        shutil.copyfile(image_path, reference)
        print("baseline %s updated" % reference)
        return 0.0
    check(os.path.isfile(reference), "baseline image %s exists (create it with "
          "FOLDREMOVAL_UPDATE_BASELINES=1 and check it by eye)" % reference)
    diff = vtkImageDifference()
    diff.SetInputData(rendered)
    diff.SetImageData(read(reference))
    diff.Update()
    error = diff.GetThresholdedError()
    check(rendered.GetDimensions() == read(reference).GetDimensions(),
          "image size %s equals the baseline's" % (rendered.GetDimensions(),))
    check(error <= threshold,
          "image differs from baseline %s by %.2f (thresholded error; limit %.2f)" % (baseline_name, error, threshold))
    return error


# --- Sections -------------------------------------------------------------------------------
_sections = []


def section(function):
    """Marks function as the script's next section: sections are numbered from 1 in the order
    they are defined and named <n>_<function name>. (Testing/Python/CMakeLists.txt reads the
    "@ft.section" lines of the script to register one CTest case per section.)"""
    _sections.append(function)
    return function


def shared(function):
    """Marks a set-up function whose result sections share: it runs once per process (per
    distinct arguments), the first time a section asks for it."""
    return functools.lru_cache(maxsize=None)(function)


def section_names():
    return ["%d_%s" % (number, function.__name__) for number, function in enumerate(_sections, 1)]


def run_sections(argv=None):
    """Runs the section named by the script's first argument ("<n>_<name>", or its number
    alone), or every section in order when there is none."""
    argv = sys.argv[1:] if argv is None else argv
    names = section_names()
    if not argv:
        chosen = names
    elif argv[0] in names:
        chosen = [argv[0]]
    elif argv[0].isdigit() and 1 <= int(argv[0]) <= len(names):
        chosen = [names[int(argv[0]) - 1]]
    else:
        fail("no section %r in %s (it has %s)" % (argv[0], os.path.basename(sys.argv[0]), ", ".join(names)))
    for name in chosen:
        print("=== section %s" % name)
        sys.stdout.flush()
        _sections[names.index(name)]()
