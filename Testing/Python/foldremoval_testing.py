"""Shared helpers for the plugin's pvbatch / pvpython tests.

The test environment (set by Testing/Python/CMakeLists.txt) gives the plugin's path in
FOLDREMOVAL_PLUGIN, the baseline images in FOLDREMOVAL_BASELINES and a scratch folder in
FOLDREMOVAL_TEST_OUTPUT, and puts this folder and Scripts/ (the main job's package
foldremoval_job) on PYTHONPATH.
"""
import os
import sys

from paraview import simple

from foldremoval_job.pipeline import table_columns

PROXY_LABELS = {
    "sources": ["Fold Phantom", "Colon CT Phantom"],
    "filters": ["Colon Lumen Surface", "Fold Metrics", "Colon Centerline", "Colon Flatten", "Quasistatic Stretch"],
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


def feature_table(proxy, port):
    """A table output (a phantom's feature table, Fold Metrics' measures) after an update, as
    {column name: numpy array} of its numeric columns."""
    proxy.UpdatePipeline()
    return table_columns(proxy, port)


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


class CapturedVTKMessages:
    """Context manager collecting VTK's error and warning text.

    Python's print also goes through vtkOutputWindow in pvbatch, so the original window is
    put back before anything is printed.
    """

    def __enter__(self):
        from vtkmodules.vtkCommonCore import vtkOutputWindow, vtkStringOutputWindow
        self._previous = vtkOutputWindow.GetInstance()
        self._window = vtkStringOutputWindow()
        vtkOutputWindow.SetInstance(self._window)
        return self

    def __exit__(self, *exc):
        from vtkmodules.vtkCommonCore import vtkOutputWindow
        vtkOutputWindow.SetInstance(self._previous)
        self.text = self._window.GetOutput()
        return False


def expect_error(proxy, fragment, port=0):
    """Updates proxy, asserts that VTK reported an error containing fragment (case-insensitive)
    and that the output of port is empty. Returns the error text."""
    with CapturedVTKMessages() as messages:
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
