"""Fold Metrics' Automatic Detection without labels: the sheet detector on Fold Phantom sheets,
the shape-index detector on surfaces that are not sheets, the detection options' errors, and
the Colon CT Phantom's presets written to .vti without their FeatureId and FeatureType arrays
and run through the main job's chain, scored against the phantom's labels (feature_scoring.py:
every fold found once, full and partial told apart, every polyp of 6 mm or more found, at most
one false polyp per 100 mm, each fold's height change within 5 points of the labelled one)."""
import contextlib
import io
import os
import re

import numpy as np

import foldremoval_testing as ft

simple = ft.load_plugin()
from paraview import servermanager  # noqa: E402
from vtkmodules.vtkCommonDataModel import vtkImageData  # noqa: E402
from vtkmodules.vtkIOXML import vtkXMLImageDataReader, vtkXMLImageDataWriter  # noqa: E402

import feature_scoring  # noqa: E402
from foldremoval_job import options, pipeline, report  # noqa: E402


def detector(metrics):
    return servermanager.Fetch(metrics, idx=1).GetFieldData().GetAbstractArray("Detector").GetValue(0)


@ft.section
def sheet_detection_on_fold_phantoms():
    """A full fold with two polyps (Paper Fig. 2a) and a partial fold with a polyp on the wall
    and one on its side: one fold each, full ring and partial, every polyp found."""
    full = ft.updated(simple.FoldPhantom(Preset="Paper Fig. 2a"))
    partial = ft.updated(simple.FoldPhantom(Preset="Custom", SheetLength=120, SheetWidth=60, MeshSpacing=1.0,
                                            Folds=[50, 20, 5, 1.0 / 3.0, -1], Polyps=[20, 30, 4, 55, 30, 4]))
    for sheet, full_ring in ((full, 1), (partial, 0)):
        metrics = simple.FoldMetrics(Input=sheet, FeatureSource="Automatic Detection", CurvatureRadius=2.5)
        table = ft.feature_table(metrics, 1)
        ft.check(detector(metrics) == "sheet", "the sheet detector runs on a Fold Phantom sheet")
        ft.check(list(table["FeatureType"]) == [1, 2, 2], "one fold and two polyps (types %s)" % list(table["FeatureType"]))
        fraction = table["CircumferentialFraction"][0]
        ft.check(table["IsFullRing"][0] == full_ring and (fraction > 0.95 if full_ring else 0.2 < fraction < 0.5),
                 "the fold is %s (IsFullRing %d, fraction %.2f)" % ("a full ring" if full_ring else "partial",
                                                                   table["IsFullRing"][0], fraction))
        ft.check(np.all(table["IsFullRing"][1:] == -1) and np.all(np.isnan(table["CircumferentialFraction"][1:])),
                 "polyps have IsFullRing -1 and no circumferential fraction")
        surface = servermanager.Fetch(metrics)
        labels, found = ft.point_array(surface, "FeatureId"), ft.point_array(surface, "DetectedFeatureId")
        types = ft.point_array(surface, "FeatureType")
        for polyp in np.unique(labels[types == 2]):
            hits = np.unique(found[(labels == polyp)])
            ft.check(any(h in table["FeatureId"][1:] for h in hits), "labelled polyp %d is detected" % polyp)
        labelled = ft.feature_table(simple.FoldMetrics(Input=sheet, CurvatureRadius=2.5), 1)["HeightAfter_mm"][0]
        ft.check(abs(table["HeightAfter_mm"][0] / labelled - 1.0) < 0.15,
                 "the detected fold measures %.2f mm high, the labelled one %.2f mm (the detected foot lies "
                 "a little up a wide fold's flank)" % (table["HeightAfter_mm"][0], labelled))


@ft.section
def surfaces_that_are_not_sheets():
    """A sphere and a lumen surface: the shape-index detector labels them, no error, no
    circumferential columns."""
    sphere = ft.updated(simple.Sphere(ThetaResolution=64, PhiResolution=64, Radius=10.0))
    phantom = ft.colon_ct_phantom(Preset="Test (small)")
    lumen = ft.updated(simple.ColonLumenSurface(Input=phantom, Scalars=["POINTS", "HU"], IsoValue=-500.0))
    for surface, name in ((sphere, "sphere"), (lumen, "lumen surface")):
        metrics = simple.FoldMetrics(Input=surface, FeatureSource="Automatic Detection")
        table = ft.feature_table(metrics, 1)
        ft.check(detector(metrics) == "shape index", "the shape-index detector runs on the %s (got %s)"
                 % (name, detector(metrics)))
        ft.check("IsFullRing" not in table and "CircumferentialFraction" not in table,
                 "no circumferential columns for the %s" % name)
        ft.check(servermanager.Fetch(metrics).GetPointData().GetArray("DetectedFeatureId") is not None,
                 "the %s gets DetectedFeatureId" % name)
    off = simple.FoldMetrics(Input=ft.updated(simple.FoldPhantom(Preset="Paper Fig. 2a")),
                             FeatureSource="Automatic Detection", SheetDetection=0)
    off.UpdatePipeline()
    ft.check(detector(off) == "shape index", "Sheet Detection off gives the shape-index detector on a sheet")


@ft.section
def bad_detection_options():
    """Each sheet detection option out of range: an error naming it, empty outputs."""
    sheet = ft.updated(simple.FoldPhantom(Preset="Paper Fig. 2a"))
    for name, value, fragment in (("MaximumFoldWidth", 0.0, "maximum fold width"),
                                  ("MinimumFoldHeight", 0.0, "minimum fold height"),
                                  ("FullRingFraction", 1.5, "full ring fraction"),
                                  ("MinimumPolypHeight", -1.0, "minimum polyp height"),
                                  ("MaximumPolypDiameter", 0.0, "maximum polyp diameter")):
        metrics = simple.FoldMetrics(Input=sheet, FeatureSource="Automatic Detection")
        setattr(metrics, name, value)
        text = ft.expect_error(metrics, fragment)
        ft.check("Sheet Detection off" in text, "the %s error names the way out" % name)
    # Options of the sheet detector do not matter with labels.
    labelled = simple.FoldMetrics(Input=sheet, FullRingFraction=1.5)
    ft.check(len(ft.feature_table(labelled, 1)["FeatureId"]) == 3, "labels are measured whatever the detection options")


def unlabelled_volume(phantom, name):
    """The phantom's volume written to <output>/<name>.vti with its HU array only (as a
    patient's CT volume comes); returns the path, after checking it reads back without labels."""
    image = ft.fetch(phantom)
    hu = vtkImageData()
    hu.CopyStructure(image)
    hu.GetPointData().SetScalars(image.GetPointData().GetArray("HU"))
    path = os.path.join(ft.output_dir(), name + ".vti")
    writer = vtkXMLImageDataWriter()
    writer.SetDataModeToBinary()  # appended XML cannot be read back by this ParaView
    writer.SetFileName(path)
    writer.SetInputData(hu)
    writer.Write()
    reader = vtkXMLImageDataReader()
    reader.SetFileName(path)
    reader.Update()
    back = reader.GetOutput().GetPointData()
    ft.check(back.GetArray("HU") is not None and back.GetArray("FeatureId") is None and back.GetArray("FeatureType") is None,
             "%s.vti holds HU and no labels" % name)
    return path


def labelled_sheet(phantom, job, args):
    """The flattened sheet of the labelled phantom, built as the job built its sheet (same
    centerline, cut and trim): the same points, with the labels, to score against."""
    lumen, _ = pipeline.lumen_and_centerline(phantom, "HU", args)
    sheet = ft.updated(simple.ColonFlatten(Input=lumen, Centerline=job["centerline"], CutAngle=args.cut_angle,
                                           TrimEnds=1, TrimMargin=args.trim_margin))
    a, b = ft.points(ft.fetch(sheet)), ft.points(ft.fetch(job["sheet"]))
    ft.check(a.shape == b.shape and abs(a - b).max() < 1e-6,
             "the labelled phantom's sheet has the unlabelled sheet's %d points" % len(b))
    return sheet


def scored(phantom, sheet, stretch, detected, args, what):
    problems, lines = feature_scoring.evaluate(feature_scoring.truth(phantom), sheet, stretch,
                                               args.curvature_radius, detected=detected)
    print("%s %s" % (what, "\n".join(lines)))
    ft.check(detector(detected) == "sheet", "%s: the sheet detector ran" % what)
    ft.check(not problems, "%s: every target met (%s)" % (what, "; ".join(problems)))


def unlabelled_chain(name, job_options=(), **properties):
    """The phantom without labels through lumen, centerline, flatten and stretch as the main
    job runs them (with job_options), detection on the stretched sheet against the sheet, scored."""
    phantom = ft.colon_ct_phantom(**properties)
    args = options.parse_args(["--input", unlabelled_volume(phantom, name), "--no-images"] + list(job_options))
    times = []
    volume, scalars, _ = pipeline.input_volume(args, times)
    lumen, centerline = pipeline.lumen_and_centerline(volume, scalars, args)
    sheet = pipeline.flattened_sheet(lumen, centerline, args, times)
    stretch, _ = pipeline.stretched_sheet(sheet, args, times)
    detected = simple.FoldMetrics(Input=stretch, Reference=sheet, CurvatureRadius=args.curvature_radius,
                                  FeatureSource="Automatic Detection")
    detected.UpdatePipeline()
    job = dict(centerline=centerline, sheet=sheet)
    scored(phantom, labelled_sheet(phantom, job, args), stretch, detected, args, name)


@ft.section
def test_preset_main_job():
    """The Test preset without labels through the main job: detection finds its 3 full-ring
    folds, its partial fold and its 3 polyps, and the summary reports the means over them."""
    phantom = ft.colon_ct_phantom(Preset="Test (small)")
    args = options.parse_args(["--input", unlabelled_volume(phantom, "test_unlabelled"), "--no-images",
                               "--output", os.path.join(ft.output_dir(), "detection_job")])
    job = pipeline.run(args)
    ft.check(job["metrics"].FeatureSource == "Automatic Detection", "the job detects features on an unlabelled volume")
    scored(phantom, labelled_sheet(phantom, job, args), job["stretch"], job["metrics"], args, "Test preset")
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        report.print_summary(job)
    summary = printed.getvalue()
    print(summary)
    table = feature_scoring.columns(job["metrics"])
    for group, count, rows in (("full-ring folds", 3, (table["FeatureType"] == 1) & (table["IsFullRing"] == 1)),
                               ("partial folds", 1, (table["FeatureType"] == 1) & (table["IsFullRing"] == 0)),
                               ("polyps", 3, table["FeatureType"] == 2)):
        match = re.search(r"mean over (\d+) %s: height ([-+0-9.]+) %%" % group, summary)
        ft.check(match is not None and int(match.group(1)) == count == np.count_nonzero(rows),
                 "the summary's mean is over the %d detected %s (%s)" % (count, group, match and match.group(0)))
        ft.check_close(float(match.group(2)), table["HeightChange_percent"][rows].mean(), 0.051,
                       "mean height change of the %s" % group)
    ft.check("partial fold (detected, " in summary, "the summary names the detected partial fold")


@ft.section
def partial_folds_preset():
    """The Partial folds preset (one full ring, three partial folds), noise seed 2, stretched
    with End Pull: Fold Growth keeps the crest polyp's foot up with the polyp, and that foot is
    in fold 3's labels but not in the detected fold (-76.9 % labelled, -92.7 % detected), so the
    two measure different tissue there. The other presets run with the default mechanism."""
    unlabelled_chain("partial_folds_unlabelled", ["--mechanism", "end-pull"], Preset="Partial folds", RandomSeed=2)


@ft.section
def sharp_bend_preset():
    """The Sharp bend preset, noise seed 3."""
    unlabelled_chain("sharp_bend_unlabelled", Preset="Sharp bend", RandomSeed=3)


@ft.section
def custom_phantom():
    """A hand-made Custom phantom: a narrow lumen with three wide low full-ring folds and a
    polyp on a crest near the axis (spread around the circumference on the sheet), seed 4."""
    unlabelled_chain("custom_unlabelled", Preset="Custom", RandomSeed=4, Dimensions=[72, 72, 110],
                     Spacing=[0.8, 0.8, 1.0], LumenRadius=9.0, NumberOfFolds=3, FoldHeight=3.0, FoldWidth=11.0,
                     PartialFolds=0, PolypRadius=4.0)


ft.run_sections()
print("FeatureDetection test passed")
