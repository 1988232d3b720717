"""Writes the sample files of Data/ (see Data/README.md) from the plugin's own Colon CT Phantom:

    ColonCTPhantom.vti         the phantom's Test preset as a scanner stores a volume: HU rounded
                               to int16, with the phantom's FeatureId/FeatureType labels (int32);
                               VTK XML, inline binary, LZMA-compressed
    FoldRemovalPipeline.pvsm   a ParaView state: the main job's pipeline on the built-in phantom,
                               with a 3-D view of the lumen and a view of the stretched sheet,
                               and the main job's reading views (sheet, colon in 3-D, CT
                               slice, tied by Map To Colon; Documentation/MainJob.md)

Usage:  pvbatch --force-offscreen-rendering Scripts/make_sample_data.py [--plugin PATH] [--output DIR]
"""
import argparse
import os
import sys

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(REPO, "Scripts"))

from paraview import servermanager, simple  # noqa: E402

from foldremoval_job import options, pipeline, report  # noqa: E402

VOLUME_FILE = "ColonCTPhantom.vti"
STATE_FILE = "FoldRemovalPipeline.pvsm"


def scanner_volume(phantom):
    """The phantom's volume with HU rounded to int16 and integer labels, as a vtkImageData."""
    import numpy as np
    from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
    from vtkmodules.vtkCommonDataModel import vtkImageData

    phantom.UpdatePipeline()
    data = servermanager.Fetch(phantom)
    volume = vtkImageData()
    volume.CopyStructure(data)
    for name, dtype in (("HU", np.int16), ("FeatureId", np.int32), ("FeatureType", np.int32)):
        values = vtk_to_numpy(data.GetPointData().GetArray(name))
        array = numpy_to_vtk(np.rint(values).astype(dtype), deep=1)
        array.SetName(name)
        if name == "HU":
            volume.GetPointData().SetScalars(array)
        else:
            volume.GetPointData().AddArray(array)
    return volume


def write_volume(volume, path):
    from vtkmodules.vtkIOXML import vtkXMLImageDataWriter
    writer = vtkXMLImageDataWriter()
    writer.SetInputData(volume)
    writer.SetFileName(path)
    writer.SetDataModeToBinary()  # appended XML cannot be read back by this ParaView
    writer.SetCompressorTypeToLZMA()
    writer.SetCompressionLevel(9)
    if not writer.Write():
        raise RuntimeError("could not write %s" % path)


def show_pipeline(job):
    """Two views side by side: the lumen surface with its centerline, and the stretched sheet
    coloured by feature type."""
    layout = simple.CreateLayout("Fold Removal")
    colon = simple.CreateRenderView()
    simple.AssignViewToLayout(view=colon, layout=layout, hint=0)
    simple.Show(job["lumen"], colon).Opacity = 0.5
    simple.Show(job["centerline"], colon)
    colon.ResetCamera()
    sheet = simple.CreateRenderView()
    simple.AssignViewToLayout(view=sheet, layout=layout, hint=0)
    display = simple.Show(job["stretch"], sheet)
    simple.ColorBy(display, ("POINTS", "FeatureType"))
    sheet.CameraPosition = [0.0, 0.0, 1.0]
    sheet.CameraViewUp = [0.0, 1.0, 0.0]
    sheet.CameraParallelProjection = 1
    sheet.ResetCamera()


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--plugin", default=os.environ.get("FOLDREMOVAL_PLUGIN", ""), help="path of FoldRemoval.so")
    parser.add_argument("--output", default=os.path.join(REPO, "Data"), help="folder to write into (default Data/)")
    args = parser.parse_args(argv)
    pipeline.load_plugin(args.plugin)
    os.makedirs(args.output, exist_ok=True)

    phantom = simple.ColonCTPhantom()
    write_volume(scanner_volume(phantom), os.path.join(args.output, VOLUME_FILE))
    simple.Delete(phantom)
    print("wrote %s" % os.path.join(args.output, VOLUME_FILE))

    job = pipeline.run(options.parse_args(["--plugin", args.plugin] if args.plugin else []))
    simple.RenameSource("Fold Metrics", job["metrics"])
    show_pipeline(job)
    report.reading_views(job)
    simple.SaveState(os.path.join(args.output, STATE_FILE))
    print("wrote %s" % os.path.join(args.output, STATE_FILE))


if __name__ == "__main__":
    main(sys.argv[1:])
