"""The main job on the user's own data: the Colon CT Phantom written as a DICOM series (uint16
with a rescale intercept), .mha, .mhd, .nrrd, .nii, .nii.gz and .vti reads back in Hounsfield
units with its geometry; a whole run on a volume without labels (folds and polyps detected by
shape) writes every result; a missing file, an unknown or unreadable format and a volume with no
colon each give one error line, status 1, and leave nothing in the output folder."""
import contextlib
import io
import os
import shutil
import struct

import numpy as np

import foldremoval_testing as ft

simple = ft.load_plugin()
import main_job  # noqa: E402
from foldremoval_job import report, volumes  # noqa: E402
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402
from vtkmodules.vtkIOImage import vtkMetaImageWriter, vtkNIFTIImageWriter  # noqa: E402
from vtkmodules.vtkIOXML import vtkXMLImageDataWriter  # noqa: E402

work = os.path.join(ft.output_dir(), "main_job_inputs")
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
plugin = os.environ["FOLDREMOVAL_PLUGIN"]

volume = ft.fetch(simple.ColonCTPhantom())
nx, ny, nz = volume.GetDimensions()
spacing, origin = volume.GetSpacing(), volume.GetOrigin()
hu = ft.point_array(volume, "HU").reshape(nz, ny, nx)  # x fastest, as VTK stores it
stored = np.rint(hu + 1024.0).astype(np.int16)  # what a scanner stores, with RescaleIntercept -1024


def hu_only_volume():
    from vtkmodules.vtkCommonDataModel import vtkImageData
    from vtkmodules.util.numpy_support import numpy_to_vtk
    image = vtkImageData()
    image.SetDimensions(nx, ny, nz)
    image.SetSpacing(spacing)
    image.SetOrigin(origin)
    array = numpy_to_vtk(hu.ravel().astype(np.float32), deep=True)
    array.SetName("HU")
    image.GetPointData().SetScalars(array)
    return image


def write_with(writer_type, path):
    writer = writer_type()
    writer.SetInputData(hu_only_volume())
    writer.SetFileName(path)
    writer.Write()
    return path


def write_nrrd(path):
    header = ("NRRD0004\ntype: short\ndimension: 3\nsizes: %d %d %d\nspacings: %r %r %r\n"
              "axis mins: %r %r %r\nendian: little\nencoding: raw\n\n"
              % (nx, ny, nz, *spacing, *origin))
    with open(path, "wb") as f:
        f.write(header.encode())
        f.write(np.rint(hu).astype("<i2").tobytes())
    return path


def dicom_element(group, element, vr, value):
    """One explicit-VR little-endian data element."""
    if isinstance(value, str):
        value = value.encode()
        if len(value) % 2:
            value += b"\0" if vr == "UI" else b" "
    if vr in ("OB", "OW", "UN", "SQ", "UT"):
        return struct.pack("<HH2sHI", group, element, vr.encode(), 0, len(value)) + value
    return struct.pack("<HH2sH", group, element, vr.encode(), len(value)) + value


def write_dicom_series(folder):
    """A CT series of nz slices, one file each, as a scanner writes it: int16 stored values,
    RescaleIntercept -1024, positions along z."""
    os.makedirs(folder)
    uid = "1.2.826.0.1.3680043.8.498.1"
    for k in range(nz):
        meta = dicom_element(0x0002, 0x0001, "OB", b"\0\1") + \
            dicom_element(0x0002, 0x0002, "UI", "1.2.840.10008.5.1.4.1.1.2") + \
            dicom_element(0x0002, 0x0003, "UI", "%s.%d" % (uid, k + 1)) + \
            dicom_element(0x0002, 0x0010, "UI", "1.2.840.10008.1.2.1")
        body = b"".join([
            dicom_element(0x0008, 0x0016, "UI", "1.2.840.10008.5.1.4.1.1.2"),
            dicom_element(0x0008, 0x0018, "UI", "%s.%d" % (uid, k + 1)),
            dicom_element(0x0008, 0x0060, "CS", "CT"),
            dicom_element(0x0018, 0x0050, "DS", "%g" % spacing[2]),
            dicom_element(0x0020, 0x000D, "UI", uid + ".0"),
            dicom_element(0x0020, 0x000E, "UI", uid + ".00"),
            dicom_element(0x0020, 0x0013, "IS", "%d" % (k + 1)),
            dicom_element(0x0020, 0x0032, "DS", "%g\\%g\\%g" % (origin[0], origin[1], origin[2] + k * spacing[2])),
            dicom_element(0x0020, 0x0037, "DS", "1\\0\\0\\0\\1\\0"),
            dicom_element(0x0028, 0x0002, "US", struct.pack("<H", 1)),
            dicom_element(0x0028, 0x0004, "CS", "MONOCHROME2"),
            dicom_element(0x0028, 0x0010, "US", struct.pack("<H", ny)),
            dicom_element(0x0028, 0x0011, "US", struct.pack("<H", nx)),
            dicom_element(0x0028, 0x0030, "DS", "%g\\%g" % (spacing[1], spacing[0])),
            dicom_element(0x0028, 0x0100, "US", struct.pack("<H", 16)),
            dicom_element(0x0028, 0x0101, "US", struct.pack("<H", 16)),
            dicom_element(0x0028, 0x0102, "US", struct.pack("<H", 15)),
            dicom_element(0x0028, 0x0103, "US", struct.pack("<H", 1)),
            dicom_element(0x0028, 0x1052, "DS", "-1024"),
            dicom_element(0x0028, 0x1053, "DS", "1"),
            dicom_element(0x7FE0, 0x0010, "OW", stored[k].tobytes()),
        ])
        group_length = dicom_element(0x0002, 0x0000, "UL", struct.pack("<I", len(meta)))
        with open(os.path.join(folder, "slice%04d.dcm" % k), "wb") as f:
            f.write(b"\0" * 128 + b"DICM" + group_length + meta + body)
    return folder


inputs = {
    "DICOM series": write_dicom_series(os.path.join(work, "dicom")),
    ".mha": write_with(vtkMetaImageWriter, os.path.join(work, "colon.mha")),
    ".mhd": write_with(vtkMetaImageWriter, os.path.join(work, "colon.mhd")),
    ".nrrd": write_nrrd(os.path.join(work, "colon.nrrd")),
    ".nii": write_with(vtkNIFTIImageWriter, os.path.join(work, "colon.nii")),
    ".nii.gz": write_with(vtkNIFTIImageWriter, os.path.join(work, "colon.nii.gz")),
    ".vti": write_with(vtkXMLImageDataWriter, os.path.join(work, "colon.vti")),
}

# Every format reads back in HU on the phantom's grid (values stored as integers round HU to
# 0.5); the DICOM series in patient coordinates, as the phantom (TestDICOMInput.py has the other
# patient positions and orientations).
for kind, path in inputs.items():
    reader, label = volumes.open_volume(path)
    source, scalars, _ = volumes.hounsfield_source(reader, label, None)
    image = ft.fetch(source)
    values = vtk_to_numpy(image.GetPointData().GetArray(scalars)).astype(float).reshape(nz, ny, nx)
    ft.check(image.GetDimensions() == (nx, ny, nz), "%s: %s reads as %s voxels" % (kind, scalars, image.GetDimensions()))
    ft.check(np.allclose(image.GetSpacing(), spacing, rtol=1e-6), "%s: spacing %s" % (kind, image.GetSpacing()))
    if kind not in (".nii", ".nii.gz"):  # NIfTI's origin comes from the qform, which VTK's reader leaves out
        ft.check(np.allclose(image.GetOrigin(), origin, atol=1e-6), "%s: origin %s" % (kind, image.GetOrigin()))
    error = np.abs(values - hu).max()
    ft.check(error <= 0.5 + 1e-3, "%s: values equal the phantom's HU to %.3f HU" % (kind, error))

# A whole run on user data without labels: the .mha carries HU only, so the metrics detect
# the folds and polyps by shape.
out = os.path.join(work, "results_mha")
status = main_job.main(["--input", inputs[".mha"], "--output", out, "--plugin", plugin, "--no-images",
                        "--load-steps", "8"])
ft.check(status == 0, "main job on colon.mha exits with status 0")
written = sorted(os.listdir(out))
ft.check(written == sorted(report.DATA_FILES),
         "main job on colon.mha writes the data results (%s)" % written)
with open(os.path.join(out, report.METRICS_FILE)) as f:
    rows = [line for line in f.read().splitlines()[1:] if line.strip()]
ft.check(len(rows) >= 2, "folds and polyps are detected on the unlabelled volume (%d rows)" % len(rows))


def failing_run(argv, fragment):
    """Runs the job expecting failure: status 1, one error line naming the problem, no output."""
    target = os.path.join(work, "results_failed")
    shutil.rmtree(target, ignore_errors=True)
    stderr = io.StringIO()
    with contextlib.redirect_stderr(stderr):
        status = main_job.main(argv + ["--output", target, "--plugin", plugin, "--no-images"])
    lines = [line for line in stderr.getvalue().splitlines() if line.strip()]
    ft.check(status == 1, "%s: status 1" % fragment)
    ft.check(len(lines) == 1 and lines[0].startswith("main_job: error: ") and fragment in lines[0],
             "%s: one error line (%s)" % (fragment, lines))
    ft.check(not os.path.exists(target) or not os.listdir(target), "%s: nothing written" % fragment)


failing_run(["--input", os.path.join(work, "no_such_file.mha")], "does not exist")
with open(os.path.join(work, "notes.txt"), "w") as f:
    f.write("not a volume\n")
failing_run(["--input", os.path.join(work, "notes.txt")], "unsupported file type")
with open(os.path.join(work, "garbage.mha"), "w") as f:
    f.write("garbage\n")
failing_run(["--input", os.path.join(work, "garbage.mha")], "cannot be read")
os.makedirs(os.path.join(work, "empty_folder"))
failing_run(["--input", os.path.join(work, "empty_folder")], "is empty")
failing_run(["--input", inputs[".vti"], "--scalars", "Density"], "no single-component point array 'Density'")
# Soft tissue only: no air anywhere, so there is no colon.
solid = hu_only_volume()
solid.GetPointData().GetScalars().Fill(40.0)
writer = vtkXMLImageDataWriter()
writer.SetInputData(solid)
writer.SetFileName(os.path.join(work, "no_colon.vti"))
writer.Write()
failing_run(["--input", os.path.join(work, "no_colon.vti")], "lumen failed")
failing_run(["--start", "0", "0", "0"], "give both --start and --end")
failing_run(["--polyp-stiffness", "0.5"], "Polyp Stiffness Factor must be a finite number >= 1")
