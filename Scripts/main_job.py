"""FoldRemoval main job (run with pvbatch).

On the paper's two mathematical phantoms it runs the stretch and the metrics, and it
generates the synthetic CT colon; everything goes into the results folder:

    fold_phantom_fig2a.vtp / .png / _features.csv    "Paper Fig. 2a" Fold Phantom
    fold_phantom_fig2a_stretched.vtp / .png          after the Quasistatic Stretch (default stop)
    fold_phantom_fig2a_metrics.csv                   Fold Metrics: before / after / change %
    fold_phantom_fig2d...                            the same for "Paper Fig. 2d"
    colon_ct_phantom.vti, colon_ct_centerline.vtp,   Colon CT Phantom (test preset): volume,
    colon_ct_phantom.png, colon_ct_features.csv      true centerline, lumen rendering, features

The CT volume's stages (lumen surface, centerline, flatten, stretch) are not chained here yet.

Usage:  pvbatch --force-offscreen-rendering Scripts/main_job.py [--output DIR] [--plugin PATH]
The plugin is found from --plugin, else $FOLDREMOVAL_PLUGIN, else by name in PV_PLUGIN_PATH.
"""
import argparse
import os
import shutil
import sys
import tempfile
import time

from paraview import simple, servermanager


def parse_args(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--output", default=os.path.join(os.getcwd(), "results"),
                        help="results folder (created; existing files of the same name are replaced)")
    parser.add_argument("--plugin", default=os.environ.get("FOLDREMOVAL_PLUGIN", ""),
                        help="path of FoldRemoval.so")
    parser.add_argument("--fold-spacing", type=float, default=0.4,
                        help="mesh spacing of the Fold Phantoms in mm (default 0.4, the presets')")
    return parser.parse_args(argv)


def load_plugin(path):
    if hasattr(simple, "FoldPhantom"):
        return  # already loaded (by PV_PLUGIN_PATH, or by a calling script)
    if path:
        if not os.path.isfile(path):
            raise SystemExit("main_job: error: plugin %s not found; build first (Scripts/setup.sh)" % path)
        simple.LoadPlugin(path, remote=False, ns=simple.__dict__)
    if not hasattr(simple, "FoldPhantom"):
        raise SystemExit("main_job: error: the FoldRemoval plugin is not loaded; pass --plugin "
                         "PATH/FoldRemoval.so or set PV_PLUGIN_PATH to its folder")


def write_polydata(proxy, path, port=0):
    writer = simple.XMLPolyDataWriter(Input=simple.OutputPort(proxy, port), FileName=path)
    writer.DataMode = "Binary"  # appended XML cannot be read back by this ParaView
    writer.UpdatePipeline()
    simple.Delete(writer)


def write_image(proxy, path):
    writer = simple.XMLImageDataWriter(Input=proxy, FileName=path)
    writer.DataMode = "Binary"
    writer.UpdatePipeline()
    simple.Delete(writer)


def write_table(proxy, path, port):
    writer = simple.CSVWriter(Input=simple.OutputPort(proxy, port), FileName=path)
    writer.UpdatePipeline()
    simple.Delete(writer)


def render_fold_phantom(proxy, path):
    view = simple.CreateRenderView(ViewSize=[1200, 700])
    view.OrientationAxesVisibility = 1
    display = simple.Show(proxy, view)
    simple.ColorBy(display, ("POINTS", "FeatureType"))
    display.LookupTable = simple.GetColorTransferFunction("FeatureType")
    display.SetScalarBarVisibility(view, True)
    view.CameraPosition = [-30.0, -70.0, 70.0]
    view.CameraFocalPoint = [40.0, 20.0, 0.0]
    view.CameraViewUp = [0.0, 0.0, 1.0]
    view.ResetCamera()
    simple.SaveScreenshot(path, view, ImageResolution=[1200, 700])
    simple.Delete(view)


def render_colon_phantom(proxy, path):
    view = simple.CreateRenderView(ViewSize=[1000, 800])
    view.OrientationAxesVisibility = 1
    lumen = simple.Contour(Input=simple.OutputPort(proxy, 0), ContourBy=["POINTS", "HU"], Isosurfaces=[-500.0])
    lumen.ComputeScalars = 0
    display = simple.Show(lumen, view)
    display.Opacity = 0.45
    display.DiffuseColor = [0.95, 0.75, 0.65]
    centerline = simple.Tube(Input=simple.OutputPort(proxy, 1), Radius=0.6)
    cl = simple.Show(centerline, view)
    cl.DiffuseColor = [0.1, 0.3, 0.9]
    view.CameraPosition = [1.0, -1.6, 0.8]
    view.CameraFocalPoint = [0.0, 0.0, 0.0]
    view.CameraViewUp = [0.0, 0.0, 1.0]
    view.ResetCamera()
    simple.SaveScreenshot(path, view, ImageResolution=[1000, 800])
    simple.Delete(view)


def updated(factory, source):
    proxy = factory(Input=source)
    proxy.UpdatePipeline()
    return proxy


def print_metrics(table_proxy, label):
    """Prints the fold and polyp changes of a Fold Metrics table (output port 1)."""
    from vtkmodules.numpy_interface import dataset_adapter as dsa
    table = dsa.WrapDataObject(servermanager.Fetch(table_proxy, idx=1))
    rows = table.RowData
    names = {0: "wall", 1: "fold", 2: "polyp"}
    print("  %s: feature  height %%   max curvature %%   width along axis %%" % label)
    for r in range(len(rows["FeatureId"])):
        print("  %-6s %2d %10.1f %17.1f %20.1f" % (
            names.get(int(rows["FeatureType"][r]), "?"), int(rows["FeatureId"][r]),
            rows["HeightChange_percent"][r], rows["MaxCurvatureChange_percent"][r],
            rows["WidthAlongAxisChange_percent"][r]))


def stage(name, function, *args):
    """Runs function(*args), printing its wall time; returns its result."""
    start = time.perf_counter()
    result = function(*args)
    print("%-34s %7.2f s" % (name, time.perf_counter() - start))
    sys.stdout.flush()
    return result


def main(argv):
    args = parse_args(argv)
    load_plugin(args.plugin)
    output = os.path.abspath(args.output)
    os.makedirs(output, exist_ok=True)
    # Write into a scratch folder next to the results and move files in at the end, so a
    # failure leaves nothing half-written in the results folder.
    scratch = tempfile.mkdtemp(prefix=".main_job.", dir=output)
    try:
        for preset, stem in (("Paper Fig. 2a", "fold_phantom_fig2a"), ("Paper Fig. 2d", "fold_phantom_fig2d")):
            phantom = simple.FoldPhantom(Preset=preset, MeshSpacing=args.fold_spacing)
            stage("Fold Phantom (%s)" % preset, phantom.UpdatePipeline)
            write_polydata(phantom, os.path.join(scratch, stem + ".vtp"))
            write_table(phantom, os.path.join(scratch, stem + "_features.csv"), 1)
            stage("  render %s.png" % stem, render_fold_phantom, phantom, os.path.join(scratch, stem + ".png"))
            info = phantom.GetDataInformation()
            print("  %d points, %d triangles" % (info.GetNumberOfPoints(), info.GetNumberOfCells()))

            # Timed from the proxy's creation: the stretch solves as soon as ParaView asks for
            # its time steps.
            stretch = stage("Quasistatic Stretch (%s)" % preset, updated, simple.QuasistaticStretch, phantom)
            write_polydata(stretch, os.path.join(scratch, stem + "_stretched.vtp"))
            stage("  render %s_stretched.png" % stem, render_fold_phantom, stretch,
                  os.path.join(scratch, stem + "_stretched.png"))
            metrics = simple.FoldMetrics(Input=stretch, Reference=phantom)
            stage("Fold Metrics (%s)" % preset, metrics.UpdatePipeline)
            write_table(metrics, os.path.join(scratch, stem + "_metrics.csv"), 1)
            print_metrics(metrics, preset)

        colon = simple.ColonCTPhantom()
        stage("Colon CT Phantom", colon.UpdatePipeline)
        write_image(colon, os.path.join(scratch, "colon_ct_phantom.vti"))
        write_polydata(colon, os.path.join(scratch, "colon_ct_centerline.vtp"), 1)
        write_table(colon, os.path.join(scratch, "colon_ct_features.csv"), 2)
        stage("  render colon_ct_phantom.png", render_colon_phantom, colon, os.path.join(scratch, "colon_ct_phantom.png"))
        dims = colon.GetDataInformation().GetExtent()
        print("  %d x %d x %d voxels" % (dims[1] - dims[0] + 1, dims[3] - dims[2] + 1, dims[5] - dims[4] + 1))

        for name in sorted(os.listdir(scratch)):
            shutil.move(os.path.join(scratch, name), os.path.join(output, name))
            print("wrote %s" % os.path.join(output, name))
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


if __name__ == "__main__":
    main(sys.argv[1:])
