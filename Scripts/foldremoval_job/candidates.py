"""Polyp candidates mapped back to the CT volume, and the reader's pictures of the stretched
sheet (the columns and the pictures are described in Documentation/MainJob.md).

polyp_candidates(job) gives one row per polyp that Fold Metrics reports (FeatureType 2: the
volume's labels, or its automatic detection): Fold Metrics' size, height and curvature
columns, the median shape index over the polyp's cap, the polyp's apex (Fold Metrics'
ApexPointId: its point farthest from its rim plane, the polyp's own tip however the wall under
it tilts; else its point of largest HeightAboveBase) in 3-D from OriginalCoordinates, the CT
voxel index of that position, and where the apex lies on the stretched sheet.
write_candidates_csv writes them; candidate_pictures and dissection_picture render the close-ups
and the whole sheet cut into strips with the candidates marked and numbered.
"""
import csv
import math
import os

import numpy as np
from paraview import servermanager, simple

from .messages import JobError

CANDIDATES_FILE = "candidates.csv"
DISSECTION_FILE = "dissection.png"
CLOSE_UP_SIZE = (500, 500)  # pixels of each candidate_<id>.png
DISSECTION_WIDTH = 1600     # pixels across dissection.png
MAX_STRIP_ASPECT = 3.0      # a strip of the sheet is at most this long for its width
STRIP_GAP = 8               # background pixels between two strips
MARKER_RGB = (1.0, 1.0, 0.0)  # the candidates' rings and numbers, drawn unlit
BACKGROUND_RGB = (0.08, 0.08, 0.12)
MUCOSA_RGB = (0.93, 0.66, 0.60)

# (csv column, Fold Metrics' table column measured on the stretched sheet)
MEASURE_COLUMNS = (("Diameter_mm", "DiameterAfter_mm"), ("WidthAlongAxis_mm", "WidthAlongAxisAfter_mm"),
                   ("WidthAcrossAxis_mm", "WidthAcrossAxisAfter_mm"), ("RimDiameter_mm", "RimDiameterAfter_mm"),
                   ("GeodesicDiameter_mm", "GeodesicDiameterAfter_mm"), ("Height_mm", "HeightAfter_mm"),
                   ("MaxCurvature_per_mm", "MaxCurvatureAfter_per_mm"))
COLUMNS = (("CandidateId", "FeatureId", "Source", "NumberOfPoints") + tuple(c for c, _ in MEASURE_COLUMNS) +
           ("Extent3D_mm", "ShapeIndex", "ApexX_mm", "ApexY_mm", "ApexZ_mm", "VoxelI", "VoxelJ", "VoxelK",
            "InsideVolume", "SheetX_mm", "SheetY_mm", "SheetRadius_mm", "AtCut", "Segment"))
CUT_BAND = 1.0  # mm: a polyp with points this close to both long edges of the sheet lies across the cut


def candidate_picture_name(candidate_id):
    return "candidate_%d.png" % candidate_id


# ---------------------------------------------------------------------------------------------
# The volume's placement and the voxel index of a position

def image_geometry(image):
    """{origin, spacing, extent, direction (3x3)} of a vtkImageData."""
    direction = np.eye(3)
    matrix = image.GetDirectionMatrix() if hasattr(image, "GetDirectionMatrix") else None
    if matrix is not None:
        direction = np.array([[matrix.GetElement(r, c) for c in range(3)] for r in range(3)])
    return dict(origin=np.array(image.GetOrigin(), dtype=float), spacing=np.array(image.GetSpacing(), dtype=float),
                extent=tuple(int(e) for e in image.GetExtent()), direction=direction)


def volume_geometry(volume, local=True):
    """The placement of the job's volume proxy (image_geometry): read from the volume itself
    in a built-in session (pvbatch; with local), else from a one-voxel extract fetched from the
    server."""
    image = volume.GetClientSideObject().GetOutputDataObject(0) if local and volume.GetClientSideObject() else None
    if image is not None and image.IsA("vtkImageData") and image.GetNumberOfPoints() > 0:
        return image_geometry(image)
    e = volume.GetDataInformation().GetExtent()
    corner = simple.ExtractSubset(Input=volume, VOI=[e[0], e[0], e[2], e[2], e[4], e[4]])
    geometry = image_geometry(servermanager.Fetch(corner))
    simple.Delete(corner)
    geometry["extent"] = tuple(int(v) for v in e)
    return geometry


def continuous_index(geometry, positions):
    """The continuous structured index (i, j, k) of world positions (n x 3, mm) in a volume of
    that placement: world = origin + direction (index * spacing), so index = direction^-1
    (world - origin) / spacing. The index counts from index 0 of VTK's structured index (the
    extent's numbers), as TransformPhysicalPointToContinuousIndex does."""
    positions = np.atleast_2d(np.asarray(positions, dtype=float))
    local = np.linalg.solve(geometry["direction"], (positions - geometry["origin"]).T).T
    return local / geometry["spacing"]


def voxel_index(geometry, positions):
    """(nearest voxel index (n x 3 int), inside: each index within the volume's extent)."""
    index = np.rint(continuous_index(geometry, positions)).astype(int)
    e = geometry["extent"]
    inside = np.all((index >= [e[0], e[2], e[4]]) & (index <= [e[1], e[3], e[5]]), axis=1)
    return index, inside


def index_to_world(geometry, index):
    """The world position (n x 3, mm) of structured indices: origin + direction (index * spacing)."""
    index = np.atleast_2d(np.asarray(index, dtype=float))
    return geometry["origin"] + (geometry["direction"] @ (index * geometry["spacing"]).T).T


# ---------------------------------------------------------------------------------------------
# The candidates

def feature_labels(surface):
    """(point FeatureId array, source) of Fold Metrics' output: the detected labels when it
    detected the features, else the labels it measured (the input's FeatureId)."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    data = surface.GetPointData()
    if data.GetArray("DetectedFeatureId") is not None:
        return vtk_to_numpy(data.GetArray("DetectedFeatureId")).astype(int), "detection"
    if data.GetArray("FeatureId") is not None:
        return vtk_to_numpy(data.GetArray("FeatureId")).astype(int), "labels"
    return None, "none"


def cap_shape_index(members, height, shape_index, curvedness):
    """The median shape index over a polyp's cap: its points at least half its height above its
    base, leaving out points without a curvature fit (curvedness 0); NaN when none is left."""
    if shape_index is None:
        return float("nan")
    cap = members[height[members] >= 0.5 * height[members].max()]
    if curvedness is not None:
        cap = cap[curvedness[cap] > 0.0]
    return float(np.median(shape_index[cap])) if cap.size else float("nan")


def largest_distance(points, most=4000):
    """The largest distance (mm) between two of the points (of at most `most` of them, evenly
    taken, for a large feature)."""
    if len(points) > most:
        points = points[np.linspace(0, len(points) - 1, most).astype(int)]
    best = 0.0
    for start in range(0, len(points), 500):
        block = points[start:start + 500]
        best = max(best, float(np.sqrt(((block[:, None, :] - points[None, :, :]) ** 2).sum(axis=2).max())))
    return best


def polyp_apex(members, height, table, row):
    """The polyp's apex: Fold Metrics' ApexPointId (the point farthest from its rim plane) when
    it is one of the polyp's points, else its point of largest HeightAboveBase."""
    if "ApexPointId" in table:
        apex = int(table["ApexPointId"][row])
        if apex in members:
            return apex
    return members[np.argmax(height[members])]


def polyp_candidates(metrics, volume):
    """One dict per polyp of Fold Metrics' table (the COLUMNS), numbered 1.. along the
    stretched sheet's x (the colon's axis), with each polyp's apex mapped back to the CT."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from .pipeline import table_columns
    table = table_columns(metrics, 1)
    if "FeatureType" not in table:
        return []
    rows = [r for r in range(len(table["FeatureType"])) if int(table["FeatureType"][r]) == 2]
    if not rows:
        return []
    surface = servermanager.Fetch(metrics, idx=0)
    labels, source = feature_labels(surface)
    data = surface.GetPointData()
    missing = [name for name, present in (("FeatureId", labels is not None),
                                          ("OriginalCoordinates", data.GetArray("OriginalCoordinates") is not None),
                                          ("HeightAboveBase", data.GetArray("HeightAboveBase") is not None))
               if not present]
    if missing:
        raise JobError("candidates: Fold Metrics' output has no %s point array, so its %d polyp(s) cannot be "
                       "mapped back to the CT; measure a sheet from Colon Flatten (it carries OriginalCoordinates)"
                       % (" / ".join(missing), len(rows)))
    sheet = vtk_to_numpy(surface.GetPoints().GetData())
    original = vtk_to_numpy(data.GetArray("OriginalCoordinates"))
    height = vtk_to_numpy(data.GetArray("HeightAboveBase"))
    shape_index, curvedness = (vtk_to_numpy(data.GetArray(n)) if data.GetArray(n) is not None else None
                               for n in ("ShapeIndex", "Curvedness"))
    y_range = surface.GetBounds()[2:4]
    geometry = volume_geometry(volume)
    candidates = []
    for r in rows:
        fid = int(table["FeatureId"][r])
        members = np.flatnonzero(labels == fid)
        if members.size == 0:
            continue
        apex = polyp_apex(members, height, table, r)
        # Segment: the colon segment of the sheet (0; the main job sets it per segment).
        row = dict(FeatureId=fid, Source=source, NumberOfPoints=int(members.size), Segment=0)
        for name, column in MEASURE_COLUMNS:
            row[name] = float(table[column][r]) if column in table else float("nan")
        row["ShapeIndex"] = cap_shape_index(members, height, shape_index, curvedness)
        row["Extent3D_mm"] = largest_distance(original[members])
        # The polyp's footprint around its apex on the sheet, on the apex's side of the cut.
        offsets = np.linalg.norm(sheet[members, :2] - sheet[apex, :2], axis=1)
        row["SheetRadius_mm"] = float(offsets[offsets <= 2.0 * row["Extent3D_mm"] + 1e-9].max())
        y = sheet[members, 1]
        row["AtCut"] = int(y.min() <= y_range[0] + CUT_BAND and y.max() >= y_range[1] - CUT_BAND)
        position = original[apex]
        index, inside = voxel_index(geometry, position)
        row.update(ApexX_mm=float(position[0]), ApexY_mm=float(position[1]), ApexZ_mm=float(position[2]),
                   VoxelI=int(index[0, 0]), VoxelJ=int(index[0, 1]), VoxelK=int(index[0, 2]),
                   InsideVolume=int(inside[0]), SheetX_mm=float(sheet[apex, 0]), SheetY_mm=float(sheet[apex, 1]),
                   SheetZ_mm=float(sheet[apex, 2]))
        candidates.append(row)
    candidates.sort(key=lambda c: (c["SheetX_mm"], c["SheetY_mm"]))
    for number, row in enumerate(candidates, start=1):
        row["CandidateId"] = number
    return candidates


def write_candidates_csv(candidates, path):
    """candidates.csv: the header (COLUMNS) and one row per candidate (no row without polyps)."""
    with open(path, "w", newline="") as f:
        out = csv.writer(f)
        out.writerow(COLUMNS)
        for c in candidates:
            out.writerow([("%.6g" % c[k]) if isinstance(c[k], float) else c[k] for k in COLUMNS])


# ---------------------------------------------------------------------------------------------
# The pictures

def marker_radius(candidate):
    """Inner radius (mm) of a candidate's ring: 1 mm outside the polyp's footprint around its
    apex on the sheet (SheetRadius_mm)."""
    return candidate["SheetRadius_mm"] + 1.0


def ring_width(inner):
    """Width (mm) of a ring of that inner radius."""
    return max(0.6, 0.12 * inner)


def marker_centres(candidate, y_range):
    """[(x, y)] where the pictures centre a candidate's rings: its apex on the sheet and, for a
    polyp across the cut (AtCut), the same place one sheet width across, where its other part
    lies along the opposite long edge."""
    x, y = candidate["SheetX_mm"], candidate["SheetY_mm"]
    centres = [(x, y)]
    if candidate["AtCut"]:
        width = y_range[1] - y_range[0]
        centres.append((x, y - width if y > 0.5 * (y_range[0] + y_range[1]) else y + width))
    return centres


def dissection_layout(bounds, width=DISSECTION_WIDTH, max_aspect=MAX_STRIP_ASPECT, gap=STRIP_GAP):
    """How dissection.png shows the sheet of those bounds (x along the colon, y around it):
    cut into n equal strips along x, each at most max_aspect times as long as the sheet is
    wide, stacked top to bottom, all at one scale. Returns {strips: [(x0, x1)], margin (mm
    of background around each strip), strip_height (pixels), width, gap, size (pixels),
    mm_per_pixel, y_range}."""
    x0, x1, y0, y1 = bounds[:4]
    length, sheet_width = max(x1 - x0, 1e-6), max(y1 - y0, 1e-6)
    n = max(1, int(math.ceil(length / (max_aspect * sheet_width) - 1e-9)))
    piece = length / n
    margin = 0.04 * sheet_width
    mm_per_pixel = (piece + 2.0 * margin) / width
    strip_height = int(round((sheet_width + 2.0 * margin) / mm_per_pixel))
    return dict(strips=[(x0 + k * piece, x0 + (k + 1) * piece) for k in range(n)], margin=margin,
                strip_height=strip_height, width=width, gap=gap, mm_per_pixel=mm_per_pixel, y_range=(y0, y1),
                size=(width, n * strip_height + (n - 1) * gap))


def dissection_pixels(layout, x, y):
    """[(column, row from the top)] of dissection.png where the sheet point (x, y) is drawn
    (in every strip whose window shows it: strips overlap by their margins)."""
    m, scale = layout["margin"], layout["mm_per_pixel"]
    y1 = layout["y_range"][1]
    found = []
    for k, (a, b) in enumerate(layout["strips"]):
        if a - m <= x <= b + m:
            found.append(((x - (a - m)) / scale, k * (layout["strip_height"] + layout["gap"]) + (y1 + m - y) / scale))
    return found


def last_time(proxy):
    """The proxy's last time step (0 without time steps)."""
    times = getattr(proxy, "TimestepValues", None)
    if times is None:
        return 0.0
    try:
        times = [float(t) for t in times]
    except TypeError:  # one time step comes as a number
        times = [float(times)]
    return max(times) if times else 0.0


def solid(display, rgb):
    """The display in one colour (no array colouring); returns it."""
    display.ColorArrayName = ["POINTS", ""]
    display.AmbientColor = display.DiffuseColor = list(rgb)
    return display


class SheetScene:
    """A render view of the stretched sheet seen from above (parallel projection), shaded, with
    a ring and the number of every candidate; deletes its proxies and view on close()."""

    def __init__(self, sheet_proxy, candidates, size):
        self.proxies = []
        self.view = simple.CreateRenderView(ViewSize=list(size))
        view = self.view
        if hasattr(view, "UseColorPaletteForBackground"):
            view.UseColorPaletteForBackground = 0
        view.Background = list(BACKGROUND_RGB)
        view.OrientationAxesVisibility = 0
        view.CameraParallelProjection = 1
        # The sheet's last time step (Quasistatic Stretch's final load step).
        view.ViewTime = last_time(sheet_proxy)
        self.bounds = sheet_proxy.GetDataInformation().GetBounds()
        self.top = self.bounds[5] + 1.0
        normals = self.keep(simple.GenerateSurfaceNormals(Input=sheet_proxy, FeatureAngle=180.0, Splitting=0))
        solid(simple.Show(normals, view), MUCOSA_RGB).Specular = 0.0
        # The sheet's neighbours across the cut (copies shifted by its width), for close-ups of a
        # polyp that the cut splits between the two long edges.
        self.wrapped = []
        width = self.bounds[3] - self.bounds[2]
        for shift in (-width, width):
            copy = self.keep(simple.Transform(Input=normals))
            copy.Transform.Translate = [0.0, shift, 0.0]
            display = solid(simple.Show(copy, view), MUCOSA_RGB)
            display.Specular = 0.0
            display.Visibility = 0
            self.wrapped.append(display)
        for c in candidates:
            inner = marker_radius(c)
            ring = self.keep(simple.Disk(InnerRadius=inner, OuterRadius=inner + ring_width(inner),
                                         CircumferentialResolution=72))
            for x, y in marker_centres(c, self.bounds[2:4]):
                placed = self.keep(simple.Transform(Input=ring))
                placed.Transform.Translate = [x, y, self.top]
                ring_display = solid(simple.Show(placed, view), MARKER_RGB)
                ring_display.Ambient, ring_display.Diffuse, ring_display.Specular = 1.0, 0.0, 0.0
                text = self.keep(simple.Text(Text="%d" % c["CandidateId"]))
                text_display = simple.Show(text, view)
                text_display.TextPropMode = "Billboard 3D Text"
                text_display.BillboardPosition = [x + inner + ring_width(inner) + 0.5, y, self.top]
                text_display.Color = list(MARKER_RGB)
                text_display.FontSize = 40
                text_display.Bold = 1

    def show_wrapped(self, visible):
        """Shows or hides the sheet's copies beyond its long edges."""
        for display in self.wrapped:
            display.Visibility = 1 if visible else 0

    def keep(self, proxy):
        self.proxies.append(proxy)
        return proxy

    def look_at(self, x, y, half_height, size):
        """The camera over (x, y), showing half_height mm above and below it."""
        view = self.view
        view.ViewSize = list(size)
        view.CameraFocalPoint = [x, y, 0.0]
        view.CameraPosition = [x, y, self.top + 100.0]
        view.CameraViewUp = [0.0, 1.0, 0.0]
        view.CameraParallelScale = half_height

    def save(self, path, size):
        simple.SaveScreenshot(path, self.view, ImageResolution=list(size), TransparentBackground=0)

    def close(self):
        simple.Delete(self.view)
        for proxy in reversed(self.proxies):
            simple.Delete(proxy)
        self.proxies = []


def read_png(path):
    """A PNG as an (rows from the top, columns, 3) uint8 array."""
    from vtkmodules.vtkIOImage import vtkPNGReader
    from vtkmodules.util.numpy_support import vtk_to_numpy
    reader = vtkPNGReader()
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    w, h = image.GetDimensions()[:2]
    pixels = vtk_to_numpy(image.GetPointData().GetScalars()).reshape(h, w, -1)[:, :, :3]
    return pixels[::-1].copy()  # VTK's rows start at the bottom


def write_png(pixels, path):
    """Writes an (rows from the top, columns, 3) uint8 array as a PNG."""
    from vtkmodules.vtkCommonDataModel import vtkImageData
    from vtkmodules.vtkIOImage import vtkPNGWriter
    from vtkmodules.util.numpy_support import numpy_to_vtk
    h, w = pixels.shape[:2]
    image = vtkImageData()
    image.SetDimensions(w, h, 1)
    scalars = numpy_to_vtk(np.ascontiguousarray(pixels[::-1].reshape(-1, 3)), deep=1)
    image.GetPointData().SetScalars(scalars)
    writer = vtkPNGWriter()
    writer.SetFileName(path)
    writer.SetInputData(image)
    writer.Write()


def dissection_picture(scene, path):
    """dissection.png: the whole stretched sheet at one scale, cut into strips stacked top to
    bottom (dissection_layout). Returns the layout."""
    layout = dissection_layout(scene.bounds)
    m, (y0, y1) = layout["margin"], layout["y_range"]
    strip_size = (layout["width"], layout["strip_height"])
    rows = []
    for k, (a, b) in enumerate(layout["strips"]):
        scene.look_at(0.5 * (a + b), 0.5 * (y0 + y1), 0.5 * (y1 - y0) + m, strip_size)
        strip_path = "%s.strip%d.png" % (path, k)
        scene.save(strip_path, strip_size)
        rows.append(read_png(strip_path))
        os.remove(strip_path)
        if k + 1 < len(layout["strips"]):
            rows.append(np.tile((np.array(BACKGROUND_RGB) * 255).round().astype(np.uint8),
                                (layout["gap"], layout["width"], 1)))
    write_png(np.concatenate(rows, axis=0), path)
    return layout


def close_up_half_height(candidate):
    """Half the height (mm) a close-up shows: the ring with room around it."""
    return max(2.2 * marker_radius(candidate), 10.0)


def candidate_pictures(scene, candidates, folder):
    """candidate_<id>.png: a close-up of each candidate centred on its apex, the ring around it."""
    caption = scene.keep(simple.Text())
    caption_display = simple.Show(caption, scene.view)
    caption_display.WindowLocation = "Upper Left Corner"
    caption_display.FontSize = 14
    caption_display.Color = [1.0, 1.0, 1.0]
    caption_display.Justification = "Left"
    scene.show_wrapped(True)
    for c in candidates:
        caption.Text = ("candidate %d (polyp %d): %.1f mm across in 3-D, %.1f mm high\napex (%.1f, %.1f, %.1f) mm, voxel (%d, %d, %d)"
                        % (c["CandidateId"], c["FeatureId"], c["Extent3D_mm"], c["Height_mm"], c["ApexX_mm"],
                           c["ApexY_mm"], c["ApexZ_mm"], c["VoxelI"], c["VoxelJ"], c["VoxelK"]))
        scene.look_at(c["SheetX_mm"], c["SheetY_mm"], close_up_half_height(c), CLOSE_UP_SIZE)
        scene.save(os.path.join(folder, candidate_picture_name(c["CandidateId"])), CLOSE_UP_SIZE)
    simple.Hide(caption, scene.view)
    scene.show_wrapped(False)


def write_pictures(sheet_proxy, candidates, folder):
    """dissection.png and the candidates' close-ups into folder; returns the dissection layout."""
    scene = SheetScene(sheet_proxy, candidates, (DISSECTION_WIDTH, 400))
    try:
        layout = dissection_picture(scene, os.path.join(folder, DISSECTION_FILE))
        candidate_pictures(scene, candidates, folder)
    finally:
        scene.close()
    return layout
