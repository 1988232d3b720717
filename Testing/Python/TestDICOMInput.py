"""The main job on DICOM CT series of one patient (the Colon CT Phantom, its coordinates taken
as the patient's LPS coordinates) written as a scanner writes them in the patient positions HFS,
FFS, HFP (prone) and FFP and with an oblique orientation (rotated 20 degrees about two axes):
each reads back in patient coordinates, its lumen surface and centerline lie where the .vti's
do (mapped by the series' rotation), and the fold and polyp metrics equal the .vti run's.
ParaView's own DICOM reader puts the oblique and feet-first series elsewhere (the reason for
foldremoval_job/dicom.py). A folder with two series, an uneven slice spacing, a missing
orientation or position tag, or compressed pixel data gives one error line naming it."""
import contextlib
import csv
import io
import math
import os
import random
import shutil
import struct
import sys

import numpy as np

import foldremoval_testing as ft

simple = ft.load_plugin()
import main_job  # noqa: E402
from foldremoval_job import options, pipeline, volumes  # noqa: E402
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy  # noqa: E402
from vtkmodules.vtkCommonDataModel import vtkImageData  # noqa: E402
from vtkmodules.vtkIOXML import vtkXMLImageDataWriter  # noqa: E402

# One folder per section run, so that sections run in parallel (ctest -j) do not share files.
work = os.path.join(ft.output_dir(), "dicom_input", sys.argv[1] if len(sys.argv) > 1 else "all")
plugin = os.environ["FOLDREMOVAL_PLUGIN"]
EXPLICIT_LE, IMPLICIT_LE = "1.2.840.10008.1.2.1", "1.2.840.10008.1.2"


def rotation(degrees_x, degrees_y):
    """Rotation about x, then about y."""
    cx, sx = math.cos(math.radians(degrees_x)), math.sin(math.radians(degrees_x))
    cy, sy = math.cos(math.radians(degrees_y)), math.sin(math.radians(degrees_y))
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    return ry @ rx


OBLIQUE = rotation(20.0, 20.0)


@ft.shared
def phantom():
    """The Test preset's HU (numpy z, y, x) and its grid."""
    volume = ft.fetch(simple.ColonCTPhantom())
    nx, ny, nz = volume.GetDimensions()
    hu = ft.point_array(volume, "HU").reshape(nz, ny, nx).astype(float)
    return hu, np.array(volume.GetSpacing()), np.array(volume.GetOrigin())


def centre():
    hu, spacing, origin = phantom()
    return origin + 0.5 * spacing * (np.array(hu.shape[::-1]) - 1)


def to_patient(case, points):
    """Where the phantom's points are in the patient coordinates of a case's series."""
    if case != "oblique":
        return points
    return (points - centre()) @ OBLIQUE.T + centre()


def from_patient(case, points):
    if case != "oblique":
        return points
    return (points - centre()) @ OBLIQUE + centre()


# --- A minimal DICOM CT writer (uncompressed, little endian) ----------------------------------
def element(group, number, vr, value, explicit=True):
    """One data element; value bytes or text (padded to even length)."""
    if isinstance(value, str):
        value = value.encode()
        if len(value) % 2:
            value += b"\0" if vr == "UI" else b" "
    if not explicit:
        return struct.pack("<HHI", group, number, len(value)) + value
    if vr in ("OB", "OW", "UN", "SQ", "UT"):
        return struct.pack("<HH2sHI", group, number, vr.encode(), 0, len(value)) + value
    return struct.pack("<HH2sH", group, number, vr.encode(), len(value)) + value


def decoy_sequence(explicit):
    """A sequence of undefined length whose item holds an orientation and a position that are
    not the image's (as a ReferencedImageSequence or a private sequence may): the reader must
    not take them for the image's own."""
    inner = (element(0x0020, 0x0032, "DS", "999\\999\\999", explicit)
             + element(0x0020, 0x0037, "DS", "0\\0\\1\\1\\0\\0", explicit))
    item = struct.pack("<HHI", 0xFFFE, 0xE000, 0xFFFFFFFF) + inner + struct.pack("<HHI", 0xFFFE, 0xE00D, 0)
    head = (struct.pack("<HH2sHI", 0x0008, 0x1140, b"SQ", 0, 0xFFFFFFFF) if explicit
            else struct.pack("<HHI", 0x0008, 0x1140, 0xFFFFFFFF))
    return head + item + struct.pack("<HHI", 0xFFFE, 0xE0DD, 0)


def ds(values):
    return "\\".join("%.10g" % v for v in values)


def write_series(folder, slices, row, column, pixel_spacing, positions, patient_position="HFS",
                 series_uid="1.2.826.0.1.3680043.8.498.7", syntax=EXPLICIT_LE, leave_out=(), order=None):
    """One file per slice: slices (n, rows, columns) of HU stored as int16 with RescaleIntercept
    -1024; row, column: ImageOrientationPatient; pixel_spacing: (between rows, between
    columns); positions: ImagePositionPatient of each slice. Files are written (and numbered)
    in `order` under shuffled names, so that only the positions can order them."""
    os.makedirs(folder, exist_ok=True)
    explicit = syntax != IMPLICIT_LE
    order = list(range(len(slices))) if order is None else order
    names = ["s%s_f%05d" % (series_uid.split(".")[-1], n)
             for n in random.Random(len(order)).sample(range(10 * len(order)), len(order))]
    for instance, k in enumerate(order):
        uid = "%s.%d" % (series_uid, k + 1)
        meta = (element(0x0002, 0x0001, "OB", b"\0\1") + element(0x0002, 0x0002, "UI", "1.2.840.10008.5.1.4.1.1.2")
                + element(0x0002, 0x0003, "UI", uid) + element(0x0002, 0x0010, "UI", syntax))
        tags = [
            (0x0008, 0x0016, "UI", "1.2.840.10008.5.1.4.1.1.2"),
            (0x0008, 0x0018, "UI", uid),
            (0x0008, 0x0060, "CS", "CT"),
            (0x0008, 0x103E, "LO", "colon phantom %s" % patient_position),
            (0x0008, 0x1140, "SQ", None),
            (0x0018, 0x0050, "DS", "%g" % pixel_spacing[0]),
            (0x0018, 0x5100, "CS", patient_position),
            (0x0020, 0x000D, "UI", "1.2.826.0.1.3680043.8.498.1"),
            (0x0020, 0x000E, "UI", series_uid),
            (0x0020, 0x0013, "IS", "%d" % (instance + 1)),
            (0x0020, 0x0032, "DS", ds(positions[k])),
            (0x0020, 0x0037, "DS", ds(list(row) + list(column))),
            (0x0028, 0x0002, "US", struct.pack("<H", 1)),
            (0x0028, 0x0004, "CS", "MONOCHROME2"),
            (0x0028, 0x0010, "US", struct.pack("<H", slices.shape[1])),
            (0x0028, 0x0011, "US", struct.pack("<H", slices.shape[2])),
            (0x0028, 0x0030, "DS", ds(pixel_spacing)),
            (0x0028, 0x0100, "US", struct.pack("<H", 16)),
            (0x0028, 0x0101, "US", struct.pack("<H", 16)),
            (0x0028, 0x0102, "US", struct.pack("<H", 15)),
            (0x0028, 0x0103, "US", struct.pack("<H", 1)),
            (0x0028, 0x1052, "DS", "-1024"),
            (0x0028, 0x1053, "DS", "1"),
            (0x7FE0, 0x0010, "OW", np.rint(slices[k] + 1024.0).astype("<i2").tobytes()),
        ]
        body = b"".join(decoy_sequence(explicit) if vr == "SQ" else element(g, e, vr, v, explicit)
                        for g, e, vr, v in tags if (g, e) not in leave_out)
        group_length = element(0x0002, 0x0000, "UL", struct.pack("<I", len(meta)))
        with open(os.path.join(folder, names[instance]), "wb") as f:
            f.write(b"\0" * 128 + b"DICM" + group_length + meta + body)
    return folder


def series_of(case, folder, **extra):
    """The phantom as a scanner writes it for a case: the patient positions HFS, FFS, HFP, FFP
    (axial slices; the image rows run to the patient's left or right, the columns to posterior
    or anterior, as the table and gantry see the patient) or oblique (the phantom's voxels on a
    grid rotated by OBLIQUE about the volume's centre). The slices are written from the head
    down (or for the feet-first positions from the feet up)."""
    hu, spacing, origin = phantom()
    nz, ny, nx = hu.shape
    far = origin + spacing * (np.array([nx, ny, nz]) - 1)
    flips = {"HFS": (False, False), "FFS": (True, False), "HFP": (True, True), "FFP": (False, True),
             "oblique": (False, False)}[case]
    row = np.array([-1.0 if flips[0] else 1.0, 0.0, 0.0])
    column = np.array([0.0, -1.0 if flips[1] else 1.0, 0.0])
    slices = hu[:, ::-1 if flips[1] else 1, ::-1 if flips[0] else 1]
    corner = np.array([far[0] if flips[0] else origin[0], far[1] if flips[1] else origin[1], origin[2]])
    positions = [corner + np.array([0.0, 0.0, k * spacing[2]]) for k in range(nz)]
    if case == "oblique":
        row, column = OBLIQUE @ row, OBLIQUE @ column
        positions = [to_patient(case, p[None, :])[0] for p in positions]
    order = list(range(nz))[::-1] if case in ("HFS", "HFP", "oblique") else list(range(nz))
    return write_series(os.path.join(work, folder), slices, row, column, (spacing[1], spacing[0]),
                        positions, patient_position="HFS" if case == "oblique" else case, order=order, **extra)


CASES = ("HFS", "FFS", "HFP", "FFP", "oblique")


@ft.shared
def written():
    """Every case's series folder (HFP in implicit VR) and the phantom's HU (rounded to whole
    HU, as in the series) as a .vti."""
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    folders = {case: series_of(case, case, syntax=IMPLICIT_LE if case == "HFP" else EXPLICIT_LE) for case in CASES}
    hu, spacing, origin = phantom()
    image = vtkImageData()
    image.SetDimensions(*hu.shape[::-1])
    image.SetSpacing(*spacing)
    image.SetOrigin(*origin)
    # The values a scanner stores: whole HU (the series hold the same integers).
    array = numpy_to_vtk(np.rint(hu).ravel().astype(np.float32), deep=True)
    array.SetName("HU")
    image.GetPointData().SetScalars(array)
    writer = vtkXMLImageDataWriter()
    writer.SetDataModeToBinary()
    writer.SetInputData(image)
    writer.SetFileName(os.path.join(work, "phantom.vti"))
    writer.Write()
    folders["vti"] = os.path.join(work, "phantom.vti")
    return folders


def job_volume(path):
    """The job's volume stage on a path: (proxy, HU array name)."""
    reader, label = volumes.open_volume(path)
    source, scalars, _ = volumes.hounsfield_source(reader, label, None)
    return source, scalars


@ft.section
def series_read_in_patient_coordinates():
    """Every case reads back as the phantom's voxels placed in patient coordinates: the four
    patient positions on the phantom's own axis-aligned grid (direction the identity, origin
    the phantom's), the oblique one on the rotated grid (direction = the rotation)."""
    hu, spacing, origin = phantom()
    folders = written()
    for case in CASES:
        source, scalars = job_volume(folders[case])
        image = ft.fetch(source)
        values = vtk_to_numpy(image.GetPointData().GetArray(scalars)).astype(float)
        direction = np.array([image.GetDirectionMatrix().GetElement(r, c) for r in range(3) for c in range(3)])
        expected_direction = OBLIQUE if case == "oblique" else np.eye(3)
        expected_origin = to_patient(case, origin[None, :])[0]
        ft.check(image.GetDimensions() == hu.shape[::-1], "%s: %s voxels" % (case, image.GetDimensions()))
        ft.check(np.allclose(image.GetSpacing(), spacing, atol=1e-6), "%s: spacing %s" % (case, image.GetSpacing()))
        ft.check(np.abs(direction.reshape(3, 3) - expected_direction).max() < 1e-7,
                 "%s: direction matrix %s" % (case, np.round(direction, 4).tolist()))
        ft.check(np.abs(np.array(image.GetOrigin()) - expected_origin).max() < 1e-6,
                 "%s: origin %s = expected %s" % (case, image.GetOrigin(), np.round(expected_origin, 4)))
        error = np.abs(values.reshape(hu.shape) - np.rint(hu)).max()
        ft.check(error == 0.0, "%s: HU (stored + RescaleIntercept -1024) equal the phantom's (max error %g)"
                 % (case, error))
        position = image.GetFieldData().GetAbstractArray("PatientPosition").GetValue(0)
        ft.check(position == ("HFS" if case == "oblique" else case), "%s: PatientPosition %s kept" % (case, position))
    # ParaView runs a Programmable Source's scripts after star imports of numpy into __main__;
    # the job puts this script's globals back.
    ft.check(not {"min", "all", "spacing", "volume", "dataset_adapter"} & set(globals()),
             "the calling script's globals are left as they were (no numpy names added)")


@ft.section
def coronal_and_sagittal_series():
    """Slices along the other patient axes (coronal, sagittal; rows and columns running either
    way) of a small volume whose every voxel holds its own number: each reads back as that
    volume on its axis-aligned grid, with each axis's spacing."""
    shape, spacing, origin = (4, 5, 6), np.array([0.5, 0.75, 1.25]), np.array([-3.0, 7.0, 20.0])  # x, y, z
    numbered = np.arange(np.prod(shape), dtype=float).reshape(shape[::-1]) - 1000.0  # numpy z, y, x
    by_axis = numbered.transpose(2, 1, 0)  # indexed [x, y, z]
    cases = {  # name: (row axis, row sign, column axis, column sign)
        "coronal": (0, 1, 2, -1), "coronal, mirrored rows": (0, -1, 2, -1),
        "sagittal": (1, 1, 2, -1), "sagittal, rows and columns swapped": (2, 1, 1, -1)}
    for name, (row_axis, row_sign, column_axis, column_sign) in cases.items():
        row, column = np.zeros(3), np.zeros(3)
        row[row_axis], column[column_axis] = row_sign, column_sign
        normal = np.cross(row, column)
        normal_axis = int(np.argmax(np.abs(normal)))
        slices = by_axis.transpose(normal_axis, column_axis, row_axis)
        flips = tuple(a for a, sign in enumerate((normal[normal_axis], column_sign, row_sign)) if sign < 0)
        slices = np.flip(slices, flips) if flips else slices
        corner = np.zeros(3)
        corner[row_axis] = 0 if row_sign > 0 else shape[row_axis] - 1
        corner[column_axis] = 0 if column_sign > 0 else shape[column_axis] - 1
        positions = []
        for k in range(slices.shape[0]):
            index = corner.copy()
            index[normal_axis] = k if normal[normal_axis] > 0 else shape[normal_axis] - 1 - k
            positions.append(origin + spacing * index)
        folder = os.path.join(work, name.replace(" ", "_").replace(",", ""))
        shutil.rmtree(folder, ignore_errors=True)
        order = list(random.Random(7).sample(range(len(positions)), len(positions)))
        write_series(folder, slices, row, column, (spacing[column_axis], spacing[row_axis]), positions, order=order)
        image = ft.fetch(job_volume(folder)[0])
        values = vtk_to_numpy(image.GetPointData().GetArray("HU")).astype(float).reshape(numbered.shape)
        direction = np.array([image.GetDirectionMatrix().GetElement(r, c) for r in range(3) for c in range(3)])
        ft.check(image.GetDimensions() == shape and np.allclose(image.GetSpacing(), spacing)
                 and np.allclose(image.GetOrigin(), origin) and np.array_equal(direction, np.eye(3).ravel()),
                 "%s: %s voxels of %s mm from %s, direction the identity"
                 % (name, image.GetDimensions(), image.GetSpacing(), image.GetOrigin()))
        ft.check(np.array_equal(values, numbered), "%s: every voxel is where its number says" % name)


def lumen_and_centerline(path):
    """The job's lumen surface and centerline of a volume (default options): (surface points,
    centerline points)."""
    source, scalars = job_volume(path)
    lumen, centerline = pipeline.lumen_and_centerline(source, scalars, options.parse_args([]))
    return ft.points(ft.fetch(lumen)).astype(float), ft.points(ft.fetch(centerline)).astype(float)


@ft.section
def same_lumen_in_patient_coordinates():
    """Every case's lumen surface and centerline, mapped back from patient coordinates, lie
    where the .vti's do: centroid and bounds of the surface and both centerline ends within a
    tenth of a voxel (the same voxels, rigidly placed). ParaView's DICOM reader alone (no
    orientation, no position, rows and slices reversed) puts the HFS and oblique centerlines
    several voxels away: the check can tell."""
    folders = written()
    _, spacing, _ = phantom()
    voxel = float(spacing.min())
    surface, line = lumen_and_centerline(folders["vti"])
    bounds = np.r_[surface.min(axis=0), surface.max(axis=0)]
    print("vti: %d surface points, centroid %s, centerline %s -> %s"
          % (len(surface), np.round(surface.mean(axis=0), 3), np.round(line[0], 2), np.round(line[-1], 2)))
    for case in CASES:
        points, path = lumen_and_centerline(folders[case])
        back, path_back = from_patient(case, points), from_patient(case, path)
        # The same voxels: the same triangles, but for a point or two that the oblique placement's
        # rounding (positions written to 10 digits) merges or splits.
        ft.check(abs(len(points) - len(surface)) <= 1e-3 * len(surface),
                 "%s: %d surface points (vti: %d)" % (case, len(points), len(surface)))
        offset = np.abs(back.mean(axis=0) - surface.mean(axis=0)).max()
        ft.check(offset < 0.1 * voxel, "%s: the surface's centroid in patient coordinates %s is the "
                 "expected one to %.2g mm" % (case, np.round(points.mean(axis=0), 3), offset))
        bound_offset = np.abs(np.r_[back.min(axis=0), back.max(axis=0)] - bounds).max()
        ft.check(bound_offset < 0.1 * voxel, "%s: the surface's bounds (mapped back) agree to %.2g mm"
                 % (case, bound_offset))
        # The centerline runs between the same two ends (its direction may differ).
        ends = np.array([path_back[0], path_back[-1]])
        expected = np.array([line[0], line[-1]])
        end_offset = float(np.min([np.linalg.norm(ends - expected, axis=1).max(),
                                   np.linalg.norm(ends[::-1] - expected, axis=1).max()]))
        ft.check(end_offset < 0.1 * voxel, "%s: centerline ends %s, %s in patient coordinates, expected to %.2g mm"
                 % (case, np.round(path[0], 2), np.round(path[-1], 2), end_offset))
        ft.check(abs(len(path) - len(line)) <= 1,
                 "%s: centerline of %d points (vti: %d)" % (case, len(path), len(line)))
    # ParaView's DICOM reader alone on the same series: its centerline ends are far from the
    # lumen's ends in patient coordinates.
    for case in ("HFS", "oblique"):
        reader = simple.DICOMReaderdirectory(FileName=folders[case])
        _, plain = (ft.points(ft.fetch(p)).astype(float) for p in pipeline.lumen_and_centerline(
            reader, "DICOMImage", options.parse_args([])))
        expected = to_patient(case, np.array([line[0], line[-1]]))
        ends = np.array([plain[0], plain[-1]])
        miss = float(np.min([np.linalg.norm(ends - expected, axis=1).max(),
                             np.linalg.norm(ends[::-1] - expected, axis=1).max()]))
        ft.check(miss > 5 * voxel, "%s: ParaView's DICOM reader alone puts the centerline ends %.1f mm "
                 "from their patient positions" % (case, miss))


STATE_CHECK = """
import json, os, sys
import numpy as np
from paraview import simple
from vtkmodules.util.numpy_support import vtk_to_numpy
simple.LoadPlugin(os.environ["FOLDREMOVAL_PLUGIN"], remote=False, ns=simple.__dict__)
simple.LoadState(sys.argv[1])
image = simple.servermanager.Fetch(simple.FindSource("CT volume"))
hu = vtk_to_numpy(image.GetPointData().GetArray("HU")).astype(float)
print("STATE " + json.dumps({"dimensions": image.GetDimensions(), "origin": image.GetOrigin(),
      "direction": [image.GetDirectionMatrix().GetElement(r, c) for r in range(3) for c in range(3)],
      "sum": float(hu.sum())}))
"""


@ft.section
def state_file_reads_the_series_again():
    """A state file saved with the oblique series' volume (as main_job.pvsm is) reads the
    folder again in a new pvpython: the same grid, direction and values."""
    import json
    import subprocess
    folders = written()
    source, scalars = job_volume(folders["oblique"])
    simple.RenameSource("CT volume", source)
    image = ft.fetch(source)
    expected = {"dimensions": list(image.GetDimensions()), "origin": list(image.GetOrigin()),
                "direction": [image.GetDirectionMatrix().GetElement(r, c) for r in range(3) for c in range(3)],
                "sum": float(vtk_to_numpy(image.GetPointData().GetArray(scalars)).astype(float).sum())}
    state = os.path.join(work, "oblique.pvsm")
    simple.SaveState(state)
    script = os.path.join(work, "state_check.py")
    with open(script, "w") as f:
        f.write(STATE_CHECK)
    done = subprocess.run([os.environ["FOLDREMOVAL_PVPYTHON"], "--force-offscreen-rendering", script, state],
                          capture_output=True, text=True, timeout=300)
    lines = [line for line in done.stdout.splitlines() if line.startswith("STATE ")]
    ft.check(done.returncode == 0 and len(lines) == 1,
             "pvpython loads the state (status %d, %s)" % (done.returncode, done.stderr.strip()[-300:]))
    output = done.stdout + done.stderr
    ft.check(not any(mark in output for mark in ("Traceback", "ERROR", "ERR|")),
             "the state's Programmable Source runs without an error (%s)" % output.strip()[-300:])
    got = json.loads(lines[0][len("STATE "):])
    ft.check(got["dimensions"] == expected["dimensions"], "state: %s voxels" % got["dimensions"])
    ft.check(np.allclose(got["origin"], expected["origin"], atol=1e-9)
             and np.allclose(got["direction"], expected["direction"], atol=1e-12),
             "state: the oblique origin and direction matrix again")
    ft.check(got["sum"] == expected["sum"], "state: the same HU (sum %.0f)" % got["sum"])


def metrics_rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


@ft.section
def main_job_metrics_match_vti():
    """The whole job on the oblique series gives the .vti run's folds and polyps (detected by
    shape: no FeatureId in DICOM) with the same metrics: lengths and areas to 0.02 mm + 1 %,
    maximum curvatures to 0.03 /mm + 10 % (a maximum over the feature's points: the surface
    differs by a point, measured 5.1 %; on a flattened fold the supported maximum is near 0.1 /mm,
    where 10 % is below that difference), point counts to 1 %. (The four
    patient positions give the .vti's very voxels on its very grid, checked in
    same_lumen_in_patient_coordinates.)"""
    folders = written()
    runs = {}
    for case in ("vti", "oblique"):
        out = os.path.join(work, "results_%s" % case)
        shutil.rmtree(out, ignore_errors=True)
        status = main_job.main(["--input", folders[case], "--output", out, "--plugin", plugin, "--no-images",
                                "--load-steps", "8"])
        ft.check(status == 0, "main job on the %s input exits with status 0" % case)
        runs[case] = metrics_rows(os.path.join(out, "metrics.csv"))
    reference, rows = runs["vti"], runs["oblique"]
    ft.check(len(reference) >= 2, "the .vti run measures %d folds and polyps" % len(reference))
    ft.check([r["FeatureId"] for r in rows] == [r["FeatureId"] for r in reference]
             and [r["FeatureType"] for r in rows] == [r["FeatureType"] for r in reference],
             "oblique: the same %d features of the same kinds" % len(rows))
    worst = {"mm": (0.0, ""), "curvature": (0.0, ""), "points": (0.0, "")}
    for row, ref in zip(rows, reference):
        for key in ref:
            kind = ("curvature" if key.endswith("_per_mm") else "mm" if key.endswith(("_mm", "_mm2"))
                    else "points" if key == "NumberOfPoints" else None)
            if kind is None or not (_is_number(ref[key]) and _is_number(row[key])):
                continue
            a, b = float(row[key]), float(ref[key])
            if math.isnan(a) and math.isnan(b):
                continue  # not defined for this kind of feature in either run
            # mm: 0.02 mm + 1 %; curvature (a maximum over points): 0.03 /mm + 10 %; points: 1 %.
            scale = {"mm": 0.02 + 0.01 * abs(b), "curvature": 0.03 + 0.10 * abs(b), "points": 0.01 * abs(b)}[kind]
            if math.isnan(a) or math.isnan(b):
                ratio = float("inf")
            else:
                ratio = abs(a - b) / scale if scale > 0 else (0.0 if a == b else float("inf"))
            if ratio > worst[kind][0]:
                worst[kind] = (ratio, "feature %s %s: %g vs %g" % (ref["FeatureId"], key, a, b))
    for kind, (ratio, where) in worst.items():
        ft.check(ratio <= 1.0, "oblique: %s metrics equal the .vti run's within tolerance (worst at %.2f of it: %s)"
                 % (kind, ratio, where))


def _is_number(text):
    try:
        float(text)
        return True
    except (TypeError, ValueError):
        return False


def failing_run(folder, fragment):
    """The job on a bad folder: status 1, one error line naming the problem, nothing written."""
    target = os.path.join(work, "results_failed")
    shutil.rmtree(target, ignore_errors=True)
    stderr = io.StringIO()
    with contextlib.redirect_stderr(stderr):
        status = main_job.main(["--input", folder, "--output", target, "--plugin", plugin, "--no-images"])
    lines = [line for line in stderr.getvalue().splitlines() if line.strip()]
    ft.check(status == 1, "%s: status 1" % fragment)
    ft.check(len(lines) == 1 and lines[0].startswith("main_job: error: ") and fragment in lines[0],
             "%s: one error line (%s)" % (fragment, lines))
    ft.check(not os.path.exists(target) or not os.listdir(target), "%s: nothing written" % fragment)
    return lines[0]


def small_series(folder, heights=(0, 2, 4, 6, 8, 10), fresh=True, **extra):
    """A small axial series: 16 x 12 pixels, slices at the given heights (mm), in a new folder
    (fresh) or added to the folder's files."""
    if fresh:
        shutil.rmtree(os.path.join(work, folder), ignore_errors=True)
    slices = np.full((len(heights), 12, 16), -1000.0)
    positions = [np.array([0.0, 0.0, float(z)]) for z in heights]
    return write_series(os.path.join(work, folder), slices, (1, 0, 0), (0, 1, 0), (0.5, 0.5), positions, **extra)


@ft.section
def mixed_series_error():
    """Two series in one folder: the error names both, with their file counts."""
    os.makedirs(work, exist_ok=True)
    folder = small_series("mixed")
    small_series("mixed", heights=(0, 2, 4, 6), fresh=False, series_uid="1.2.826.0.1.3680043.8.498.8")
    line = failing_run(folder, "holds 2 DICOM series")
    ft.check("1.2.826.0.1.3680043.8.498.7: 6 files" in line and "1.2.826.0.1.3680043.8.498.8: 4 files" in line,
             "the error lists each series with its number of files")


@ft.section
def inconsistent_spacing_error():
    """A missing slice (a 4 mm gap among 2 mm ones), and two slices at one position."""
    os.makedirs(work, exist_ok=True)
    folder = small_series("gap", heights=(0, 2, 4, 8, 10, 12))
    line = failing_run(folder, "inconsistent slice spacing")
    ft.check("4 mm between" in line and "2 mm elsewhere" in line, "the error gives the odd gap and the usual one")
    failing_run(small_series("repeated", heights=(0, 2, 2, 4)), "two slices at the same position")
    # A slice removed after the folder was checked: the source's own error names it.
    from foldremoval_job import dicom
    from foldremoval_job.messages import JobError
    folder = small_series("changed")
    reader, label = volumes.open_volume(folder)
    middle = [name for name in os.listdir(folder)
              if dicom.read_header(os.path.join(folder, name)).get("ImagePositionPatient")[2] == 4.0]
    os.remove(os.path.join(folder, middle[0]))
    try:
        volumes.hounsfield_source(reader, label, None)
        message = "no error"
    except JobError as error:
        message = str(error)
    ft.check(message.startswith("volume failed: DICOM source: DICOM series in") and "inconsistent slice spacing" in message,
             "a slice removed after the check: %s" % message)


@ft.section
def missing_orientation_error():
    """A series without ImageOrientationPatient, or without ImagePositionPatient: the error
    names the tag (the job does not guess an axial stack)."""
    os.makedirs(work, exist_ok=True)
    failing_run(small_series("no_orientation", leave_out=[(0x0020, 0x0037)]),
                "has no valid ImageOrientationPatient (0020,0037)")
    failing_run(small_series("no_position", leave_out=[(0x0020, 0x0032)]),
                "has no valid ImagePositionPatient (0020,0032)")


@ft.section
def unreadable_series_errors():
    """Compressed pixel data (a JPEG transfer syntax), a folder of non-DICOM files, and
    slices shifted sideways (a tilted gantry) each say what is wrong."""
    os.makedirs(work, exist_ok=True)
    failing_run(small_series("jpeg", syntax="1.2.840.10008.1.2.4.70"),
                "transfer syntax 1.2.840.10008.1.2.4.70 (compressed or unsupported)")
    notes = os.path.join(work, "notes")
    os.makedirs(notes, exist_ok=True)
    with open(os.path.join(notes, "readme.txt"), "w") as f:
        f.write("not DICOM\n" * 20)
    failing_run(notes, "holds no DICOM image")
    slices = np.full((4, 12, 16), -1000.0)
    shutil.rmtree(os.path.join(work, "tilted"), ignore_errors=True)
    write_series(os.path.join(work, "tilted"), slices, (1, 0, 0), (0, 1, 0), (0.5, 0.5),
                 [np.array([0.0, 0.3 * k, 2.0 * k]) for k in range(4)])
    failing_run(os.path.join(work, "tilted"), "not stacked along their normal")


ft.run_sections()
