"""How the stretch mechanisms carry over to colons the presets do not show (not a test): the Colon
CT Phantom's Test preset written as a volume with its spacing scaled (the whole colon, its folds
and polyps larger or smaller by that factor) and, optionally, turned by 90 degrees about z and
shifted (its placement: the centerline works in the volume's own frame, so the sheet comes out the same
up to rounding), or with its content turned about z by any angles (--angles: 30, 45, 60, 135, 180 ...
degrees, resampled; so the sheet's cut falls elsewhere on the colon), then the main job on each volume with
each mechanism. It prints, per volume and mechanism, every fold's height change and every
polyp's height, rim-plane height, area, geodesic diameter and maximum curvature changes (%), and
flags the polyps that lose more than 5 % of their rim-plane height or area (grown in part).

    pvbatch Testing/Benchmarks/benchmark_colon_sizes.py [--plugin SO] [--scales 0.8,1,1.25,1.5]
        [--turns 0,1] [--angles 45,135] [--mechanisms end-pull,fold-growth] [--output DIR]

The volumes of --angles (none by default) are made for every scale, after those of --turns; use
--turns= to make only them.

Each job runs in its own pvbatch (the main job's default command line with --input, --mechanism
and --no-images); the volumes and results stay in DIR (default: a temporary folder). About a
minute per job on this 2-core machine.
"""
import argparse
import csv
import os
import subprocess
import sys
import tempfile

import numpy as np

SCRIPTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "Scripts")
sys.path.insert(0, SCRIPTS)

from paraview import servermanager, simple  # noqa: E402
from vtkmodules.vtkCommonDataModel import vtkImageData  # noqa: E402
from vtkmodules.vtkCommonTransforms import vtkTransform  # noqa: E402
from vtkmodules.vtkImagingCore import vtkImageReslice  # noqa: E402
from vtkmodules.vtkIOXML import vtkXMLImageDataWriter  # noqa: E402

POLYP_COLUMNS = (("height", "HeightChange_percent"), ("rim h", "RimPlaneHeightChange_percent"),
                 ("area", "PolypAreaChange_percent"), ("geod", "GeodesicDiameterChange_percent"),
                 ("curv", "MaxCurvatureChange_percent"))
# A 90-degree turn about z (world x = -index y, world y = index x) and a shift of the origin.
TURN = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])



SHIFTED_ORIGIN = (-61.5, 17.25, 305.0)
GROWN_IN_PART = 5.0  # % of rim-plane height or area lost


def turned_content(image, degrees):
    """The image with its voxels turned by degrees about the z axis through its centre, on the
    same grid: the colon itself turns in the volume, so the centerline's frames, and the sheet's
    cut, fall elsewhere on it. The HU linearly interpolated (the lowest HU outside), the phantom's
    labels (FeatureId, FeatureType) taken from the nearest voxel (0 outside)."""
    bounds = np.array(image.GetBounds())
    centre = 0.5 * (bounds[0::2] + bounds[1::2])
    transform = vtkTransform()
    transform.Translate(*centre)
    transform.RotateZ(degrees)
    transform.Translate(*(-centre))
    point_data = image.GetPointData()
    names = [point_data.GetArrayName(i) for i in range(point_data.GetNumberOfArrays())]
    scalars = point_data.GetScalars().GetName()
    turned = vtkImageData()
    turned.CopyStructure(image)
    for name in [scalars] + [n for n in names if n != scalars]:
        one = vtkImageData()
        one.CopyStructure(image)
        one.GetPointData().SetScalars(point_data.GetArray(name))
        reslice = vtkImageReslice()
        reslice.SetInputData(one)
        reslice.SetResliceTransform(transform)
        if name == scalars:
            reslice.SetInterpolationModeToLinear()
            reslice.SetBackgroundLevel(point_data.GetArray(name).GetRange()[0])
        else:
            reslice.SetInterpolationModeToNearestNeighbor()
            reslice.SetBackgroundLevel(0.0)
        reslice.SetOutputExtent(image.GetExtent())
        reslice.SetOutputSpacing(image.GetSpacing())
        reslice.SetOutputOrigin(image.GetOrigin())
        reslice.Update()
        array = reslice.GetOutput().GetPointData().GetScalars()
        array.SetName(name)
        if name == scalars:
            turned.GetPointData().SetScalars(array)
        else:
            turned.GetPointData().AddArray(array)
    return turned


def write_volume(test_preset, scale, turned, angle, path):
    """The Test preset's volume with its spacing times scale; turned by 90 degrees about z and
    shifted by its placement (direction matrix and origin) when turned; its content turned by
    angle degrees about z when angle is not 0."""
    volume = vtkImageData()
    volume.ShallowCopy(turned_content(test_preset, angle) if angle else test_preset)
    volume.SetSpacing(*(scale * np.array(test_preset.GetSpacing())))
    if turned:
        volume.SetOrigin(*SHIFTED_ORIGIN)
        volume.SetDirectionMatrix(*TURN.ravel())
    writer = vtkXMLImageDataWriter()
    writer.SetDataModeToBinary()  # appended XML cannot be read back by this ParaView
    writer.SetFileName(path)
    writer.SetInputData(volume)
    writer.Write()


def run_job(plugin, volume, mechanism, output):
    """The main job on one volume in its own pvbatch; returns metrics.csv's rows (or None)."""
    command = ["pvbatch", os.path.join(SCRIPTS, "main_job.py"), "--input", volume, "--no-images",
               "--mechanism", mechanism, "--plugin", plugin, "--output", output]
    done = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    metrics = os.path.join(output, "metrics.csv")
    if done.returncode != 0 or not os.path.isfile(metrics):
        print("  the job failed (status %d):\n%s" % (done.returncode, done.stdout[-2000:]))
        return None
    with open(metrics) as f:
        return list(csv.DictReader(f))


def print_rows(rows):
    """One line for the folds, one per polyp, flagging polyps grown in part."""
    folds = [r for r in rows if int(float(r["FeatureType"])) == 1]
    print("    folds: " + ", ".join("%s %+.1f" % (r["FeatureId"], float(r["HeightChange_percent"])) for r in folds))
    for r in rows:
        if int(float(r["FeatureType"])) != 2:
            continue
        values = {name: float(r[column]) for name, column in POLYP_COLUMNS}
        lost = min(values["rim h"], values["area"]) < -GROWN_IN_PART
        print("    polyp %s: %s%s" % (r["FeatureId"], "  ".join("%s %+6.1f" % (n, v) for n, v in values.items()),
                                      "   <- grown in part" if lost else ""))


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plugin", default=os.environ.get("FOLDREMOVAL_PLUGIN", ""))
    parser.add_argument("--scales", default="0.8,1,1.25,1.5")
    parser.add_argument("--turns", default="0,1", help="0: as the phantom lies; 1: turned and shifted")
    parser.add_argument("--angles", default="",
                        help="turns of the volume's content about z in degrees (e.g. 30,45,60,135,180)")
    parser.add_argument("--mechanisms", default="end-pull,fold-growth")
    parser.add_argument("--output", default=os.path.join(tempfile.gettempdir(), "benchmark_colon_sizes"))
    args = parser.parse_args(argv)
    if not os.path.isfile(args.plugin):
        parser.error("give the plugin with --plugin (or FOLDREMOVAL_PLUGIN)")
    simple.LoadPlugin(args.plugin, remote=False, ns=simple.__dict__)
    phantom = simple.ColonCTPhantom(Preset="Test (small)")
    test_preset = servermanager.Fetch(phantom)
    os.makedirs(args.output, exist_ok=True)
    volumes = [(int(t), 0.0) for t in args.turns.split(",") if t]
    volumes += [(0, float(a)) for a in args.angles.split(",") if a]
    for scale in (float(s) for s in args.scales.split(",")):
        for turned, angle in volumes:
            name = "test_x%g%s%s" % (scale, "_turned" if turned else "", "_content%g" % angle if angle else "")
            volume = os.path.join(args.output, name + ".vti")
            write_volume(test_preset, scale, turned, angle, volume)
            print("%s (spacing x %g%s%s)" % (name, scale, ", turned 90 degrees about z and shifted" if turned else "",
                                             ", its content turned %g degrees about z" % angle if angle else ""))
            for mechanism in args.mechanisms.split(","):
                print("  %s" % mechanism)
                rows = run_job(args.plugin, volume, mechanism, os.path.join(args.output, name + "_" + mechanism))
                if rows is not None:
                    print_rows(rows)
            sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
