"""The Colon CT Phantom's Realistic preset in pvbatch: its HU values at known points (tagged
fluid, air-fluid level, collapse, small bowel, catheter) from the analytic truth in its field
data, and Colon Lumen Surface with Tagged Fluid on it: the Tagged array, no catheter and no
small bowel in the surface, and the threshold's bad input."""
import numpy as np

import foldremoval_testing as ft

simple = ft.load_plugin()
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import vtkPolyData
from vtkmodules.vtkFiltersCore import vtkProbeFilter


def field(data, name):
    array = data.GetFieldData().GetArray(name)
    if array is None:
        ft.fail("field data %r missing" % name)
    return np.array([array.GetComponent(0, c) for c in range(array.GetNumberOfComponents())])


@ft.shared
def realistic():
    """The noise-free Realistic phantom: proxy, volume, true centerline points and arc lengths."""
    source = simple.ColonCTPhantom(Preset="Realistic", NoiseSigma=0.0)
    image = ft.fetch(source, 0)
    line = ft.fetch(source, 1)
    return source, image, ft.points(line), ft.point_array(line, "ArcLength")


def probe(image, xyz):
    """Trilinear HU at the points xyz (n x 3)."""
    pts = vtkPoints()
    for p in xyz:
        pts.InsertNextPoint(*p)
    poly = vtkPolyData()
    poly.SetPoints(pts)
    prober = vtkProbeFilter()
    prober.SetInputData(poly)
    prober.SetSourceData(image)
    prober.Update()
    return ft.point_array(prober.GetOutput(), "HU")


def at(arc, points, s):
    return points[int(np.argmin(np.abs(arc - s)))]


@ft.section
def hu_at_known_points():
    """Fluid, air, level, collapse, small bowel and catheter have their HU values."""
    source, image, points, arc = realistic()
    ft.check(image.GetDimensions() == (80, 80, 120), "volume is 80 x 80 x 120 voxels")
    fluid_hu = field(image, "TaggedFluidHU")[0]
    gravity = field(image, "TaggedFluidGravity")
    level = field(image, "TaggedFluidLevel_mm")[0]
    ft.check(fluid_hu == 700.0 and np.allclose(gravity, (0, 1, 0)), "fluid of 700 HU, gravity +y")
    table = ft.fetch(source, 2)
    ft.check(table.GetFieldData().GetArray("TaggedFluidLevel_mm") is not None, "the table has the truth too")
    middle = at(arc, points, 0.5 * arc[-1])
    ft.check(middle[1] + 11.0 > level + 4.0, "the lumen's bottom is 4 mm below the level in the middle")
    closed = field(image, "CollapseClosedInterval_mm")
    ft.check(closed[1] - closed[0] > 3.0, "the collapse closes the lumen over %.2f mm" % (closed[1] - closed[0]))
    start, end = field(image, "SmallBowelStart_mm"), field(image, "SmallBowelEnd_mm")
    tip = field(image, "CatheterTipArcLength_mm")[0]
    inner, outer = field(image, "CatheterRadii_mm")
    catheter_axis = at(arc, points, 0.5 * tip)
    # The catheter's wall, across the tube (the centerline here runs nearly along z).
    across = np.array([1.0, 0.0, 0.0])
    queries = [
        ("deep in the fluid", (middle[0], level + 3.0, middle[2]), 700.0, 2.0),
        ("in the air above the fluid", (middle[0], middle[1] - 5.0, middle[2]), -1000.0, 2.0),
        ("on the air-fluid level", (middle[0], level, middle[2]), -150.0, 30.0),
        ("in the closed collapse", at(arc, points, 0.5 * (closed[0] + closed[1])), 40.0, 3.0),
        ("in the small bowel", 0.5 * (start + end), -1000.0, 2.0),
        ("inside the catheter", catheter_axis, -1000.0, 2.0),
        ("around the catheter", catheter_axis + (outer + 3.0) * across, -1000.0, 2.0),
        ("beyond the catheter's tip", at(arc, points, tip + 5.0) + 0.5 * (inner + outer) * across, -1000.0, 5.0),
    ]
    values = probe(image, [q[1] for q in queries])
    for (what, _, expected, tol), value in zip(queries, values):
        ft.check_close(value, expected, tol, "HU %s" % what)
    # The catheter's wall: a ridge above the isovalue between its radii (the blurred plastic of
    # +60 HU across 1.25 mm, sampled on 0.8 mm voxels).
    rho = np.arange(0.0, outer + 3.0, 0.05)
    profile = probe(image, [catheter_axis + r * across for r in rho])
    peak = rho[int(np.argmax(profile))]
    ft.check(profile.max() > -450.0 and inner - 0.4 <= peak <= outer + 0.4,
             "the catheter's wall peaks at %.0f HU at %.2f mm (radii %.2f, %.2f)" % (profile.max(), peak, inner, outer))


@ft.section
def lumen_surface_with_tagged_fluid():
    """Tagged Fluid on: the wall under the fluid is Tagged, no catheter or small bowel."""
    source, image, points, arc = realistic()
    level = field(image, "TaggedFluidLevel_mm")[0]
    start, end = field(image, "SmallBowelStart_mm"), field(image, "SmallBowelEnd_mm")
    radius = field(image, "SmallBowelRadius_mm")[0]
    tip = field(image, "CatheterTipArcLength_mm")[0]
    outer = field(image, "CatheterRadii_mm")[1]
    results = {}
    for tagged in (0, 1):
        lumen = simple.ColonLumenSurface(Input=source, Scalars=["POINTS", "HU"], TaggedFluid=tagged)
        surface = ft.fetch(lumen)
        results[tagged] = surface
        xyz = ft.points(surface)
        below = xyz[:, 1] > level + 1.0
        if tagged:
            flags = ft.point_array(surface, "Tagged")
            ft.check(below.sum() > 1000, "%d points under the fluid" % below.sum())
            ft.check(flags[below].mean() >= 0.99, "tagged under the fluid: %.4f" % flags[below].mean())
            above = xyz[:, 1] < level - 1.0
            ft.check(flags[above].mean() <= 0.01, "tagged under the air: %.4f" % flags[above].mean())
            estimates = field(surface, "TaggedFluidEstimatedHU")
            ft.check(abs(estimates[0] - 40.0) < 15.0 and abs(estimates[1] - 700.0) < 120.0,
                     "estimated tissue and fluid HU %s" % estimates)
        else:
            ft.check(below.sum() == 0, "off: no surface under the fluid (%d points)" % below.sum())
            ft.check(surface.GetPointData().GetArray("Tagged") is None, "off: no Tagged array")
        # The catheter: no point within its outer radius + 2 mm of the centerline before its tip.
        line = points[arc <= tip + 1.0]
        nearest = min(np.min(np.linalg.norm(xyz - p, axis=1)) for p in line[::4])
        ft.check(nearest > outer + 2.0,
                 "no surface within %.1f mm of the catheter (nearest %.2f)" % (outer + 2.0, nearest))
        # The small bowel: no point within 2 mm of the capsule.
        axis = end - start
        t = np.clip((xyz - start) @ axis / (axis @ axis), 0.0, 1.0)
        gap = np.linalg.norm(xyz - (start + t[:, None] * axis), axis=1) - radius
        ft.check(gap.min() > 2.0, "no surface within 2 mm of the small bowel (nearest %.2f)" % gap.min())
    islands = field(results[1], "LumenIslandVoxels")[0]
    ft.check(islands > 500, "the catheter's plastic was filled (%d voxels)" % islands)
    kept = simple.ColonLumenSurface(Input=source, Scalars=["POINTS", "HU"], FillLumenIslands=0)
    xyz = ft.points(ft.fetch(kept))
    nearest = min(np.min(np.linalg.norm(xyz - p, axis=1)) for p in points[arc <= tip][::4])
    ft.check(nearest < outer + 0.5, "Fill Lumen Islands off: the catheter is in the surface (%.2f mm)" % nearest)


@ft.section
def bad_threshold():
    """A threshold not above the isovalue is refused."""
    source = realistic()[0]
    ft.expect_error(simple.ColonLumenSurface(Input=source, Scalars=["POINTS", "HU"], TaggedFluid=1,
                                             TaggedFluidThreshold=-600.0), "above the isovalue")


ft.run_sections()
