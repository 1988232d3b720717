"""Sheet Distortion on sheets whose distortion is known: Colon Flatten of a straight tube (the
Colon CT Phantom's Custom preset, no folds, no noise), where the only distortion of the map is
the circumferential R_ref / rho; of a tube with a quarter-circle bend of radius R_b = 2 R
(Sharp bend path), where the wall at offset q from the centerline is laid out with the axial
factor 1 / (1 - kappa . q) on top of that; a Quasistatic Stretch of the straight tube's sheet
by a prescribed 1.2, whose distortion is the stretch's; the arrays and field data written;
degenerate triangles; and an error with an empty output for each kind of bad input."""
import math

import numpy as np

import foldremoval_testing as ft

simple = ft.load_plugin()
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402

SUMMARY = ("Minimum", "Percentile5", "Median", "Percentile95", "Maximum", "Mean")


def field(data, name):
    array = data.GetFieldData().GetArray(name)
    if array is None:
        ft.fail("field data %r missing" % name)
    return vtk_to_numpy(array)[0]


def cell_array(data, name):
    array = data.GetCellData().GetArray(name)
    if array is None:
        ft.fail("cell array %r missing" % name)
    return vtk_to_numpy(array)


@ft.shared
def tube(shape):
    """(phantom, lumen, flattened sheet, Sheet Distortion) of a fold-free, noise-free phantom."""
    radius = 11.0 if shape == "Straight" else 8.0
    phantom = simple.ColonCTPhantom(Preset="Custom", PathShape=shape, NumberOfFolds=0, LumenRadius=radius,
                                    PolypRadius=2.0, NoiseSigma=0.0)
    lumen = simple.ColonLumenSurface(Input=phantom, Scalars=["POINTS", "HU"])
    flat = simple.ColonFlatten(Input=lumen, Centerline=simple.OutputPort(phantom, 1))
    distortion = simple.SheetDistortion(Input=flat)
    return phantom, lumen, flat, distortion


def corner_mean(sheet, T, name):
    return ft.point_array(sheet, name)[T].mean(axis=1)


def check_arrays(sheet, what):
    """The arrays and field data every output has; returns the cell AreaRatio and
    AngleDistortion."""
    T = ft.triangles(sheet, what)
    area, angle = cell_array(sheet, "AreaRatio"), cell_array(sheet, "AngleDistortion")
    ft.check(len(area) == len(T) and len(cell_array(sheet, "ConformalEnergy")) == len(T)
             and len(cell_array(sheet, "DegenerateTriangle")) == len(T),
             "%s: one AreaRatio, AngleDistortion, ConformalEnergy, DegenerateTriangle per triangle" % what)
    ft.check(np.all(np.isfinite(area)) and np.all(angle >= 1.0 - 1e-12),
             "%s: area ratios finite, angle distortions >= 1" % what)
    point_area = ft.point_array(sheet, "AreaRatio")
    ft.check(len(point_area) == sheet.GetNumberOfPoints() and np.all(np.isfinite(point_area))
             and len(ft.point_array(sheet, "AngleDistortion")) == sheet.GetNumberOfPoints(),
             "%s: point arrays AreaRatio and AngleDistortion" % what)
    summary = [field(sheet, "AreaRatio" + s) for s in SUMMARY]
    ft.check(summary[0] <= summary[1] <= summary[2] <= summary[3] <= summary[4]
             and summary[0] <= summary[5] <= summary[4],
             "%s: area ratio summary min %.4f <= p5 %.4f <= median %.4f <= p95 %.4f <= max %.4f, mean %.4f"
             % ((what,) + tuple(summary)))
    ft.check_close(field(sheet, "AreaRatioMean"),
                   field(sheet, "DistortionSheetArea") / field(sheet, "DistortionSurfaceArea"), 1e-9,
                   "%s: the area-weighted mean area ratio is sheet area / 3-D area" % what)
    return T, area, angle


@ft.section
def straight_tube():
    """A straight tube: per triangle the map keeps lengths along the line and radially and
    scales the circumference by R_ref / rho, so the area ratio is R_ref / rho (the corners'
    CircumferentialStretch, i.e. 1 within the isosurface's roughness) and the angle distortion
    max(that, 1 / that)."""
    _, _, flat, distortion = tube("Straight")
    sheet = ft.fetch(distortion)
    T, area, angle = check_arrays(sheet, "straight tube")
    expected = corner_mean(sheet, T, "CircumferentialStretch")
    error = np.abs(area - expected)
    print("straight tube: |area ratio - R_ref/rho| median %.2e, 99th percentile %.2e, max %.2e; "
          "area ratio %.4f .. %.4f" % (np.median(error), np.percentile(error, 99), error.max(), area.min(), area.max()))
    # The isosurface's triangles tilt against the cylinder by up to a voxel's facets; rho
    # changes across such a triangle, so its R_ref / rho varies by (its size / R) x tilt:
    # of the order 1e-3 on 0.8 mm voxels around R = 11 mm.
    ft.check(np.percentile(error, 99) < 0.01, "straight tube: area ratio within 0.01 of R_ref / rho (99 %)")
    ft.check(abs(field(sheet, "AreaRatioMedian") - 1.0) < 0.002 and field(sheet, "AreaRatioPercentile5") > 0.99
             and field(sheet, "AreaRatioPercentile95") < 1.01,
             "straight tube: area ratio median %.4f, 5-95 %% %.4f .. %.4f (1 within 1 %%)"
             % (field(sheet, "AreaRatioMedian"), field(sheet, "AreaRatioPercentile5"),
                field(sheet, "AreaRatioPercentile95")))
    ft.check(field(sheet, "AngleDistortionMedian") < 1.002 and field(sheet, "AngleDistortionPercentile95") < 1.01
             and field(sheet, "AreaRatioOutsideFraction") < 0.001,
             "straight tube: angle distortion median %.4f, 95 %% %.4f; %.4f of the area outside [0.8, 1.25]"
             % (field(sheet, "AngleDistortionMedian"), field(sheet, "AngleDistortionPercentile95"),
                field(sheet, "AreaRatioOutsideFraction")))
    # Point averages between their triangles' values.
    point_area = ft.point_array(sheet, "AreaRatio")
    ft.check(point_area.min() >= area.min() - 1e-12 and point_area.max() <= area.max() + 1e-12,
             "straight tube: point averages within the triangles' range")
    ft.check(field(sheet, "DistortionDegenerateTriangles") == 0, "straight tube: no degenerate triangle")
    # The flatten's own field data is carried.
    ft.check(abs(field(sheet, "ReferenceRadius") - 11.0) < 0.1, "straight tube: Colon Flatten's field data kept")


@ft.section
def bent_tube():
    """A quarter-circle bend of radius R_b = 16 mm (lumen radius 8): the wall at offset q
    from the centerline point C(s) is laid out along x with the factor 1 / (1 - kappa . q)
    (the curvature vector kappa; q . kappa = (rho / R_b) cos theta towards the bend's centre),
    around with R_ref / rho: area ratio (R_ref / rho) / (1 - kappa . q) from R_b / (R_b + r) =
    2/3 outside to R_b / (R_b - r) = 2 inside, angle distortion its larger ratio."""
    phantom, _, flat, distortion = tube("Sharp bend")
    sheet = ft.fetch(distortion)
    T, area, angle = check_arrays(sheet, "bent tube")
    ft.check(field(sheet, "RegularisedCenterlineSamples") == 0, "bent tube: the planes are not tilted (sweep 0.5)")
    line = ft.fetch(phantom, 1)
    C, S = ft.points(line).astype(float), ft.point_array(line, "ArcLength").astype(float)
    tangent = ft.point_array(line, "Tangent").astype(float)
    kappa = np.gradient(tangent, S, axis=0)
    curvature = np.linalg.norm(kappa, axis=1)
    on_arc = np.where(curvature > 0.5 / 16.0)[0]
    s0, s1 = S[on_arc[0]], S[on_arc[-1]]
    ft.check(abs((s1 - s0) - 0.5 * math.pi * 16.0) < 2.0, "bent tube: the arc is %.1f mm long (8 pi)" % (s1 - s0))
    # Triangles whose every corner lies on planes inside the arc, a lumen radius (8 mm) from
    # its ends: nearer, the phantom's wall (the points at the lumen radius from the path) is
    # shaped by the straight part too, not a torus (the error doubles 2-6 mm from the ends on
    # the inner side).
    s = ft.point_array(sheet, "ArcLength")[T]
    inside = np.all((s > s0 + 8.0) & (s < s1 - 8.0), axis=1)
    O = ft.point_array(sheet, "OriginalCoordinates")[T].mean(axis=1)
    centroid_s = s.mean(axis=1)
    Cs = np.stack([np.interp(centroid_s, S, C[:, k]) for k in range(3)], axis=1)
    Ks = np.stack([np.interp(centroid_s, S, kappa[:, k]) for k in range(3)], axis=1)
    axial = 1.0 / (1.0 - np.sum(Ks * (O - Cs), axis=1))
    expected = axial * corner_mean(sheet, T, "CircumferentialStretch")
    error = np.abs(area / expected - 1.0)[inside]
    expected_angle = np.maximum(expected, 1.0 / expected)
    angle_error = np.abs(angle / expected_angle - 1.0)[inside]
    print("bent tube: %d triangles inside the arc, expected area ratio %.3f .. %.3f; relative error median %.2e, "
          "99th percentile %.2e; angle distortion's relative error 99th percentile %.2e" % (
              inside.sum(), expected[inside].min(), expected[inside].max(), np.median(error),
              np.percentile(error, 99), np.percentile(angle_error, 99)))
    ft.check(inside.sum() > 500 and expected[inside].min() < 0.7 and expected[inside].max() > 1.8,
             "bent tube: the triangles inside the arc span the analytic range 2/3 .. 2")
    # Per triangle, the isosurface's facets tilt against the smooth wall (the voxel
    # staircase); where the map is anisotropic (axial factor up to 2, radial 1) a facet tilted
    # by a from the wall's tangent plane has its ratio changed by up to (factor - 1) sin^2 a:
    # a few per cent at the inner wall. Over bands of the wall (16 around) the tilts average
    # out: the band's sheet area over its 3-D area against the area-weighted expectation.
    ft.check(np.median(error) < 0.01 and np.percentile(error, 99) < 0.06,
             "bent tube: per triangle, area ratio within 6 % of (R_ref / rho) / (1 - kappa . q) (99 %)")
    P = ft.points(sheet).astype(float)
    O3 = ft.point_array(sheet, "OriginalCoordinates").astype(float)
    def areas(X):
        return 0.5 * np.linalg.norm(np.cross(X[T[:, 1]] - X[T[:, 0]], X[T[:, 2]] - X[T[:, 0]]), axis=1)
    sheet_area, wall_area = areas(P), areas(O3)
    band = np.floor(ft.point_array(sheet, "Angle")[T].mean(axis=1) / (2.0 * math.pi) * 16.0).astype(int)
    band_error = []
    for b in range(16):
        chosen = inside & (band == b)
        band_error.append(sheet_area[chosen].sum() / (wall_area[chosen] * expected[chosen]).sum() - 1.0)
    band_error = np.abs(band_error)
    print("bent tube: band area ratios' relative error median %.2e, max %.2e" % (np.median(band_error), band_error.max()))
    ft.check(band_error.max() < 0.005, "bent tube: in each of 16 bands around, sheet area / 3-D area within 0.5 % of "
             "the analytic (R_ref / rho) / (1 - kappa . q)")
    ft.check(np.percentile(angle_error, 99) < 0.06, "bent tube: angle distortion matches the larger ratio")
    # The fraction of the arc's wall outside [0.8, 1.25]: where |(r / R_b) cos theta| > 0.2 ...
    ft.check(field(sheet, "AreaRatioOutsideFraction") > 0.05, "bent tube: part of the wall is distorted by more "
             "than [0.8, 1.25] (%.3f of the area)" % field(sheet, "AreaRatioOutsideFraction"))


@ft.section
def stretched_sheet():
    """Quasistatic Stretch of the straight tube's sheet by a prescribed end-to-end 1.2 with
    Poisson ratio ~0: the reference is still the 3-D surface, so the stretched sheet's area
    ratio and angle distortion are about 1.2 (flatten x stretch), the flattened sheet's 1."""
    _, _, flat, _ = tube("Straight")
    stretch = simple.QuasistaticStretch(Input=flat, LoadMode="Prescribed Stretch", StretchRatio=1.2,
                                        PoissonRatio=1e-10, NumberOfLoadSteps=4, AutomaticStop=0)
    distortion = simple.SheetDistortion(Input=stretch)
    times = list(stretch.TimestepValues) if stretch.TimestepValues else [0.0]
    distortion.UpdatePipeline(time=times[-1])
    sheet = simple.servermanager.Fetch(distortion)
    check_arrays(sheet, "stretched tube")
    median, angle = field(sheet, "AreaRatioMedian"), field(sheet, "AngleDistortionMedian")
    ft.check(abs(median - 1.2) < 0.03 and abs(angle - 1.2) < 0.03,
             "stretched tube: area ratio median %.4f and angle distortion median %.4f are about the stretch 1.2"
             % (median, angle))
    ft.check(field(sheet, "AreaRatioOutsideFraction") < 0.5 or median > 1.25,
             "stretched tube: outside fraction %.3f consistent with the median" % field(sheet, "AreaRatioOutsideFraction"))


@ft.section
def degenerate_triangles():
    """A triangle without 3-D area (OriginalCoordinates of one corner moved onto the opposite
    edge) is flagged and left out of the summary; its values are its corners' averages, not
    NaN; and a warning says so."""
    plane = simple.Triangulate(Input=simple.Plane(XResolution=4, YResolution=4))
    # OriginalCoordinates = the points, point 6 moved onto point 1: the triangles using both
    # have two coincident corners in 3-D.
    original = simple.ProgrammableFilter(Input=plane, Script=(
        "import numpy as np\n"
        "P = np.array(inputs[0].Points)\n"
        "P[6] = P[1]\n"
        "output.PointData.append(P, 'OriginalCoordinates')\n"))
    data = ft.fetch(original)
    T = ft.triangles(data, "plane")
    O = ft.point_array(data, "OriginalCoordinates").astype(float)
    a, b, c = O[T[:, 0]], O[T[:, 1]], O[T[:, 2]]
    zero = np.linalg.norm(np.cross(b - a, c - a), axis=1) < 1e-9
    ft.check(zero.sum() >= 1, "test sheet: %d triangles without 3-D area" % zero.sum())
    distortion = simple.SheetDistortion(Input=original)
    with ft.CapturedMessages() as messages:
        sheet = ft.fetch(distortion)
    flags = cell_array(sheet, "DegenerateTriangle")
    area = cell_array(sheet, "AreaRatio")
    ft.check(np.array_equal(flags.astype(bool), zero) and field(sheet, "DistortionDegenerateTriangles") == zero.sum(),
             "degenerate: exactly the triangles without 3-D area are flagged")
    ft.check(np.all(np.isfinite(area)) and np.all(np.isfinite(cell_array(sheet, "AngleDistortion")))
             and np.all(np.isfinite(ft.point_array(sheet, "AreaRatio"))), "degenerate: no NaN anywhere")
    ft.check("Warning" in messages.text and "no area" in messages.text, "degenerate: a warning names them")


@ft.section
def bad_input():
    plane = simple.Triangulate(Input=simple.Plane(XResolution=3, YResolution=3))
    ft.expect_error(simple.SheetDistortion(Input=plane), "no point array OriginalCoordinates")
    two = simple.Calculator(Input=plane, ResultArrayName="OriginalCoordinates", Function="coordsX")
    ft.expect_error(simple.SheetDistortion(Input=two), "components, not 3")
    quads = simple.Calculator(Input=simple.Plane(XResolution=3, YResolution=3), ResultArrayName="OriginalCoordinates",
                              Function="coords")
    ft.expect_error(simple.SheetDistortion(Input=quads), "not triangles")
    flat = simple.Calculator(Input=plane, ResultArrayName="OriginalCoordinates", Function="0 * coords")
    ft.expect_error(simple.SheetDistortion(Input=flat), "zero area in its original coordinates")
    empty = simple.Clip(Input=plane, ClipType="Plane", Invert=0)  # keeps x > 10: nothing
    empty.ClipType.Origin = [10.0, 0.0, 0.0]
    ft.expect_error(simple.SheetDistortion(Input=simple.ExtractSurface(Input=empty)), "empty")
    bounds = simple.Calculator(Input=plane, ResultArrayName="OriginalCoordinates", Function="coords")
    ft.expect_error(simple.SheetDistortion(Input=bounds, LowerAreaRatio=1.5), "Lower Area Ratio")


ft.run_sections()
