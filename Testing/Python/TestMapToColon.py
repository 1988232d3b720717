"""Map To Colon on the Colon CT Phantom's Test preset: a polyp's points picked on the sheet
(an ID selection extracted with Extract Selection, as a click in the GUI gives) land on the
phantom's polyp in 3-D, on the lumen surface's points their LumenPointId names; VoxelIndex
follows from the volume's origin and spacing, the sampled HU is the surface's iso value and
the slice through the picked points is the volume's k plane there, air inside the lumen.
Without a volume the positions alone; each bad input is an error."""
import numpy as np

import foldremoval_testing as ft

simple = ft.load_plugin()

POLYP_RADIUS = 4.0  # mm, the Test preset's polyps
ISO_VALUE = -500.0  # HU, Colon Lumen Surface's default: the surface the sheet is cut from


def field(data, name):
    array = data.GetFieldData().GetArray(name)
    ft.check(array is not None, "field data %s present" % name)
    return np.array([array.GetComponent(0, c) for c in range(array.GetNumberOfComponents())])


@ft.shared
def phantom_sheet():
    """The Test preset, its feature table, lumen surface and trimmed flattened sheet."""
    phantom = ft.colon_ct_phantom()
    table = ft.feature_table(phantom, 2)
    lumen = simple.ColonLumenSurface(Input=phantom, Scalars=["POINTS", "HU"])
    line = simple.ColonCenterline(Input=phantom, Scalars=["POINTS", "HU"])
    sheet = simple.ColonFlatten(Input=lumen, Centerline=line, TrimEnds=1)
    return dict(phantom=phantom, table=table, lumen=lumen, line=line, sheet=sheet, sheet_data=ft.fetch(sheet),
                lumen_data=ft.fetch(lumen), volume=ft.fetch(phantom, 0))


def picked(sheet, ids):
    """The sheet's points ids selected and extracted, as the GUI's Extract Selection does."""
    selection = simple.IDSelectionSource(IDs=[v for i in ids for v in (0, int(i))], FieldType="POINT")
    return simple.ExtractSelection(Input=sheet, Selection=selection)


def polyp_points(sheet_data, fid):
    return np.nonzero(ft.point_array(sheet_data, "FeatureId") == fid)[0]


@ft.shared
def polyps():
    """(feature id, true centre) of every polyp of the phantom."""
    t = phantom_sheet()["table"]
    centres = np.stack([t["CenterX_mm"], t["CenterY_mm"], t["CenterZ_mm"]], axis=1)
    return [(int(i), centres[r]) for r, (i, ty) in enumerate(zip(t["FeatureId"], t["FeatureType"])) if ty == 2]


@ft.section
def polyp_on_sheet_lands_on_the_polyp():
    s = phantom_sheet()
    ft.check("LumenPointId" in s["sheet"].PointData.keys(), "Colon Flatten writes LumenPointId")
    lumen_points = ft.points(s["lumen_data"])
    for fid, centre in polyps():
        ids = polyp_points(s["sheet_data"], fid)
        mapped = simple.MapToColon(Input=picked(s["sheet"], ids), Volume=s["phantom"])
        data = ft.fetch(mapped)
        ft.check(data.GetNumberOfPoints() == len(ids) == data.GetNumberOfVerts() > 20,
                 "polyp %d: its %d sheet points mapped, one vertex each" % (fid, len(ids)))
        P = ft.points(data)
        ft.check(np.abs(P - ft.point_array(data, "OriginalCoordinates")).max() == 0.0,
                 "polyp %d: the points sit at their OriginalCoordinates" % fid)
        sheet_xyz = ft.points(s["sheet_data"])[ids]
        ft.check(np.abs(ft.point_array(data, "SheetCoordinates") - sheet_xyz).max() < 1e-6,
                 "polyp %d: SheetCoordinates are the sheet positions" % fid)
        fitted, radius, used = ft.fitted_sphere(P)
        distance = np.linalg.norm(fitted - centre)
        print("polyp %d: fitted centre %s, true %s, %.2f mm apart, radius %.2f mm (%d points)"
              % (fid, np.round(fitted, 2), np.round(centre, 2), distance, radius, used))
        ft.check(distance < 1.0, "polyp %d: the picked points' sphere is centred on the true polyp (%.2f mm)" % (fid, distance))
        ft.check(abs(radius - POLYP_RADIUS) < 0.5, "polyp %d: ... with the polyp's radius (%.2f mm)" % (fid, radius))
        far = np.linalg.norm(P - centre, axis=1).max()
        ft.check(far < POLYP_RADIUS + 2.0, "polyp %d: every picked point is within %.1f mm of the centre (%.2f)"
                 % (fid, POLYP_RADIUS + 2.0, far))
        lumen_ids = ft.point_array(data, "LumenPointId")
        gap = np.linalg.norm(lumen_points[lumen_ids] - P, axis=1)
        ft.check(np.median(gap) < 1e-6 and gap.max() < 1.5,
                 "polyp %d: LumenPointId names the lumen surface's point there (median %.1e, max %.2f mm)"
                 % (fid, np.median(gap), gap.max()))
        centre_field = field(data, "Centre")
        ft.check(np.abs(centre_field - P.mean(axis=0)).max() < 1e-9, "polyp %d: field Centre is the mean position" % fid)


@ft.section
def voxel_index_hu_and_slice():
    s = phantom_sheet()
    volume = s["volume"]
    origin, spacing = np.array(volume.GetOrigin()), np.array(volume.GetSpacing())
    fid, centre = polyps()[0]
    mapped = simple.MapToColon(Input=picked(s["sheet"], polyp_points(s["sheet_data"], fid)), Volume=s["phantom"])
    data = ft.fetch(mapped)
    P = ft.points(data)
    voxel = ft.point_array(data, "VoxelIndex")
    expected = np.floor((P - origin) / spacing + 0.5).astype(int)
    ft.check(voxel.shape == P.shape and np.array_equal(voxel, expected),
             "VoxelIndex = round((x - origin) / spacing) at every point (origin %s, spacing %s)" % (origin, spacing))
    hu = ft.point_array(data, "HU")
    print("HU at the picked surface points: min %.1f median %.1f max %.1f" % (hu.min(), np.median(hu), hu.max()))
    ft.check(abs(np.median(hu) - ISO_VALUE) < 25.0 and np.all(np.isfinite(hu)),
             "HU sampled at the lumen surface's points is its iso value, %g HU (median %.1f)" % (ISO_VALUE, np.median(hu)))
    # The same trilinear value from the volume itself at one point.
    dims = volume.GetDimensions()
    grid = ft.point_array(volume, "HU").reshape(dims[2], dims[1], dims[0])
    c = (P[0] - origin) / spacing
    i0 = np.floor(c).astype(int)
    t = c - i0
    value = sum(grid[i0[2] + dk, i0[1] + dj, i0[0] + di] * (t[0] if di else 1 - t[0]) * (t[1] if dj else 1 - t[1])
                * (t[2] if dk else 1 - t[2]) for di in (0, 1) for dj in (0, 1) for dk in (0, 1))
    ft.check_close(hu[0], value, 1e-3, "HU at the first picked point against trilinear interpolation by hand")

    slice_data = ft.fetch(mapped, 1)
    k = int(field(slice_data, "SliceIndex")[0])
    mean = P.mean(axis=0)
    ft.check(k == int(np.floor((mean[2] - origin[2]) / spacing[2] + 0.5)),
             "the slice is the k plane nearest the picked points' centre (k = %d)" % k)
    ft.check(abs(origin[2] + k * spacing[2] - centre[2]) <= spacing[2],
             "the slice (z = %.2f mm) passes within a voxel of the polyp's centre (z = %.2f mm)"
             % (origin[2] + k * spacing[2], centre[2]))
    S = ft.points(slice_data)
    ft.check(slice_data.GetNumberOfPoints() == dims[0] * dims[1] and
             slice_data.GetNumberOfCells() == (dims[0] - 1) * (dims[1] - 1),
             "the slice has the volume's %d x %d voxels of the plane, as quads" % (dims[0], dims[1]))
    ft.check(np.abs(S[:, 2] - (origin[2] + k * spacing[2])).max() < 1e-9, "the slice's points lie in the plane k = %d" % k)
    ft.check(np.allclose(field(slice_data, "SliceOrigin"), origin + [0, 0, k * spacing[2]]), "SliceOrigin is voxel (0, 0, k)")
    values = ft.point_array(slice_data, "HU")
    ft.check(np.array_equal(values, grid[k].ravel()), "the slice's HU are the volume's voxels of plane k")
    # Inside the lumen, at the true centerline in that plane: air.
    line = ft.fetch(s["phantom"], 1)
    L = ft.points(line)
    at = L[np.argmin(np.abs(L[:, 2] - S[0, 2]))]
    inside = values[np.argmin(np.linalg.norm(S[:, :2] - at[:2], axis=1))]
    ft.check(inside < -900.0, "the slice is air at the lumen's centre (%.0f HU)" % inside)
    ft.check_close(np.linalg.norm(field(slice_data, "SliceCentre")[:2] - mean[:2]), 0.0, 1e-9,
                   "SliceCentre is the picked centre moved onto the plane")


@ft.section
def whole_sheet_without_volume():
    s = phantom_sheet()
    positions = simple.MapToColon(Input=s["sheet"], SampleVolume=0)
    data = ft.fetch(positions)
    ft.check(data.GetNumberOfPoints() == s["sheet_data"].GetNumberOfPoints(), "the whole sheet maps, point for point")
    ft.check(np.abs(ft.points(data) - ft.point_array(s["sheet_data"], "OriginalCoordinates")).max() == 0.0,
             "the points are the sheet's OriginalCoordinates")
    ft.check(data.GetPointData().GetArray("VoxelIndex") is None, "no VoxelIndex without the volume")
    ft.check(ft.fetch(positions, 1).GetNumberOfPoints() == 0, "no slice without the volume")
    # Connected but not asked for: ignored.
    positions.Volume = s["phantom"]
    ft.check(ft.fetch(positions).GetPointData().GetArray("HU") is None or
             np.array_equal(ft.point_array(ft.fetch(positions), "HU"), ft.point_array(s["sheet_data"], "HU")),
             "with Sample Volume off a connected volume is not sampled (the sheet's own HU passes)")


@ft.section
def a_few_points_outside_the_volume_warn():
    s = phantom_sheet()
    # Two sheet points, one moved 500 mm out of the volume.
    ids = polyp_points(s["sheet_data"], polyps()[0][0])[:2]
    moved = simple.Calculator(Input=picked(s["sheet"], ids), ResultArrayName="OriginalCoordinates",
                              Function="OriginalCoordinates + 500 * (vtkOriginalPointIds - %d) / %d * kHat"
                              % (ids[0], ids[1] - ids[0]))
    mapped = simple.MapToColon(Input=moved, Volume=s["phantom"])
    with ft.CapturedMessages() as messages:
        data = ft.fetch(mapped)
    ft.check("1 of 2 points lie outside" in messages.text, "a warning says 1 of 2 points lie outside the volume")
    ft.check(list(ft.point_array(data, "VoxelIndex")[1]) == [-1, -1, -1] and np.isnan(ft.point_array(data, "HU")[1]),
             "the point outside has VoxelIndex -1 -1 -1 and HU NaN")
    ft.check(int(field(data, "PointsOutsideVolume")[0]) == 1, "PointsOutsideVolume = 1")


@ft.section
def bad_inputs_are_errors():
    s = phantom_sheet()
    empty = picked(s["sheet"], [])
    ft.expect_error(simple.MapToColon(Input=empty, Volume=s["phantom"]), "selection is empty")
    ft.expect_error(simple.MapToColon(Input=simple.Sphere(), Volume=s["phantom"]), "OriginalCoordinates")
    some = picked(s["sheet"], polyp_points(s["sheet_data"], polyps()[0][0]))
    ft.expect_error(simple.MapToColon(Input=some), "No CT volume is connected")
    wrong = simple.Wavelet(WholeExtent=[-5, 5, -5, 5, -5, 5])
    shifted = simple.MapToColon(Input=some, Volume=wrong, VolumeArray="RTData")
    ft.expect_error(shifted, "None of the")
    ft.expect_error(simple.MapToColon(Input=some, Volume=s["phantom"], VolumeArray="NoSuchArray"),
                    "no point array named 'NoSuchArray'")
    gradient = simple.Gradient(Input=s["phantom"], ScalarArray=["POINTS", "HU"], ResultArrayName="HUGradient")
    ft.expect_error(simple.MapToColon(Input=some, Volume=gradient, VolumeArray="HUGradient"), "3 components")


ft.run_sections()
