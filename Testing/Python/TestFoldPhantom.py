"""The Fold Phantom source in pvbatch: geometry and labels of both paper presets and of the
Partial Fold preset, the feature table, a Custom phantom driven by the repeatable Folds/Polyps
properties, a binary VTK XML round trip, and a clear error with empty outputs for each kind of
bad property."""
import math
import os

import numpy as np

import foldremoval_testing as ft

simple = ft.load_plugin()
from paraview import servermanager
from vtkmodules.util.numpy_support import vtk_to_numpy

FOLD_X0, FOLD_W, FOLD_H = 40.0, 20.0, 5.0
POLYP_R = 4.0


def fetch_both(proxy):
    proxy.UpdatePipeline()
    return servermanager.Fetch(proxy), servermanager.Fetch(proxy, idx=1)


def table_column(table, name):
    column = table.GetColumnByName(name)
    if column is None:
        ft.fail("feature table lacks column %r" % name)
    return vtk_to_numpy(column)


def wall_height(x, folds, y=None, span=None):
    """The analytic wall z(x): full-width folds, or with y and span = (low, high) one partial
    fold's raised-cosine taper over half the span (its ramp when the span is under 2 w)."""
    z = np.zeros_like(x)
    for x0, w, h in folds:
        inside = (x > x0) & (x < x0 + w)
        z[inside] += h * np.sin(math.pi * (x[inside] - x0) / w)
    if span is not None:
        ramp = 0.5 * (span[1] - span[0])
        d = np.clip(np.minimum(y - span[0], span[1] - y), 0.0, ramp)
        z *= 0.5 * (1.0 - np.cos(math.pi * d / ramp))
    return z


def fitted_sphere(points):
    """Least-squares sphere through points: |p|^2 = 2 c.p + (r^2 - |c|^2)."""
    a = np.hstack([2.0 * points, np.ones((len(points), 1))])
    b = (points ** 2).sum(axis=1)
    solution = np.linalg.lstsq(a, b, rcond=None)[0]
    center = solution[:3]
    return center, math.sqrt(solution[3] + center.dot(center))


def check_preset(preset, second_polyp_x):
    source = simple.FoldPhantom(Preset=preset)
    surface, table = fetch_both(source)
    points = ft.points(surface)
    ids = ft.point_array(surface, "FeatureId")
    types = ft.point_array(surface, "FeatureType")
    normals = ft.point_array(surface, "Normals")
    print("%s: %d points, %d triangles" % (preset, surface.GetNumberOfPoints(), surface.GetNumberOfCells()))
    ft.check(surface.GetNumberOfCells() > 30000, "%s has a fine mesh" % preset)

    # Labels: 0 wall, 1 the fold, 2 and 3 the polyps; types follow the ids.
    counts = np.bincount(ids, minlength=4)
    print("label counts:", counts.tolist())
    ft.check(len(counts) == 4 and counts.min() > 300, "every feature has its points")
    ft.check(np.array_equal(types, np.select([ids == 0, ids == 1], [0, 1], 2)),
             "FeatureType is 0 for the wall, 1 for the fold, 2 for the polyps")
    fold_x = points[ids == 1, 0]
    ft.check(fold_x.min() > FOLD_X0 and fold_x.max() < FOLD_X0 + FOLD_W,
             "fold points lie within x0 < x < x0 + w")
    ft.check_close(points[ids == 1, 2].max(), FOLD_H, 1e-9, "%s fold crest height" % preset)
    wall = ids <= 1
    ft.check_close(np.abs(points[wall, 2] - wall_height(points[wall, 0], [(FOLD_X0, FOLD_W, FOLD_H)])).max(),
                   0.0, 1e-9, "largest distance of wall points from z = h sin(pi (x - x0) / w)")
    ft.check_close(np.abs(np.linalg.norm(normals, axis=1) - 1.0).max(), 0.0, 1e-9,
                   "largest deviation of |Normals| from 1")

    # Polyps: the points of each id lie on a sphere of radius 4 centred on the wall.
    for polyp_id, cx in ((2, 20.0), (3, second_polyp_x)):
        p = points[ids == polyp_id]
        center, radius = fitted_sphere(p)
        ft.check_close(radius, POLYP_R, 1e-6, "%s polyp %d fitted radius" % (preset, polyp_id))
        expected = np.array([cx, 20.0, wall_height(np.array([cx]), [(FOLD_X0, FOLD_W, FOLD_H)])[0]])
        ft.check_close(np.linalg.norm(center - expected), 0.0, 1e-6,
                       "%s polyp %d centre distance from the wall point" % (preset, polyp_id))
        ft.check_close(p[:, 2].max() - expected[2], POLYP_R, 1e-9,
                       "%s polyp %d apex height above the wall" % (preset, polyp_id))
        ft.check(len(p) > 400, "polyp %d resolved by %d points" % (polyp_id, len(p)))

    # The table: one row per FeatureId with the nominal geometry.
    ft.check(table.GetNumberOfRows() == 4, "feature table has 4 rows (got %d)" % table.GetNumberOfRows())
    ft.check(list(table_column(table, "FeatureId")) == [0, 1, 2, 3], "table FeatureId column")
    ft.check(list(table_column(table, "FeatureType")) == [0, 1, 2, 2], "table FeatureType column")
    x, y = table_column(table, "X_mm"), table_column(table, "Y_mm")
    ft.check_close(x[1], FOLD_X0 + FOLD_W / 2, 1e-12, "table fold crest line x")
    ft.check_close(table_column(table, "Width_mm")[1], FOLD_W, 1e-12, "table fold width")
    ft.check_close(table_column(table, "Height_mm")[1], FOLD_H, 1e-12, "table fold height")
    ft.check_close(table_column(table, "CrestCurvature_per_mm")[1], FOLD_H * math.pi ** 2 / FOLD_W ** 2,
                   1e-12, "table fold crest curvature")
    ft.check_close(x[3], second_polyp_x, 1e-12, "table second polyp x")
    ft.check_close(y[2], 20.0, 1e-12, "table first polyp y")
    ft.check(np.allclose(table_column(table, "Radius_mm")[2:], POLYP_R), "table polyp radii")
    ft.check(np.allclose(table_column(table, "Extent")[1], 1.0), "table fold extent")
    return source, surface


@ft.shared
def fig2a():
    """The Fig. 2a preset, checked: (proxy, surface)."""
    return check_preset("Paper Fig. 2a", 50.0)


@ft.section
def paper_presets():
    """Paper Fig. 2a and Fig. 2d: geometry, labels, feature table."""
    fig2a()
    check_preset("Paper Fig. 2d", 45.0)


@ft.section
def round_trip():
    """Binary VTK XML round trip (appended mode cannot be read back by this ParaView)."""
    source_a, surface_a = fig2a()
    path = os.path.join(ft.output_dir(), "FoldPhantomFig2a.vtp")
    writer = simple.XMLPolyDataWriter(FileName=path, Input=source_a)
    writer.DataMode = "Binary"
    writer.UpdatePipeline()
    reader = simple.XMLPolyDataReader(FileName=[path])
    back = servermanager.Fetch(reader)
    ft.check(back.GetNumberOfPoints() == surface_a.GetNumberOfPoints() and
             back.GetNumberOfCells() == surface_a.GetNumberOfCells(),
             "read back %d points, %d cells" % (back.GetNumberOfPoints(), back.GetNumberOfCells()))
    for name in ("FeatureId", "FeatureType", "Normals"):
        ft.check(np.array_equal(ft.point_array(back, name), ft.point_array(surface_a, name)),
                 "array %s survives the round trip" % name)
    ft.check(np.array_equal(ft.points(back), ft.points(surface_a)), "points survive the round trip")


@ft.section
def custom_partial_fold():
    """Custom: a partial fold and one polyp, through the repeatable properties."""
    custom = simple.FoldPhantom(Preset="Custom", SheetLength=60, SheetWidth=30, MeshSpacing=0.5)
    custom.Folds = [30, 14, 4, 0.5, 15]
    custom.Polyps = [10, 15, 3]
    surface, table = fetch_both(custom)
    ids = ft.point_array(surface, "FeatureId")
    pts = ft.points(surface)
    ft.check(table.GetNumberOfRows() == 3, "Custom feature table has 3 rows")
    ft.check_close(table_column(table, "Extent")[1], 0.5, 1e-12, "Custom fold extent")
    ft.check_close(pts[ids == 1, 2].max(), 4.0, 1e-9, "Custom fold crest height")
    ft.check(pts[ids == 1, 1].min() > 7.5 and pts[ids == 1, 1].max() < 22.5,
             "partial fold stays within its span y = 7.5 .. 22.5 mm")
    ft.check_close(pts[pts[:, 1] <= 7.5, 2].max(), 0.0, 0.0, "no height outside the partial fold's span")
    _, radius = fitted_sphere(pts[ids == 2])
    ft.check_close(radius, 3.0, 1e-6, "Custom polyp fitted radius")


@ft.section
def partial_fold_preset():
    """Partial Fold preset: Fig. 2d's fold over the middle third of the width (Extent 1/3)."""
    surface, table = fetch_both(simple.FoldPhantom(Preset="Partial Fold"))
    points, ids = ft.points(surface), ft.point_array(surface, "FeatureId")
    span = (40.0 / 3.0, 80.0 / 3.0)  # the middle third of the 40 mm width
    # Features table: the fold's extent and span centre, the polyps' placements.
    ft.check(table.GetNumberOfRows() == 4, "feature table has 4 rows (got %d)" % table.GetNumberOfRows())
    ft.check(list(table_column(table, "FeatureType")) == [0, 1, 2, 2], "table FeatureType column")
    ft.check_close(table_column(table, "Extent")[1], 1.0 / 3.0, 1e-12, "table fold extent")
    ft.check_close(table_column(table, "Y_mm")[1], 20.0, 1e-12, "table fold span centre y")
    ft.check(np.allclose(table_column(table, "X_mm"), [40, 50, 20, 45]) and
             np.allclose(table_column(table, "Y_mm")[2:], 20.0), "polyps on the flat wall (20, 20) and the fold's side (45, 20)")
    # The wall and the fold: on the tapered half-sine, the fold's labels within its span only.
    wall = ids <= 1
    expected = wall_height(points[wall, 0], [(FOLD_X0, FOLD_W, FOLD_H)], points[wall, 1], span)
    ft.check_close(np.abs(points[wall, 2] - expected).max(), 0.0, 1e-9, "largest distance of wall points from the tapered fold")
    fold_y = points[ids == 1, 1]
    ft.check(fold_y.min() > span[0] and fold_y.max() < span[1], "fold points lie within y = 13.3 .. 26.7 mm")
    # The side polyp: a sphere of radius 4 centred on the fold's rising side, h sin(pi / 4) up,
    # with fold-labelled wall around it.
    center, radius = fitted_sphere(points[ids == 3])
    ft.check_close(radius, POLYP_R, 1e-6, "side polyp fitted radius")
    ft.check_close(np.linalg.norm(center - [45.0, 20.0, FOLD_H * math.sqrt(0.5)]), 0.0, 1e-6,
                   "side polyp centre distance from the wall point")
    near = np.hypot(points[:, 0] - 45.0, points[:, 1] - 20.0) < POLYP_R + 1.0
    ft.check(((ids == 1) & near).sum() > 50, "%d fold points next to the side polyp" % ((ids == 1) & near).sum())


@ft.section
def bad_properties():
    """Bad properties: an error naming the problem, and empty outputs."""
    bad_cases = [
        ({"SheetLength": -80.0}, "sheet length (x) must be a positive"),
        ({"MeshSpacing": 0.0}, "mesh spacing must be a positive"),
        ({"MeshSpacing": 2.5}, "too coarse for polyp 1"),
        ({"Preset": "Custom", "Polyps": [78, 20, 4]}, "reaches outside the sheet"),
        ({"Preset": "Custom", "Folds": [0, 100, 5, 1, -1], "Polyps": []}, "wider"),
    ]
    for properties, fragment in bad_cases:
        bad = simple.FoldPhantom(**properties)
        ft.expect_error(bad, fragment)
        with ft.CapturedMessages():
            features = servermanager.Fetch(bad, idx=1)
        ft.check(features.GetNumberOfRows() == 0, "feature table is empty after the error")
        simple.Delete(bad)


ft.run_sections()
