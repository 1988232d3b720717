"""The main job's polyp candidates (candidates.csv) and its reader's pictures (dissection.png,
candidate_<id>.png): on the built-in phantom with its labels each polyp's row lands on the
phantom's own polyp (its apex in 3-D, the voxel that carries its label); a volume placed
elsewhere (shifted origin, other spacing, a rotating direction matrix) gives the same voxels;
the pictures have their promised sizes and show the rings where the candidates are.
The built-in phantom's results are the MainJob test's (fixture MainJobResults)."""
import contextlib
import csv
import io
import os
import shutil

import numpy as np

import foldremoval_testing as ft

simple = ft.load_plugin()
import main_job  # noqa: E402
from foldremoval_job import candidates as cand  # noqa: E402
from foldremoval_job import options, report, volumes  # noqa: E402
from foldremoval_job.messages import JobError  # noqa: E402
from vtkmodules.vtkCommonDataModel import vtkImageData  # noqa: E402
from vtkmodules.vtkIOXML import vtkXMLImageDataWriter, vtkXMLPolyDataReader  # noqa: E402
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402
from vtkmodules.vtkCommonCore import reference as vtk_mutable  # noqa: E402

RESULTS = os.path.join(ft.output_dir(), "main_job")
MARKER = np.array(cand.MARKER_RGB) * 255.0


def read_candidates(folder):
    path = os.path.join(folder, cand.CANDIDATES_FILE)
    ft.check(os.path.isfile(path), "%s was written" % path)
    with open(path) as f:
        reader = csv.DictReader(f)
        ft.check(tuple(reader.fieldnames) == cand.COLUMNS, "candidates.csv has the documented columns")
        return list(reader)


def position(row):
    return np.array([float(row[c]) for c in ("ApexX_mm", "ApexY_mm", "ApexZ_mm")])


def voxel(row):
    return np.array([int(row[c]) for c in ("VoxelI", "VoxelJ", "VoxelK")])


@ft.shared
def phantom():
    """The job's default phantom (the MainJob test ran the job on it): (image, feature table,
    true centerline points)."""
    volume, _ = volumes.phantom_volume(options.parse_args([]).phantom)
    return ft.fetch(volume), ft.feature_table(volume, 2), ft.points(ft.fetch(volume, 1))


@ft.shared
def builtin_candidates():
    ft.check(os.path.isdir(RESULTS), "the MainJob test left its results in %s" % RESULTS)
    return read_candidates(RESULTS)


def label_near(image, index, name="FeatureId"):
    """The labels of the voxels within one voxel of index (3x3x3)."""
    dims = image.GetDimensions()
    labels = vtk_to_numpy(image.GetPointData().GetArray(name)).reshape(dims[2], dims[1], dims[0])
    i, j, k = index
    return set(labels[max(k - 1, 0):k + 2, max(j - 1, 0):j + 2, max(i - 1, 0):i + 2].ravel().tolist())


@ft.section
def candidates_match_phantom_truth():
    image, features, centerline = phantom()
    rows = builtin_candidates()
    truth = {int(i): r for r, i in enumerate(features["FeatureId"]) if int(features["FeatureType"][r]) == 2}
    ft.check(sorted(int(r["FeatureId"]) for r in rows) == sorted(truth),
             "one candidate per labelled polyp of the phantom (%s)" % sorted(truth))
    ft.check([int(r["CandidateId"]) for r in rows] == list(range(1, len(rows) + 1)),
             "candidates are numbered 1..%d" % len(rows))
    sheet_x = [float(r["SheetX_mm"]) for r in rows]
    ft.check(sheet_x == sorted(sheet_x), "numbered along the sheet's x (the colon's axis)")
    origin, spacing = np.array(image.GetOrigin()), np.array(image.GetSpacing())
    with open(os.path.join(RESULTS, "metrics.csv")) as f:
        metrics = {int(float(r["FeatureId"])): r for r in csv.DictReader(f)}
    sheet = read_sheet(RESULTS)
    labels, original = ft.point_array(sheet, "FeatureId"), ft.point_array(sheet, "OriginalCoordinates")
    sheet_points, y_range = ft.points(sheet), sheet.GetBounds()[2:4]
    for row in rows:
        fid = int(row["FeatureId"])
        r = truth[fid]
        centre = np.array([features[c][r] for c in ("CenterX_mm", "CenterY_mm", "CenterZ_mm")])
        radius = features["Radius_mm"][r]
        # The polyp is a ball centred on the wall; its apex is the ball's point nearest the
        # true centerline's point opposite it.
        axis_point = centerline[np.argmin(np.linalg.norm(centerline - centre, axis=1))]
        inward = (axis_point - centre) / np.linalg.norm(axis_point - centre)
        apex_truth = centre + radius * inward
        apex = position(row)
        ft.check(row["Source"] == "labels", "polyp %d: measured from the volume's labels" % fid)
        # On a fold's flank "highest above its base" leans off the axis-ward direction a little.
        tolerance = 1.0 if int(features["Placement"][r]) == 0 else 2.0
        ft.check(np.linalg.norm(apex - apex_truth) < tolerance,
                 "polyp %d: apex %s within %.0f mm of the phantom's apex %s (%.2f mm)"
                 % (fid, apex.round(2), tolerance, apex_truth.round(2), np.linalg.norm(apex - apex_truth)))
        ft.check(abs(np.linalg.norm(apex - centre) - radius) < 0.6,
                 "polyp %d: the apex lies on the polyp's ball (%.2f mm from its centre, radius %.1f)"
                 % (fid, np.linalg.norm(apex - centre), radius))
        # The voxel index, mapped back with the volume's own origin and spacing.
        index = voxel(row)
        back = origin + index * spacing
        ft.check(np.all(np.abs(back - apex) <= 0.5 * spacing + 1e-6) and int(row["InsideVolume"]) == 1,
                 "polyp %d: voxel %s maps back to %s, the nearest voxel of the apex" % (fid, index, back.round(2)))
        ft.check(fid in label_near(image, index),
                 "polyp %d: the phantom labels its voxel %s (or a neighbour) with the polyp's id" % (fid, index))
        # Fold Metrics' measures of that polyp, as metrics.csv has them.
        measured = metrics[fid]
        for column, source in cand.MEASURE_COLUMNS:
            ft.check(abs(float(row[column]) - float(measured[source])) <= 1e-4 * max(1.0, abs(float(measured[source]))),
                     "polyp %d: %s %.4g is metrics.csv's %s" % (fid, column, float(row[column]), source))
        ft.check(2.0 * radius < float(row["Extent3D_mm"]) < 2.0 * radius + 3.0,
                 "polyp %d (ball of radius %.1f mm on the wall): %.2f mm across in 3-D (its labelled patch)"
                 % (fid, radius, float(row["Extent3D_mm"])))
        ft.check(float(row["MaxCurvature_per_mm"]) > 0.1 and float(row["ShapeIndex"]) > 0.4,
                 "polyp %d: a cap: max curvature %.3f /mm, cap shape index %.2f"
                 % (fid, float(row["MaxCurvature_per_mm"]), float(row["ShapeIndex"])))
        # Where the polyp lies on the stretched sheet (its FeatureId travels through the stretch).
        members = labels == fid
        apex_points = np.flatnonzero(np.all(np.abs(original - apex) < 1e-4, axis=1))
        ft.check(apex_points.size >= 1 and members[apex_points].any() and
                 np.allclose(sheet_points[apex_points[0], :2], [float(row["SheetX_mm"]), float(row["SheetY_mm"])], atol=1e-4),
                 "polyp %d: its apex is a point of the polyp on the sheet, at SheetX/SheetY" % fid)
        ft.check(int(float(measured["ApexPointId"])) in apex_points,
                 "polyp %d: the apex is Fold Metrics' ApexPointId (%s), its point farthest from its rim plane"
                 % (fid, measured["ApexPointId"]))
        y = sheet_points[members, 1]
        across = y.min() < y_range[0] + 1.0 and y.max() > y_range[1] - 1.0
        ft.check(int(row["AtCut"]) == int(across), "polyp %d: AtCut %s (its sheet points span y %.1f .. %.1f of %.1f .. %.1f)"
                 % (fid, row["AtCut"], y.min(), y.max(), y_range[0], y_range[1]))
        ft.check(float(row["SheetRadius_mm"]) <= float(row["Extent3D_mm"]) + 4.0,
                 "polyp %d: its footprint on the sheet reaches %.1f mm from the apex (%.1f mm across in 3-D)"
                 % (fid, float(row["SheetRadius_mm"]), float(row["Extent3D_mm"])))


def numeric(row):
    return {k: float(v) for k, v in row.items() if k != "Source"}


def read_sheet(folder):
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(os.path.join(folder, "sheet_stretched.vtp"))
    reader.Update()
    return reader.GetOutput()


def marker_share(pixels, centre, radius, samples=48):
    """The share of the pixels on a circle (column, row centre; radius in pixels) that have
    the marker's colour."""
    angles = np.linspace(0.0, 2.0 * np.pi, samples, endpoint=False)
    cols = np.rint(centre[0] + radius * np.cos(angles)).astype(int)
    rows = np.rint(centre[1] + radius * np.sin(angles)).astype(int)
    keep = (cols >= 0) & (cols < pixels.shape[1]) & (rows >= 0) & (rows < pixels.shape[0])
    colours = pixels[rows[keep], cols[keep]].astype(float)
    return float(np.mean(np.linalg.norm(colours - MARKER, axis=1) < 60.0)), int(keep.sum())


def is_marker(pixels):
    return np.linalg.norm(pixels.astype(float) - MARKER, axis=-1) < 60.0


@ft.section
def dissection_picture():
    rows = builtin_candidates()
    sheet = read_sheet(RESULTS)
    layout = cand.dissection_layout(sheet.GetBounds())
    pixels = cand.read_png(os.path.join(RESULTS, cand.DISSECTION_FILE))
    size = (pixels.shape[1], pixels.shape[0])
    ft.check(size == layout["size"], "dissection.png is %dx%d pixels, as its layout says %s" % (size + (layout["size"],)))
    length, width = np.ptp(ft.points(sheet)[:, 0]), np.ptp(ft.points(sheet)[:, 1])
    strips = len(layout["strips"])
    ft.check(length / strips <= cand.MAX_STRIP_ASPECT * width + 1e-6 and
             (strips == 1 or length / (strips - 1) > cand.MAX_STRIP_ASPECT * width),
             "the %.0f x %.0f mm sheet is cut into %d strip(s) of at most %.0f:1" % (length, width, strips, cand.MAX_STRIP_ASPECT))
    background = (np.array(cand.BACKGROUND_RGB) * 255).round()
    sheet_pixels = np.linalg.norm(pixels.astype(float) - background, axis=-1) > 30
    ft.check(0.6 < sheet_pixels.mean() < 0.97,
             "the sheet covers %.0f %% of the picture (the rest is the background margin)" % (100 * sheet_pixels.mean()))
    shading = pixels[sheet_pixels & ~is_marker(pixels)].astype(float).sum(axis=1)
    ft.check(shading.std() > 3.0 and len(np.unique(shading)) > 30,
             "the sheet is shaded: %d brightness levels, std %.1f" % (len(np.unique(shading)), shading.std()))
    for row in rows:
        x, y = float(row["SheetX_mm"]), float(row["SheetY_mm"])
        places = cand.dissection_pixels(layout, x, y)
        ft.check(len(places) >= 1, "candidate %s is in a strip" % row["CandidateId"])
        inner = cand.marker_radius(numeric(row))
        ring = (inner + 0.5 * cand.ring_width(inner)) / layout["mm_per_pixel"]
        for column, line in places:
            share, n = marker_share(pixels, (column, line), ring)
            ft.check(share > 0.7 and n > 24, "candidate %s: its ring is drawn %.0f px around (%.0f, %.0f): %.0f %% of %d pixels"
                     % (row["CandidateId"], ring, column, line, 100 * share, n))
            centre = pixels[int(round(line)), int(round(column))]
            ft.check(not is_marker(centre), "candidate %s: the polyp itself is not painted over (%s)"
                     % (row["CandidateId"], centre))
    # Marker colour only near candidates: 3 ring radii around each, nowhere else.
    marked = np.argwhere(is_marker(pixels))
    near = np.zeros(len(marked), bool)
    for row in rows:
        inner = cand.marker_radius(numeric(row)) / layout["mm_per_pixel"]
        # A polyp across the cut is ringed at both long edges.
        for x, y in cand.marker_centres(numeric(row), sheet.GetBounds()[2:4]):
            for column, line in cand.dissection_pixels(layout, x, y):
                near |= np.hypot(marked[:, 1] - column, marked[:, 0] - line) < 3.0 * inner
    ft.check(len(marked) > 0 and near.all(), "every one of the %d marker pixels is at a candidate" % len(marked))


@ft.section
def candidate_close_ups():
    rows = builtin_candidates()
    pngs = sorted(f for f in os.listdir(RESULTS) if f.startswith("candidate_") and f.endswith(".png"))
    ft.check(pngs == sorted(cand.candidate_picture_name(int(r["CandidateId"])) for r in rows),
             "one close-up per candidate (%s)" % pngs)
    for row in rows:
        pixels = cand.read_png(os.path.join(RESULTS, cand.candidate_picture_name(int(row["CandidateId"]))))
        ft.check((pixels.shape[1], pixels.shape[0]) == cand.CLOSE_UP_SIZE,
                 "candidate_%s.png is %dx%d" % (row["CandidateId"], pixels.shape[1], pixels.shape[0]))
        c = numeric(row)
        mm_per_pixel = 2.0 * cand.close_up_half_height(c) / cand.CLOSE_UP_SIZE[1]
        inner = cand.marker_radius(c)
        ring = (inner + 0.5 * cand.ring_width(inner)) / mm_per_pixel
        centre = (0.5 * cand.CLOSE_UP_SIZE[0], 0.5 * cand.CLOSE_UP_SIZE[1])
        share, n = marker_share(pixels, centre, ring)
        ft.check(share > 0.7, "candidate %s: the close-up is centred on it, ring %.0f px around the centre (%.0f %%)"
                 % (row["CandidateId"], ring, 100 * share))
        colours = len({tuple(p) for p in pixels.reshape(-1, 3)[::7]})
        ft.check(colours > 50, "candidate %s: the close-up is a shaded picture (%d colours)" % (row["CandidateId"], colours))


@ft.section
def long_sheet_in_strips():
    # A sheet 400 mm long and 60 mm wide (a long colon) with one bump: three strips of at most
    # 3:1, the bump ringed where the layout puts it, the gaps between strips background.
    plane = simple.Plane(Origin=[0.0, 0.0, 0.0], Point1=[400.0, 0.0, 0.0], Point2=[0.0, 60.0, 0.0],
                         XResolution=800, YResolution=120)
    bump = simple.Calculator(Input=plane, ResultArrayName="moved", CoordinateResults=1,
                             Function="coords + kHat * 4 * exp(-((coordsX - 250)^2 + (coordsY - 20)^2) / 9)")
    bump.UpdatePipeline()
    polyp = dict(CandidateId=1, FeatureId=9, Extent3D_mm=8.0, Height_mm=4.0, ApexX_mm=0.0, ApexY_mm=0.0,
                 ApexZ_mm=0.0, VoxelI=0, VoxelJ=0, VoxelK=0, SheetX_mm=250.0, SheetY_mm=20.0, SheetRadius_mm=5.0,
                 AtCut=0)
    folder = os.path.join(ft.output_dir(), "candidates_long_sheet")
    shutil.rmtree(folder, ignore_errors=True)
    os.makedirs(folder)
    layout = cand.write_pictures(bump, [polyp], folder)
    pixels = cand.read_png(os.path.join(folder, cand.DISSECTION_FILE))
    ft.check(len(layout["strips"]) == 3 and (pixels.shape[1], pixels.shape[0]) == layout["size"],
             "a 400 x 60 mm sheet: %d strips, %dx%d pixels" % (len(layout["strips"]), pixels.shape[1], pixels.shape[0]))
    ft.check(all(abs((b - a) / 60.0 - 400.0 / 180.0) < 1e-9 for a, b in layout["strips"]),
             "equal strips of %.2f:1" % ((layout["strips"][0][1] - layout["strips"][0][0]) / 60.0))
    background = (np.array(cand.BACKGROUND_RGB) * 255).round()
    h = layout["strip_height"]
    for k in (1, 2):
        gap = pixels[k * (h + layout["gap"]) - layout["gap"]:k * (h + layout["gap"])]
        ft.check(np.abs(gap.astype(float) - background).max() <= 2, "the gap above strip %d is background" % (k + 1))
        strip = pixels[k * (h + layout["gap"]):k * (h + layout["gap"]) + h]
        ft.check((np.linalg.norm(strip.astype(float) - background, axis=-1) > 30).mean() > 0.8,
                 "strip %d shows the sheet" % (k + 1))
    places = cand.dissection_pixels(layout, 250.0, 20.0)
    ft.check(len(places) == 1 and h + layout["gap"] <= places[0][1] < 2 * h + layout["gap"],
             "the bump at x = 250 mm is in the second strip (row %.0f)" % places[0][1])
    ring = (6.0 + 0.5 * cand.ring_width(6.0)) / layout["mm_per_pixel"]
    share, n = marker_share(pixels, places[0], ring)
    ft.check(share > 0.8, "its ring is drawn around it: %.0f %% of %d pixels" % (100 * share, n))
    # Shaded: the bump's flank facing away from the light is darker than the flat sheet.
    column, line = places[0]
    flat = pixels[int(line), int(column + 2.0 * ring)].astype(float).sum()
    flank = pixels[int(line), int(column + 1.5 / layout["mm_per_pixel"])].astype(float).sum()
    ft.check(flank < flat - 20, "the bump is shaded (flank %.0f, flat sheet %.0f)" % (flank, flat))
    ft.check(sorted(os.listdir(folder)) == [cand.candidate_picture_name(1), cand.DISSECTION_FILE],
             "the dissection and the one close-up are written (%s)" % sorted(os.listdir(folder)))


@ft.section
def voxel_index_with_direction():
    # A volume rotated by a direction matrix (and mirrored), shifted and with anisotropic
    # spacing: the index of a position agrees with VTK's own transform both ways.
    image = vtkImageData()
    image.SetExtent(-3, 40, 2, 50, 0, 30)
    image.SetOrigin(-120.5, 33.25, 410.0)
    image.SetSpacing(0.7, 0.9, 2.5)
    c, s = np.cos(0.4), np.sin(0.4)
    rotation = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, -1.0]])
    image.SetDirectionMatrix(*rotation.ravel())
    geometry = cand.image_geometry(image)
    rng = np.random.default_rng(7)
    index = rng.uniform([-3, 2, 0], [40, 50, 30], size=(20, 3))
    world = cand.index_to_world(geometry, index)
    for q, p in zip(index, world):
        expected = [0.0, 0.0, 0.0]
        image.TransformContinuousIndexToPhysicalPoint(*q, expected)
        ft.check(np.allclose(p, expected, atol=1e-9), "index %s -> world %s as VTK" % (q.round(2), p.round(3)))
    ft.check(np.allclose(cand.continuous_index(geometry, world), index, atol=1e-9), "world -> index inverts it")
    nearest, inside = cand.voxel_index(geometry, world)
    ft.check(np.array_equal(nearest, np.rint(index).astype(int)) and inside.all(), "nearest voxels, inside the extent")
    _, outside = cand.voxel_index(geometry, cand.index_to_world(geometry, [[41.0, 10.0, 5.0], [0.0, 1.0, 5.0]]))
    ft.check(not outside.any(), "indices beyond the extent (41 > 40, 1 < 2) are flagged outside")


@ft.section
def reader_geometry():
    # The placement the candidates use is the one of the volume as each reader gives it
    # (.vti with a direction matrix, .mha, .nii), read locally and through a fetched extract.
    from vtkmodules.vtkIOImage import vtkMetaImageWriter, vtkNIFTIImageWriter
    image, _, _ = phantom()
    moved = vtkImageData()
    moved.ShallowCopy(image)
    moved.SetOrigin(*SHIFTED_ORIGIN)
    moved.SetSpacing(0.7, 0.9, 1.3)
    folder = os.path.join(ft.output_dir(), "candidates_readers")
    shutil.rmtree(folder, ignore_errors=True)
    os.makedirs(folder)
    for name, writer_type, direction in (("moved.vti", vtkXMLImageDataWriter, DIRECTION), ("moved.mha", vtkMetaImageWriter, None),
                                         ("moved.nii", vtkNIFTIImageWriter, None)):
        moved.SetDirectionMatrix(*(np.eye(3) if direction is None else direction).ravel())
        writer = writer_type()
        writer.SetInputData(moved)
        writer.SetFileName(os.path.join(folder, name))
        if writer_type is vtkXMLImageDataWriter:
            writer.SetDataModeToBinary()
        writer.Write()
        reader, label = volumes.open_volume(os.path.join(folder, name))
        source, _, _ = volumes.hounsfield_source(reader, label, None)
        read = ft.fetch(source)
        for local in (True, False):
            geometry = cand.volume_geometry(source, local=local)
            ft.check(np.allclose(geometry["origin"], read.GetOrigin()) and np.allclose(geometry["spacing"], read.GetSpacing())
                     and geometry["extent"] == tuple(read.GetExtent()),
                     "%s (%s): origin %s, spacing %s, extent %s as read" % (name, "local" if local else "fetched",
                                                                            geometry["origin"], geometry["spacing"], geometry["extent"]))
            expected_direction = np.eye(3) if direction is None else direction
            ft.check(np.allclose(geometry["direction"], expected_direction), "%s: direction %s" % (name, geometry["direction"].tolist()))
            world = [0.0, 0.0, 0.0]
            read.TransformContinuousIndexToPhysicalPoint(12.0, 40.0, 77.0, world)
            index, inside = cand.voxel_index(geometry, world)
            ft.check(index.tolist() == [[12, 40, 77]] and inside.all(), "%s: voxel of %s is (12, 40, 77)" % (name, np.round(world, 2)))
    ft.check(np.allclose(cand.volume_geometry(source)["origin"], 0.0),
             "the NIfTI reader places the volume at origin 0 (documented in MainJob.md)")


@ft.section
def no_polyps_and_missing_arrays():
    # The Fold Phantom with its polyps relabelled as wall: no candidate, a header-only
    # candidates.csv, "none" in the summary.
    ids = simple.Calculator(Input=simple.FoldPhantom(), ResultArrayName="FeatureId", ResultArrayType="Int",
                            Function="FeatureId * (FeatureType < 2)")
    types = simple.Calculator(Input=ids, ResultArrayName="FeatureType", ResultArrayType="Int",
                              Function="FeatureType * (FeatureType < 2)")
    metrics = simple.FoldMetrics(Input=types)
    metrics.UpdatePipeline()
    rows = cand.polyp_candidates(metrics, None)
    ft.check(rows == [] and len(ft.feature_table(metrics, 1)["FeatureId"]) == 1,
             "a sheet with its fold alone has no candidate")
    path = os.path.join(ft.output_dir(), "candidates_none.csv")
    cand.write_candidates_csv(rows, path)
    with open(path) as f:
        lines = f.read().splitlines()
    ft.check(lines == [",".join(cand.COLUMNS)], "candidates.csv then holds the header only")
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        report.print_candidates(rows)
    ft.check("polyp candidates: none" in printed.getvalue(), "the summary says there is none")
    # Polyps on a surface without OriginalCoordinates (not a flattened colon): an error naming it.
    with_polyps = simple.FoldMetrics(Input=simple.FoldPhantom())
    with_polyps.UpdatePipeline()
    try:
        cand.polyp_candidates(with_polyps, None)
        ft.fail("polyps without OriginalCoordinates were mapped back")
    except JobError as error:
        ft.check("OriginalCoordinates" in str(error) and "2 polyp" in str(error),
                 "polyps without OriginalCoordinates: %s" % error)


SHIFTED_ORIGIN = (-61.5, 17.25, 305.0)
SPACING_SCALE = 1.25
# A rotation of 90 degrees about z: world x = -index y, world y = index x.
DIRECTION = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


@ft.section
def shifted_volume_voxels():
    image, _, _ = phantom()
    moved = vtkImageData()
    moved.ShallowCopy(image)
    moved.SetOrigin(*SHIFTED_ORIGIN)
    spacing = SPACING_SCALE * np.array(image.GetSpacing())
    moved.SetSpacing(*spacing)
    moved.SetDirectionMatrix(*DIRECTION.ravel())
    folder = os.path.join(ft.output_dir(), "candidates_shifted")
    shutil.rmtree(folder, ignore_errors=True)
    os.makedirs(folder)
    path = os.path.join(folder, "shifted_phantom.vti")
    writer = vtkXMLImageDataWriter()
    writer.SetFileName(path)
    writer.SetInputData(moved)
    writer.SetDataModeToBinary()
    writer.Write()
    out = os.path.join(folder, "results")
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        status = main_job.main(["--input", path, "--output", out, "--no-images",
                                "--plugin", os.environ["FOLDREMOVAL_PLUGIN"]])
    print(printed.getvalue())
    ft.check(status == 0, "the job runs on the shifted, rescaled and rotated volume")
    ft.check("voxel i, j, k" in printed.getvalue() and "polyp candidates: none" not in printed.getvalue(),
             "the summary lists the candidates")
    ft.check(not [f for f in os.listdir(out) if f.endswith(".png")], "--no-images: no pictures")
    rows = {int(r["FeatureId"]): r for r in read_candidates(out)}
    builtin = {int(r["FeatureId"]): r for r in builtin_candidates()}
    ft.check(sorted(rows) == sorted(builtin), "the same polyps (%s)" % sorted(rows))
    origin = np.array(SHIFTED_ORIGIN)
    for fid, row in rows.items():
        apex, index = position(row), voxel(row)
        back = origin + DIRECTION @ (index * spacing)
        local = DIRECTION.T @ (apex - origin)  # the apex in the volume's own axes
        ft.check(np.all(np.abs(local - index * spacing) <= 0.5 * spacing + 1e-6),
                 "polyp %d: voxel %s of the moved volume maps back to %s, the nearest voxel of the apex %s"
                 % (fid, index, back.round(2), apex.round(2)))
        ft.check(np.abs(index - voxel(builtin[fid])).max() <= 1,
                 "polyp %d: the same voxel as in the phantom itself (%s vs %s)" % (fid, index, voxel(builtin[fid])))
        expected = origin + DIRECTION @ (SPACING_SCALE * position(builtin[fid]))
        ft.check(np.linalg.norm(apex - expected) < 1.5 * SPACING_SCALE,
                 "polyp %d: apex %s where the phantom's apex moved to %s" % (fid, apex.round(2), expected.round(2)))
        ft.check(fid in label_near(moved, index), "polyp %d: the moved volume labels voxel %s with it" % (fid, index))


@ft.section
def detected_candidates():
    # Without labels (--detect-features) the rows are Fold Metrics' detected polyps, mapped back
    # the same way; whatever the detection finds, each row is a polyp of metrics.csv whose apex
    # lies on the lumen surface, and a candidate at one of the phantom's polyps lands in its voxels.
    image, features, centerline = phantom()
    out = os.path.join(ft.output_dir(), "candidates_detected")
    shutil.rmtree(out, ignore_errors=True)
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        status = main_job.main(["--output", out, "--no-images", "--detect-features",
                                "--plugin", os.environ["FOLDREMOVAL_PLUGIN"]])
    print(printed.getvalue())
    ft.check(status == 0, "the job runs with --detect-features")
    rows = read_candidates(out)
    with open(os.path.join(out, "metrics.csv")) as f:
        polyps = sorted(int(float(r["FeatureId"])) for r in csv.DictReader(f) if int(float(r["FeatureType"])) == 2)
    ft.check(sorted(int(r["FeatureId"]) for r in rows) == polyps,
             "one row per polyp that the detection reports in metrics.csv (%s)" % polyps)
    ft.check(all(r["Source"] == "detection" for r in rows), "every row says it comes from the detection")
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(os.path.join(out, "lumen_surface.vtp"))
    reader.Update()
    from vtkmodules.vtkCommonDataModel import vtkStaticCellLocator
    locator = vtkStaticCellLocator()
    locator.SetDataSet(reader.GetOutput())
    locator.BuildLocator()

    def distance_to_lumen(p):
        closest, cell, sub, d2 = [0.0, 0.0, 0.0], vtk_mutable(0), vtk_mutable(0), vtk_mutable(0.0)
        locator.FindClosestPoint(list(p), closest, cell, sub, d2)
        return float(np.sqrt(d2.get()))
    origin, spacing = np.array(image.GetOrigin()), np.array(image.GetSpacing())
    truth = {int(i): r for r, i in enumerate(features["FeatureId"]) if int(features["FeatureType"][r]) == 2}
    found = set()
    for row in rows:
        apex, index = position(row), voxel(row)
        gap = distance_to_lumen(apex)
        ft.check(gap < 0.01, "candidate %s: its apex lies on the lumen surface (%.3f mm)" % (row["CandidateId"], gap))
        ft.check(np.all(np.abs(origin + index * spacing - apex) <= 0.5 * spacing + 1e-6),
                 "candidate %s: voxel %s is the apex's" % (row["CandidateId"], index))
        for fid, r in truth.items():
            centre = np.array([features[c][r] for c in ("CenterX_mm", "CenterY_mm", "CenterZ_mm")])
            if np.linalg.norm(apex - centre) < features["Radius_mm"][r] + 0.5:
                found.add(fid)
                ft.check(fid in label_near(image, index),
                         "candidate %s on polyp %d: the phantom labels voxel %s with it" % (row["CandidateId"], fid, index))
    ft.check(len(found) >= 1, "the detection's candidates include the phantom's polyp(s) %s" % sorted(found))


ft.run_sections()
