"""The Fold Metrics filter in pvbatch: curvature and feature measures on the paper phantoms
against their nominal geometry, a sphere and a cylinder, invariance under rigid motion, the
percent changes of a before/after pair, the polyps' intrinsic measures against their exact
caps, the selection workflow (vtkInsidedness, any integer
array), automatic detection, the maximum curvature over the points interior on both surfaces, a
polyp the sheet's cut divides measured whole, a fold's height as a percentile of its column crests, progress and abort, and a clear error with empty outputs for each
kind of bad input."""
import math

import numpy as np

import foldremoval_testing as ft

simple = ft.load_plugin()
from paraview import servermanager

CURVATURE_ARRAYS = ("MeanCurvature", "GaussianCurvature", "MaxPrincipalCurvature", "MinPrincipalCurvature",
                    "ShapeIndex", "Curvedness", "HeightAboveBase")
MEASURES = (("Height", "mm"), ("MaxCurvature", "per_mm"), ("SupportedMaxCurvature", "per_mm"), ("WidthAlongAxis", "mm"), ("WidthAcrossAxis", "mm"),
            ("Diameter", "mm"))
# The polyps' measures on themselves (NaN for folds), with their exact values on a hemisphere of radius r.
POLYP_MEASURES = (("RimPlaneWidth", "mm"), ("RimDiameter", "mm"), ("RimPlaneHeight", "mm"), ("GeodesicDiameter", "mm"),
                  ("PolypArea", "mm2"))
HEMISPHERE = {"RimPlaneWidth": lambda r: 2 * r, "RimDiameter": lambda r: 2 * r, "RimPlaneHeight": lambda r: r,
              "GeodesicDiameter": lambda r: math.pi * r, "PolypArea": lambda r: 2 * math.pi * r * r}
ALL_MEASURES = MEASURES + POLYP_MEASURES
SPHERE_R = 10.0
CYLINDER_R = 5.0


def measure_columns(table):
    return [name for name in table if name.endswith(("_mm", "_per_mm", "_mm2", "_percent"))]


def same(a, b):
    """Equal arrays, NaN where the other has NaN (the folds' polyp measures)."""
    return np.array_equal(a, b, equal_nan=True)


def relative(value, expected):
    return abs(value / expected - 1.0)


def abort_midway(o, e):
    if o.GetProgress() > 0.2:
        o.SetAbortExecute(1)


def expect_failure(proxy, fragment):
    """An error naming the problem, and an empty feature table too."""
    ft.expect_error(proxy, fragment)
    with ft.CapturedMessages():
        proxy.UpdatePipeline()
        rows = servermanager.Fetch(proxy, idx=1).GetNumberOfRows()
    ft.check(rows == 0, "feature table is empty after the error")
    simple.Delete(proxy)


@ft.shared
def measured_phantom(preset, curvature_radius):
    """A paper preset of the Fold Phantom and its Fold Metrics: (phantom, metrics, table)."""
    phantom = ft.updated(simple.FoldPhantom(Preset=preset))
    metrics = simple.FoldMetrics(Input=phantom, CurvatureRadius=curvature_radius)
    return phantom, metrics, ft.feature_table(metrics, 1)


def paper_fig_2a():
    """Fig. 2a measured with the filter's default curvature radius."""
    return measured_phantom("Paper Fig. 2a", 1.5)


@ft.shared
def sphere_source():
    return simple.Sphere(Radius=SPHERE_R, ThetaResolution=120, PhiResolution=120)


@ft.shared
def cylinder_plane():
    """The plane that the cylinder of radius CYLINDER_R is rolled from (300 degrees of it)."""
    return simple.Plane(Origin=[0, -10, 0], Point1=[CYLINDER_R * 5 * math.pi / 3, -10, 0], Point2=[0, 10, 0],
                        XResolution=105, YResolution=80)


@ft.shared
def stretched_phantom():
    """Fig. 2a with x stretched by 1.2 and z flattened to 0.3."""
    stretched = simple.Transform(Input=paper_fig_2a()[0])
    stretched.Transform.Scale = [1.2, 1.0, 0.3]
    return stretched


@ft.shared
def before_after_pair():
    """Fold Metrics of the stretched phantom against Fig. 2a: (proxy, table)."""
    pair = simple.FoldMetrics(Input=stretched_phantom(), Reference=paper_fig_2a()[0])
    return pair, ft.feature_table(pair, 1)


def check_phantom(preset, curvature_radius):
    phantom, metrics, table = measured_phantom(preset, curvature_radius)
    spacing = phantom.MeshSpacing
    nominal = ft.feature_table(phantom, 1)
    surface = servermanager.Fetch(metrics)
    print("%s, curvature radius %g mm:" % (preset, curvature_radius))
    for name, values in table.items():
        print("  %-26s %s" % (name, np.array2string(values, precision=5)))

    ft.check(list(table["FeatureId"]) == [1, 2, 3] and list(table["FeatureType"]) == [1, 2, 2],
             "%s: one row per feature: the fold and two polyps" % preset)
    ft.check(not any(name.startswith(("HeightBefore", "HeightChange")) for name in table),
             "without a Reference the table has only the After columns")
    ft.check(sorted(measure_columns(table)) == sorted(m + "After_" + u for m, u in ALL_MEASURES),
             "After columns with units in their names")
    ft.check(all(np.isnan(table[m + "After_" + u][0]) for m, u in POLYP_MEASURES),
             "the polyp measures of the fold are NaN")
    for name in CURVATURE_ARRAYS:
        ft.check(len(ft.point_array(surface, name)) == surface.GetNumberOfPoints(), "point array %s" % name)
    ft.check(np.array_equal(ft.point_array(surface, "FeatureId"),
                            ft.point_array(servermanager.Fetch(phantom), "FeatureId")),
             "the input's arrays pass through")

    row = {fid: k for k, fid in enumerate(table["FeatureId"])}
    fold = row[1]
    crest = nominal["CrestCurvature_per_mm"][1]
    ft.check(relative(table["MaxCurvatureAfter_per_mm"][fold], crest) <= 0.03,
             "%s fold crest curvature %.5f vs h (pi/w)^2 = %.5f /mm (rel. error %.4f, limit 0.03)"
             % (preset, table["MaxCurvatureAfter_per_mm"][fold], crest,
                relative(table["MaxCurvatureAfter_per_mm"][fold], crest)))
    ft.check(relative(table["HeightAfter_mm"][fold], nominal["Height_mm"][1]) <= 0.01,
             "%s fold height %.5f vs %.5f mm (limit 1 %%)"
             % (preset, table["HeightAfter_mm"][fold], nominal["Height_mm"][1]))
    ft.check_close(table["WidthAlongAxisAfter_mm"][fold], nominal["Width_mm"][1], 2 * spacing,
                   "%s fold width along x" % preset)
    ft.check_close(table["WidthAcrossAxisAfter_mm"][fold], phantom.SheetWidth, 1e-9, "%s fold width across x" % preset)
    heights = ft.point_array(surface, "HeightAboveBase")
    ids = ft.point_array(surface, "FeatureId")
    ft.check_close(heights[ids == 1].max(), table["HeightAfter_mm"][fold], 1e-12,
                   "largest HeightAboveBase on the fold equals its table height")
    ft.check(np.all(heights[ids == 0] == 0.0), "HeightAboveBase is 0 on the wall")
    for polyp in (2, 3):
        r, k = row[polyp], nominal["Radius_mm"][polyp]
        ft.check_close(table["DiameterAfter_mm"][r], 2 * k, spacing,
                       "%s polyp %d diameter (within one mesh spacing %.2f mm)" % (preset, polyp, spacing))
        error = relative(table["MaxCurvatureAfter_per_mm"][r], 1.0 / k)
        ft.check(error <= 0.03, "%s polyp %d cap curvature %.5f vs 1/r = %.5f /mm (rel. error %.4f, limit 0.03)"
                 % (preset, polyp, table["MaxCurvatureAfter_per_mm"][r], 1.0 / k, error))
        supported = table["SupportedMaxCurvatureAfter_per_mm"][r]
        ft.check(relative(supported, 1.0 / k) <= 0.03 and supported <= table["MaxCurvatureAfter_per_mm"][r],
                 "%s polyp %d supported maximum curvature %.5f vs 1/r = %.5f /mm (limit 0.03; at most the maximum)"
                 % (preset, polyp, supported, 1.0 / k))
        ft.check(relative(table["HeightAfter_mm"][r], k) <= 0.02,
                 "%s polyp %d height %.4f vs r = %.4f mm (limit 2 %%)" % (preset, polyp, table["HeightAfter_mm"][r], k))
    return phantom, metrics, table


@ft.section
def paper_phantoms():
    """The paper phantoms against their own nominal feature tables."""
    phantom, metrics, table_a = check_phantom("Paper Fig. 2a", 1.5)  # the filter's default radius
    check_phantom("Paper Fig. 2d", 1.0)
    ft.check(float(metrics.CurvatureRadius) == 1.5 and list(metrics.StretchAxis) == [1, 0, 0]
             and float(metrics.BaseRingWidth) == 2 and int(metrics.FitDegree) == 3,
             "XML defaults: curvature radius 1.5 mm, stretch axis 1 0 0, ring 2 mm, degree 3")


@ft.section
def sphere_and_cylinder():
    """Sphere and cylinder: curvature only."""
    sphere = sphere_source()
    sphere_metrics = simple.FoldMetrics(Input=sphere, FeatureSource="Curvature Only")
    sphere_metrics.UpdatePipeline()
    surface = servermanager.Fetch(sphere_metrics)
    for name in ("MeanCurvature", "MaxPrincipalCurvature", "MinPrincipalCurvature"):
        error = np.abs(ft.point_array(surface, name) * SPHERE_R - 1.0).max()
        ft.check(error <= 0.02, "sphere r = %g mm, %d points: worst rel. error of %s against 1/r: %.5f (limit 0.02)"
                 % (SPHERE_R, surface.GetNumberOfPoints(), name, error))
    ft.check(np.abs(ft.point_array(surface, "ShapeIndex") - 1.0).max() < 1e-3, "sphere shape index is +1 (cap)")
    ft.check(ft.feature_table(sphere_metrics, 1)["FeatureId"].size == 0, "Curvature Only gives an empty feature table")

    # With its defaults on a surface without labels: the curvature, and a message saying so.
    defaults = simple.FoldMetrics(Input=sphere)
    with ft.CapturedMessages() as messages:
        defaults.UpdatePipeline()
    ft.check("ERROR" not in messages.text and "no FeatureId point array" in messages.text,
             "defaults on an unlabelled sphere: no error, a message that no labels were found")
    unlabelled = servermanager.Fetch(defaults)
    ft.check(np.allclose(ft.point_array(unlabelled, "MeanCurvature"), ft.point_array(surface, "MeanCurvature")),
             "defaults on an unlabelled sphere compute its curvature (as Curvature Only)")
    ft.check(ft.feature_table(defaults, 1)["FeatureId"].size == 0, "and an empty feature table")

    plane = cylinder_plane()
    flat = ft.updated(simple.Triangulate(Input=plane))
    cylinder = simple.Calculator(Input=flat, CoordinateResults=1,
                                 Function="%g*cos(coordsX/%g)*iHat+%g*sin(coordsX/%g)*jHat+coordsY*kHat"
                                 % ((CYLINDER_R,) * 4))
    cylinder_metrics = simple.FoldMetrics(Input=cylinder, FeatureSource="Curvature Only")
    cylinder_metrics.UpdatePipeline()
    surface = servermanager.Fetch(cylinder_metrics)
    uv = ft.points(servermanager.Fetch(flat))
    # Away from the border by more than the curvature radius (the open cylinder's 300 degrees).
    interior = (uv[:, 0] > 3) & (uv[:, 0] < uv[:, 0].max() - 3) & (np.abs(uv[:, 1]) < 7)
    k1 = np.abs(ft.point_array(surface, "MaxPrincipalCurvature"))[interior]
    k2 = np.abs(ft.point_array(surface, "MinPrincipalCurvature"))[interior]
    big, small = np.maximum(k1, k2), np.minimum(k1, k2)
    ft.check(np.abs(big * CYLINDER_R - 1.0).max() <= 0.02,
             "cylinder r = %g mm, %d interior points: worst rel. error of the principal curvature 1/r: %.5f (limit 0.02)"
             % (CYLINDER_R, interior.sum(), np.abs(big * CYLINDER_R - 1.0).max()))
    ft.check(small.max() * CYLINDER_R <= 0.02,
             "cylinder: largest |other principal curvature| x r = %.5f (expected 0, limit 0.02)"
             % (small.max() * CYLINDER_R))


@ft.section
def rigid_motion():
    """Rigid motion: every number of the table unchanged."""
    phantom, _, table_a = paper_fig_2a()
    moved = simple.Transform(Input=phantom)
    moved.Transform.Rotate = [20.0, 30.0, 40.0]
    moved.Transform.Translate = [5.0, -3.0, 7.0]
    moved.UpdatePipeline()
    before_points, after_points = ft.points(servermanager.Fetch(phantom)), ft.points(servermanager.Fetch(moved))
    affine = np.linalg.lstsq(np.hstack([before_points, np.ones((len(before_points), 1))]), after_points, rcond=None)[0]
    rotation = affine[:3].T
    ft.check(np.abs(rotation.T @ rotation - np.eye(3)).max() < 1e-9, "Transform is a rigid motion")
    moved_metrics = simple.FoldMetrics(Input=moved, StretchAxis=[float(c) for c in rotation @ np.array([1.0, 0.0, 0.0])])
    table_moved = ft.feature_table(moved_metrics, 1)
    ft.check(all(np.array_equal(np.isnan(table_moved[c]), np.isnan(table_a[c])) for c in measure_columns(table_a)),
             "NaN in the same places after the motion")
    worst = max(np.nanmax(np.abs(table_moved[c] - table_a[c]) / np.maximum(np.abs(table_a[c]), 1e-12))
                for c in measure_columns(table_a))
    ft.check(worst < 1e-8,
             "rotated by (20, 30, 40) degrees and translated: worst rel. change of a table number %.2e" % worst)
    ft.check(np.array_equal(table_moved["FeatureId"], table_a["FeatureId"]) and
             np.array_equal(table_moved["NumberOfPoints"], table_a["NumberOfPoints"]), "same features after the motion")


@ft.section
def before_after():
    """Before / after: x stretched by 1.2, z flattened to 0.3."""
    phantom, _, table_a = paper_fig_2a()
    stretched = stretched_phantom()
    pair, table = before_after_pair()
    print("before/after pair:")
    for name, values in table.items():
        print("  %-28s %s" % (name, np.array2string(values, precision=4)))
    ft.check(sorted(measure_columns(table)) ==
             sorted(m + s for m, u in ALL_MEASURES for s in ("Before_" + u, "After_" + u, "Change_percent")),
             "with a Reference: Before, After and Change columns of every measure")
    row = {fid: k for k, fid in enumerate(table["FeatureId"])}
    fold, flat_polyp = row[1], row[2]
    for m, u in ALL_MEASURES:
        # The supported maximum's edges need both ends counted, on both surfaces with a
        # Reference: the stretched surface's interior drops a few of the cap's edges (0.2562 ->
        # 0.2561 /mm on the polyp), where the maximum's own point is still counted.
        rtol = 1e-3 if m == "SupportedMaxCurvature" else 1e-12
        ft.check(np.allclose(table[m + "Before_" + u], table_a[m + "After_" + u], rtol=rtol, atol=0, equal_nan=True),
                 "%s before equals the Reference measured alone (relative tolerance %g)" % (m, rtol))
        ft.check(np.allclose(table[m + "Change_percent"],
                             100 * (table[m + "After_" + u] - table[m + "Before_" + u]) / np.abs(table[m + "Before_" + u]),
                             rtol=1e-12, equal_nan=True), "%s change = 100 (after - before) / |before|" % m)
    expected_curvature_change = 100 * (0.3 / 1.2 ** 2 - 1)  # h (pi / w)^2
    ft.check_close(table["HeightChange_percent"][fold], -70.0, 0.1, "fold height change %")
    ft.check_close(table["MaxCurvatureChange_percent"][fold], expected_curvature_change, 1.0,
                   "fold crest curvature change % (0.3 / 1.2^2 - 1)")
    ft.check_close(table["WidthAlongAxisChange_percent"][fold], 20.0, 1e-6, "fold width-along change %")
    ft.check_close(table["WidthAcrossAxisChange_percent"][fold], 0.0, 1e-6, "fold width-across change %")
    ft.check_close(table["HeightChange_percent"][flat_polyp], -70.0, 0.1, "flat-wall polyp height change %")
    ft.check_close(table["WidthAlongAxisChange_percent"][flat_polyp], 20.0, 1e-6, "polyp width-along change %")
    ft.check_close(table["WidthAcrossAxisChange_percent"][flat_polyp], 0.0, 1e-6, "polyp width-across change %")
    # The flat polyp's rim stays in a plane z = const: its rim-plane measures scale as the axes do.
    ft.check_close(table["RimPlaneWidthChange_percent"][flat_polyp], 20.0, 1e-6, "polyp rim-plane width change %")
    ft.check_close(table["RimPlaneHeightChange_percent"][flat_polyp], -70.0, 1e-6, "polyp rim-plane height change %")
    ft.check_close(table["RimDiameterChange_percent"][flat_polyp], 100 * (math.sqrt((1.2 ** 2 + 1) / 2) - 1), 1e-6,
                   "round rim's mean diameter change %: sqrt((1.2^2 + 1) / 2)")
    stretched_alone = ft.feature_table(simple.FoldMetrics(Input=stretched), 1)
    ft.check(all(same(table[m + "After_" + u], stretched_alone[m + "After_" + u]) for m, u in ALL_MEASURES),
             "after columns equal the Input measured alone")
    # Labels only on the Reference: they are read from there.
    bare = simple.PassArrays(Input=stretched, PointDataArrays=[])
    bare_pair = ft.feature_table(simple.FoldMetrics(Input=bare, Reference=phantom), 1)
    ft.check(all(same(bare_pair[c], table[c]) for c in table),
             "an Input without label arrays takes them from the Reference")


def exact_cap(wall, centre, r, meridians=3600, steps=200):
    """The polyp measures of the part of the sphere (centre, r) above the wall z = wall(x, y):
    the rim by bisection along meridians uniform in azimuth about z (as the phantom's rim
    vertices are), the cap's area, height and geodesic distances on the sphere itself."""
    phi = 2 * math.pi * np.arange(meridians) / meridians

    def on_sphere(theta, phi):
        return centre + r * np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)], axis=-1)

    lo, hi = np.zeros(meridians), np.full(meridians, math.pi)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        p = on_sphere(mid, phi)
        above = p[:, 2] > wall(p[:, 0], p[:, 1])
        lo, hi = np.where(above, mid, lo), np.where(above, hi, mid)
    rim = on_sphere(lo, phi)
    offsets = rim - rim.mean(axis=0)
    normal = np.linalg.eigh(offsets.T @ offsets)[1][:, 0]
    normal *= np.sign(normal[2])
    in_plane = offsets - np.outer(offsets @ normal, normal)
    along = np.array([1.0, 0.0, 0.0]) - normal[0] * normal
    cap = on_sphere(lo[:, None] * np.linspace(0, 1, steps + 1)[None, :], phi[:, None]) @ (along / np.linalg.norm(along))
    return {"RimPlaneWidth": cap.max() - cap.min(),
            "RimDiameter": 2 * math.sqrt((in_plane ** 2).sum(axis=1).mean()),
            "RimPlaneHeight": r + (centre - rim.mean(axis=0)) @ normal,
            "GeodesicDiameter": 2 * r * np.arccos(np.clip((rim - centre) @ normal / r, -1, 1)).mean(),
            "PolypArea": 2 * math.pi * r * r * (1 - np.cos(lo)).mean(),
            "Apex": centre + r * normal}


@ft.section
def intrinsic_polyp_measures():
    """Polyps measured on themselves: Fig. 2d against itself and rotated, against the exact caps."""
    phantom = ft.updated(simple.FoldPhantom(Preset="Paper Fig. 2d"))
    nominal = ft.feature_table(phantom, 1)
    table = ft.feature_table(simple.FoldMetrics(Input=phantom, Reference=phantom), 1)
    print("Fig. 2d against itself:")
    for m, u in POLYP_MEASURES:
        print("  %-24s %s" % (m + "After_" + u, np.array2string(table[m + "After_" + u], precision=5)))
    ft.check(list(table["FeatureType"]) == [1, 2, 2], "Fig. 2d: a fold and two polyps")
    ft.check(all(np.isnan(table[m + c][0]) for m, u in POLYP_MEASURES for c in ("After_" + u, "Change_percent")),
             "the fold's polyp measures and their changes are NaN")
    ft.check(all(np.all(table[m + "Change_percent"][1:] == 0.0) for m, _ in POLYP_MEASURES),
             "measured against itself every polyp measure changes by 0 %")

    # The exact caps: a sphere centred on the wall shows more than its upper half where the
    # wall curves away from it, as on the fold's side.
    x0, w, h = nominal["X_mm"][1] - nominal["Width_mm"][1] / 2, nominal["Width_mm"][1], nominal["Height_mm"][1]

    def wall(x, y):
        return np.where((x >= x0) & (x <= x0 + w), h * np.sin(np.pi * (x - x0) / w), 0.0)

    for row, where in ((1, "on the flat wall"), (2, "on the fold's side")):
        r = nominal["Radius_mm"][row + 1]
        cx, cy = nominal["X_mm"][row + 1], nominal["Y_mm"][row + 1]
        exact = exact_cap(wall, np.array([cx, cy, float(wall(np.array(cx), np.array(cy)))]), r)
        for m, u in POLYP_MEASURES:
            value = table[m + "After_" + u][row]
            ft.check(relative(value, exact[m]) <= 0.01,
                     "polyp %s (r = %g mm): %s %.4f vs exact %.4f %s (hemisphere %.4f; rel. error %.4f, limit 0.01)"
                     % (where, r, m, value, exact[m], u, HEMISPHERE[m](r), relative(value, exact[m])))
        points, ids = ft.points(servermanager.Fetch(phantom)), ft.point_array(servermanager.Fetch(phantom), "FeatureId")
        apex = int(table["ApexPointId"][row])
        ft.check(ids[apex] == table["FeatureId"][row] and np.linalg.norm(points[apex] - exact["Apex"]) < 0.3,
                 "polyp %s: ApexPointId %d is its point %.3f mm from the exact tip (farthest from its rim plane)"
                 % (where, apex, np.linalg.norm(points[apex] - exact["Apex"])))
    ft.check(table["ApexPointId"][0] == -1, "the fold has no apex (ApexPointId -1)")
    side = 2
    ft.check(relative(table["RimPlaneWidthAfter_mm"][side], 8.0) <= 0.005,
             "the side polyp is 2r = 8 mm wide in its rim plane (%.4f mm)" % table["RimPlaneWidthAfter_mm"][side])

    # Rotated (and moved) by a Transform filter, the stretch axis with it: the same values.
    moved = simple.Transform(Input=phantom)
    moved.Transform.Rotate = [35.0, -20.0, 60.0]
    moved.Transform.Translate = [-4.0, 9.0, 2.5]
    before_points, after_points = ft.points(servermanager.Fetch(phantom)), ft.points(ft.fetch(moved))
    affine = np.linalg.lstsq(np.hstack([before_points, np.ones((len(before_points), 1))]), after_points, rcond=None)[0]
    axis = affine[:3].T @ np.array([1.0, 0.0, 0.0])
    moved_table = ft.feature_table(simple.FoldMetrics(Input=moved, Reference=moved,
                                                      StretchAxis=[float(c) for c in axis]), 1)
    worst = max(np.nanmax(np.abs(moved_table[m + "After_" + u] - table[m + "After_" + u]) / table[m + "After_" + u])
                for m, u in POLYP_MEASURES)
    ft.check(all(np.array_equal(np.isnan(moved_table[c]), np.isnan(table[c])) for c in measure_columns(table)),
             "rotated: NaN in the same places (the fold's polyp measures)")
    ft.check(worst < 1e-8, "rotated by (35, -20, 60) degrees and moved: worst rel. change of a polyp measure %.2e"
             % worst)
    ft.check(all(np.all(moved_table[m + "Change_percent"][1:] == 0.0) for m, _ in POLYP_MEASURES),
             "rotated, against itself: every polyp measure changes by 0 %")
    ft.check(np.array_equal(moved_table["ApexPointId"], table["ApexPointId"]),
             "rotated: the same apex points (%s)" % table["ApexPointId"])


@ft.section
def selection_workflow():
    """Selection workflow."""
    phantom, _, table_a = paper_fig_2a()
    ids = ft.point_array(servermanager.Fetch(phantom), "FeatureId")
    selected = np.flatnonzero(ids == 2)
    selection = servermanager.sources.IDSelectionSource(
        FieldType="POINT", IDs=[int(v) for i in selected for v in (0, i)])
    extracted = simple.ExtractSelection(Input=phantom, Selection=selection, PreserveTopology=1)
    inside = ft.point_array(servermanager.Fetch(ft.updated(extracted)), "vtkInsidedness")
    ft.check(inside.dtype == np.int8 and inside.sum() == len(selected),
             "Extract Selection with Preserve Topology marks the %d selected points in vtkInsidedness" % len(selected))
    reference_row = {m + "After_" + u: table_a[m + "After_" + u][1] for m, u in ALL_MEASURES}
    for label, source, array in (("vtkInsidedness of a selection", extracted, "vtkInsidedness"),
                                 ("a Calculator's Int 0/1 array", None, "OnePolyp")):
        if source is None:  # 1 on feature 2 only: id (id - 1) (3 - id) / 2 is 0, 0, 1, 0 for ids 0..3
            source = simple.Calculator(Input=phantom, ResultArrayType="Int", ResultArrayName=array,
                                       Function="FeatureId*(FeatureId-1)*(3-FeatureId)/2")
        selection_metrics = simple.FoldMetrics(Input=source, FeatureSource="Label Array Only",
                                               LabelArray=["POINTS", array], DefaultFeatureType="Polyp")
        table = ft.feature_table(selection_metrics, 1)
        ft.check(list(table["FeatureId"]) == [1] and list(table["FeatureType"]) == [2],
                 "%s: one polyp feature" % label)
        ft.check(all(abs(table[c][0] - v) <= 1e-12 * abs(v) for c, v in reference_row.items()),
                 "%s: the polyp's numbers equal its labelled measurement (diameter %.4f mm)"
                 % (label, table["DiameterAfter_mm"][0]))


@ft.section
def automatic_detection():
    """Automatic detection by shape index (Sheet Detection off; the sheet detector is tested in
    TestFeatureDetection.py)."""
    phantom = paper_fig_2a()[0]
    stretched = stretched_phantom()
    detection = simple.FoldMetrics(Input=phantom, FeatureSource="Automatic Detection", FoldDilation=5.0,
                                   SheetDetection=0)
    table = ft.feature_table(detection, 1)
    surface = servermanager.Fetch(detection)
    found_ids, found_types = ft.point_array(surface, "DetectedFeatureId"), ft.point_array(surface, "DetectedFeatureType")
    types = ft.point_array(surface, "FeatureType")
    ft.check(list(table["FeatureType"]) == [1, 2, 2], "detection finds the fold and both polyps (types %s)"
             % list(table["FeatureType"]))
    ft.check(np.all(types[found_types == 2] == 2), "every detected polyp point lies on a polyp")
    for r in np.flatnonzero(table["FeatureType"] == 2):
        ft.check(relative(table["MaxCurvatureAfter_per_mm"][r], 0.25) <= 0.03,
                 "detected polyp %d cap curvature %.5f vs 1/r = 0.25 /mm" % (table["FeatureId"][r],
                                                                            table["MaxCurvatureAfter_per_mm"][r]))
    # With a Reference the features are detected on it: here the flattened surface is the Input.
    detection_pair = simple.FoldMetrics(Input=stretched, Reference=phantom, FeatureSource="Automatic Detection",
                                        FoldDilation=5.0, SheetDetection=0)
    detection_pair.UpdatePipeline()
    on_input = simple.FoldMetrics(Input=stretched, FeatureSource="Automatic Detection", FoldDilation=5.0,
                                  SheetDetection=0)
    on_input.UpdatePipeline()
    ft.check(np.array_equal(ft.point_array(servermanager.Fetch(detection_pair), "DetectedFeatureId"), found_ids) and
             not np.array_equal(ft.point_array(servermanager.Fetch(on_input), "DetectedFeatureId"), found_ids),
             "with a Reference the detection runs on the Reference (the flattened Input alone gives other labels)")


@ft.section
def progress_and_abort():
    """Progress and abort."""
    pair = before_after_pair()[0]
    algorithm = pair.GetClientSideObject()
    progress = []
    observer = algorithm.AddObserver("ProgressEvent", lambda o, e: progress.append(o.GetProgress()))
    pair.CurvatureRadius = 1.4
    pair.UpdatePipeline()
    algorithm.RemoveObserver(observer)
    ft.check(len(progress) >= 4 and progress[-1] == 1.0 and np.all(np.diff(progress) >= 0),
             "progress rises monotonically to 1 over %d reports" % len(progress))


    observer = algorithm.AddObserver("ProgressEvent", abort_midway)
    pair.CurvatureRadius = 1.3
    pair.UpdatePipeline()
    algorithm.RemoveObserver(observer)
    ft.check(servermanager.Fetch(pair, idx=1).GetNumberOfRows() == 0 and servermanager.Fetch(pair).GetNumberOfPoints() == 0,
             "an abort during the curvature fits leaves empty outputs")
    algorithm.SetAbortExecute(0)
    pair.CurvatureRadius = 1.5
    ft.check(ft.feature_table(pair, 1)["FeatureId"].size == 3, "the next update after an abort runs normally")


@ft.section
def fold_height_percentile():
    """A fold's height is the 90th percentile of its column crests along the fold: a few columns
    that stand up (here the fold's points within 0.5 mm of the sheet's edge, left at their full
    height by the stretch) do not decide it; Fold Height Percentile 100 gives the highest point."""
    raised = simple.ProgrammableFilter(Input=stretched_phantom(), Script="""
import numpy as np
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.util.numpy_support import numpy_to_vtk
output.ShallowCopy(inputs[0].VTKObject)
p = np.array(inputs[0].Points)
up = (np.asarray(inputs[0].PointData["FeatureType"]) == 1) & (p[:, 1] > p[:, 1].max() - 0.5)
p[up, 2] /= 0.3
points = vtkPoints()
points.SetData(numpy_to_vtk(p, deep=1))
output.SetPoints(points)
""")
    raised.UpdatePipeline()
    phantom = paper_fig_2a()[0]
    default = simple.FoldMetrics(Input=raised, Reference=phantom)
    ft.check(float(default.FoldHeightPercentile) == 90.0, "XML default: Fold Height Percentile 90")
    robust = ft.feature_table(default, 1)
    highest = ft.feature_table(simple.FoldMetrics(Input=raised, Reference=phantom, FoldHeightPercentile=100), 1)
    plain = before_after_pair()[1]
    fold = list(robust["FeatureId"]).index(1)
    print("fold height change: %.3f %% (90th percentile of the column crests), %.3f %% (highest point), "
          "%.3f %% without the raised edge" % (robust["HeightChange_percent"][fold],
                                               highest["HeightChange_percent"][fold], plain["HeightChange_percent"][fold]))
    ft.check_close(robust["HeightChange_percent"][fold], plain["HeightChange_percent"][fold], 0.1,
                   "the raised edge leaves the fold's height change (%)")
    ft.check(highest["HeightChange_percent"][fold] > -10.0,
             "by its highest point the fold hangs on the raised edge (%.1f %%)" % highest["HeightChange_percent"][fold])
    polyps = robust["FeatureType"] == 2
    ft.check(np.array_equal(robust["HeightAfter_mm"][polyps], highest["HeightAfter_mm"][polyps]),
             "polyps keep their highest point")


def grid_sheet(xs, ys, z, ids, types, original=None):
    """A triangulated grid (x along the rows, y across) as a PVTrivialProducer with FeatureId and
    FeatureType, and OriginalCoordinates when given (one row per point)."""
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkPolyData
    from vtkmodules.util.numpy_support import numpy_to_vtk
    nx, ny = len(xs), len(ys)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    P = np.column_stack([X.ravel(), Y.ravel(), z.ravel()])
    points = vtkPoints()
    points.SetData(numpy_to_vtk(np.ascontiguousarray(P), deep=True))
    cells = vtkCellArray()
    for i in range(nx - 1):
        for j in range(ny - 1):
            a, b, c, d = i * ny + j, (i + 1) * ny + j, (i + 1) * ny + j + 1, i * ny + j + 1
            for tri in ((a, b, c), (a, c, d)):
                cells.InsertNextCell(3, tri)
    sheet = vtkPolyData()
    sheet.SetPoints(points)
    sheet.SetPolys(cells)
    for name, values in (("FeatureId", ids), ("FeatureType", types)):
        array = numpy_to_vtk(np.ascontiguousarray(values.ravel().astype(np.int32)), deep=True)
        array.SetName(name)
        sheet.GetPointData().AddArray(array)
    if original is not None:
        array = numpy_to_vtk(np.ascontiguousarray(original), deep=True)
        array.SetName("OriginalCoordinates")
        sheet.GetPointData().AddArray(array)
    producer = simple.PVTrivialProducer()
    producer.GetClientSideObject().SetOutput(sheet)
    producer.UpdatePipeline()
    return producer


@ft.section
def interior_on_both_surfaces():
    """The maximum curvature comes from the points interior on both surfaces: a point that only
    the stretch moved away from the wall must not count on the stretched surface alone."""
    # x: 1 mm, but 0.45 mm between 2.1 and 5.25 mm, so the point S at x = 3 mm has the wall
    # (x >= 4.35 mm) 1.35 mm away but 3 edge hops (more than the radius's 2 hops of the 1 mm
    # median edge): interior by hops, not by distance. A spike at S (0.3 mm) makes its curvature
    # the polyp label's largest.
    xs = np.concatenate([np.arange(-9.0, 2.0, 1.0), np.arange(2.1, 5.3, 0.45), np.arange(6.25, 14.0, 1.0)])
    ys = np.arange(-9.0, 9.5, 1.0)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    polyp = (X <= 3.95) & (X >= -6.0) & (np.abs(Y) <= 6.0)
    spike = np.isclose(X, 3.0) & np.isclose(Y, 0.0)
    ft.check(spike.sum() == 1, "one spike point")
    z = np.where(spike, 0.3, 0.0)
    ids, types = polyp.astype(int), 2 * polyp.astype(int)
    before = grid_sheet(xs, ys, z, ids, types)
    # The stretched sheet: the wall beyond the polyp moved 0.5 mm along x, in its own plane.
    moved = np.where(X > 3.95, X + 0.5, X)
    after = grid_sheet(np.unique(moved[:, 0]), ys, z, ids, types)
    metrics = simple.FoldMetrics(Input=after, Reference=before, CurvatureRadius=1.5)
    table = ft.feature_table(metrics, 1)
    alone = [ft.feature_table(simple.FoldMetrics(Input=s, CurvatureRadius=1.5), 1)["MaxCurvatureAfter_per_mm"][0]
             for s in (before, after)]
    b, a = table["MaxCurvatureBefore_per_mm"][0], table["MaxCurvatureAfter_per_mm"][0]
    print("polyp maximum curvature: before %.5f, after %.5f /mm; each surface on its own: %.5f, %.5f /mm"
          % (b, a, alone[0], alone[1]))
    ft.check(alone[1] > 1.2 * alone[0], "on its own the stretched surface counts the spike point (%.4f against %.4f)"
             % (alone[1], alone[0]))
    # The polyp's points did not move; only the vertex areas and normals of its points next to the
    # moved wall changed, which the fits of its points within the radius weigh.
    ft.check(abs(table["MaxCurvatureChange_percent"][0]) <= 2.0,
             "with the Reference the spike point, next to the wall before the stretch, does not count: the "
             "polyp, whose points did not move, keeps its maximum curvature (%.5f -> %.5f /mm, %+.2f %%; measured "
             "apart, %+.1f %%)" % (b, a, table["MaxCurvatureChange_percent"][0], 100 * (alone[1] / alone[0] - 1)))


def cut_sheet(yc, original_components=3, h=0.5, r=4.0, length=20.0, width=20.0):
    """A sheet cut open as Colon Flatten cuts a tube: its last row (y = width) holds the second copies
    of its first row's points, with the same OriginalCoordinates; a hemispherical polyp of radius r at
    (10, yc), periodic across the cut."""
    xs, ys = np.arange(0.0, length + h / 2, h), np.arange(0.0, width + h / 2, h)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    dy = np.abs(Y - yc) % width
    dy = np.minimum(dy, width - dy)
    d2 = (X - 10.0) ** 2 + dy ** 2
    z = np.where(d2 < r * r, np.sqrt(np.maximum(r * r - d2, 0.0)), 0.0)
    polyp = (np.sqrt(d2) <= r + h / 2).astype(int)
    angle = np.where(np.isclose(Y, width), 0.0, 2 * math.pi * Y / width)
    original = np.column_stack([X.ravel(), np.cos(angle).ravel(), np.sin(angle).ravel()])[:, :original_components]
    return grid_sheet(xs, ys, z, polyp, 2 * polyp, np.ascontiguousarray(original))


@ft.section
def cut_edges_joined():
    """A polyp that a sheet's cut divides is measured whole with Join Cut Edges, as the same polyp in the
    sheet's middle; without (the default), its two pieces' rims lie far apart."""
    across, middle = cut_sheet(0.0), cut_sheet(10.0)
    joined = ft.feature_table(simple.FoldMetrics(Input=across, CurvatureRadius=1.0, JoinCutEdges=1), 1)
    apart = ft.feature_table(simple.FoldMetrics(Input=across, CurvatureRadius=1.0), 1)
    whole = ft.feature_table(simple.FoldMetrics(Input=middle, CurvatureRadius=1.0, JoinCutEdges=1), 1)
    for name in ("RimDiameterAfter_mm", "GeodesicDiameterAfter_mm", "PolypAreaAfter_mm2", "WidthAcrossAxisAfter_mm"):
        print("  %-26s joined %.4f, apart %.4f, in the middle %.4f" % (name, joined[name][0], apart[name][0],
                                                                     whole[name][0]))
        ft.check(abs(joined[name][0] - whole[name][0]) <= 1e-6 * whole[name][0],
                 "%s across the cut, joined, is the middle polyp's" % name)
    ft.check(joined["MeasuredAcrossCut"][0] == 1 and apart["MeasuredAcrossCut"][0] == 0
             and whole["MeasuredAcrossCut"][0] == 0, "MeasuredAcrossCut says which polyp was rolled across the cut")
    ft.check(apart["RimDiameterAfter_mm"][0] > 12.0, "apart, the two pieces' rims are far apart (%.2f mm)"
             % apart["RimDiameterAfter_mm"][0])
    ft.check(abs(joined["RimDiameterAfter_mm"][0] - 8.0) <= 0.2, "the rim's diameter is the polyp's 8 mm")
    expect_failure(simple.FoldMetrics(Input=cut_sheet(0.0, original_components=2), JoinCutEdges=1),
                   "OriginalCoordinates must hold 3 numbers per point")
    with ft.CapturedMessages():
        off = simple.FoldMetrics(Input=cut_sheet(0.0, original_components=2), JoinCutEdges=0)
        rows = ft.feature_table(off, 1)["FeatureId"]
    ft.check(len(rows) == 1, "with Join Cut Edges off the array is not read")


@ft.section
def bad_input():
    """Bad input: an error naming the problem, empty outputs."""
    phantom = paper_fig_2a()[0]
    sphere, plane = sphere_source(), cylinder_plane()
    coarse = ft.updated(simple.FoldPhantom(MeshSpacing=0.5))
    expect_failure(simple.FoldMetrics(Input=phantom, Reference=coarse), "same points in the same order")
    expect_failure(simple.FoldMetrics(Input=sphere, LabelArray=["POINTS", "Labels"]), "'Labels' is not a point array")
    as_float = ft.updated(simple.Calculator(Input=phantom, Function="FeatureId*1.0", ResultArrayName="FloatIds"))
    expect_failure(simple.FoldMetrics(Input=as_float, LabelArray=["POINTS", "FloatIds"]), "values, not integers")
    expect_failure(simple.FoldMetrics(Input=as_float, TypeArray=["POINTS", "FloatIds"]), "type array 'FloatIds'")
    two_points = servermanager.sources.IDSelectionSource(FieldType="POINT", IDs=[0, 100, 0, 101])
    tiny = ft.updated(simple.ExtractSelection(Input=phantom, Selection=two_points, PreserveTopology=1))
    expect_failure(simple.FoldMetrics(Input=tiny, FeatureSource="Label Array Only",
                                      LabelArray=["POINTS", "vtkInsidedness"]),
                   "has only 2 points")
    expect_failure(simple.FoldMetrics(Input=ft.updated(plane), FeatureSource="Curvature Only"), "apply Triangulate")
    strips = ft.updated(simple.TriangleStrips(Input=sphere))
    expect_failure(simple.FoldMetrics(Input=strips, FeatureSource="Curvature Only"), "triangle strips")
    empty = ft.updated(simple.Slice(Input=sphere))
    empty.SliceType.Origin = [100.0, 0.0, 0.0]
    expect_failure(simple.FoldMetrics(Input=empty, FeatureSource="Curvature Only"), "surface is empty")
    expect_failure(simple.FoldMetrics(Input=phantom, StretchAxis=[0, 0, 1]), "perpendicular to the surface")


ft.run_sections()
print("FoldMetrics test passed")
