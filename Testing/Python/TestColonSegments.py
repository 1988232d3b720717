"""Several colon segments in pvbatch (issue 19, point 3): on the Colon CT Phantom's Realistic
preset, whose collapsed segment splits the lumen's air into two components, Colon Lumen Surface,
Colon Centerline and Colon Flatten with Segments All colon segments find the two segments in
colon order, leave the small bowel and the catheter out, carry SegmentId, and report the
coverage, whose gap matches the phantom's analytic collapse; a volume with no colon segment
names each air component and the rule that excluded it."""
import numpy as np

import foldremoval_testing as ft

simple = ft.load_plugin()


def field(data, name):
    """A field array's values: the components of its one tuple, or one value per tuple."""
    array = data.GetFieldData().GetArray(name)
    if array is None:
        ft.fail("field data %r missing" % name)
    if array.GetNumberOfTuples() == 1:
        return np.array([array.GetComponent(0, c) for c in range(array.GetNumberOfComponents())])
    return np.array([array.GetComponent(t, 0) for t in range(array.GetNumberOfTuples())])


def cell_array(data, name):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    array = data.GetCellData().GetArray(name)
    if array is None:
        ft.fail("cell array %r missing" % name)
    return vtk_to_numpy(array)


@ft.shared
def realistic():
    """The Realistic phantom with noise (the default), its truth, and the All-segments surface
    and centerline with Tagged Fluid (as the main job runs them)."""
    source = simple.ColonCTPhantom(Preset="Realistic")
    image = ft.fetch(source, 0)
    truth = ft.fetch(source, 1)
    lumen = simple.ColonLumenSurface(Input=source, Scalars=["POINTS", "HU"], TaggedFluid=1, Segments=1)
    line = simple.ColonCenterline(Input=source, Scalars=["POINTS", "HU"], TaggedFluid=1, Segments=1)
    return dict(source=source, image=image, points=ft.points(truth), arc=ft.point_array(truth, "ArcLength"),
                lumen=lumen, line=line)


def arc_length_of(case, xyz):
    """The phantom's centerline arc length nearest to each point."""
    d = ((xyz[:, None, :] - case["points"][None, :, :]) ** 2).sum(axis=2)
    return case["arc"][np.argmin(d, axis=1)]


@ft.section
def surface_has_two_segments_in_order():
    """Two segments, SegmentId on points and cells, segment 0 before the collapse."""
    case = realistic()
    surface = ft.fetch(case["lumen"])
    ids = ft.point_array(surface, "SegmentId").astype(int)
    cells = cell_array(surface, "SegmentId").astype(int)
    ft.check(sorted(set(ids)) == [0, 1] and sorted(set(cells)) == [0, 1], "SegmentId 0 and 1 on points and cells")
    closed = field(case["image"], "CollapseClosedInterval_mm")
    s = arc_length_of(case, ft.points(surface)[::7])
    first, second = s[ids[::7] == 0], s[ids[::7] == 1]
    ft.check(np.percentile(first, 99) < closed[0] + 2.0 and np.percentile(second, 1) > closed[1] - 2.0,
             "segment 0 lies before the collapse (%.1f .. %.1f mm) and 1 after it (arc 99th %.1f, 1st %.1f)" % (
                 closed[0], closed[1], np.percentile(first, 99), np.percentile(second, 1)))
    volumes = field(surface, "SegmentVolume")
    lengths = field(surface, "SegmentAxisLength")
    ft.check(len(volumes) == 2 and volumes[0] > volumes[1] > 2.0, "segment volumes %s ml" % volumes)
    total = case["arc"][-1]
    ft.check_close(lengths.sum(), total, 0.25 * total, "the segments' axis lengths %s mm add up to about the "
                   "colon's %.1f mm" % (lengths, total))
    verdicts = surface.GetFieldData().GetAbstractArray("AirComponents").GetValue(0)
    ft.check("too thin" in verdicts and "edge of the volume's box" in verdicts,
             "the small bowel is too thin and the outside air touches the box's edges:\n%s" % verdicts)


@ft.section
def small_bowel_and_catheter_not_in_the_surface():
    """No surface point near the small bowel's capsule or the catheter."""
    case = realistic()
    image, xyz = case["image"], ft.points(ft.fetch(case["lumen"]))
    start, end = field(image, "SmallBowelStart_mm"), field(image, "SmallBowelEnd_mm")
    radius = field(image, "SmallBowelRadius_mm")[0]
    axis = end - start
    t = np.clip((xyz - start) @ axis / (axis @ axis), 0.0, 1.0)
    gap = np.linalg.norm(xyz - (start + t[:, None] * axis), axis=1) - radius
    ft.check(gap.min() > 2.0, "no surface within 2 mm of the small bowel (nearest %.2f mm)" % gap.min())
    tip = field(image, "CatheterTipArcLength_mm")[0]
    outer = field(image, "CatheterRadii_mm")[1]
    line = case["points"][case["arc"] <= tip + 1.0]
    nearest = min(np.min(np.linalg.norm(xyz - p, axis=1)) for p in line[::4])
    ft.check(nearest > outer + 2.0, "no surface within %.1f mm of the catheter (nearest %.2f)" % (outer + 2.0, nearest))


@ft.section
def centerline_per_segment_and_coverage():
    """A polyline per segment, in colon order, reaching the collapse; the gap between them
    within a few mm of the analytic closed interval."""
    case = realistic()
    line = ft.fetch(case["line"])
    ft.check(line.GetNumberOfLines() == 2, "two polylines (%d)" % line.GetNumberOfLines())
    ids = ft.point_array(line, "SegmentId").astype(int)
    ft.check(sorted(set(cell_array(line, "SegmentId").astype(int))) == [0, 1], "SegmentId on the cells")
    xyz = ft.points(line)
    closed = field(case["image"], "CollapseClosedInterval_mm")
    ends = [arc_length_of(case, xyz[ids == k][[0, -1]]) for k in (0, 1)]
    ft.check(ends[0][0] < 2.0 and ends[0][1] < ends[1][0] and ends[1][1] > case["arc"][-1] - 3.0,
             "segment 0 from the entry to the collapse, 1 from the collapse to the exit: %s" % ends)
    ft.check_close(ends[0][1], closed[0], 3.0, "segment 0 ends at the collapse's start (arc length)")
    ft.check_close(ends[1][0], closed[1], 3.0, "segment 1 starts at the collapse's end (arc length)")
    gap = field(line, "GapLength")
    width = closed[1] - closed[0]
    ft.check(len(gap) == 1 and width <= gap[0] <= width + 6.0,
             "gap %.2f mm against the closed interval's %.2f mm" % (gap[0], width))
    lengths, starts = field(line, "SegmentLength"), field(line, "SegmentStart")
    ft.check_close(field(line, "CoveredLength")[0], lengths.sum(), 1e-9, "covered length = sum of the lengths")
    ft.check_close(starts[1], lengths[0] + gap[0], 1e-9, "segment 1 starts after segment 0 and the gap")
    # The lines' continuations into the collapse's caps follow the lumen's axis: within 20 mm of
    # the collapse the lines keep within 0.5 mm of the phantom's centerline (continued straight
    # along the end tangent, segment 1's ran 17.5 mm through the colon's bend and 4.4 mm off it).
    s = arc_length_of(case, xyz)
    near = np.abs(s - 0.5 * (closed[0] + closed[1])) < 20.0
    dense = np.linspace(0.0, case["arc"][-1], 4000)
    axis = np.array([np.interp(dense, case["arc"], case["points"][:, c]) for c in range(3)]).T
    off = np.sqrt(((xyz[near][:, None, :] - axis[None, :, :]) ** 2).sum(axis=2)).min(axis=1)
    ft.check(near.sum() >= 20 and off.max() < 0.5,
             "near the collapse the lines keep within 0.5 mm of the phantom's centerline (%d points, up to "
             "%.2f mm off)" % (near.sum(), off.max()))
    arc = ft.point_array(line, "ArcLength")
    ft.check(abs(arc[ids == 1][0]) < 1e-9 and abs(arc[ids == 1][-1] - lengths[1]) < 1e-6,
             "each line's ArcLength runs from 0 to its length")


@ft.section
def flatten_per_segment():
    """Colon Flatten Segment k gives segment k's sheet; -1 all sheets laid along the colon."""
    case = realistic()
    sheets = []
    for k in (0, 1):
        flat = simple.ColonFlatten(Input=case["lumen"], Centerline=case["line"], Segment=k)
        sheet = ft.fetch(flat)
        ft.check(sheet.GetNumberOfPoints() > 1000, "segment %d's sheet has %d points" % (k, sheet.GetNumberOfPoints()))
        ft.check(set(ft.point_array(sheet, "SegmentId").astype(int)) == {k}, "its SegmentId is %d" % k)
        ft.check(field(sheet, "FoldedTriangles")[0] <= 5, "segment %d: few folded triangles" % k)
        ft.check_close(field(sheet, "ClosedEndFraction")[0], 0.1, 1e-12,
                       "segment %d's closed end opened where the lumen's radius is a tenth of its typical one" % k)
        sheets.append(sheet)
    # The ends the collapse closes are opened deep in the narrowing into it, where the lumen's
    # radius is a tenth of its typical one: segment 0's sheet ends, and segment 1's begins, on the
    # narrowing wall (opened 2 mm before the lines' ends they stopped 0.7 and 1.9 mm short of it,
    # the stretch's end bands on the feet of the folds beside the collapse).
    fields = case["image"].GetFieldData()
    centre = fields.GetArray("CollapseArcLength_mm").GetValue(0)
    half = 0.5 * fields.GetArray("CollapseWidth_mm").GetValue(0)
    closed = [fields.GetArray("CollapseClosedInterval_mm").GetValue(i) for i in (0, 1)]
    for k, sheet in enumerate(sheets):
        x = ft.points(sheet)[:, 0]
        at_end = x >= x.max() - 0.5 if k == 0 else x <= x.min() + 0.5
        s = float(np.median(arc_length_of(case, ft.point_array(sheet, "OriginalCoordinates")[at_end])))
        # Deep in the narrowing: within 3 mm of where the lumen closes (opened where the radius
        # was half the typical one, they stopped 3.3 and 4.6 mm from it).
        if k == 0:
            ok = max(centre - half, closed[0] - 3.0) < s < closed[0]
        else:
            ok = closed[1] < s < min(centre + half, closed[1] + 3.0)
        ft.check(ok, "segment %d's sheet %s at s = %.2f mm, deep in the narrowing wall (%.2f .. %.2f mm, within "
                 "3 mm of where the lumen closes)" % (
                     k, "ends" if k == 0 else "begins", s,
                     *((max(centre - half, closed[0] - 3.0), closed[0]) if k == 0 else
                       (closed[1], min(centre + half, closed[1] + 3.0)))))
    all_flat = simple.ColonFlatten(Input=case["lumen"], Centerline=case["line"], Segment=-1)
    both = ft.fetch(all_flat)
    ft.check(both.GetNumberOfPoints() == sum(s.GetNumberOfPoints() for s in sheets), "-1: both sheets")
    ft.check(list(field(both, "SegmentClosedEndFraction")) == [0.1, 0.1], "-1: SegmentClosedEndFraction per segment")
    x, ids = ft.points(both)[:, 0], ft.point_array(both, "SegmentId").astype(int)
    ft.check(x[ids == 1].min() > x[ids == 0].max(), "-1: segment 1's sheet lies after segment 0's along x")
    # LumenPointId refers to the whole surface: the sheet's original coordinates are its points.
    surface = ft.points(ft.fetch(case["lumen"]))
    lumen_ids = ft.point_array(sheets[1], "LumenPointId").astype(int)
    original = ft.point_array(sheets[1], "OriginalCoordinates")
    inputs = np.flatnonzero(np.linalg.norm(surface[lumen_ids] - original, axis=1) < 1e-6)
    ft.check(len(inputs) > 0.9 * len(lumen_ids), "LumenPointId of segment 1 indexes the whole surface")
    ft.expect_error(simple.ColonFlatten(Input=case["lumen"], Centerline=case["line"], Segment=2),
                    "does not exist")


@ft.section
def no_colon_segment_names_each_rule():
    """A minimum volume above every component: the error lists each component and its rule."""
    case = realistic()
    for proxy in (simple.ColonLumenSurface, simple.ColonCenterline):
        bad = proxy(Input=case["source"], Scalars=["POINTS", "HU"], Segments=1, MinimumSegmentVolume=1000.0)
        text = ft.expect_error(bad, "no air component is a colon segment")
        for fragment in ("#0:", "#1:", "#2:", "#3:", "edge of the volume's box", "too small", "seed point",
                         "Minimum Segment Volume", " ml, voxels i "):
            ft.check(fragment in text, "%s: the error names %r" % (proxy.__name__, fragment))
    thin = simple.ColonLumenSurface(Input=case["source"], Scalars=["POINTS", "HU"], Segments=1,
                                    MinimumSegmentRadius=30.0, MaximumSegmentRadius=40.0)
    ft.check("too thin" in ft.expect_error(thin, "no air component is a colon segment"), "too thin named")
    flat = simple.ColonFlatten(Input=simple.ColonLumenSurface(Input=case["source"], Scalars=["POINTS", "HU"]),
                               Centerline=case["line"])
    ft.expect_error(flat, "Only the centerline carries the cell array SegmentId")


ft.run_sections()
