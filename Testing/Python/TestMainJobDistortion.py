"""The main job's distortion and wall results (written by the MainJob test, run on the
built-in Colon CT Phantom): distortion.csv holds the summary of the flattened and the
stretched sheet, the same numbers as the field data of sheet.vtp and sheet_stretched.vtp,
which carry the per-triangle and per-point arrays; the stretched sheet carries WallMeanHU and
WallMaxHU with the phantom's HU; distortion.png is the stretched sheet's area ratio with a
colour legend; the state file holds the two new filters."""
import csv
import math
import os

import numpy as np

import foldremoval_testing as ft

simple = ft.load_plugin()
from foldremoval_job import report  # noqa: E402
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402
from vtkmodules.vtkIOImage import vtkPNGReader  # noqa: E402
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader  # noqa: E402

RESULTS = os.path.join(ft.output_dir(), "main_job")


def read(name):
    path = os.path.join(RESULTS, name)
    ft.check(os.path.isfile(path), "the MainJob test left %s" % path)
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(path)
    reader.Update()
    return reader.GetOutput()


def csv_rows():
    path = os.path.join(RESULTS, report.DISTORTION_FILE)
    ft.check(os.path.isfile(path), "the MainJob test left %s" % path)
    with open(path) as f:
        return {row["Sheet"]: row for row in csv.DictReader(f)}


def wall_and_fold_area_ratios(data):
    """The median AreaRatio of the triangles whose three points are wall, and of the folds'."""
    area = vtk_to_numpy(data.GetCellData().GetArray("AreaRatio"))
    kind = ft.point_array(data, "FeatureType")[ft.triangles(data, "sheet")]
    return (float(np.median(area[np.all(kind == 0, axis=1)])), float(np.median(area[np.all(kind == 1, axis=1)])))


@ft.section
def summary_in_csv_and_field_data():
    rows = csv_rows()
    ft.check(sorted(rows) == ["flattened", "stretched"], "distortion.csv has a row per sheet (%s)" % sorted(rows))
    for name, file in (("flattened", "sheet.vtp"), ("stretched", "sheet_stretched.vtp")):
        data = read(file)
        fields = data.GetFieldData()
        for column in report.DISTORTION_FIELDS:
            value = fields.GetArray(column).GetValue(0)
            ft.check(math.isclose(float(rows[name][column]), value, rel_tol=1e-8, abs_tol=1e-12),
                     "%s: %s %.6g in distortion.csv and the field data of %s" % (name, column, value, file))
        T = ft.triangles(data, file)
        area = vtk_to_numpy(data.GetCellData().GetArray("AreaRatio"))
        ft.check(len(area) == len(T) and np.all(np.isfinite(area))
                 and len(ft.point_array(data, "AngleDistortion")) == data.GetNumberOfPoints(),
                 "%s: AreaRatio per triangle and AngleDistortion per point" % file)
        ft.check_close(np.median(area), float(rows[name]["AreaRatioMedian"]), 0.05,
                       "%s: the per-triangle median near the area-weighted one" % file)
    flat, stretched = rows["flattened"], rows["stretched"]
    # The phantom's S-curve and folds: the flattened sheet is close to area-preserving in the
    # median (the folds' crests lie nearer the centerline: R_ref / rho > 1 there).
    ft.check(0.95 < float(flat["AreaRatioMedian"]) < 1.15 and float(flat["AngleDistortionMedian"]) < 1.3,
             "flattened: area ratio median %s, angle distortion median %s" % (flat["AreaRatioMedian"],
                                                                           flat["AngleDistortionMedian"]))
    # Fold Growth (the default) gives each fold's excess area up to its flat footprint; the wall
    # between the folds keeps its area ratio against the 3-D wall.
    ratios = {name: wall_and_fold_area_ratios(read(file)) for name, file in (("flattened", "sheet.vtp"),
                                                                             ("stretched", "sheet_stretched.vtp"))}
    ft.check(abs(ratios["stretched"][0] - ratios["flattened"][0]) < 0.02,
             "the wall's median area ratio %.3f stretched, %.3f flattened" % (ratios["stretched"][0], ratios["flattened"][0]))
    ft.check(ratios["stretched"][1] < ratios["flattened"][1] - 0.2,
             "the folds' median area ratio falls from %.3f to %.3f (their excess area grown flat)"
             % (ratios["flattened"][1], ratios["stretched"][1]))
    ft.check(float(stretched["DistortionSurfaceArea"]) == float(flat["DistortionSurfaceArea"]),
             "both are measured against the same 3-D surface (%.1f mm^2)" % float(flat["DistortionSurfaceArea"]))


@ft.section
def wall_intensity_on_the_stretched_sheet():
    data = read("sheet_stretched.vtp")
    mean, top = ft.point_array(data, "WallMeanHU"), ft.point_array(data, "WallMaxHU")
    kind = ft.point_array(data, "FeatureType")
    ft.check(len(mean) == data.GetNumberOfPoints() and np.isnan(mean).mean() < 0.001,
             "WallMeanHU and WallMaxHU on every stretched point (%d without data)" % np.isnan(mean).sum())
    # The default slab (0-2 mm) crosses the phantom's blurred edge: the mean lies between air
    # and tissue (TestWallIntensity: -111 HU measured, -91 from the edge profile); the maximum
    # reaches the tissue's 40 HU past the edge.
    ft.check(-200.0 < np.nanmedian(mean[kind == 0]) < 0.0 and abs(np.nanmedian(top[kind == 0]) - 40.0) < 15.0,
             "wall: WallMeanHU median %.1f HU, WallMaxHU median %.1f HU" % (
                 np.nanmedian(mean[kind == 0]), np.nanmedian(top[kind == 0])))
    ft.check(abs(np.nanmedian(top[kind == 2]) - 40.0) < 15.0,
             "polyps: WallMaxHU median %.1f HU (soft tissue)" % np.nanmedian(top[kind == 2]))
    ft.check(data.GetFieldData().GetArray("WallSlabDepth").GetValue(0) == 2.0, "the default slab depth 2 mm")


@ft.section
def distortion_picture():
    png = vtkPNGReader()
    png.SetFileName(os.path.join(RESULTS, "distortion.png"))
    png.Update()
    image = png.GetOutput()
    size = report.PICTURES["distortion.png"]
    pixels = vtk_to_numpy(image.GetPointData().GetScalars())[:, :3].astype(int)
    ft.check(image.GetDimensions()[:2] == size, "distortion.png is %dx%d" % size)
    red = ((pixels[:, 0] > 150) & (pixels[:, 2] < 100)).sum()
    blue = ((pixels[:, 2] > 150) & (pixels[:, 0] < 120)).sum()
    ft.check(red > 500 and blue > 500, "distortion.png shows expanded (red, %d pixels) and compressed or kept "
             "(blue, %d pixels) parts of the wall and the legend" % (red, blue))
    with open(os.path.join(RESULTS, report.STATE_FILE)) as f:
        state = f.read()
    for proxy in ("SheetDistortion", "WallIntensity"):
        ft.check('type="%s"' % proxy in state, "main_job.pvsm holds the %s proxy" % proxy)


ft.run_sections()
