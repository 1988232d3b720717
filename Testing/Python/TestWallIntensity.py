"""Wall Intensity on the Colon CT Phantom ("Test (small)": HU -1000 air in the lumen, 40
tissue from the wall outwards, edge blurred with a Gaussian of 0.6 mm, noise 25 HU): with the
slab starting 2 mm (3.3 sigma) into the wall its mean is the tissue's 40 HU on the wall and
on the polyps (soft tissue); from the surface (the default) the mean follows the blurred
edge's profile; a bright blob (1500 HU, like tagged stool or a calcification) put into the
wall shows in WallMaxHU at its place and nowhere else; the lumen surface itself (Use Original
Coordinates off) gives the sheet's values; and an error with an empty output for each kind of
bad input."""
import math

import numpy as np

import foldremoval_testing as ft

simple = ft.load_plugin()
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402

TISSUE, AIR, BLUR = 40.0, -1000.0, 0.6


def field(data, name):
    array = data.GetFieldData().GetArray(name)
    if array is None:
        ft.fail("field data %r missing" % name)
    return vtk_to_numpy(array)[0]


@ft.shared
def chain():
    """(phantom, lumen surface, flattened sheet) of the Test preset."""
    phantom = simple.ColonCTPhantom()
    lumen = simple.ColonLumenSurface(Input=phantom, Scalars=["POINTS", "HU"])
    flat = simple.ColonFlatten(Input=lumen, Centerline=simple.OutputPort(phantom, 1))
    return phantom, lumen, flat


def wall(sheet, volume, **properties):
    proxy = simple.WallIntensity(Input=sheet, Volume=volume, Scalars=["POINTS", "HU"], **properties)
    return proxy, ft.fetch(proxy)


def blurred_edge_mean(start, depth, samples):
    """The slab's mean (at the filter's midpoints) across the phantom's edge profile
    AIR + (TISSUE - AIR) Phi(d / BLUR), d the depth below the true wall; the -500 HU
    isosurface lies 0.029 mm on the air side of it."""
    phi = lambda x: 0.5 * (1.0 + math.erf(x / math.sqrt(2.0)))  # noqa: E731
    t = [start + depth * (k + 0.5) / samples for k in range(samples)]
    return sum(AIR + (TISSUE - AIR) * phi((x - 0.029) / BLUR) for x in t) / samples


@ft.section
def tissue_under_the_wall():
    phantom, _, flat = chain()
    _, data = wall(flat, phantom, SlabStart=2.0)
    mean, kind = ft.point_array(data, "WallMeanHU"), ft.point_array(data, "FeatureType")
    ft.check(field(data, "WallNormalSign") == -1, "the wall lies against the lumen surface's normals "
             "(they point into the lumen)")
    ft.check(field(data, "WallSlabStart") == 2.0 and field(data, "WallSlabDepth") == 2.0
             and field(data, "WallNumberOfSamples") == 8, "the slab's settings in the field data")
    outside = int(field(data, "WallPointsOutsideVolume"))
    ft.check(outside == np.isnan(mean).sum() and outside < 0.001 * len(mean),
             "%d points (on the open ends at the volume's faces) have their slab outside the volume: NaN" % outside)
    wall_mean = mean[kind == 0]
    p5, median, p95 = np.nanpercentile(wall_mean, [5, 50, 95])
    # Noise 25 HU over 8 samples along 2 mm, correlated over a voxel (0.8-1 mm) and smoothed
    # by the trilinear weights: a spread of about +-15 HU around the tissue's value.
    ft.check(abs(median - TISSUE) < 5.0 and TISSUE - 25.0 < p5 and p95 < TISSUE + 25.0,
             "wall: slab 2-4 mm into the wall, mean HU median %.1f, 5-95 %% %.1f .. %.1f (tissue %g +- 25)"
             % (median, p5, p95, TISSUE))
    polyp = mean[kind == 2]
    ft.check(len(polyp) > 100 and abs(np.nanmedian(polyp) - TISSUE) < 10.0,
             "polyps: %d points, slab mean HU median %.1f: soft tissue" % (len(polyp), np.nanmedian(polyp)))


@ft.section
def blurred_edge_from_the_surface():
    """The default slab (0-2 mm) crosses the blurred edge: its mean follows the profile."""
    phantom, _, flat = chain()
    _, data = wall(flat, phantom)
    mean, kind = ft.point_array(data, "WallMeanHU"), ft.point_array(data, "FeatureType")
    top = ft.point_array(data, "WallMaxHU")
    for start, depth in ((0.0, 2.0), (1.0, 2.0)):
        expected = blurred_edge_mean(start, depth, 8)
        _, d = wall(flat, phantom, SlabStart=start, SlabDepth=depth)
        measured = np.nanmedian(ft.point_array(d, "WallMeanHU")[kind == 0])
        # Lower than the analytic profile by the trilinear interpolation's own smoothing of the
        # 0.8 mm voxels and the facets' tilt (a shorter path into the wall): 20 HU measured.
        ft.check(abs(measured - expected) < 30.0 and measured < TISSUE,
                 "wall: slab %g-%g mm, mean HU median %.1f, the blurred edge's profile gives %.1f"
                 % (start, start + depth, measured, expected))
    ft.check(np.all(top[~np.isnan(top)] >= mean[~np.isnan(mean)] - 1e-9), "WallMaxHU >= WallMeanHU everywhere")


def bright_blob(phantom, centre, radius, hu):
    """The phantom's volume with HU = hu within radius of centre (a Programmable Filter)."""
    script = (
        "import numpy as np\n"
        "image = inputs[0].VTKObject\n"
        "e, o, s = image.GetExtent(), image.GetOrigin(), image.GetSpacing()\n"
        "x = o[0] + s[0] * np.arange(e[0], e[1] + 1)\n"
        "y = o[1] + s[1] * np.arange(e[2], e[3] + 1)\n"
        "z = o[2] + s[2] * np.arange(e[4], e[5] + 1)\n"
        "Z, Y, X = np.meshgrid(z, y, x, indexing='ij')\n"
        "inside = ((X - %r) ** 2 + (Y - %r) ** 2 + (Z - %r) ** 2 <= %r ** 2).ravel()\n"
        "hu = np.array(inputs[0].PointData['HU'])\n"
        "hu[inside] = %r\n"
        "output.PointData.append(hu.astype(np.float32), 'HU')\n" % (centre[0], centre[1], centre[2], radius, hu))
    return simple.ProgrammableFilter(Input=phantom, Script=script, CopyArrays=1)


@ft.section
def bright_object_in_the_wall():
    """A blob of 1500 HU, radius 1.5 mm, centred 1.2 mm behind a wall point: WallMaxHU is high
    (> 800) at the points above it, and only near it."""
    phantom, _, flat = chain()
    sheet = ft.fetch(flat)
    O = ft.point_array(sheet, "OriginalCoordinates").astype(float)
    kind, x = ft.point_array(sheet, "FeatureType"), ft.points(sheet)[:, 0]
    line = ft.fetch(phantom, 1)
    C = ft.points(line).astype(float)
    # A wall point in the middle of the sheet, away from folds and polyps.
    candidates = np.where((kind == 0) & (np.abs(x - np.median(x)) < 20.0))[0]
    labels = ft.point_array(sheet, "FeatureId")
    features = O[labels > 0]
    distance_to_feature = np.array([np.min(np.linalg.norm(features - O[i], axis=1)) for i in candidates[::25]])
    chosen = candidates[::25][np.argmax(distance_to_feature)]
    p = O[chosen]
    nearest = C[np.argmin(np.linalg.norm(C - p, axis=1))]
    outward = (p - nearest) / np.linalg.norm(p - nearest)
    centre = p + 1.2 * outward
    print("blob at %s (%.1f mm from any fold or polyp)" % (np.round(centre, 2), distance_to_feature.max()))
    _, data = wall(flat, bright_blob(phantom, centre, 1.5, 1500.0))
    top = ft.point_array(data, "WallMaxHU")
    near = np.linalg.norm(O - p, axis=1)
    far = np.linalg.norm(O - centre, axis=1) > 4.0
    ft.check(np.nanmin(top[near < 0.8]) > 800.0, "WallMaxHU above 800 HU at every point within 0.8 mm of the "
             "blob's surface point (%d points, lowest %.0f)" % ((near < 0.8).sum(), np.nanmin(top[near < 0.8])))
    ft.check(np.linalg.norm(O[np.nanargmax(top)] - p) < 1.5, "the brightest point is %.2f mm from the blob's "
             "surface point" % np.linalg.norm(O[np.nanargmax(top)] - p))
    ft.check(np.nanmax(top[far]) < 250.0, "WallMaxHU below 250 HU at every point more than 4 mm from the blob "
             "(highest %.0f: tissue and noise)" % np.nanmax(top[far]))
    _, plain = wall(flat, phantom)
    ft.check(np.nanmax(ft.point_array(plain, "WallMaxHU")) < 250.0, "without the blob no point is above 250 HU")


@ft.section
def lumen_surface_directly():
    """Use Original Coordinates off on the lumen surface: the same values as on the sheet at
    the sheet's points that are the surface's own (its first points), away from the cut,
    where the sheet's triangles are the surface's (Trim Ends off keeps every point)."""
    phantom, lumen, _ = chain()
    whole = simple.ColonFlatten(Input=lumen, Centerline=simple.OutputPort(phantom, 1), TrimEnds=0)
    _, on_sheet = wall(whole, phantom)
    _, on_surface = wall(lumen, phantom, UseOriginalCoordinates=0)
    n = on_surface.GetNumberOfPoints()
    a, b = ft.point_array(on_sheet, "WallMeanHU")[:n], ft.point_array(on_surface, "WallMeanHU")
    same = np.isclose(a, b, rtol=0.0, atol=1e-6) | (np.isnan(a) & np.isnan(b))
    y = ft.points(on_sheet)[:n, 1]
    width = field(on_sheet, "SheetWidth")
    near_cut = (y < 3.0) | (y > width - 3.0)
    ft.check(same.mean() > 0.95 and np.all(same | near_cut),
             "%.4f of the surface's points have the sheet's WallMeanHU; the others lie within 3 mm of the "
             "cut, whose split triangles weigh their normals differently" % same.mean())


@ft.section
def volume_with_a_direction_matrix():
    """The same volume turned by 90 degrees about z through its origin (direction matrix
    (0 -1 0; 1 0 0; 0 0 1)) and the sheet's OriginalCoordinates turned with it: the same
    values (the points are taken into the volume's index frame)."""
    phantom, _, flat = chain()
    turned_volume = simple.ProgrammableFilter(Input=phantom, CopyArrays=1, Script=(
        "output.VTKObject.SetDirectionMatrix(0, -1, 0, 1, 0, 0, 0, 0, 1)\n"))
    turned_sheet = simple.Calculator(Input=flat, ResultArrayName="OriginalCoordinates", Function=(
        "-OriginalCoordinates_Y * iHat + OriginalCoordinates_X * jHat + OriginalCoordinates_Z * kHat"))
    origin = ft.fetch(phantom).GetOrigin()
    ft.check(max(abs(c) for c in origin) == 0.0, "the phantom's origin is (0, 0, 0): the turn is about it")
    ft.check(ft.fetch(turned_volume).GetDirectionMatrix().GetElement(0, 1) == -1.0, "the turned volume's direction")
    _, plain = wall(flat, phantom)
    _, turned = wall(turned_sheet, turned_volume)
    a, b = ft.point_array(plain, "WallMeanHU"), ft.point_array(turned, "WallMeanHU")
    difference = np.nanmax(np.abs(a - b))
    ft.check(np.array_equal(np.isnan(a), np.isnan(b)) and difference < 1e-3,
             "turned volume and sheet: the same WallMeanHU (largest difference %.2e HU)" % difference)


@ft.section
def bad_input():
    phantom, lumen, flat = chain()
    ft.expect_error(simple.WallIntensity(Input=lumen, Volume=phantom, Scalars=["POINTS", "HU"]),
                    "no three-component point array OriginalCoordinates")
    ft.expect_error(simple.WallIntensity(Input=flat, Volume=phantom, Scalars=["POINTS", "FeatureId"],
                                         SlabDepth=0.0), "Slab Depth")
    ft.expect_error(simple.WallIntensity(Input=flat, Volume=phantom, SlabStart=-1.0), "Slab Start")
    ft.expect_error(simple.WallIntensity(Input=flat, Volume=phantom, NumberOfSamples=0), "Number Of Samples")
    # The sheet carries HU (interpolated from the volume onto the surface): the array is read
    # from the Volume port, where a Calculator's volume has only "Doubled".
    doubled = simple.PassArrays(Input=simple.Calculator(Input=phantom, ResultArrayName="Doubled",
                                                        Function="2 * HU"), PointDataArrays=["Doubled"])
    ft.expect_error(simple.WallIntensity(Input=flat, Volume=doubled, Scalars=["POINTS", "HU"]),
                    "has no point array 'HU'")
    # A volume moved 500 mm away: no point has air and wall along its normal.
    moved = simple.ColonCTPhantom(Preset="Custom", Origin=[500.0, 500.0, 500.0])
    ft.expect_error(simple.WallIntensity(Input=flat, Volume=moved, Scalars=["POINTS", "HU"]),
                    "No point of the surface has air on one side")
    quads = simple.Calculator(Input=simple.Plane(), ResultArrayName="OriginalCoordinates", Function="coords")
    ft.expect_error(simple.WallIntensity(Input=quads, Volume=phantom, Scalars=["POINTS", "HU"]), "not triangles")


ft.run_sections()
