"""The Colon CT Phantom source in pvbatch: numbers from its three outputs (volume, true
centerline, feature table), reproducibility, files written in inline binary VTK XML and read
back, and an error with empty outputs for each kind of bad property."""
import math
import os
from types import SimpleNamespace

import numpy as np

import foldremoval_testing as ft

simple = ft.load_plugin()
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkFiltersCore import vtkProbeFilter


def column(table, name):
    array = table.GetColumnByName(name)
    if array is None:
        ft.fail("table column %r missing" % name)
    if hasattr(array, "GetValue") and array.GetClassName() == "vtkStringArray":
        return [array.GetValue(i) for i in range(array.GetNumberOfValues())]
    return vtk_to_numpy(array)


def volume_arrays(image):
    dims = image.GetDimensions()
    shape = (dims[2], dims[1], dims[0])  # VTK order: x fastest
    return {name: ft.point_array(image, name).reshape(shape) for name in ("HU", "FeatureId", "FeatureType")}


@ft.shared
def default_phantom_data():
    """The default phantom's proxy, its three outputs and its volume's arrays."""
    source = simple.ColonCTPhantom()
    image = ft.fetch(source, 0)
    line = ft.fetch(source, 1)
    table = ft.fetch(source, 2)
    return SimpleNamespace(source=source, image=image, line=line, table=table, noisy=volume_arrays(image))


@ft.shared
def noise_free_phantom():
    """The default phantom's noise-free twin: the same geometry, so noise = noisy - clean and
    the clean values tell which voxels are deep in the lumen, in tissue and in the outside
    air. (proxy, volume arrays)."""
    clean_source = simple.ColonCTPhantom(NoiseSigma=0.0)
    return clean_source, volume_arrays(ft.fetch(clean_source, 0))


@ft.section
def default_phantom():
    """Default ("Test (small)") phantom."""
    d = default_phantom_data()
    source, image, line, table, noisy = d.source, d.image, d.line, d.table, d.noisy

    ft.check(image.GetDimensions() == (80, 80, 100), "volume is 80 x 80 x 100 voxels (got %s)" % (image.GetDimensions(),))
    ft.check(np.allclose(image.GetSpacing(), (0.8, 0.8, 1.0)), "spacing 0.8 0.8 1.0 mm")
    ft.check(image.GetPointData().GetScalars().GetName() == "HU", "point scalars are HU")
    ft.check(image.GetPointData().GetScalars().GetDataTypeAsString() == "float", "HU is float")
    for name in ("FeatureId", "FeatureType"):
        ft.check(image.GetPointData().GetArray(name).GetDataTypeAsString() == "int", name + " is int")
    info = source.GetDataInformation().DataInformation
    ft.check(info.GetNumberOfPoints() == 640000, "ParaView's data information sees 640000 points")

    clean_source, clean = noise_free_phantom()
    hu, hu0 = noisy["HU"].astype(np.float64), clean["HU"].astype(np.float64)
    sigma = 25.0
    noise = hu - hu0
    ft.check_close(noise.mean(), 0.0, 3 * sigma / math.sqrt(noise.size), "mean noise (HU)")
    ft.check_close(noise.std(), sigma, 0.01 * sigma, "noise standard deviation (HU)")

    dims = image.GetDimensions()
    k, j, i = np.meshgrid(np.arange(dims[2]), np.arange(dims[1]), np.arange(dims[0]), indexing="ij")
    # The body is a cylinder along z of radius 0.94 x 31.6 mm = 37.1 voxels around the centre.
    from_axis = np.hypot(i - 39.5, j - 39.5)
    air = np.abs(hu0 + 1000.0) < 0.01
    tissue = np.abs(hu0 - 40.0) < 0.01
    regions = [("lumen", air & (from_axis < 33.0), -1000.0), ("tissue", tissue, 40.0),
               ("outside air", air & (from_axis > 41.5), -1000.0)]
    for name, mask, expected in regions:
        n = int(mask.sum())
        ft.check(n > 10000, "%s has %d deep voxels" % (name, n))
        ft.check_close(hu[mask].mean(), expected, 3 * sigma / math.sqrt(n), "mean HU in the %s" % name)
        ft.check_close(hu[mask].std(), sigma, 0.03 * sigma, "HU std in the %s" % name)
    ft.check(hu0.min() >= -1000.0 - 1e-3 and hu0.max() <= 40.0 + 1e-3, "noise-free HU within [-1000, 40]")
    # The mid value occurs: the wall is partial-volume blurred, not a step.
    between = ((hu0 > -900) & (hu0 < -100)).sum()
    ft.check(between > 5000, "%d voxels in the blurred wall between -900 and -100 HU" % between)

    # True centerline.
    points = ft.points(line)
    arc = ft.point_array(line, "ArcLength")
    radius = ft.point_array(line, "Radius")
    ft.check(line.GetNumberOfCells() == 1 and line.GetCell(0).GetNumberOfPoints() == len(points),
             "the centerline is one polyline through all %d points" % len(points))
    chords = np.linalg.norm(np.diff(points, axis=0), axis=1)
    ft.check(np.all(np.diff(arc) > 0), "ArcLength increases")
    ft.check_close(arc[0], 0.0, 1e-9, "ArcLength at the entry face")
    ft.check_close(arc[-1], chords.sum(), 1e-3, "ArcLength at the exit = polyline length (mm)")
    ft.check(100.0 < arc[-1] < 115.0, "the S-curve is %.2f mm long inside the 99 mm volume" % arc[-1])
    ft.check_close(len(points), math.floor(arc[-1] / 0.5) + 2, 1, "number of centerline samples (0.5 mm step)")
    ft.check_close(points[0][2], 0.0, 1e-6, "centerline enters through z = 0")
    ft.check_close(points[-1][2], 99.0, 1e-6, "centerline leaves through z = 99 mm")
    ft.check_close(radius.max(), 11.0, 1e-6, "largest radius = lumen radius (mm)")
    ft.check_close(radius.min(), 3.0, 0.01, "smallest radius = crest polyp's apex (11 - 4 - 4 mm)")
    for name in ("Tangent", "Normal", "Binormal"):
        frame = ft.point_array(line, name)
        ft.check(np.allclose(np.linalg.norm(frame, axis=1), 1.0, atol=1e-9), name + " is unit length")
    tangent, normal = ft.point_array(line, "Tangent"), ft.point_array(line, "Normal")
    ft.check(np.abs((tangent * normal).sum(axis=1)).max() < 1e-9, "Normal is perpendicular to Tangent")
    # The centerline runs through the lumen: the noise-free HU along it is air.
    probe = vtkProbeFilter()
    probe.SetInputData(line)
    probe.SetSourceData(ft.fetch(clean_source, 0))
    probe.Update()
    along = vtk_to_numpy(probe.GetOutput().GetPointData().GetArray("HU"))
    ft.check(along.max() < -990.0, "noise-free HU along the true centerline at most %.2f" % along.max())

    # Feature table.
    ids = column(table, "FeatureId")
    types = column(table, "FeatureType")
    ft.check(table.GetNumberOfRows() == 8, "8 features: wall, 4 folds, 3 polyps (got %d)" % table.GetNumberOfRows())
    ft.check(list(ids) == list(range(8)), "FeatureId counts from 0 by row")
    ft.check(list(types) == [0, 1, 1, 1, 1, 2, 2, 2], "FeatureType per row %s" % list(types))
    extent = column(table, "AngularExtent")
    ft.check(sorted(np.round(extent[1:5], 4)) == [0.3333, 1.0, 1.0, 1.0], "three full-ring folds and one partial (1/3) fold")
    ft.check(sorted(column(table, "Placement")[5:]) == [0, 1, 2], "polyps on the wall, a fold crest and a fold side")
    ft.check(np.allclose(column(table, "Radius_mm")[5:], 4.0), "polyp radius 4 mm")
    ft.check(np.allclose(column(table, "Height_mm")[1:5], 4.0), "fold height 4 mm")
    ft.check(all(0.0 < s < arc[-1] for s in column(table, "ArcLength_mm")[1:]), "features lie along the centerline")
    # Labels in the volume at the polyps' centres.
    origin, spacing = np.array(image.GetOrigin()), np.array(image.GetSpacing())
    centres = np.stack([column(table, "CenterX_mm"), column(table, "CenterY_mm"), column(table, "CenterZ_mm")], axis=1)
    for row in range(5, 8):
        ii, jj, kk = np.rint((centres[row] - origin) / spacing).astype(int)
        ft.check(noisy["FeatureId"][kk, jj, ii] == row and noisy["FeatureType"][kk, jj, ii] == 2,
                 "voxel at polyp %d's centre is labelled with it" % row)
    counts = np.bincount(noisy["FeatureId"].ravel(), minlength=8)
    ft.check(np.all(counts[1:] > 100), "every feature labels voxels (%s)" % counts.tolist())
    ft.check(np.array_equal(np.unique(noisy["FeatureType"]), [0, 1, 2]), "FeatureType values are 0, 1, 2")


@ft.section
def reproducibility():
    """Reproducibility."""
    noisy = default_phantom_data().noisy
    again = volume_arrays(ft.fetch(simple.ColonCTPhantom(), 0))
    ft.check(np.array_equal(again["HU"], noisy["HU"]), "the same seed gives the identical volume")
    other = volume_arrays(ft.fetch(simple.ColonCTPhantom(RandomSeed=7), 0))
    ft.check((other["HU"] != noisy["HU"]).mean() > 0.99, "another seed gives other noise")
    ft.check(np.array_equal(other["FeatureId"], noisy["FeatureId"]), "the labels do not depend on the seed")


@ft.section
def files():
    """Files: inline binary VTK XML, read back."""
    d = default_phantom_data()
    source, image, line, noisy = d.source, d.image, d.line, d.noisy
    origin, spacing = np.array(image.GetOrigin()), np.array(image.GetSpacing())
    points, radius = ft.points(line), ft.point_array(line, "Radius")
    out = ft.output_dir()
    vti = os.path.join(out, "ColonCTPhantom.vti")
    vtp = os.path.join(out, "ColonCTPhantomCenterline.vtp")
    for path in (vti, vtp):
        if os.path.exists(path):
            os.remove(path)
    writer = simple.XMLImageDataWriter(Input=simple.OutputPort(source, 0), FileName=vti, DataMode="Binary")
    writer.UpdatePipeline()
    writer = simple.XMLPolyDataWriter(Input=simple.OutputPort(source, 1), FileName=vtp, DataMode="Binary")
    writer.UpdatePipeline()
    with open(vti, "rb") as f:
        head = f.read(4096)
    ft.check(b'format="binary"' in head and b"AppendedData" not in head, "the .vti is inline binary")
    back = ft.fetch(simple.XMLImageDataReader(FileName=[vti]), 0)
    ft.check(back.GetDimensions() == (80, 80, 100), "the .vti reads back with 80 x 80 x 100 voxels")
    back_arrays = volume_arrays(back)
    for name in ("HU", "FeatureId", "FeatureType"):
        ft.check(np.array_equal(back_arrays[name], noisy[name]), "%s reads back unchanged" % name)
    ft.check(np.allclose(back.GetSpacing(), spacing) and np.allclose(back.GetOrigin(), origin), "spacing and origin read back")
    back_line = ft.fetch(simple.XMLPolyDataReader(FileName=[vtp]), 0)
    ft.check(back_line.GetNumberOfPoints() == len(points), "the .vtp reads back with %d points" % len(points))
    ft.check(np.allclose(ft.points(back_line), points) and np.allclose(ft.point_array(back_line, "Radius"), radius),
             "centerline points and Radius read back unchanged")


@ft.section
def fold_profile():
    """Fold profile: half-sine (default) or raised cosine; the same table and labels."""
    d = default_phantom_data()
    source, table = d.source, d.table
    _, clean = noise_free_phantom()
    hu0 = clean["HU"].astype(np.float64)
    profile = source.SMProxy.GetProperty("FoldProfile").GetElement(0)
    ft.check(source.FoldProfile == "Half-sine" and profile == 1,
             "FoldProfile defaults to the half-sine (%r, %d)" % (source.FoldProfile, profile))
    raised_source = simple.ColonCTPhantom(NoiseSigma=0.0, FoldProfile="Raised cosine")
    raised = volume_arrays(ft.fetch(raised_source, 0))
    raised_table = ft.fetch(raised_source, 2)
    for name in ("FeatureType", "Placement", "Width_mm", "Height_mm", "ArcLength_mm", "Angle_rad", "Radius_mm"):
        ft.check(np.allclose(column(raised_table, name), column(table, name)), "raised cosine: the same %s" % name)
    # Fold crests and the polyps on the wall or a crest stay put; the polyp on a fold's side sits
    # on the flank, which is h / 2 high a quarter of the width from the base instead of
    # h / sqrt(2): its centre moves 4 (1 / sqrt(2) - 1 / 2) = 0.83 mm away from the centerline.
    centre_names = ("CenterX_mm", "CenterY_mm", "CenterZ_mm")
    moved = np.linalg.norm(np.stack([column(raised_table, n) - column(table, n) for n in centre_names], axis=1), axis=1)
    side = column(table, "Placement") == 2
    ft.check(np.all(moved[~side] < 1e-9), "raised cosine: fold crests and the other polyps keep their centres")
    ft.check_close(moved[side][0], 4.0 * (1 / math.sqrt(2) - 0.5), 0.01, "raised cosine: the side polyp's centre moves (mm)")
    fold_counts = [(clean["FeatureId"] == k).sum() for k in range(1, 5)]
    raised_counts = [(raised["FeatureId"] == k).sum() for k in range(1, 5)]
    ft.check(all(abs(a - b) < 0.1 * a for a, b in zip(fold_counts, raised_counts)),
             "raised cosine: about as many fold-labelled voxels per fold (%s vs %s)" % (raised_counts, fold_counts))
    # Only the folds change: between the base and the crest the half-sine is higher
    # (h / sqrt(2) against h / 2 at a quarter of the width), so more voxels are tissue there.
    fold_voxels = (clean["FeatureType"] == 1)
    changed = np.abs(raised["HU"].astype(np.float64) - hu0) > 1.0
    ft.check(changed.sum() > 1000, "raised cosine: %d voxels differ from the half-sine's volume" % changed.sum())
    ft.check(changed[~fold_voxels].sum() < 0.2 * changed.sum(),
             "raised cosine: the voxels that differ are mostly fold-labelled (%d of %d elsewhere)"
             % (changed[~fold_voxels].sum(), changed.sum()))
    ft.check(hu0[fold_voxels].mean() > raised["HU"][fold_voxels].mean() + 10.0,
             "half-sine folds are fuller: mean HU over fold voxels %.1f vs %.1f"
             % (hu0[fold_voxels].mean(), raised["HU"][fold_voxels].mean()))


@ft.section
def sharp_bend():
    """Sharp bend preset."""
    bend = simple.ColonCTPhantom(Preset="Sharp bend")
    bend_line = ft.points(ft.fetch(bend, 1))
    a, b, c = bend_line[:-2], bend_line[1:-1], bend_line[2:]
    area2 = np.linalg.norm(np.cross(b - a, c - a), axis=1)
    ok = area2 > 1e-9
    circle = (np.linalg.norm(b - a, axis=1) * np.linalg.norm(c - b, axis=1) * np.linalg.norm(c - a, axis=1))[ok] / (2 * area2[ok])
    ft.check_close(circle.min(), 22.0, 0.5, "sharp bend: smallest radius of curvature (mm, 2 x lumen radius)")
    bend_image = ft.fetch(bend, 0)
    bounds = bend_image.GetBounds()
    ft.check_close(bend_line[0][2], bounds[4], 1e-6, "sharp bend enters through z = min")
    ft.check_close(bend_line[-1][0], bounds[1], 1e-6, "sharp bend leaves through x = max")


@ft.section
def partial_folds():
    """Partial folds preset: the Test volume with folds 2 to 4 partial, polyps on two of them."""
    source = simple.ColonCTPhantom(Preset="Partial folds", NoiseSigma=0.0)
    image, table = ft.fetch(source, 0), ft.fetch(source, 2)
    ids = volume_arrays(image)["FeatureId"]
    ft.check(image.GetDimensions() == (80, 80, 100), "the Test preset's 80 x 80 x 100 voxels")
    # Feature table: one full ring and three thirds of the circumference at 0, -90, -150 degrees.
    ft.check(list(column(table, "FeatureType")) == [0, 1, 1, 1, 1, 2, 2, 2], "wall, 4 folds, 3 polyps")
    ft.check(np.allclose(column(table, "AngularExtent")[1:5], [1, 1 / 3, 1 / 3, 1 / 3]), "fold 1 a full ring, folds 2-4 partial")
    ft.check(np.allclose(np.degrees(column(table, "Angle_rad")[2:5]), [0, -90, -150]), "the partial folds at 0, -90, -150 degrees")
    # Polyps: on the wall, on fold 3's crest and on fold 4's side, at those folds' angles.
    ft.check(list(column(table, "Placement")[5:]) == [0, 1, 2], "polyps on the wall, a crest, a side")
    ft.check(list(column(table, "HostFeatureId")[5:]) == [0, 3, 4], "the polyps' hosts: wall, fold 3, fold 4")
    ft.check(np.allclose(column(table, "Angle_rad")[6:], column(table, "Angle_rad")[3:5]), "polyps at their folds' angles")
    # Labels: every feature labels voxels; a partial fold about a third as many as the full ring.
    counts = np.bincount(ids.ravel(), minlength=8)
    ft.check(np.all(counts[1:] > 100), "every feature labels voxels (%s)" % counts.tolist())
    ft.check(np.all((counts[2:5] > 0.2 * counts[1]) & (counts[2:5] < 0.45 * counts[1])),
             "partial folds label about a third of the full ring's voxels (%s vs %d)" % (counts[2:5].tolist(), counts[1]))
    origin, spacing = np.array(image.GetOrigin()), np.array(image.GetSpacing())
    for row in range(5, 8):
        centre = [column(table, name)[row] for name in ("CenterX_mm", "CenterY_mm", "CenterZ_mm")]
        ii, jj, kk = np.rint((centre - origin) / spacing).astype(int)
        ft.check(ids[kk, jj, ii] == row, "voxel at polyp %d's centre is labelled with it" % row)


@ft.section
def custom_without_polyps():
    """Custom without polyps."""
    plain = simple.ColonCTPhantom(Preset="Custom", PolypRadius=0.0, NumberOfFolds=3, PartialFolds=0)
    plain_table = ft.fetch(plain, 2)
    ft.check(plain_table.GetNumberOfRows() == 4, "Custom, 3 full folds, no polyps: 4 table rows")
    ft.check(np.allclose(column(plain_table, "AngularExtent")[1:], 1.0), "PartialFolds off: full rings only")


@ft.section
def bad_properties():
    """Bad properties: a clear error and empty outputs."""
    bad_cases = [
        (dict(Dimensions=[0, 80, 100]), "zero-size volume"),
        (dict(Dimensions=[80, -3, 100]), "zero-size volume"),
        (dict(Spacing=[0.8, -1.0, 1.0]), "Spacing must be positive"),
        (dict(Spacing=[0.0, 0.8, 1.0]), "Spacing must be positive"),
        (dict(PolypRadius=-2.0), "PolypRadius must be positive"),
        (dict(LumenRadius=40.0), "too big for the volume"),
        (dict(LumenRadius=0.0), "LumenRadius must be positive"),
        (dict(FoldHeight=11.0), "not below LumenRadius"),
        (dict(NumberOfFolds=30), "do not fit"),
        (dict(Dimensions=[2000, 2000, 1000]), "more than the limit"),
        (dict(Spacing=[4.5, 4.5, 4.5], Dimensions=[20, 20, 25]), "coarser than"),
        (dict(NoiseSigma=-5.0), "NoiseSigma"),
        (dict(BlurSigma=-0.5), "BlurSigma"),
    ]
    for properties, fragment in bad_cases:
        bad = simple.ColonCTPhantom(Preset="Custom", **properties)
        ft.expect_error(bad, fragment)
        with ft.CapturedMessages():
            bad_line = simple.servermanager.Fetch(bad, idx=1)
            bad_table = simple.servermanager.Fetch(bad, idx=2)
        ft.check(bad_line.GetNumberOfPoints() == 0 and bad_table.GetNumberOfRows() == 0,
                 "centerline and feature table are empty too")
        simple.Delete(bad)
    # A preset with a bad image property fails too, and fixing it recovers.
    broken = simple.ColonCTPhantom(Preset="Sharp bend", NoiseSigma=-1.0)
    ft.expect_error(broken, "NoiseSigma")
    broken.NoiseSigma = 10.0
    ft.check(ft.fetch(broken, 0).GetNumberOfPoints() == 128 * 64 * 112, "fixing the property recovers the volume")
    # A source that had produced a volume empties its outputs when a property goes bad.
    clean_source = ft.updated(simple.ColonCTPhantom(NoiseSigma=0.0))
    clean_source.Preset = "Custom"
    clean_source.Spacing = [0.8, 0.8, -1.0]
    ft.expect_error(clean_source, "Spacing must be positive")



@ft.section
def whole_colon():
    """Whole colon preset: its grid, a slab of six slices through the flexures' height (the whole
    volume is 157 M voxels), its true centerline and feature table."""
    source = simple.ColonCTPhantom(Preset="Whole colon", NoiseSigma=0.0)
    algorithm = source.GetClientSideObject()
    algorithm.UpdateInformation()
    algorithm.UpdateExtent((0, 511, 0, 511, 437, 442))
    image = algorithm.GetOutputDataObject(0)
    ft.check(image.GetExtent() == (0, 511, 0, 511, 437, 442) and
             np.allclose(image.GetSpacing(), (0.7, 0.7, 1.0)), "a slab of the 512 x 512 x 600 voxels of 0.7 x 0.7 x 1 mm")
    hu, ids = ft.point_array(image, "HU"), ft.point_array(image, "FeatureId")
    line, table = algorithm.GetOutputDataObject(1), algorithm.GetOutputDataObject(2)
    s = vtk_to_numpy(line.GetPointData().GetArray("ArcLength"))
    radius = vtk_to_numpy(line.GetPointData().GetArray("Radius"))
    ft.check_close(s[-1], 1536.7, 0.1, "the true centerline's length (mm)")
    # The lumen radius along the colon, where no fold or polyp is nearer: the sigmoid's 12 mm,
    # the caecum's 22 mm.
    ft.check_close(radius[(s > 200) & (s < 400)].max(), 12.0, 0.1, "sigmoid: largest distance to the wall (mm)")
    ft.check_close(radius[s > 1450].max(), 22.0, 0.1, "caecum: largest distance to the wall (mm)")
    types, extents = column(table, "FeatureType"), column(table, "AngularExtent")
    folds, polyps = types == 1, types == 2
    ft.check(folds.sum() == 66 and (extents[folds] < 1).sum() == 44 and polyps.sum() == 13,
             "66 folds, 44 of them partial, 13 polyps (%d, %d, %d)" % (folds.sum(), (extents[folds] < 1).sum(), polyps.sum()))
    # The slab, at the height of the flexures' tops, cuts both flexures where the colon runs
    # nearly level: lumen air, and the labels of the folds and polyps there.
    ft.check((hu < -900).sum() > 3 * 6 * 1000, "the slab holds lumen air of several parts of the colon (%d voxels)" % (hu < -900).sum())
    labelled = set(np.unique(ids[ids > 0]).tolist())
    ft.check(len(labelled) >= 4 and all(types[i] in (1, 2) for i in labelled),
             "the slab's voxels carry the labels of folds or polyps there (%s)" % sorted(labelled))


ft.run_sections()
print("Colon CT Phantom: all checks passed")
