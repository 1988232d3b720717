"""The main job's input volume: the built-in Colon CT Phantom, or the user's CT volume (a DICOM
series folder, .mha/.mhd, .nrrd/.nhdr, .nii/.nii.gz, .vti), as one point array in Hounsfield
units (the --scalars selection)."""
import contextlib
import os

from paraview import simple, servermanager

from . import dicom
from .messages import CapturedMessages, JobError, local_output, note, quietly, run_stage

# --phantom's choices: the Colon CT Phantom's presets.
PHANTOM_PRESETS = {"test": "Test (small)", "sharp-bend": "Sharp bend", "benchmark": "Benchmark 512x512x400",
                   "partial-folds": "Partial folds", "realistic": "Realistic",
                   "realistic-benchmark": "Realistic benchmark", "whole-colon": "Whole colon"}
VOLUME_EXTENSIONS = (".mha", ".mhd", ".nrrd", ".nhdr", ".nii", ".nii.gz", ".vti")


def phantom_volume(preset, seed=None):
    """The Colon CT Phantom of a --phantom preset (seed: its Random Seed, the noise), run as the
    volume stage; returns (proxy, seconds)."""
    volume = phantom_source(preset, seed)
    return volume, run_stage("volume", volume)


def phantom_source(preset, seed=None):
    """The Colon CT Phantom proxy of a --phantom preset, not run yet."""
    extra = {} if seed is None else dict(RandomSeed=seed)
    return quietly(simple.ColonCTPhantom, Preset=PHANTOM_PRESETS[preset], **extra)


def phantom_feature_kinds(phantom):
    """FeatureId -> the phantom's own description ('full-ring fold', 'polyp on the crest of fold 3')."""
    table = servermanager.Fetch(phantom, idx=2)
    ids, descriptions = table.GetColumnByName("FeatureId"), table.GetColumnByName("Description")
    return {int(ids.GetValue(r)): descriptions.GetValue(r) for r in range(table.GetNumberOfRows())
            if int(ids.GetValue(r)) > 0}


def open_volume(path):
    """A reader proxy for the user's volume, or JobError naming what is wrong."""
    if not os.path.exists(path):
        raise JobError("input %s does not exist" % path)
    if os.path.isdir(path):
        files = [f for f in os.listdir(path) if os.path.isfile(os.path.join(path, f))]
        if not files:
            raise JobError("input folder %s is empty; give a DICOM series folder or a volume file" % path)
        return dicom_source(path), "DICOM series"
    lower = path.lower()
    if not lower.endswith(VOLUME_EXTENSIONS):
        raise JobError("input %s: unsupported file type; give a DICOM series folder or a %s file"
                       % (path, "/".join(VOLUME_EXTENSIONS)))
    if lower.endswith((".nii", ".nii.gz")):
        # Debian's ParaView has no NIfTI reader proxy; the plugin declares one for VTK's.
        return quietly(simple.NIfTIImageReader, FileName=path), "NIfTI"
    with CapturedMessages():
        try:
            reader = simple.OpenDataFile(path)
        except RuntimeError:
            reader = None
    if reader is None:
        raise JobError("input %s cannot be read (not a valid %s file)" % (path, os.path.splitext(lower)[1]))
    return reader, reader.GetXMLLabel()


def dicom_source(folder):
    """A Programmable Source giving the DICOM series of folder in patient coordinates (see
    dicom.py: ParaView's own DICOM reader leaves the orientation and position out). The folder
    is checked first: JobError says what is wrong with it."""
    dicom.cached_series(folder)
    information, data = dicom.scripts(folder)
    with dicom.main_namespace_kept():
        source = quietly(simple.ProgrammableSource, OutputDataSetType="vtkImageData",
                         PythonPath=os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                         ScriptRequestInformation=information, Script=data)
    _dicom_folders[source.GetGlobalIDAsString()] = folder
    return source


_dicom_folders = {}  # Programmable Source id -> its DICOM folder


def describe_dicom(folder):
    """One line on how the series was placed: slices, orientation, patient position."""
    series = dicom.cached_series(folder)
    placement = dicom.patient_placement(series)
    text = "DICOM series: %d slices of %d x %d, %s, PatientPosition %s, spacing %.4g x %.4g x %.4g mm" % (
        series.shape[0], series.shape[2], series.shape[1], series.orientation_name(),
        series.patient_position or "not given", *placement["spacing"])
    if not placement["aligned"]:
        text += ", direction matrix rows %s" % "; ".join(
            " ".join("%.4f" % v for v in row) for row in placement["direction"])
    if series.skipped:
        text += "; %d non-image files skipped" % len(series.skipped)
    if series.modality and series.modality != "CT":
        text += "; warning: modality %s, not CT: values are not HU" % series.modality
    return text


def hounsfield_source(reader, label, requested):
    """Returns (proxy, array name, seconds) giving the volume in HU: runs the reader as the
    volume stage, picks the array and applies a NIfTI header's scl_slope/scl_inter (VTK's NIfTI
    reader gives the stored values; the DICOM source applies each slice's rescale itself)."""
    with dicom.main_namespace_kept() if label == "DICOM series" else contextlib.nullcontext():
        elapsed = run_stage("volume", reader)
    data = local_output(reader)
    kind = data.GetClassName() if data is not None else reader.GetDataInformation().GetDataSetTypeAsString()
    if kind != "vtkImageData":
        raise JobError("input is a %s, not a volume (vtkImageData); give a CT volume" % kind)
    if label == "DICOM series":
        note(describe_dicom(_dicom_folders[reader.GetGlobalIDAsString()]))
    name = hounsfield_array(reader, requested)
    if label == "NIfTI":
        reader, name = nifti_rescaled(reader, name, label)
    return reader, name, elapsed


def hounsfield_array(reader, requested):
    """The name of the point array to read HU from: the requested one, else HU, else the first
    single-component array."""
    data = local_output(reader)
    if data is not None:  # (not ParaView's data information: see messages.local_output)
        point_data = data.GetPointData()
        arrays = [point_data.GetArray(i) for i in range(point_data.GetNumberOfArrays())]
        names = [a.GetName() for a in arrays if a is not None and a.GetName() and a.GetNumberOfComponents() == 1]
    else:
        arrays = [reader.PointData[i] for i in range(len(reader.PointData))]
        names = [a.Name for a in arrays if a.GetNumberOfComponents() == 1]
    if requested:
        if requested not in names:
            raise JobError("input has no single-component point array %r (it has: %s)"
                           % (requested, ", ".join(names) or "none"))
        return requested
    if "HU" in names:
        return "HU"
    if names:
        return names[0]
    raise JobError("input has no single-component point array to read Hounsfield units from")


def nifti_rescaled(reader, name, label):
    """(proxy, array name) of the NIfTI volume in HU. VTK's NIfTI reader gives the stored
    values and reports the header's scaling apart (the DICOM source applies
    RescaleSlope/Intercept itself)."""
    header = reader.GetClientSideObject()
    slope, intercept = header.GetRescaleSlope(), header.GetRescaleIntercept()
    if slope == 0.0:  # NIfTI: scl_slope 0 means "no scaling"
        slope, intercept = 1.0, 0.0
    if (slope, intercept) == (1.0, 0.0):
        return reader, name
    rescaled = simple.Calculator(Input=reader, ResultArrayName="HU", Function="%r*%s+%r" % (slope, name, intercept))
    rescaled.ResultArrayType = "Float"
    note("%s rescale applied: HU = %g x stored + %g" % (label, slope, intercept))
    return rescaled, "HU"
