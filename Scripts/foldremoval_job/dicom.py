"""A DICOM CT series folder as one volume in patient coordinates (DICOM's LPS, in mm).

ParaView 5.11's DICOM readers (DICOMReaderdirectory, DICOMReaderSingleFile: VTK's
vtkDICOMImageReader) leave ImageOrientationPatient and ImagePositionPatient out of the image
they make (origin 0, no direction matrix), swap the two PixelSpacing values, and read only the
first series of a folder; Documentation/MainJob.md ("DICOM series") has what was measured. So
the job reads the series itself: a small reader of the few tags it needs and of uncompressed
pixel data (no new dependency), which

- keeps the files of one series and says what is wrong with the folder otherwise (several
  series, missing orientation or position, differing orientation or pixel grid, uneven slice
  spacing, slices not stacked along their normal, compressed pixel data);
- orders the slices by their position along the slice normal (row x column direction), not
  by file name or instance number;
- applies each slice's RescaleSlope and RescaleIntercept (CT values in HU);
- places the voxels in patient coordinates: physical point = origin + direction @ (spacing *
  index). When the orientation is a signed permutation of the patient axes (axial, coronal or
  sagittal slices, whatever the PatientPosition: HFS, FFS, HFP, FFP, decubitus), the voxels
  are reordered so that the grid is axis-aligned in patient coordinates (direction matrix the
  identity, index x = patient left, y = posterior, z = head). An oblique orientation keeps
  its rotation as the image's direction matrix (which the plugin's filters honour), with the
  axes reordered so that the matrix is the rotation nearest the identity.

PatientPosition (0018,5100) does not enter the geometry (the position and orientation tags
are already in patient coordinates); it is kept as the field array PatientPosition.
"""
import contextlib
import mmap
import os
import struct
import sys

import numpy as np

from .messages import JobError

TRANSFER_SYNTAXES = {  # uid: (little endian, explicit VR)
    "1.2.840.10008.1.2": (True, False),
    "1.2.840.10008.1.2.1": (True, True),
    "1.2.840.10008.1.2.2": (False, True),
}

# The tags the reader keeps, with how their values are read.
TAGS = {
    (0x0002, 0x0010): ("TransferSyntaxUID", "text"),
    (0x0008, 0x0060): ("Modality", "text"),
    (0x0008, 0x103E): ("SeriesDescription", "text"),
    (0x0018, 0x5100): ("PatientPosition", "text"),
    (0x0020, 0x000E): ("SeriesInstanceUID", "text"),
    (0x0020, 0x0013): ("InstanceNumber", "numbers"),
    (0x0020, 0x0032): ("ImagePositionPatient", "numbers"),
    (0x0020, 0x0037): ("ImageOrientationPatient", "numbers"),
    (0x0028, 0x0002): ("SamplesPerPixel", "US"),
    (0x0028, 0x0008): ("NumberOfFrames", "numbers"),
    (0x0028, 0x0010): ("Rows", "US"),
    (0x0028, 0x0011): ("Columns", "US"),
    (0x0028, 0x0030): ("PixelSpacing", "numbers"),
    (0x0028, 0x0100): ("BitsAllocated", "US"),
    (0x0028, 0x0103): ("PixelRepresentation", "US"),
    (0x0028, 0x1052): ("RescaleIntercept", "numbers"),
    (0x0028, 0x1053): ("RescaleSlope", "numbers"),
}
PIXEL_DATA = (0x7FE0, 0x0010)
# Explicit VRs with a 4-byte length after two reserved bytes.
LONG_VRS = {b"OB", b"OD", b"OF", b"OL", b"OV", b"OW", b"SQ", b"SV", b"UC", b"UN", b"UR", b"UT", b"UV"}
UNDEFINED = 0xFFFFFFFF
ITEM, ITEM_END, SEQUENCE_END = (0xFFFE, 0xE000), (0xFFFE, 0xE00D), (0xFFFE, 0xE0DD)

# Tolerances of the series' geometry.
ORTHONORMAL_TOLERANCE = 1e-3  # |row . column| and | |row| - 1 |, |column| - 1
SNAP_TOLERANCE = 1e-4  # an orientation this close to a signed permutation is taken as one
SPACING_TOLERANCE = 0.01  # relative spread of the gaps between slices
STACK_TOLERANCE = 0.01  # in-plane offset between slices, relative to the pixel spacing


class DicomHeader:
    """The kept tags of one file ({name: value}), where its pixel data starts and how long
    it is, and its byte order."""

    def __init__(self, path, values, pixels, little):
        self.path, self.values, self.pixels, self.little = path, values, pixels, little

    def get(self, name, default=None):
        return self.values.get(name, default)


def _decode(kind, raw, little):
    if kind == "US":
        return struct.unpack(("<" if little else ">") + "H", raw[:2])[0] if len(raw) >= 2 else None
    text = raw.decode("latin-1").strip("\0 ")
    if kind == "text":
        return text
    try:
        return [float(v) for v in text.split("\\") if v.strip()]
    except ValueError:
        return None


def _walk(buffer, position, little, explicit, found, depth, until):
    """Reads data elements from position; keeps the TAGS of depth 0 in found and stops at the
    pixel data (found["_pixels"] = (offset, length)) or after the delimiter `until`. Returns
    the position reached."""
    order = "<" if little else ">"
    end = len(buffer)
    while position + 8 <= end:
        group, element = struct.unpack(order + "HH", buffer[position:position + 4])
        tag = (group, element)
        if group == 0xFFFE:  # item and delimiters: tag and a 4-byte length, no VR
            length = struct.unpack(order + "I", buffer[position + 4:position + 8])[0]
            position += 8
            if tag == until:
                return position
            if tag == ITEM:
                if length == UNDEFINED:
                    position = _walk(buffer, position, little, explicit, found, depth + 1, ITEM_END)
                else:
                    position += length
            continue
        # The file meta information (group 2) is explicit VR little endian whatever follows.
        meta = group == 0x0002
        use_order, use_explicit = ("<", True) if meta else (order, explicit)
        if use_explicit:
            vr = bytes(buffer[position + 4:position + 6])
            if vr in LONG_VRS:
                length = struct.unpack(use_order + "I", buffer[position + 8:position + 12])[0]
                start = position + 12
            else:
                length = struct.unpack(use_order + "H", buffer[position + 6:position + 8])[0]
                start = position + 8
        else:
            length = struct.unpack(use_order + "I", buffer[position + 4:position + 8])[0]
            start = position + 8
        if tag == PIXEL_DATA and depth == 0:
            found["_pixels"] = (start, length)
            return start
        if length == UNDEFINED:  # a sequence of undefined length
            position = _walk(buffer, start, little, explicit, found, depth + 1, SEQUENCE_END)
            continue
        if depth == 0 and tag in TAGS:
            name, kind = TAGS[tag]
            found[name] = _decode(kind, bytes(buffer[start:start + length]), use_order == "<")
        position = start + length
    return position


def read_header(path):
    """The DicomHeader of a file, or None when it is not a DICOM file. Raises JobError for a
    DICOM file this reader cannot read (compressed or unknown transfer syntax)."""
    try:
        with open(path, "rb") as f:
            if os.fstat(f.fileno()).st_size < 132:
                return None
            buffer = mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ)
    except (OSError, ValueError):
        return None
    try:
        if buffer[128:132] == b"DICM":
            start = 132
            meta = {}
            # The meta group alone first: it names the transfer syntax of the rest.
            position = start
            while position + 8 <= len(buffer) and struct.unpack("<H", buffer[position:position + 2])[0] == 0x0002:
                position = _walk_one_meta(buffer, position, meta)
            syntax = meta.get("TransferSyntaxUID", "1.2.840.10008.1.2.1")
            if syntax not in TRANSFER_SYNTAXES:
                raise JobError("DICOM file %s has pixel data in transfer syntax %s (compressed or "
                               "unsupported); the job reads uncompressed series only: convert it first "
                               "(e.g. gdcmconv --raw or dcmdjpeg)" % (path, syntax))
            little, explicit = TRANSFER_SYNTAXES[syntax]
            found = dict(meta)
            _walk(buffer, position, little, explicit, found, 0, None)
        else:
            # No preamble (ACR-NEMA style): implicit VR little endian from the first byte, taken
            # as DICOM only when it starts with a plausible group and has pixel data.
            group = struct.unpack("<H", buffer[0:2])[0]
            if group not in (0x0008, 0x0002):
                return None
            little, explicit = True, False
            found = {}
            _walk(buffer, 0, little, explicit, found, 0, None)
            if "_pixels" not in found or "Rows" not in found:
                return None
    except (struct.error, RecursionError):  # truncated, or not DICOM after all
        return None
    finally:
        buffer.close()
    pixels = found.pop("_pixels", None)
    return DicomHeader(path, found, pixels, little)


def _walk_one_meta(buffer, position, meta):
    """Reads one element of the meta group (explicit VR little endian); returns the next
    position."""
    group, element = struct.unpack("<HH", buffer[position:position + 4])
    vr = bytes(buffer[position + 4:position + 6])
    if vr in LONG_VRS:
        length = struct.unpack("<I", buffer[position + 8:position + 12])[0]
        start = position + 12
    else:
        length = struct.unpack("<H", buffer[position + 6:position + 8])[0]
        start = position + 8
    if (group, element) in TAGS:
        name, kind = TAGS[(group, element)]
        meta[name] = _decode(kind, bytes(buffer[start:start + length]), True)
    return start + length


class Series:
    """One CT series: its slices in order along the normal and the volume's placement.

    headers     DicomHeader of each slice, ordered by position along the normal (ascending)
    shape       (slices, rows, columns)
    origin      patient position of the first voxel of the stored order (mm)
    axes        3x3 matrix whose columns are the row, column and slice directions
    spacing     (column spacing, row spacing, slice spacing) in mm, along those axes
    """

    def __init__(self, folder, headers, axes, spacing, skipped):
        self.folder, self.headers, self.axes, self.spacing = folder, headers, axes, spacing
        self.skipped = skipped
        first = headers[0]
        self.shape = (len(headers), first.get("Rows"), first.get("Columns"))
        self.origin = np.array(first.get("ImagePositionPatient"), float)
        self.patient_position = first.get("PatientPosition") or ""
        self.modality = first.get("Modality") or ""
        self.description = first.get("SeriesDescription") or ""
        self.uid = first.get("SeriesInstanceUID") or ""

    def orientation_name(self):
        """axial, coronal, sagittal (slices along one patient axis) or oblique."""
        placement = patient_placement(self)
        if not placement["aligned"]:
            return "oblique"
        normal = np.argmax(np.abs(self.axes[:, 2]))
        return ("sagittal", "coronal", "axial")[normal]


def _short(path, folder):
    return os.path.relpath(path, folder)


def read_series(folder):
    """The Series of a DICOM folder; JobError naming the problem when the folder does not hold
    exactly one readable CT series with a regular grid."""
    headers, skipped = image_headers(folder)
    check_one_series(folder, headers)
    check_each_file(headers)
    check_same_grid(folder, headers)
    row, column, normal = slice_axes(folder, headers[0])
    headers, step = stacked_along(folder, headers, normal)
    pixel_spacing = headers[0].get("PixelSpacing")  # (between rows, between columns)
    return Series(folder, headers, np.column_stack([row, column, normal]),
                  (pixel_spacing[1], pixel_spacing[0], step), skipped)


def image_headers(folder):
    """(headers of the folder's DICOM images, names of its other files); JobError when it has
    no DICOM image."""
    names = sorted(f for f in os.listdir(folder) if os.path.isfile(os.path.join(folder, f)))
    headers, skipped = [], []
    for name in names:
        header = read_header(os.path.join(folder, name))
        if header is None or header.pixels is None:  # not DICOM, or no image (DICOMDIR, a report)
            skipped.append(name)
        else:
            headers.append(header)
    if not headers:
        raise JobError("input folder %s holds no DICOM image (%d files, none a DICOM image with "
                       "pixel data)" % (folder, len(names)))
    return headers, skipped


def check_each_file(headers):
    """JobError naming the file and what it lacks when a slice cannot be placed or read."""
    counts = {"ImageOrientationPatient": 6, "ImagePositionPatient": 3, "PixelSpacing": 2}
    for header in headers:
        for name in ("ImageOrientationPatient", "ImagePositionPatient", "PixelSpacing", "Rows", "Columns"):
            value = header.get(name)
            if value is None or (name in counts and len(value) != counts[name]):
                tag = [t for t, (n, _) in TAGS.items() if n == name][0]
                raise JobError("DICOM file %s has no valid %s (%04X,%04X); the job needs it to place "
                               "the slices in patient coordinates" % (header.path, name, tag[0], tag[1]))
        if header.pixels[1] == UNDEFINED:
            raise JobError("DICOM file %s has encapsulated (compressed) pixel data; convert the "
                           "series to uncompressed first (e.g. gdcmconv --raw)" % header.path)
        if (header.get("NumberOfFrames") or [1])[0] > 1:
            raise JobError("DICOM file %s is a multi-frame image (%d frames); the job reads one slice "
                           "per file" % (header.path, header.get("NumberOfFrames")[0]))
        if (header.get("SamplesPerPixel") or 1) != 1:
            raise JobError("DICOM file %s is not a grey-scale image (SamplesPerPixel %d)"
                           % (header.path, header.get("SamplesPerPixel")))
        if header.get("BitsAllocated") not in (8, 16, 32):
            raise JobError("DICOM file %s has BitsAllocated %s; the job reads 8, 16 or 32"
                           % (header.path, header.get("BitsAllocated")))


def check_same_grid(folder, headers):
    """JobError when the slices differ in orientation, pixel grid or pixel format."""
    first = headers[0]
    for name in ("ImageOrientationPatient", "PixelSpacing", "Rows", "Columns", "BitsAllocated",
                 "PixelRepresentation"):
        reference = first.get(name)
        for header in headers[1:]:
            value = header.get(name)
            same = np.allclose(value, reference, atol=1e-4) if isinstance(reference, list) else value == reference
            if not same:
                raise JobError("DICOM series in %s is not one regular stack: %s differs between %s (%s) and "
                               "%s (%s)" % (folder, name, _short(first.path, folder), reference,
                                            _short(header.path, folder), value))


def slice_axes(folder, header):
    """The row, column and normal (row x column) directions of ImageOrientationPatient,
    orthonormalized; JobError when they are not nearly orthonormal."""
    orientation = header.get("ImageOrientationPatient")
    row, column = np.array(orientation[:3]), np.array(orientation[3:])
    if (abs(np.linalg.norm(row) - 1) > ORTHONORMAL_TOLERANCE or abs(np.linalg.norm(column) - 1) > ORTHONORMAL_TOLERANCE
            or abs(row.dot(column)) > ORTHONORMAL_TOLERANCE):
        raise JobError("DICOM series in %s: ImageOrientationPatient %s is not two orthonormal "
                       "directions" % (folder, orientation))
    row /= np.linalg.norm(row)
    column -= row * row.dot(column)
    column /= np.linalg.norm(column)
    return row, column, np.cross(row, column)


def stacked_along(folder, headers, normal):
    """(the headers ordered by position along the normal, the slice spacing); JobError when
    the slices are not one evenly spaced stack along the normal."""
    if len(headers) < 2:
        raise JobError("DICOM series in %s has a single slice; the job needs a volume" % folder)
    positions = np.array([h.get("ImagePositionPatient") for h in headers], float)
    along = positions @ normal
    order = np.argsort(along, kind="stable")
    headers = [headers[i] for i in order]
    positions, along = positions[order], along[order]
    gaps = np.diff(along)
    pixel = min(headers[0].get("PixelSpacing"))
    repeated = np.nonzero(gaps < 1e-3 * pixel)[0]
    if len(repeated):
        k = int(repeated[0])
        raise JobError("DICOM series in %s has two slices at the same position %.3f mm along the normal "
                       "(%s and %s): a repeated acquisition or two stacks in one series"
                       % (folder, along[k], _short(headers[k].path, folder), _short(headers[k + 1].path, folder)))
    step = float(np.median(gaps))
    worst = int(np.argmax(np.abs(gaps - step)))
    if abs(gaps[worst] - step) > SPACING_TOLERANCE * step:
        raise JobError("DICOM series in %s has inconsistent slice spacing: %.4g mm between %s and %s, "
                       "%.4g mm elsewhere (a missing slice, or slices of different stacks); give a "
                       "series with one spacing"
                       % (folder, gaps[worst], _short(headers[worst].path, folder),
                          _short(headers[worst + 1].path, folder), step))
    lateral = positions - positions[0] - np.outer(along - along[0], normal)
    offset = np.linalg.norm(lateral, axis=1)
    if offset.max() > STACK_TOLERANCE * pixel:
        k = int(np.argmax(offset))
        raise JobError("DICOM series in %s: the slices are not stacked along their normal (%s is shifted "
                       "%.3g mm sideways; gantry tilt?); resample the series onto a regular grid first"
                       % (folder, _short(headers[k].path, folder), offset[k]))
    return headers, step


def check_one_series(folder, headers):
    """JobError listing the series when the folder holds more than one."""
    series = {}
    for header in headers:
        series.setdefault(header.get("SeriesInstanceUID") or "(no SeriesInstanceUID)", []).append(header)
    if len(series) > 1:
        listed = "; ".join("%s: %d files, e.g. %s%s" % (
            uid, len(members), _short(members[0].path, folder),
            (" '%s'" % members[0].get("SeriesDescription")) if members[0].get("SeriesDescription") else "")
            for uid, members in sorted(series.items()))
        raise JobError("input folder %s holds %d DICOM series (%s); put one series in a folder of its "
                       "own and give that folder" % (folder, len(series), listed))


def patient_placement(series):
    """How the stored voxels (slices, rows, columns) are laid out as the output image:
    {"permutation": for each output axis (x, y, z) the stored axis (0 column, 1 row, 2 slice),
    "flip": per output axis whether it runs against the stored one, "direction": 3x3,
    "spacing", "origin", "aligned": whether the orientation is a signed permutation (then the
    direction is exactly the identity)}."""
    axes = series.axes
    dominant = [int(np.argmax(np.abs(axes[:, a]))) for a in range(3)]
    if sorted(dominant) != [0, 1, 2]:  # no clear nearest axis: keep the stored order
        dominant = [0, 1, 2]
        signs = [1.0, 1.0, 1.0]
    else:
        signs = [float(np.sign(axes[dominant[a], a])) for a in range(3)]
    permutation = [dominant.index(w) for w in range(3)]
    direction = np.column_stack([axes[:, permutation[w]] * signs[permutation[w]] for w in range(3)])
    flip = [signs[permutation[w]] < 0 for w in range(3)]
    sizes = (series.shape[2], series.shape[1], series.shape[0])  # columns, rows, slices
    origin = series.origin.copy()
    for a in range(3):
        if signs[a] < 0:
            origin += axes[:, a] * series.spacing[a] * (sizes[a] - 1)
    aligned = np.abs(direction - np.eye(3)).max() < SNAP_TOLERANCE
    if aligned:
        direction = np.eye(3)
    return {"permutation": permutation, "flip": flip, "direction": direction, "aligned": aligned,
            "spacing": tuple(float(series.spacing[permutation[w]]) for w in range(3)), "origin": origin,
            "dimensions": tuple(int(sizes[permutation[w]]) for w in range(3))}


def stored_slice(header, rows, columns):
    """One slice's stored values as a (rows, columns) numpy array."""
    bits, signed = header.get("BitsAllocated"), header.get("PixelRepresentation") == 1
    dtype = np.dtype({8: "i1", 16: "i2", 32: "i4"}[bits] if signed else {8: "u1", 16: "u2", 32: "u4"}[bits])
    dtype = dtype.newbyteorder("<" if header.little else ">")
    offset, length = header.pixels
    count = rows * columns
    if length < count * dtype.itemsize:
        raise JobError("DICOM file %s has %d bytes of pixel data, %d expected for %d x %d pixels"
                       % (header.path, length, count * dtype.itemsize, rows, columns))
    with open(header.path, "rb") as f:
        f.seek(offset)
        values = np.frombuffer(f.read(count * dtype.itemsize), dtype=dtype)
    return values.reshape(rows, columns)


def hounsfield_voxels(series, layout=None):
    """The series' values after each slice's rescale (HU for CT): int16 when every slope and
    intercept is a whole number and the values fit, else float32. layout(dtype) gives the
    array to fill: the output image's, seen in the stored (slice, row, column) order (so the
    voxels are reordered as they are read, without a copy); default a new array in the
    stored order. Returns the array layout gave."""
    slices, rows, columns = series.shape
    layout = layout or (lambda dtype: np.empty((slices, rows, columns), dtype))
    rescales = [((h.get("RescaleSlope") or [1.0])[0], (h.get("RescaleIntercept") or [0.0])[0])
                for h in series.headers]
    if all(float(s).is_integer() and float(i).is_integer() for s, i in rescales):
        out = layout(np.int16)
        for k, header in enumerate(series.headers):
            slope, intercept = int(rescales[k][0]), int(rescales[k][1])
            values = stored_slice(header, rows, columns).astype(np.int64) * slope + intercept
            if values.min() < -32768 or values.max() > 32767:
                break  # does not fit: float32 below
            out[k] = values
        else:
            return out
    out = layout(np.float32)
    for k, header in enumerate(series.headers):
        slope, intercept = rescales[k]
        out[k] = stored_slice(header, rows, columns) * np.float32(slope) + np.float32(intercept)
    return out


def placed_voxels(series, allocate=np.empty):
    """(values, placement): the HU values in the output image's (z, y, x) order of
    patient_placement(series), in the array allocate(shape, dtype) gives."""
    placement = patient_placement(series)
    # numpy axes (0 slice, 1 row, 2 column) are the stored axes (2, 1, 0); the output's numpy
    # axes are (z, y, x).
    numpy_axis = {0: 2, 1: 1, 2: 0}
    transpose = [numpy_axis[placement["permutation"][w]] for w in (2, 1, 0)]
    flips = tuple(2 - w for w in range(3) if placement["flip"][w])
    shape = tuple(placement["dimensions"][::-1])
    arrays = []

    def layout(dtype):
        image = allocate(shape, dtype)
        arrays.append(image)
        view = np.flip(image, flips) if flips else image
        return view.transpose(np.argsort(transpose))

    hounsfield_voxels(series, layout)
    return arrays[-1], placement


def fill_image(image, folder):
    """Fills a vtkImageData with the series of folder in patient coordinates: point array HU,
    field array PatientPosition."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkCommonCore import vtkFloatArray, vtkShortArray, vtkStringArray
    arrays = []

    def allocate(shape, dtype):
        """A VTK array of the image's size; its numpy view is filled in place (no copy)."""
        array = (vtkShortArray if dtype == np.int16 else vtkFloatArray)()
        array.SetNumberOfTuples(int(np.prod(shape)))
        arrays.append(array)
        return vtk_to_numpy(array).reshape(shape)

    series = cached_series(folder)
    _, placement = placed_voxels(series, allocate)
    array = arrays[-1]
    image.SetDimensions(*placement["dimensions"])
    image.SetSpacing(*placement["spacing"])
    image.SetOrigin(*placement["origin"])
    image.SetDirectionMatrix(*placement["direction"].ravel())
    array.SetName("HU")
    image.GetPointData().SetScalars(array)
    position = vtkStringArray()
    position.SetName("PatientPosition")
    position.InsertNextValue(series.patient_position)
    image.GetFieldData().AddArray(position)


_cache = {}


def cached_series(folder):
    """read_series(folder), read again only when the folder's files changed."""
    folder = os.path.abspath(folder)
    stamp = tuple(sorted((f, os.stat(os.path.join(folder, f)).st_mtime_ns) for f in os.listdir(folder)))
    if folder not in _cache or _cache[folder][0] != stamp:
        _cache[folder] = (stamp, read_series(folder))
    return _cache[folder][1]


def request_information(algorithm, folder):
    """The Programmable Source's RequestInformation: the series' extent and placement."""
    from vtkmodules.vtkCommonDataModel import vtkDataObject
    from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline
    with _reported():
        placement = patient_placement(cached_series(folder))
        nx, ny, nz = placement["dimensions"]
        info = algorithm.GetOutputInformation(0)
        info.Set(vtkStreamingDemandDrivenPipeline.WHOLE_EXTENT(), 0, nx - 1, 0, ny - 1, 0, nz - 1)
        info.Set(vtkDataObject.SPACING(), *placement["spacing"])
        info.Set(vtkDataObject.ORIGIN(), *placement["origin"])
        info.Set(vtkDataObject.DIRECTION(), [float(v) for v in placement["direction"].ravel()], 9)


def request_data(algorithm, folder):
    """The Programmable Source's RequestData: the series' voxels (fill_image)."""
    with _reported():
        fill_image(algorithm.GetOutput(), folder)


@contextlib.contextmanager
def _reported():
    """Reports an exception of the source's scripts as a VTK error (which the job's stage
    then names) instead of a traceback that ParaView would print apart."""
    try:
        yield
    except Exception as error:  # noqa: BLE001 (any failure is the source's error)
        from vtkmodules.vtkCommonCore import vtkOutputWindow
        vtkOutputWindow.GetInstance().DisplayErrorText(
            "ERROR: In foldremoval_job/dicom.py\nDICOM source: %s\n" % error)


# The Programmable Source's scripts (kept in the state file): the job's package is found from
# the source's PythonPath property.
INFORMATION_SCRIPT = """from foldremoval_job import dicom
dicom.request_information(self, %(folder)r)
"""
DATA_SCRIPT = """from foldremoval_job import dicom
dicom.request_data(self, %(folder)r)
"""


@contextlib.contextmanager
def main_namespace_kept():
    """Keeps the __main__ module's globals as they were while the Programmable Source runs:
    ParaView runs its scripts after "from numpy import *" and "from
    paraview.vtk.numpy_interface.algorithms import *" in __main__, which would replace the
    calling script's own min, max, all, volume, spacing ... with numpy's."""
    main = sys.modules["__main__"].__dict__
    before = dict(main)
    try:
        yield
    finally:
        for name in [n for n in main if n not in before]:
            del main[name]
        for name, value in before.items():
            if name not in main or main[name] is not value:
                main[name] = value


def scripts(folder):
    """(RequestInformation script, RequestData script) of a Programmable Source reading the
    series of folder."""
    folder = os.path.abspath(folder)
    return INFORMATION_SCRIPT % {"folder": folder}, DATA_SCRIPT % {"folder": folder}
