"""Colon Flatten on the Colon CT Phantom's lumen surface (default noise), with the phantom's
true centerline and with the one Colon Centerline computes ("Test (small)" and "Sharp bend"):
every vertex maps once, a clean cut (no triangle spans the sheet), the sheet's coordinates and
arrays, labels copied (never interpolated), no fold-over (flipped triangles only on the rim of
polyps, whose flanks overhang as seen from the centerline; none at all without polyps, also
in the sharp bend), full-ring folds as ridges across the whole width at the right x, polyps at
the right (x, y) with their true diameter, cut angle, reference radius, a centerline without
frames, an analytic cylinder, and an error with an empty output for each kind of bad input.
Those checks see the whole sheet (Trim Ends off); then Trim Ends, on by default: the range with
the full circumference less Trim Margin, whole triangles with every array (as a Threshold on
ArcLength and Extract Surface), straight ends and its errors; and the plain chain of the
plugin's filters in their defaults gives the main job's sheet and metrics."""
import builtins
import math
import os
from types import SimpleNamespace

import numpy as np

import foldremoval_testing as ft

simple = ft.load_plugin()
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402
from vtkmodules.vtkCommonCore import vtkCommand  # noqa: E402

TWO_PI = 2.0 * math.pi
INTEGER_TYPES = (2, 3, 4, 5, 6, 7, 8, 9, 12, 15, 16, 17)


def field(data, name):
    array = data.GetFieldData().GetArray(name)
    if array is None:
        ft.fail("field data %r missing" % name)
    values = vtk_to_numpy(array)
    return values[0] if array.GetNumberOfComponents() == 1 else dict(
        (array.GetComponentName(c), values[0][c]) for c in range(array.GetNumberOfComponents()))


def signed_xy_areas(P, T):
    a, b, c = P[T[:, 0]], P[T[:, 1]], P[T[:, 2]]
    return 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (c[:, 0] - a[:, 0]) * (b[:, 1] - a[:, 1]))


def flatten(surface, centerline, **properties):
    """Colon Flatten's (proxy, sheet); the whole sheet (Trim Ends off) unless told otherwise,
    since check_sheet finds every input vertex in it."""
    properties.setdefault("TrimEnds", 0)
    proxy = simple.ColonFlatten(Input=surface, Centerline=centerline, **properties)
    return proxy, ft.fetch(proxy)


def check_sheet(surface_data, sheet, what, automatic_radius=True):
    """Every vertex once, a clean cut, the sheet's coordinates, the carried arrays. Returns
    the triangles and the sheet's signed (x, y) areas."""
    nv = surface_data.GetNumberOfPoints()
    P, O = ft.points(sheet).astype(float), ft.point_array(sheet, "OriginalCoordinates")
    T = ft.triangles(sheet, what)
    cut, duplicated = int(field(sheet, "CutVertices")), int(field(sheet, "DuplicatedVertices"))
    R, W = field(sheet, "ReferenceRadius"), field(sheet, "SheetWidth")
    # Vertices within 0.05 edge of the cut are snapped onto it: about 0.1 of the ~100 edges around.
    ft.check(len(P) == nv + 2 * cut + duplicated and duplicated <= 0.003 * nv,
             "%s: %d sheet points = %d input + 2 x %d cut vertices + %d on the cut"
             % (what, len(P), nv, cut, duplicated, ))
    ft.check(np.array_equal(O[:nv], ft.points(surface_data).astype(float)),
             "%s: OriginalCoordinates of the first %d points equal the input points" % (what, nv))
    # Each input vertex once: the extra points are the cut vertices, in pairs at y = 0 and
    # y = W with the same original position, none of them an input vertex; and input
    # vertices lying exactly on the cut (DuplicatedVertices), whose second copy is at y = W.
    extra = np.round(O[nv:], 9)
    originals = {tuple(p): i for i, p in enumerate(np.round(O[:nv], 9))}
    copies = np.array([tuple(p) in originals for p in extra], bool)
    keys, counts = np.unique(extra[~copies], axis=0, return_counts=True)
    twins = [originals[tuple(p)] for p in extra[copies]]
    ft.check(len(keys) == cut and np.all(counts == 2) and len(twins) == duplicated
             and len(set(twins)) == len(twins) and np.all(P[nv:][copies, 1] == W)
             and np.all(P[twins, 1] == 0.0),
             "%s: every input vertex appears once (%d on the cut twice, at y = 0 and W); the %d cut "
             "vertices twice each" % (what, duplicated, cut))
    ft.check(np.all(np.isin(P[nv:, 1], [0.0, W])), "%s: cut vertices lie on the sheet's two long edges" % what)
    ft.check(np.bincount(T.ravel(), minlength=len(P)).min() > 0, "%s: every sheet point is used" % what)
    # Clean cut: no triangle spans the width; the long edges run the whole length.
    span = np.ptp(P[T][:, :, 1], axis=1)
    ft.check(span.max() < 0.1 * W, "%s: no triangle spans the sheet (widest %.2f mm of %.2f mm)" % (what, span.max(), W))
    ft.check(P[:, 1].min() >= 0.0 and P[:, 1].max() <= W + 1e-9, "%s: 0 <= y <= W = %.3f mm" % (what, W))
    edges = np.sort(np.concatenate([T[:, [0, 1]], T[:, [1, 2]], T[:, [2, 0]]]), axis=1)
    edges, uses = np.unique(edges, axis=0, return_counts=True)
    boundary = edges[uses == 1]
    for y, name in ((0.0, "y = 0"), (W, "y = W")):
        on = boundary[(P[boundary[:, 0], 1] == y) & (P[boundary[:, 1], 1] == y)]
        degree = np.bincount(on.ravel())
        covered = np.abs(P[on[:, 0], 0] - P[on[:, 1], 0]).sum()
        extent = np.ptp(P[np.unique(on), 0])
        # (The open ends lie in the volume's faces, which the S-curve crosses obliquely, so
        # the ends of the sheet are not straight across: x there depends on y.)
        ft.check((degree == 1).sum() == 2 and degree.max() == 2 and extent > 0.8 * np.ptp(P[:, 0])
                 and covered <= 1.02 * extent,
                 "%s: the long edge at %s is one chain of boundary edges from end to end (%.2f mm of %.2f)"
                 % (what, name, extent, np.ptp(P[:, 0])))
    # Coordinates: x = s, y = phi R, z = R - rho.
    s, phi, rho = (ft.point_array(sheet, name) for name in ("ArcLength", "Angle", "Radius"))
    ft.check(np.abs(P[:, 0] - s).max() < 1e-9 and np.abs(P[:, 1] - phi * R).max() < 1e-9
             and np.abs(P[:, 2] - (R - rho)).max() < 1e-9 and abs(W - TWO_PI * R) < 1e-9,
             "%s: x = ArcLength, y = Angle x R_ref, z = R_ref - Radius, W = 2 pi R_ref (R_ref %.3f mm)" % (what, R))
    # Carried arrays: labels stay integers with the input's values, copied at the input
    # vertices; values (HU) are interpolated on the cut.
    for name in ("FeatureId", "FeatureType"):
        array = sheet.GetPointData().GetArray(name)
        ft.check(array is not None and array.GetDataType() in INTEGER_TYPES,
                 "%s: %s arrives as an integer array" % (what, name))
        labels, source = vtk_to_numpy(array), ft.point_array(surface_data, name)
        ft.check(np.array_equal(labels[:nv], source) and set(np.unique(labels[nv:])) <= set(np.unique(source)),
                 "%s: %s copied at every vertex (cut vertices take an end's label)" % (what, name))
    hu = sheet.GetPointData().GetArray("HU")
    ft.check(hu is not None and hu.GetDataType() in (10, 11)
             and np.array_equal(vtk_to_numpy(hu)[:nv], ft.point_array(surface_data, "HU")),
             "%s: HU carried (floating point)" % what)
    normals = sheet.GetPointData().GetArray("Normals")
    ft.check(normals is not None and sheet.GetPointData().GetNormals() is None,
             "%s: the 3-D Normals travel as an ordinary array, not as the sheet's normals" % what)
    area, edge = field(sheet, "AreaRatio"), field(sheet, "EdgeLengthRatio")
    print("%s: %d points, %d triangles, %d cut; area ratio median %.3f (p5 %.3f, p95 %.3f, max %.2f); "
          "edge ratio median %.3f (p5 %.3f, p95 %.3f, max %.2f)"
          % (what, len(P), len(T), int(field(sheet, "CutTriangles")), area["Median"], area["Percentile5"],
             area["Percentile95"], area["Maximum"], edge["Median"], edge["Percentile5"], edge["Percentile95"],
             edge["Maximum"]))
    if automatic_radius:  # the wall, at about R_ref, is laid out nearly without stretching
        ft.check(abs(area["Median"] - 1.0) < 0.1 and abs(edge["Median"] - 1.0) < 0.05,
                 "%s: median area ratio %.3f and edge length ratio %.3f near 1" % (what, area["Median"], edge["Median"]))
    return T, signed_xy_areas(P, T)


def check_orientation(sheet, T, xy_area, what, polyps=True):
    """Fold-over (the map reverses a triangle: the sheet normal against the surface normal
    carried through the map's Jacobian, or the centerline's normal planes crossing) must not
    happen anywhere, with the true or the computed centerline. Overhang (a faithful image
    that is not a height field over (x, y): (x, y) orientation against the sheet's) is
    allowed only on the polyps, balls centred on the wall whose rims curve back over their
    base; without polyps there is none. A needle triangle may turn over between the chords of
    its curved image (an inverted sliver, not a fold of the map): at most one in 10^4."""
    folded, overhangs = int(field(sheet, "FoldedTriangles")), int(field(sheet, "OverhangingTriangles"))
    slivers = int(field(sheet, "InvertedSlivers"))
    flags = {name: vtk_to_numpy(sheet.GetCellData().GetArray(name)) for name in ("FoldedOver", "Overhang")}
    ft.check(folded == 0 and int(flags["FoldedOver"].sum()) == 0,
             "%s: no triangle folds over (FoldedTriangles %d; %d inverted slivers of %d triangles)"
             % (what, folded, slivers, len(T)))
    ft.check(slivers <= max(1, int(1e-4 * len(T))), "%s: %d inverted slivers (at most 1 in 10^4)" % (what, slivers))
    overhanging = xy_area * np.sign(xy_area.sum()) < 0
    ft.check(overhangs == int(overhanging.sum()) == int(flags["Overhang"].sum())
             and np.array_equal(flags["Overhang"].astype(bool), overhanging),
             "%s: OverhangingTriangles %d and the Overhang cell array are the triangles with the wrong "
             "(x, y) orientation" % (what, overhangs))
    on_polyp = (ft.point_array(sheet, "FeatureType")[T] == 2).any(axis=1)
    elsewhere = int((overhanging & ~on_polyp).sum())
    ft.check(elsewhere == 0, "%s: %d overhanging triangles on the polyps' rims, %d on the wall and the folds"
             % (what, int((overhanging & on_polyp).sum()), elsewhere))
    if not polyps:
        ft.check(overhangs == 0, "%s: no overhang without polyps (%d)" % (what, overhangs))
    ft.check(int(field(sheet, "DegenerateTriangles")) == 0, "%s: no degenerate sheet triangle" % what)
    return overhangs


def curvature_vector_at(line, s0):
    """A centerline's point at arc length s0 and its curvature vector dT/ds (1/mm) there,
    from its tangents over +-2 mm."""
    s, P, T = ft.point_array(line, "ArcLength"), ft.points(line), ft.point_array(line, "Tangent")
    a, b, c = (int(np.argmin(np.abs(s - v))) for v in (s0 - 2.0, s0 + 2.0, s0))
    return P[c], (T[b] - T[a]) / (s[b] - s[a])


def curvature_at(line, s0):
    """Curvature (1/mm) of a centerline at arc length s0, from its tangents over +-2 mm."""
    s, T = ft.point_array(line, "ArcLength"), ft.point_array(line, "Tangent")
    a, b = np.argmin(np.abs(s - (s0 - 2.0))), np.argmin(np.abs(s - (s0 + 2.0)))
    return math.acos(min(1.0, float(np.dot(T[a], T[b])))) / (s[b] - s[a])


def check_features(sheet, table, cut_angle, what, x_tol, y_tol, true_line):
    """Folds as ridges at the right x; polyps at the right (x, y) with their diameter. The
    sheet's x is the centerline's arc length, so at distance rho from a centerline of
    curvature k a length along x is stretched by AxialStretch = 1 / (1 - k rho cos) (0.72 to
    1.1 for these polyps): the diameter in the sheet must be within 5 % plus that (5 % on a
    straight colon), and within 5 % once AxialStretch is undone about the polyp."""
    P = ft.points(sheet).astype(float)
    R, W = field(sheet, "ReferenceRadius"), field(sheet, "SheetWidth")
    fid, ftype = ft.point_array(sheet, "FeatureId"), ft.point_array(sheet, "FeatureType")
    not_polyp = ftype != 2
    results = {}
    for row in range(1, len(table["FeatureId"])):
        fid_row, s0, height = int(table["FeatureId"][row]), table["ArcLength_mm"][row], table["Height_mm"][row]
        if table["FeatureType"][row] == 1:
            # Ridge: in each of 24 strips across the width, the highest vertex near the fold's
            # arc length stands about the fold's height up, at the fold's x (where a polyp sits
            # on the fold, the strip's top is the polyp: its height counts, not its x).
            near = np.abs(P[:, 0] - s0) <= 0.5 * table["Width_mm"][row] + 2.0
            strip = np.minimum((P[near, 1] / W * 24).astype(int), 23)
            crest_x, crest_z, clear = [], [], []
            for b in range(24):
                inside = P[near][strip == b]
                top = inside[np.argmax(inside[:, 2])]
                crest_x.append(top[0])
                crest_z.append(top[2])
                clear.append(not (~not_polyp[near][strip == b]).any())
            crest_x, crest_z, clear = np.array(crest_x), np.array(crest_z), np.array(clear)
            wall = np.median(P[not_polyp & (np.abs(P[:, 0] - s0) > 0.5 * table["Width_mm"][row] + 3.0)
                               & (np.abs(P[:, 0] - s0) < 0.5 * table["Width_mm"][row] + 6.0), 2])
            raised = crest_z - wall > 0.6 * height
            offset = np.abs(crest_x - s0)[clear]
            if table["AngularExtent"][row] >= 1.0:
                ft.check(raised.all() and offset.max() <= x_tol,
                         "%s: full-ring fold %d is a ridge across the whole width at x = %.2f mm (crest "
                         "%.2f to %.2f mm high above the wall, at x within %.2f mm in %d strips)"
                         % (what, fid_row, s0, (crest_z - wall).min(), (crest_z - wall).max(),
                            offset.max(), len(offset)))
            else:
                ft.check(0.2 <= raised.mean() <= 0.5,
                         "%s: partial fold %d (%.2f of the circumference) raises %.2f of the width"
                         % (what, fid_row, table["AngularExtent"][row], raised.mean()))
        elif table["FeatureType"][row] == 2:
            # The sheet gives each vertex (s, phi, rho) = (x, y / R, R - z); in the local
            # frame (s, rho sin dphi, rho cos dphi) around the polyp the ball is a ball again
            # where the centerline's curvature times rho is small.
            Q = P[fid == fid_row].copy()
            y_true = ((table["Angle_rad"][row] - math.radians(cut_angle)) % TWO_PI) * R
            y_ref = Q[np.argmax(Q[:, 2]), 1]  # the apex; a polyp on the cut has y near 0 and W
            Q[:, 1] = (Q[:, 1] - y_ref + 0.5 * W) % W - 0.5 * W + y_ref
            dphi = (Q[:, 1] - y_ref) / R
            rho = R - Q[:, 2]
            centre, radius, used = ft.fitted_sphere(np.c_[Q[:, 0], rho * np.sin(dphi), rho * np.cos(dphi)])
            x_c = centre[0]
            y_c = (y_ref + R * math.atan2(centre[1], centre[2])) % W
            dy = (y_c - y_true + 0.5 * W) % W - 0.5 * W
            true_r = table["Radius_mm"][row]
            error = 100.0 * (radius - true_r) / true_r
            results[fid_row] = (x_c - s0, dy, error, int(table["Placement"][row]))
            ft.check(abs(x_c - s0) <= x_tol and abs(dy) <= y_tol,
                     "%s: polyp %d at the right (x, y) = (%.2f, %.2f) mm: off by %.2f, %.2f mm"
                     % (what, fid_row, s0, y_true, x_c - s0, dy))
            # x = arc length stretches lengths along x by AxialStretch, 1 / (1 - k . (P - C))
            # for the curvature vector k of the line at C: check it against the true line at
            # the polyp's centre (its base, on the wall), then undo it about the polyp to
            # measure the diameter as on the colon.
            stretch = ft.point_array(sheet, "AxialStretch")[fid == fid_row]
            s_ax = float(np.median(stretch))
            C, k = curvature_vector_at(true_line, s0)
            original = ft.point_array(sheet, "OriginalCoordinates")[fid == fid_row]
            predicted = 1.0 / (1.0 - (original - C) @ k)
            ft.check(np.median(np.abs(stretch - predicted)) <= 0.03,
                     "%s: polyp %d: AxialStretch %.3f (median), %.3f from the true line's curvature (median "
                     "difference %.3f)" % (what, fid_row, s_ax, np.median(predicted),
                                           np.median(np.abs(stretch - predicted))))
            x0 = float(np.median(Q[:, 0]))
            _, corrected, used_c = ft.fitted_sphere(np.c_[x0 + (Q[:, 0] - x0) / stretch, rho * np.sin(dphi),
                                                       rho * np.cos(dphi)])
            corrected_error = 100.0 * (corrected - true_r) / true_r
            results[fid_row] += (corrected_error, s_ax)
            # In the sheet's own coordinates the ball becomes an ellipsoid stretched by s_ax
            # along x (a bent tube cannot be laid flat without distortion); the fitted sphere
            # lies between its axes.
            bound = 5.0 + 100.0 * abs(s_ax - 1.0)
            ft.check(abs(error) <= bound and used >= 30,
                     "%s: polyp %d (placement %d) diameter in the sheet %.3f mm vs %.3f: %+.2f %% (limit %.1f %%, "
                     "%d vertices)" % (what, fid_row, int(table["Placement"][row]), 2 * radius, 2 * true_r, error,
                                       bound, used))
            ft.check(abs(corrected_error) <= 5.0 and used_c >= 30,
                     "%s: polyp %d (placement %d) diameter with AxialStretch undone %.3f mm vs %.3f: %+.2f %% "
                     "(limit 5 %%, %d vertices)" % (what, fid_row, int(table["Placement"][row]), 2 * corrected,
                                                    2 * true_r, corrected_error, used_c))
    return results


@ft.shared
def test_preset_sheets():
    """The Test preset, its true centerline (port and data), feature table and lumen surface."""
    test = ft.colon_ct_phantom()
    truth = simple.OutputPort(test, 1)
    true_data = ft.fetch(test, 1)
    table = ft.feature_table(test, 2)
    surface = simple.ColonLumenSurface(Input=test, Scalars=["POINTS", "HU"])
    return SimpleNamespace(test=test, truth=truth, true_data=true_data, table=table, surface=surface,
                           surface_data=ft.fetch(surface))


@ft.shared
def true_sheet():
    """The Test preset's lumen surface flattened along its true centerline: (proxy, sheet)."""
    t = test_preset_sheets()
    return flatten(t.surface, t.truth)


@ft.shared
def cylinder_axis():
    """A straight centerline along y through the origin, 80 mm long."""
    return simple.Line(Point1=[0.0, -40.0, 0.0], Point2=[0.0, 40.0, 0.0], Resolution=80)


def restore_builtins():
    """Running a Programmable Filter binds numpy_interface's max, min, ... in __main__ in place of
    the builtins; this puts the builtins back."""
    for name in ("abs", "all", "any", "max", "min", "round", "sum"):
        globals()[name] = getattr(builtins, name)


@ft.section
def test_preset():
    """The Test preset, its lumen surface and both centerlines."""
    t = test_preset_sheets()
    test, true_data, table, surface, surface_data = t.test, t.true_data, t.table, t.surface, t.surface_data
    true_normal0 = ft.point_array(true_data, "Normal")[0].tolist()
    # The computed centerline's first Normal is the true one, so angles compare directly.
    computed = simple.ColonCenterline(Input=test, Scalars=["POINTS", "HU"], InitialNormal=true_normal0)

    proxy, sheet = true_sheet()
    ft.check(proxy.CutAngle == 0.0 and proxy.UseReferenceRadius == 0 and proxy.ReferenceRadius == 10.0,
             "defaults: cut angle 0 deg, automatic reference radius (10 mm when set)")
    T, xy = check_sheet(surface_data, sheet, "Test, true centerline")
    check_orientation(sheet, T, xy, "Test, true centerline")
    check_features(sheet, table, 0.0, "Test, true centerline", 1.0, 1.0, true_data)
    _, computed_sheet = flatten(surface, computed)
    T_c, xy_c = check_sheet(surface_data, computed_sheet, "Test, computed centerline")
    check_features(computed_sheet, table, 0.0, "Test, computed centerline", 1.5, 1.5, true_data)
    check_orientation(computed_sheet, T_c, xy_c, "Test, computed centerline")


@ft.section
def sharp_bend_and_no_polyps():
    """The Sharp bend preset (bend radius twice the lumen radius) and both presets without polyps:
    no fold-over at all."""
    bend = ft.colon_ct_phantom(Preset=2)
    bend_surface = simple.ColonLumenSurface(Input=bend, Scalars=["POINTS", "HU"])
    bend_data = ft.fetch(bend_surface)
    bend_line = simple.ColonCenterline(Input=bend, Scalars=["POINTS", "HU"],
                                       InitialNormal=ft.point_array(ft.fetch(bend, 1), "Normal")[0].tolist())
    for name, line in (("true", simple.OutputPort(bend, 1)), ("computed", bend_line)):
        _, bend_sheet = flatten(bend_surface, line)
        what = "Sharp bend, %s centerline" % name
        T_b, xy_b = check_sheet(bend_data, bend_sheet, what)
        check_orientation(bend_sheet, T_b, xy_b, what)
        check_features(bend_sheet, ft.feature_table(bend, 2), 0.0, what, 1.5, 1.5, ft.fetch(bend, 1))

    # A kink in the centerline where it bends (a 0.6 mm bump, sigma 1.5 mm, towards the bend's
    # centre, as a computed centerline's tangent can turn sharply at a fold or polyp), without
    # frames so that Colon Flatten makes them from the kinked points: its normal planes would
    # cross inside the lumen; the filter tilts them and nothing folds over.
    kinked = simple.ProgrammableFilter(Input=simple.OutputPort(bend, 1), OutputDataSetType="vtkPolyData", Script="""
import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy, numpy_to_vtk
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import vtkCellArray
source = inputs[0].VTKObject
P = vtk_to_numpy(source.GetPoints().GetData()).astype(float)
T = vtk_to_numpy(source.GetPointData().GetArray("Tangent")).astype(float)
s = vtk_to_numpy(source.GetPointData().GetArray("ArcLength")).astype(float)
k = np.gradient(T, s, axis=0)
bending = np.flatnonzero(np.linalg.norm(k, axis=1) > 0.02)
middle = s[bending[len(bending) // 2]]
towards = k / np.maximum(np.linalg.norm(k, axis=1), 1e-12)[:, None]
P += (0.6 * np.exp(-0.5 * ((s - middle) / 1.5) ** 2))[:, None] * towards
points = vtkPoints()
points.SetData(numpy_to_vtk(P, deep=1))
line = vtkCellArray()
line.InsertNextCell(len(P))
for i in range(len(P)):
    line.InsertCellPoint(i)
output.SetPoints(points)
output.SetLines(line)
""")
    _, kinked_sheet = flatten(bend_surface, kinked)
    restore_builtins()
    T_k, xy_k = check_sheet(bend_data, kinked_sheet, "Sharp bend, kinked centerline")
    ft.check(field(kinked_sheet, "SweepRatio") > 1.0 and field(kinked_sheet, "SweepRatioUsed") <= 0.8 + 1e-12
             and int(field(kinked_sheet, "RegularisedCenterlineSamples")) > 0,
             "Sharp bend, kinked centerline: its planes would cross inside the lumen (sweep ratio %.2f); %d of them "
             "tilted by up to %.1f deg (sweep ratio %.2f)"
             % (field(kinked_sheet, "SweepRatio"), int(field(kinked_sheet, "RegularisedCenterlineSamples")),
                field(kinked_sheet, "MaximumPlaneTilt"), field(kinked_sheet, "SweepRatioUsed")))
    check_orientation(kinked_sheet, T_k, xy_k, "Sharp bend, kinked centerline")

    for name, geometry in (("Test", {}), ("Sharp bend", dict(Dimensions=[128, 64, 112], PathShape=2))):
        plain = ft.colon_ct_phantom(Preset=3, PolypRadius=0.0, **geometry)
        plain_surface = simple.ColonLumenSurface(Input=plain, Scalars=["POINTS", "HU"])
        lines = [("true", simple.OutputPort(plain, 1))]
        if name == "Sharp bend":
            lines.append(("computed", simple.ColonCenterline(Input=plain, Scalars=["POINTS", "HU"])))
        for line_name, line in lines:
            _, plain_sheet = flatten(plain_surface, line)
            what = "%s without polyps, %s centerline" % (name, line_name)
            T_p, xy_p = check_sheet(ft.fetch(plain_surface), plain_sheet, what)
            check_orientation(plain_sheet, T_p, xy_p, what, polyps=False)

    # A straight colon: there the sheet is laid out without stretching along x, and every polyp
    # (on the wall, on a fold's crest, on a fold's side) keeps its diameter within 5 %.
    straight = ft.colon_ct_phantom(Preset=3, PathShape=0)
    straight_surface = simple.ColonLumenSurface(Input=straight, Scalars=["POINTS", "HU"])
    straight_truth = ft.fetch(straight, 1)
    straight_line = simple.ColonCenterline(Input=straight, Scalars=["POINTS", "HU"],
                                           InitialNormal=ft.point_array(straight_truth, "Normal")[0].tolist())
    ft.check(max(curvature_at(straight_truth, s0) for s0 in (20.0, 50.0, 80.0)) < 1e-6, "the Straight path is straight")
    for name, line in (("true", simple.OutputPort(straight, 1)), ("computed", straight_line)):
        _, straight_sheet = flatten(straight_surface, line)
        what = "Straight, %s centerline" % name
        T_s, xy_s = check_sheet(ft.fetch(straight_surface), straight_sheet, what)
        check_orientation(straight_sheet, T_s, xy_s, what)
        check_features(straight_sheet, ft.feature_table(straight, 2), 0.0, what, 1.0, 1.0, straight_truth)


@ft.section
def cut_angle_radius_no_frames():
    """Cut angle, reference radius, a centerline without frames or arc length."""
    t = test_preset_sheets()
    surface, surface_data, truth, table, true_data = t.surface, t.surface_data, t.truth, t.table, t.true_data
    sheet = true_sheet()[1]
    nv = surface_data.GetNumberOfPoints()
    phi0 = ft.point_array(sheet, "Angle")[:nv]
    _, turned = flatten(surface, truth, CutAngle=90.0)
    check_sheet(surface_data, turned, "cut angle 90")
    phi90 = ft.point_array(turned, "Angle")[:nv]
    expected = (phi0 - math.pi / 2) % TWO_PI
    away = np.abs(((phi90 - expected) + math.pi) % TWO_PI - math.pi)
    # Vertices within 0.05 edge of either cut are snapped onto it (angle 0): not turned exactly.
    snapped = (phi0 == 0.0) | (phi90 == 0.0)
    ft.check(away[~snapped].max() < 1e-9 and snapped.sum() < 0.005 * nv,
             "cut angle 90 deg: every angle turns by 90 deg (max error %.2g rad; %d vertices snapped onto a cut)"
             % (away[~snapped].max(), snapped.sum()))
    check_features(turned, table, 90.0, "cut angle 90", 1.0, 1.0, true_data)

    _, fixed = flatten(surface, truth, UseReferenceRadius=1, ReferenceRadius=12.0)
    check_sheet(surface_data, fixed, "reference radius 12", automatic_radius=False)
    ft.check(field(fixed, "ReferenceRadius") == 12.0 and abs(field(fixed, "SheetWidth") - TWO_PI * 12.0) < 1e-9
             and np.allclose(ft.point_array(fixed, "Radius")[:nv], ft.point_array(sheet, "Radius")[:nv]),
             "ReferenceRadius 12 mm: the sheet is 2 pi 12 mm wide, the input points' radii unchanged")

    bare = simple.ProgrammableFilter(Input=truth, Script="""
output.CopyStructure(inputs[0].VTKObject)
""")
    bare_line = ft.fetch(bare)
    ft.check(bare_line.GetPointData().GetNumberOfArrays() == 0, "a centerline stripped of its arrays")
    _, bare_sheet = flatten(surface, bare)
    check_sheet(surface_data, bare_sheet, "no frames, no ArcLength")
    dx = np.abs(ft.point_array(bare_sheet, "ArcLength")[:nv] - ft.point_array(sheet, "ArcLength")[:nv]).max()
    drho = np.abs(ft.point_array(bare_sheet, "Radius")[:nv] - ft.point_array(sheet, "Radius")[:nv]).max()
    shift = (ft.point_array(bare_sheet, "Angle")[:nv] - phi0 + math.pi) % TWO_PI - math.pi
    ft.check(dx < 0.05 and drho < 0.05 and np.degrees(shift.std()) < 0.5,
             "without frames (recomputed) and ArcLength (chord length): x within %.3f mm, rho within %.3f mm, "
             "angles shifted by a constant %.1f deg (spread %.3f deg)"
             % (dx, drho, np.degrees(np.median(shift)), np.degrees(shift.std())))


@ft.section
def analytic_cylinder():
    """An analytic cylinder of radius 10 mm around a straight centerline: an isometry."""
    cylinder = simple.Triangulate(Input=simple.Cylinder(Resolution=96, Height=60.0, Radius=10.0, Capping=0))
    cylinder_data = ft.fetch(simple.Clean(Input=cylinder))
    axis = cylinder_axis()
    _, cyl_sheet = flatten(simple.Clean(Input=cylinder), axis)
    C = ft.points(cyl_sheet)
    area, edge = field(cyl_sheet, "AreaRatio"), field(cyl_sheet, "EdgeLengthRatio")
    # (The cylinder source's points are single precision.)
    ft.check(abs(field(cyl_sheet, "ReferenceRadius") - 10.0) < 1e-5 and np.abs(C[:, 2]).max() < 1e-5
             and int(field(cyl_sheet, "FoldedTriangles")) == 0 and int(field(cyl_sheet, "OverhangingTriangles")) == 0,
             "cylinder: R_ref = 10 mm, every vertex at z = 0, no flipped triangle")
    ft.check(abs(np.ptp(C[:, 0]) - 60.0) < 1e-5 and abs(C[:, 0].min() - 10.0) < 1e-5,
             "cylinder: x spans its 60 mm from arc length 10 to 70 mm")
    ft.check(0.99 < area["Minimum"] and area["Maximum"] < 1.01 and 0.99 < edge["Minimum"] and edge["Maximum"] < 1.01,
             "cylinder: area ratios %.4f to %.4f, edge length ratios %.4f to %.4f (the chords of a 96-gon)"
             % (area["Minimum"], area["Maximum"], edge["Minimum"], edge["Maximum"]))


@ft.section
def progress_reports():
    """Progress."""
    t = test_preset_sheets()
    surface, truth = t.surface, t.truth
    watched = simple.ColonFlatten(Input=surface, Centerline=truth, CutAngle=10.0)
    progress = []
    watched.GetClientSideObject().AddObserver(vtkCommand.ProgressEvent,
                                              lambda caller, event: progress.append(caller.GetProgress()))
    watched.UpdatePipeline()
    ft.check(len(progress) >= 3 and bool(np.all(np.diff(progress) >= 0)) and progress[-1] == 1.0,
             "progress is reported (%d events, monotone, ending at 1)" % len(progress))


@ft.section
def bad_input():
    """Bad input: an error naming the problem, an empty output, no crash."""
    t = test_preset_sheets()
    test, surface, truth = t.test, t.surface, t.truth
    axis = cylinder_axis()
    one_point = simple.ProgrammableFilter(Input=truth, OutputDataSetType="vtkPolyData", Script="""
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import vtkCellArray
points = vtkPoints()
points.InsertNextPoint(inputs[0].VTKObject.GetPoint(0))
line = vtkCellArray()
line.InsertNextCell(1)
line.InsertCellPoint(0)
output.SetPoints(points)
output.SetLines(line)
""")
    ft.expect_error(simple.ColonFlatten(Input=surface, Centerline=one_point), "at least two")
    far = simple.Transform(Input=truth)
    far.Transform.Translate = [100.0, 0.0, 0.0]
    ft.expect_error(simple.ColonFlatten(Input=surface, Centerline=far), "not a tube around the centerline")
    centre = ft.points(ft.fetch(test, 1))[100].tolist()
    ft.expect_error(simple.ColonFlatten(Input=simple.Sphere(Center=centre, Radius=11.0, ThetaResolution=32,
                                                            PhiResolution=32), Centerline=truth), "closed")
    sheet_surface = simple.Triangulate(Input=simple.Plane(Origin=[0.0, 0.0, 0.0], Point1=[60.0, 0.0, 0.0],
                                                          Point2=[0.0, 0.0, 99.0], XResolution=30, YResolution=50))
    ft.expect_error(simple.ColonFlatten(Input=sheet_surface, Centerline=truth), "not a tube")
    quads = simple.Cylinder(Resolution=96, Height=60.0, Radius=10.0, Capping=0)
    ft.expect_error(simple.ColonFlatten(Input=quads, Centerline=axis), "apply Triangulate first")
    empty = simple.ProgrammableSource(OutputDataSetType="vtkPolyData", Script="")
    ft.expect_error(simple.ColonFlatten(Input=empty, Centerline=truth), "surface (Input) is empty")
    ft.expect_error(simple.ColonFlatten(Input=surface, Centerline=empty), "Centerline input is empty")
    two_lines = simple.AppendGeometry(Input=[simple.Line(Point1=[31.6, 26.5, 0], Point2=[31.6, 26.5, 40]),
                                             simple.Line(Point1=[31.6, 26.5, 60], Point2=[31.6, 26.5, 99])])
    ft.expect_error(simple.ColonFlatten(Input=surface, Centerline=two_lines), "separate polylines")
    repeated = simple.ProgrammableFilter(Input=truth, OutputDataSetType="vtkPolyData", Script="""
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import vtkCellArray
source = inputs[0].VTKObject
points = vtkPoints()
ids = []
for i in range(source.GetNumberOfPoints()):
    ids.append(points.InsertNextPoint(source.GetPoint(i)))
    if i == 10:
        ids.append(points.InsertNextPoint(source.GetPoint(i)))
line = vtkCellArray()
line.InsertNextCell(len(ids))
for i in ids:
    line.InsertCellPoint(i)
output.SetPoints(points)
output.SetLines(line)
""")
    ft.expect_error(simple.ColonFlatten(Input=surface, Centerline=repeated), "coincide")



def open_end_abscissae(sheet):
    """The x of a sheet's open-end points (on edges of one triangle, off the long edges y = 0
    and y = W), split at the middle of their x range: (first end, last end)."""
    P, T = ft.points(sheet).astype(float), ft.triangles(sheet, "open ends")
    edges = np.sort(np.concatenate([T[:, [0, 1]], T[:, [1, 2]], T[:, [2, 0]]]), axis=1)
    edges, uses = np.unique(edges, axis=0, return_counts=True)
    on = np.unique(edges[uses == 1])
    W = P[:, 1].max()
    tolerance = 1e-6 * max(W, 1.0)
    x = P[on[(P[on, 1] > tolerance) & (P[on, 1] < W - tolerance)], 0]
    middle = 0.5 * (x.min() + x.max())
    return x[x < middle], x[x >= middle]


def check_same_sheet(a, b, what):
    """Same points (exactly), triangles and point and cell arrays (names, types, values)."""
    ft.check(np.array_equal(ft.points(a), ft.points(b)) and np.array_equal(ft.triangles(a, what), ft.triangles(b, what)),
             "%s: the same %d points and %d triangles" % (what, a.GetNumberOfPoints(), a.GetNumberOfCells()))
    for kind in ("GetPointData", "GetCellData"):
        da, db = getattr(a, kind)(), getattr(b, kind)()
        names = [da.GetArrayName(i) for i in range(da.GetNumberOfArrays())]
        same = [db.GetArray(n) is not None and db.GetArray(n).GetDataType() == da.GetArray(n).GetDataType()
                and np.array_equal(vtk_to_numpy(da.GetArray(n)), vtk_to_numpy(db.GetArray(n))) for n in names]
        ft.check(all(same) and da.GetNumberOfArrays() == db.GetNumberOfArrays(),
                 "%s: the same %s %s" % (what, kind[3:], names))


@ft.section
def trim_ends():
    """Trim Ends (on by default) on the Test preset's lumen and Colon Centerline's centerline."""
    t = test_preset_sheets()
    centerline = simple.ColonCenterline(Input=t.test, Scalars=["POINTS", "HU"])
    proxy = simple.ColonFlatten(Input=t.surface, Centerline=centerline)
    ft.check(proxy.TrimEnds == 1 and proxy.TrimMargin == 1.0, "defaults: Trim Ends on, Trim Margin 1 mm")
    trimmed = ft.fetch(proxy)
    whole_proxy, whole = flatten(t.surface, centerline)
    # The range: from the first end's farthest point to the last end's nearest, less 1 mm each.
    first, last = open_end_abscissae(whole)
    a, b = first.max() + 1.0, last.min() - 1.0
    ft.check(field(trimmed, "TrimStart") == a and field(trimmed, "TrimEnd") == b,
             "TrimStart %.3f and TrimEnd %.3f mm: the full circumference from %.3f to %.3f mm, less 1 mm"
             % (field(trimmed, "TrimStart"), field(trimmed, "TrimEnd"), first.max(), last.min()))
    # Whole triangles inside [a, b], the points they use in order, every array with them.
    P, T, s = ft.points(whole), ft.triangles(whole, "whole sheet"), ft.point_array(whole, "ArcLength")
    keep = ((s[T] >= a) & (s[T] <= b)).all(axis=1)
    used = np.unique(T[keep])
    renumber = np.full(len(P), -1)
    renumber[used] = np.arange(len(used))
    ft.check(np.array_equal(ft.points(trimmed), P[used])
             and np.array_equal(ft.triangles(trimmed, "trimmed sheet"), renumber[T[keep]]),
             "the trimmed sheet is the %d of %d triangles with their corners in the range and their %d points"
             % (keep.sum(), len(T), len(used)))
    for kind, rows in (("GetPointData", used), ("GetCellData", np.flatnonzero(keep))):
        source, kept = getattr(whole, kind)(), getattr(trimmed, kind)()
        for i in range(source.GetNumberOfArrays()):
            name = source.GetArrayName(i)
            ft.check(kept.GetArray(name) is not None and kept.GetArray(name).GetDataType() == source.GetArray(i).GetDataType()
                     and np.array_equal(vtk_to_numpy(kept.GetArray(name)), vtk_to_numpy(source.GetArray(i))[rows]),
                     "%s %s kept with its type and values" % (kind[3:], name))
    threshold = simple.Threshold(Input=whole_proxy, Scalars=["POINTS", "ArcLength"], LowerThreshold=a,
                                 UpperThreshold=b, ThresholdMethod="Between", AllScalars=1)
    check_same_sheet(ft.fetch(simple.ExtractSurface(Input=threshold)), trimmed,
                     "Trim Ends vs Threshold (All Scalars) + Extract Surface")
    # The ends were ragged (the colon leaves the volume obliquely); now they are straight.
    new_first, new_last = open_end_abscissae(trimmed)
    ft.check(min(np.ptp(first), np.ptp(last)) > 3.0 and max(np.ptp(new_first), np.ptp(new_last)) < 1.5,
             "the ends' x spread %.2f and %.2f mm before the trim, %.2f and %.2f mm after"
             % (np.ptp(first), np.ptp(last), np.ptp(new_first), np.ptp(new_last)))
    wider = ft.fetch(simple.ColonFlatten(Input=t.surface, Centerline=centerline, TrimMargin=3.0))
    ft.check(field(wider, "TrimStart") == first.max() + 3.0 and field(wider, "TrimEnd") == last.min() - 3.0
             and wider.GetNumberOfCells() < trimmed.GetNumberOfCells(),
             "Trim Margin 3 mm: the range shrinks by 2 mm at each end (%d triangles)" % wider.GetNumberOfCells())
    # Errors: too little colon left; triangles longer than the range (a cylinder of two rings).
    cylinder = simple.Clean(Input=simple.Triangulate(Input=simple.Cylinder(Resolution=96, Height=60.0, Radius=10.0,
                                                                           Capping=0)))
    for bad, fragment in ((simple.ColonFlatten(Input=t.surface, Centerline=centerline, TrimMargin=44.0),
                           "less than 10 mm of the colon has its full circumference"),
                          (simple.ColonFlatten(Input=cylinder, Centerline=cylinder_axis()),
                           "no triangle of the sheet lies wholly")):
        text = ft.expect_error(bad, fragment)
        ft.check("turn Trim Ends off" in text, "the error names the fix: turn Trim Ends off")


@ft.section
def plain_chain_gives_the_main_jobs_sheet():
    """The plugin's filters chained by hand in their defaults (Colon CT Phantom, Test preset >
    Colon Lumen Surface > Colon Centerline > Colon Flatten > Quasistatic Stretch > Fold Metrics)
    give the main job's sheet and metrics."""
    from foldremoval_job import options, pipeline
    job = pipeline.run(options.parse_args(["--plugin", os.environ["FOLDREMOVAL_PLUGIN"]]))
    ct = ft.colon_ct_phantom(Preset="Test (small)")
    lumen = simple.ColonLumenSurface(Input=ct)
    centerline = simple.ColonCenterline(Input=ct)
    flat = simple.ColonFlatten(Input=lumen, Centerline=centerline)
    mine, theirs = ft.fetch(flat), ft.fetch(job["sheet"])
    s_mine, s_theirs = ft.point_array(mine, "ArcLength"), ft.point_array(theirs, "ArcLength")
    ft.check(mine.GetNumberOfPoints() == theirs.GetNumberOfPoints() and mine.GetNumberOfCells() == theirs.GetNumberOfCells()
             and (s_mine.min(), s_mine.max()) == (s_theirs.min(), s_theirs.max()),
             "the plain chain's sheet has the job's %d points, %d triangles and ArcLength %.3f .. %.3f mm"
             % (mine.GetNumberOfPoints(), mine.GetNumberOfCells(), s_mine.min(), s_mine.max()))
    difference = np.abs(ft.points(mine) - ft.points(theirs)).max()
    ft.check(difference <= 1e-9, "the same point coordinates (largest difference %.1e mm)" % difference)
    stretch = simple.QuasistaticStretch(Input=flat)
    metrics = simple.FoldMetrics(Input=stretch, Reference=flat)
    metrics.UpdatePipeline(max(stretch.TimestepValues))
    mine, theirs = ft.table_columns(metrics, 1), ft.table_columns(job["metrics"], 1)
    change = mine["HeightChange_percent"]
    ft.check(sorted(mine) == sorted(theirs) and all(np.array_equal(mine[c], theirs[c], equal_nan=True) for c in mine),
             "the plain chain's Fold Metrics table is the job's (%d rows; height changes %s %%)"
             % (len(change), np.round(change, 1).tolist()))


@ft.section
def local_frame_map():
    """Circumferential Map: Radial by default; Local Frame lays the polyp on the crest of fold 3
    (FeatureId 6) out at its 3-D area, with the same heights, width and length; bad values are
    errors."""
    t = test_preset_sheets()
    surface, truth = t.surface, t.truth
    radial = simple.ColonFlatten(Input=surface, Centerline=truth)
    ft.check(radial.SMProxy.GetProperty("CircumferentialMap").GetElement(0) == 0 and radial.FrameRadius == 6.0,
             "defaults: Circumferential Map Radial (0), Frame Radius 6 mm")
    local = simple.ColonFlatten(Input=surface, Centerline=truth, CircumferentialMap="Local Frame")
    a, b = ft.fetch(radial), ft.fetch(local)

    def polyp_area_ratio(sheet, fid):
        from vtkmodules.util.numpy_support import vtk_to_numpy
        tris = vtk_to_numpy(sheet.GetPolys().GetData()).reshape(-1, 4)[:, 1:]
        labels = ft.point_array(sheet, "FeatureId")
        tris = tris[np.all(labels[tris] == fid, axis=1)]

        def area(x):
            return 0.5 * np.linalg.norm(np.cross(x[tris[:, 1]] - x[tris[:, 0]], x[tris[:, 2]] - x[tris[:, 0]]), axis=1).sum()
        return area(ft.points(sheet)) / area(ft.point_array(sheet, "OriginalCoordinates"))
    before, after = polyp_area_ratio(a, 6), polyp_area_ratio(b, 6)
    ft.check(before > 1.4 and abs(after - 1.0) < 0.1,
             "polyp 6 (on a fold's crest): sheet over 3-D area %.3f Radial, %.3f Local Frame" % (before, after))
    pa, pb = ft.points(a), ft.points(b)
    ft.check(pa.shape == pb.shape and np.array_equal(pa[:, [0, 2]], pb[:, [0, 2]])
             and abs(pb[:, 1].max() - pa[:, 1].max()) < 1e-9 and pb[:, 1].min() >= 0.0,
             "Local Frame: the same x and heights, the same width (%.3f mm)" % pb[:, 1].max())
    fd = b.GetFieldData()
    ft.check(fd.GetArray("FoldedTriangles").GetValue(0) == 0 and fd.GetArray("LocalFrameCaps").GetValue(0) >= 1,
             "Local Frame: no triangle folded over, %d caps" % fd.GetArray("LocalFrameCaps").GetValue(0))
    unknown = simple.ColonFlatten(Input=surface, Centerline=truth)
    unknown.SMProxy.GetProperty("CircumferentialMap").SetElement(0, 3)  # outside the enumeration
    unknown.SMProxy.UpdateVTKObjects()
    ft.expect_error(unknown, "unknown circumferential map")
    ft.expect_error(simple.ColonFlatten(Input=surface, Centerline=truth, CircumferentialMap="Local Frame", FrameRadius=0.0),
                    "frame radius")


ft.run_sections()
print("TestColonFlatten passed")
