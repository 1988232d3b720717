"""Colon Lumen Surface on the Colon CT Phantom (Test preset): accuracy against the analytic
wall, polyp diameters, clean manifold output, normals into the lumen, nearest-voxel labels,
component selection, scalar types, anisotropic spacing and origin, bad inputs.

The analytic wall is not reachable from Python, so accuracy is measured against a fine
reference: ParaView's plain Contour of the same phantom sampled 3x finer in each direction
(the phantom's geometry depends only on its box, which is kept), at (air + tissue) / 2 =
-480 HU, the value that the noise-free phantom puts exactly on the analytic wall. Flying
edges' vertex error shrinks with the square of the spacing, so the reference is about 9x
closer to the wall than the surface under test.
"""
from types import SimpleNamespace

import numpy as np

import foldremoval_testing as ft

simple = ft.load_plugin()

from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonCore import mutable, vtkPoints
from vtkmodules.vtkCommonDataModel import vtkPolyData, vtkStaticCellLocator
from vtkmodules.vtkFiltersCore import vtkPolyDataConnectivityFilter, vtkProbeFilter

VOXEL = 0.8  # mm, the Test preset's smallest spacing (0.8 x 0.8 x 1.0)


def surface_of(source, **properties):
    surface = simple.ColonLumenSurface(Input=source, Scalars=["POINTS", "HU"], **properties)
    return surface, ft.fetch(surface)


def check_clean_manifold(data, volume_bounds, what, face_tolerance=1e-3):
    """No duplicate points, no zero-area triangles, every edge in at most two triangles and
    traversed once in each direction (consistent orientation), boundary edges only on the
    volume's faces (the open ends)."""
    P = ft.points(data).astype(float)
    T = ft.triangles(data, what)
    ft.check(len(np.unique(P, axis=0)) == len(P), "%s: no duplicate points (%d)" % (what, len(P)))
    ft.check(np.all(np.bincount(T.ravel(), minlength=len(P)) > 0), "%s: every point is used" % what)
    area = 0.5 * np.linalg.norm(np.cross(P[T[:, 1]] - P[T[:, 0]], P[T[:, 2]] - P[T[:, 0]]), axis=1)
    ft.check(area.min() > 1e-9 * VOXEL ** 2, "%s: no zero-area triangle (smallest %.3g mm^2)" % (what, area.min()))
    directed = np.concatenate([T[:, [0, 1]], T[:, [1, 2]], T[:, [2, 0]]])
    undirected = np.sort(directed, axis=1)
    edges, counts = np.unique(undirected, axis=0, return_counts=True)
    ft.check(counts.max() <= 2, "%s: no non-manifold edge (max %d triangles per edge)" % (what, counts.max()))
    ft.check(len(np.unique(directed, axis=0)) == len(directed),
             "%s: consistent orientation (each edge traversed once each way)" % what)
    boundary = edges[counts == 1]
    if len(boundary):
        ends = np.concatenate([P[boundary[:, 0]], P[boundary[:, 1]]])
        low = np.array(volume_bounds[0::2]); high = np.array(volume_bounds[1::2])
        on_face = np.any((np.abs(ends - low) < face_tolerance) | (np.abs(ends - high) < face_tolerance), axis=1)
        ft.check(on_face.all(), "%s: all %d boundary edges lie on the volume's faces (open ends, "
                 "within %g mm)" % (what, len(boundary), face_tolerance))
    return P, T


def region_count(data):
    connectivity = vtkPolyDataConnectivityFilter()
    connectivity.SetInputData(data)
    connectivity.SetExtractionModeToAllRegions()
    connectivity.Update()
    return connectivity.GetNumberOfExtractedRegions()


def probe(image, P, name):
    points = vtkPoints()
    points.SetNumberOfPoints(len(P))
    for i, p in enumerate(P):
        points.SetPoint(i, *p)
    cloud = vtkPolyData()
    cloud.SetPoints(points)
    prober = vtkProbeFilter()
    prober.SetInputData(cloud)
    prober.SetSourceData(image)
    prober.Update()
    data = prober.GetOutput().GetPointData()
    values = vtk_to_numpy(data.GetArray(name)).astype(float)
    values[vtk_to_numpy(data.GetArray("vtkValidPointMask")) == 0] = np.nan  # outside the volume
    return values


def check_normals_into_lumen(data, image, what, winding_agreement=1.0):
    P = ft.points(data).astype(float)
    N = ft.point_array(data, "Normals").astype(float)
    ft.check(np.allclose(np.linalg.norm(N, axis=1), 1.0, atol=1e-3), "%s: unit normals" % what)
    T = ft.triangles(data, what)
    face = np.cross(P[T[:, 1]] - P[T[:, 0]], P[T[:, 2]] - P[T[:, 0]])
    agree = np.einsum("ij,ij->i", face, N[T].sum(axis=1)) > 0
    ft.check(agree.mean() >= winding_agreement, "%s: point normals agree with the triangles' winding "
             "at %d of %d triangles" % (what, agree.sum(), len(agree)))
    step = 0.3 * VOXEL
    ahead = probe(image, P + step * N, "HU")
    behind = probe(image, P - step * N, "HU")
    inside = np.isfinite(ahead) & np.isfinite(behind)
    fraction = np.mean(ahead[inside] < behind[inside])
    ft.check(inside.mean() > 0.95 and fraction > 0.999, "%s: normals point into the lumen (towards "
             "lower HU) at %.2f %% of the vertices" % (what, 100 * fraction))


def polyp_radii(phantom):
    """The phantom's feature ids and {polyp id: radius mm}, from its feature table."""
    table = ft.feature_table(phantom, 2)
    ids, types, radii = table["FeatureId"], table["FeatureType"], table["Radius_mm"]
    return ids, {int(i): r for i, t, r in zip(ids, types, radii) if t == 2}


def check_polyps(data, polyps, tolerance_percent, what):
    P = ft.points(data).astype(float)
    fid = ft.point_array(data, "FeatureId")
    errors = []
    for pid, truth in sorted(polyps.items()):
        _, radius, used = ft.fitted_sphere(P[fid == pid])
        error = 100.0 * (radius - truth) / truth
        errors.append(error)
        ft.check(used >= 30 and abs(error) <= tolerance_percent,
                 "%s: polyp %d diameter %.3f mm vs true %.3f mm: error %+.2f %% (limit %.0f %%, %d vertices)"
                 % (what, pid, 2 * radius, 2 * truth, error, tolerance_percent, used))
    return errors


class SurfaceDistance:
    """Unsigned distance from points to a triangle surface (one locator, built once)."""

    def __init__(self, reference):
        self.locator = vtkStaticCellLocator()
        self.locator.SetDataSet(reference)
        self.locator.BuildLocator()

    def __call__(self, data):
        closest = [0.0, 0.0, 0.0]
        cell, sub, d2 = mutable(0), mutable(0), mutable(0.0)
        result = np.empty(data.GetNumberOfPoints())
        for i, p in enumerate(ft.points(data).astype(float)):
            self.locator.FindClosestPoint(p, closest, cell, sub, d2)
            result[i] = float(d2)
        return np.sqrt(result)


def edge_lengths(P, T):
    edges = np.unique(np.sort(np.concatenate([T[:, [0, 1]], T[:, [1, 2]], T[:, [2, 0]]]), axis=1), axis=0)
    return np.linalg.norm(P[edges[:, 1]] - P[edges[:, 0]], axis=1)


def abort_early(caller, event):
    if caller.GetProgress() > 0.3:
        caller.SetAbortExecute(1)


@ft.shared
def noise_free():
    """The noise-free Test preset: its proxy, volume, bounds, feature ids and polyp radii."""
    clean = simple.ColonCTPhantom(NoiseSigma=0)
    image = ft.fetch(clean)
    ids, polyps = polyp_radii(clean)
    return SimpleNamespace(clean=clean, image=image, bounds=image.GetBounds(), ids=ids, polyps=polyps)


@ft.shared
def wall_distance():
    """(distance to the analytic wall, the reference phantom's bounds). The reference: the
    phantom's geometry sampled 3x finer in each direction, contoured at -480 HU."""
    fine = simple.ColonCTPhantom(Preset=3, Dimensions=[238, 238, 298],
                                 Spacing=[0.8 / 3, 0.8 / 3, 1.0 / 3], NoiseSigma=0)
    fine_bounds = ft.fetch(fine).GetBounds()
    reference = ft.fetch(simple.Contour(Input=fine, ContourBy=["POINTS", "HU"], Isosurfaces=[-480.0],
                                        ComputeNormals=0, ComputeScalars=0))
    return SurfaceDistance(reference), fine_bounds


@ft.shared
def default_surface():
    """The noise-free phantom's lumen surface with the default properties: (proxy, data)."""
    return surface_of(noise_free().clean)


@ft.shared
def uncollapsed_surface():
    """The same without the short-edge collapse: (proxy, data)."""
    return surface_of(noise_free().clean, MinimumEdgeLength=0.0)


@ft.section
def noise_free_accuracy():
    """Accuracy on the noise-free phantom, polyp diameters, clean manifold output, labels."""
    n = noise_free()
    clean, clean_image, bounds, ids, polyps = n.clean, n.image, n.bounds, n.ids, n.polyps
    ft.check(len(polyps) == 3, "the Test preset has 3 polyps")

    distance_to_wall, fine_bounds = wall_distance()
    ft.check(np.allclose(fine_bounds, bounds, atol=1e-6), "the reference phantom has the same box")

    lumen, surface = default_surface()
    P, T = check_clean_manifold(surface, bounds, "noise-free")
    distance = distance_to_wall(surface) / VOXEL
    print("accuracy (defaults, IsoValue -500): mean %.4f voxel, max %.4f voxel, %d vertices"
          % (distance.mean(), distance.max(), len(distance)))
    ft.check(distance.mean() <= 0.1, "mean distance to the wall %.4f voxel <= 0.1" % distance.mean())
    ft.check(distance.max() <= 0.35, "max distance to the wall %.4f voxel <= 0.35" % distance.max())
    at_midpoint = ft.fetch(simple.ColonLumenSurface(Input=clean, Scalars=["POINTS", "HU"], IsoValue=-480.0))
    d480 = distance_to_wall(at_midpoint) / VOXEL
    print("accuracy (IsoValue -480): mean %.4f voxel, max %.4f voxel" % (d480.mean(), d480.max()))
    ft.check(d480.mean() < distance.mean(), "at the midpoint -480 HU the surface is closer to the wall")
    check_polyps(surface, polyps, 3.0, "noise-free")
    check_normals_into_lumen(surface, clean_image, "noise-free")

    # Short edges (needle triangles of vertices near a voxel) are collapsed by default; without
    # the collapse they are there, down to about 1e-3 voxel.
    _, uncollapsed = uncollapsed_surface()
    Pu, Tu = check_clean_manifold(uncollapsed, bounds, "no edge collapse")
    short_before = int(np.sum(edge_lengths(Pu, Tu) < 0.1 * VOXEL))
    short_after = int(np.sum(edge_lengths(P, T) < 0.1 * VOXEL))
    collapses = int(surface.GetFieldData().GetArray("MinimumEdgeCollapses").GetValue(0))
    print("edges below 0.1 voxel: %d without the collapse (shortest %.2e voxel), %d with it (%d collapsed)"
          % (short_before, edge_lengths(Pu, Tu).min() / VOXEL, short_after, collapses))
    ft.check(lumen.MinimumEdgeLength == 0.1, "Minimum Edge Length defaults to 0.1 voxel")
    ft.check(edge_lengths(Pu, Tu).min() < 0.01 * VOXEL and short_before > 200,
             "without the collapse the surface has edges below 0.01 voxel")
    ft.check(collapses > 0.5 * short_before and short_after < 0.3 * short_before and collapses <= len(Tu) - len(T) <= 2 * collapses,
             "the collapse removes most edges below 0.1 voxel (%d of %d left; one or two triangles per collapse)"
             % (short_after, short_before))
    ft.check(int(uncollapsed.GetFieldData().GetArray("MinimumEdgeCollapses").GetValue(0)) == 0,
             "Minimum Edge Length 0 collapses nothing")

    # Labels: integer arrays, equal to the nearest voxel's label; HU interpolated (float).
    for name in ("FeatureId", "FeatureType"):
        array = surface.GetPointData().GetArray(name)
        ft.check(array is not None and array.GetDataType() in (4, 5, 6, 7, 8, 9, 12, 16, 17),
                 "%s arrives on the surface as an integer array" % name)
        labels = vtk_to_numpy(array)
        volume = vtk_to_numpy(clean_image.GetPointData().GetArray(name))
        dims = clean_image.GetDimensions()
        index = np.rint((P - np.array(clean_image.GetOrigin())) / np.array(clean_image.GetSpacing())).astype(int)
        index = np.clip(index, 0, np.array(dims) - 1)
        nearest = volume[index[:, 0] + dims[0] * (index[:, 1] + dims[1] * index[:, 2])]
        ft.check(np.array_equal(labels, nearest), "%s equals the nearest voxel's label at every vertex" % name)
        allowed = set(int(i) for i in ids) if name == "FeatureId" else {0, 1, 2}
        ft.check(set(np.unique(labels)) <= allowed, "%s values %s are valid" % (name, np.unique(labels)))
    fid = ft.point_array(surface, "FeatureId")
    ft.check(all(np.sum(fid == pid) > 50 for pid in polyps), "every polyp is labelled on the surface")
    hu = ft.point_array(surface, "HU")
    ft.check(surface.GetPointData().GetArray("HU").GetDataType() in (10, 11) and abs(np.median(hu) + 500) < 5,
             "HU is interpolated onto the surface (median %.1f, about the isovalue)" % np.median(hu))

    # A proxy made before its input ran has no array selected: the active scalars (HU) are used.
    unselected = simple.ColonLumenSurface(Input=simple.ColonCTPhantom(NoiseSigma=0))
    ft.check(np.array_equal(ft.points(ft.fetch(unselected)), P), "with no array selected the active "
             "scalars give the same surface (Scalars was %s)" % (unselected.Scalars,))


@ft.section
def smoothing_and_decimation():
    """Smoothing (off by default) keeps polyp diameters within 2 %; decimation."""
    n = noise_free()
    clean, clean_image, bounds, polyps = n.clean, n.image, n.bounds, n.polyps
    distance_to_wall = wall_distance()[0]
    lumen, surface = default_surface()
    Pu = ft.points(uncollapsed_surface()[1]).astype(float)
    ft.check(lumen.Smoothing == 0 and lumen.Decimation == 0, "smoothing and decimation are off by default")
    smoothed = ft.fetch(simple.ColonLumenSurface(Input=clean, Scalars=["POINTS", "HU"], Smoothing=1))
    check_clean_manifold(smoothed, bounds, "smoothed", 0.01)
    # Vertex by vertex against the unsmoothed surface: both without the edge collapse, which would
    # collapse different edges.
    smoothed_only = ft.fetch(simple.ColonLumenSurface(Input=clean, Scalars=["POINTS", "HU"], Smoothing=1,
                                                      MinimumEdgeLength=0.0))
    Ps, _ = check_clean_manifold(smoothed_only, bounds, "smoothed, no edge collapse", 0.01)
    moved = np.linalg.norm(Ps - Pu, axis=1)
    ft.check(len(Ps) == len(Pu) and moved.max() > 0.05, "smoothing moves the vertices (up to %.3f mm)" % moved.max())
    ds = distance_to_wall(smoothed) / VOXEL
    print("accuracy (smoothed): mean %.4f voxel, max %.4f voxel" % (ds.mean(), ds.max()))
    ft.check(ds.mean() <= 0.1, "smoothed: mean distance to the wall %.4f voxel <= 0.1" % ds.mean())
    check_polyps(smoothed, polyps, 2.0, "smoothed")

    decimated = ft.fetch(simple.ColonLumenSurface(Input=clean, Scalars=["POINTS", "HU"], Decimation=1,
                                                  TargetReduction=0.5))
    fraction = decimated.GetNumberOfCells() / float(surface.GetNumberOfCells())
    ft.check(0.45 <= fraction <= 0.55, "decimation keeps %.3f of the triangles (target 0.5)" % fraction)
    check_clean_manifold(decimated, bounds, "decimated", 0.01)
    # Quadric decimation may fold a rare triangle over.
    check_normals_into_lumen(decimated, clean_image, "decimated", winding_agreement=0.999)


@ft.section
def noise_and_seed():
    """Default noise: one manifold lumen component, no islands; the seed picks components."""
    n = noise_free()
    clean_image, bounds, polyps = n.image, n.bounds, n.polyps
    noisy = simple.ColonCTPhantom()
    noisy_image = ft.fetch(noisy)
    noisy_lumen, noisy_surface = surface_of(noisy)
    check_clean_manifold(noisy_surface, bounds, "noisy")
    regions = region_count(noisy_surface)
    ft.check(regions == 1, "noisy: the surface is one connected component (%d)" % regions)
    contour_regions = region_count(ft.fetch(simple.Contour(Input=noisy, ContourBy=["POINTS", "HU"],
                                                           Isosurfaces=[-500.0])))
    ft.check(contour_regions >= 2, "plain Contour has %d components (the body's outside too): the "
             "filter keeps only the lumen" % contour_regions)
    check_normals_into_lumen(noisy_surface, clean_image, "noisy")
    check_polyps(noisy_surface, polyps, 3.0, "noisy")

    centerline = simple.servermanager.Fetch(noisy, idx=1)
    seed = ft.points(centerline)[len(ft.points(centerline)) // 2].tolist()
    seeded = ft.fetch(simple.ColonLumenSurface(Input=noisy, Scalars=["POINTS", "HU"], UseSeedPoint=1,
                                               SeedPoint=seed))
    ft.check(np.array_equal(ft.points(seeded), ft.points(noisy_surface)),
             "a seed on the centerline gives the default lumen surface")
    corner = [bounds[0] + 1.0, bounds[2] + 1.0, bounds[4] + 1.0]
    outside = ft.fetch(simple.ColonLumenSurface(Input=noisy, Scalars=["POINTS", "HU"], UseSeedPoint=1,
                                                SeedPoint=corner))
    ob = outside.GetBounds()
    ft.check(outside.GetNumberOfPoints() > 0 and ob[1] - ob[0] > 0.9 * (bounds[1] - bounds[0]),
             "a seed in a corner gives the body's outer surface instead (x extent %.1f mm)" % (ob[1] - ob[0]))


@ft.section
def scalar_types():
    """Scalar types: int16, uint16 (HU + 1024 with the isovalue shifted alike) and float."""
    n = noise_free()
    clean, bounds = n.clean, n.bounds
    surface = default_surface()[1]
    P = ft.points(surface).astype(float)
    as_int16 = simple.Calculator(Input=clean, ResultArrayName="HU16", Function="floor(HU+0.5)",
                                 ResultArrayType="Short")
    as_uint16 = simple.Calculator(Input=clean, ResultArrayName="HUu16", Function="floor(HU+0.5)+1024",
                                  ResultArrayType="Unsigned Short")
    s16 = ft.fetch(simple.ColonLumenSurface(Input=as_int16, Scalars=["POINTS", "HU16"]))
    su16 = ft.fetch(simple.ColonLumenSurface(Input=as_uint16, Scalars=["POINTS", "HUu16"], IsoValue=524.0))
    ft.check(ft.fetch(as_int16).GetPointData().GetArray("HU16").GetDataType() == 4
             and ft.fetch(as_uint16).GetPointData().GetArray("HUu16").GetDataType() == 5,
             "the casts give int16 and uint16 arrays")
    ft.check(s16.GetNumberOfPoints() == su16.GetNumberOfPoints()
             and np.abs(ft.points(s16) - ft.points(su16)).max() < 1e-4,
             "int16 and uint16 (offset 1024) give the same surface")
    check_clean_manifold(s16, bounds, "int16")
    dt = SurfaceDistance(surface)(s16)
    ft.check(abs(s16.GetNumberOfPoints() - len(P)) <= 0.002 * len(P) and dt.max() < 0.01,
             "int16 and float give the same surface (%d vs %d points, max %.4f mm apart)"
             % (s16.GetNumberOfPoints(), len(P), dt.max()))


@ft.section
def spacing_origin_direction():
    """Anisotropic spacing and a non-zero origin."""
    clean = noise_free().clean
    surface = default_surface()[1]
    P = ft.points(surface).astype(float)
    geometry = dict(Preset=3, Dimensions=[64, 56, 72], Spacing=[0.9, 1.1, 1.3], NoiseSigma=0)
    shifted_phantom = simple.ColonCTPhantom(Origin=[-25.0, 40.0, 310.0], **geometry)
    at_zero = ft.fetch(simple.ColonLumenSurface(Input=simple.ColonCTPhantom(**geometry), Scalars=["POINTS", "HU"]))
    shifted = ft.fetch(simple.ColonLumenSurface(Input=shifted_phantom, Scalars=["POINTS", "HU"]))
    shifted_bounds = ft.fetch(shifted_phantom).GetBounds()
    check_clean_manifold(shifted, shifted_bounds, "anisotropic, shifted")
    ft.check(at_zero.GetNumberOfPoints() == shifted.GetNumberOfPoints() and
             np.abs(ft.points(shifted) - ft.points(at_zero) - np.array([-25.0, 40.0, 310.0])).max() < 1e-3,
             "a non-zero origin translates the surface exactly")
    _, aniso_polyps = polyp_radii(shifted_phantom)
    check_polyps(shifted, aniso_polyps, 3.0, "anisotropic 0.9 x 1.1 x 1.3 mm")

    # A mirroring direction matrix (z flipped): the mirror image, normals still into the lumen.
    mirrored = simple.ProgrammableFilter(Input=clean, Script="output.ShallowCopy(inputs[0].VTKObject)\n"
                                         "output.SetDirectionMatrix(1, 0, 0, 0, 1, 0, 0, 0, -1)")
    mirror = ft.fetch(simple.ColonLumenSurface(Input=mirrored, Scalars=["POINTS", "HU"]))
    Q = ft.points(mirror).astype(float) * [1, 1, -1]
    M = ft.point_array(mirror, "Normals") * [1, 1, -1]
    ft.check(len(Q) == len(P) and np.abs(Q - P).max() < 1e-4 and np.abs(M - ft.point_array(surface, "Normals")).max() < 1e-4,
             "a z-mirroring direction matrix gives the mirrored surface with mirrored (inward) normals")


@ft.section
def progress_and_abort():
    """Progress runs from 0 to 1 without going back; an abort gives an empty output, no error."""
    clean = noise_free().clean
    surface = default_surface()[1]
    progress_proxy = simple.ColonLumenSurface(Input=clean, Scalars=["POINTS", "HU"], IsoValue=-501.0)
    algorithm = progress_proxy.GetClientSideObject()
    seen = []
    algorithm.AddObserver("ProgressEvent", lambda caller, event: seen.append(caller.GetProgress()))
    progress_proxy.UpdatePipeline()
    ft.check(len(seen) > 20 and seen[-1] == 1.0 and np.all(np.diff(seen) >= 0),
             "progress: %d reports rising to 1" % len(seen))

    aborted = simple.ColonLumenSurface(Input=clean, Scalars=["POINTS", "HU"], IsoValue=-502.0)
    tag = aborted.GetClientSideObject().AddObserver("ProgressEvent", abort_early)
    with ft.CapturedMessages() as messages:
        aborted.UpdatePipeline()
    ft.check(aborted.GetDataInformation().GetNumberOfCells() == 0 and "ERROR" not in messages.text,
             "an abort at 30 % gives an empty output and no error")
    aborted.GetClientSideObject().RemoveObserver(tag)
    aborted.GetClientSideObject().SetAbortExecute(0)
    aborted.IsoValue = -500.0
    aborted.UpdatePipeline()
    ft.check(aborted.GetDataInformation().GetNumberOfCells() == surface.GetNumberOfCells(),
             "the next run after an abort is complete")


def largest_angles(P, T):
    """Each triangle's largest angle, degrees."""
    largest = np.zeros(len(T))
    for k in range(3):
        u = P[T[:, (k + 1) % 3]] - P[T[:, k]]
        v = P[T[:, (k + 2) % 3]] - P[T[:, k]]
        angle = np.degrees(np.arctan2(np.linalg.norm(np.cross(u, v), axis=1), np.sum(u * v, axis=1)))
        largest = np.maximum(largest, angle)
    return largest


def surface_area(P, T):
    return 0.5 * np.linalg.norm(np.cross(P[T[:, 1]] - P[T[:, 0]], P[T[:, 2]] - P[T[:, 0]]), axis=1).sum()


def field_integer(data, name):
    array = data.GetFieldData().GetArray(name)
    return None if array is None else int(array.GetValue(0))


@ft.section
def cap_flips():
    """Maximum Triangle Angle (default 0, off; 160 degrees where set): the sliver caps' long edges
    are flipped, on the noise-free and the noisy phantom; off (0), they are there. No point moves."""
    n = noise_free()
    bounds, clean_image = n.bounds, n.image
    lumen, surface = default_surface()
    ft.check(lumen.MaximumTriangleAngle == 0.0, "Maximum Triangle Angle defaults to 0 (off)")
    ft.check(field_integer(surface, "CapEdgeFlips") is None, "by default no cap is flipped")
    for what, source in (("noise-free", n.clean), ("noisy", simple.ColonCTPhantom())):
        flipped = surface_of(source, MaximumTriangleAngle=160.0)[1]
        kept = surface_of(source, MaximumTriangleAngle=0.0)[1]
        P, T = check_clean_manifold(flipped, bounds, what + ", caps flipped")
        Pk, Tk = check_clean_manifold(kept, bounds, what + ", caps kept")
        before, after = largest_angles(Pk, Tk), largest_angles(P, T)
        flips, left = field_integer(flipped, "CapEdgeFlips"), field_integer(flipped, "CapTrianglesLeft")
        print("%s: triangles above 160 degrees %d without the flip (largest %.2f), %d with it (largest "
              "%.2f, %d flips, %d left)" % (what, np.sum(before > 160), before.max(), np.sum(after > 160),
                                          after.max(), flips, left))
        ft.check(before.max() > 175.0 and np.sum(before > 160) > 100,
                 "%s: the isosurface has sliver caps (largest angle %.2f)" % (what, before.max()))
        ft.check(flips >= np.sum(before > 160) and left == int(np.sum(after > 160)) and left <= 2,
                 "%s: %d flips, %d triangles above 160 degrees left (field data agrees)" % (what, flips, left))
        lower = surface_of(source, MaximumTriangleAngle=150.0)[1]
        ft.check(np.sum(largest_angles(*check_clean_manifold(lower, bounds, what + ", 150 degrees")) > 150) <= 2,
                 "%s: with 150 degrees no triangle (but two at most) is left above 150 degrees" % what)
        ft.check(np.array_equal(P, Pk) and len(T) == len(Tk), "%s: the flips move no point and keep the "
                 "triangle count" % what)
        ft.check(abs(surface_area(P, T) / surface_area(Pk, Tk) - 1.0) < 1e-3,
                 "%s: the area is kept within 0.1 %%" % what)
        ft.check(field_integer(kept, "CapEdgeFlips") is None, "%s: off, no CapEdgeFlips field data" % what)
        check_normals_into_lumen(flipped, clean_image, what + ", caps flipped")


@ft.section
def bad_input():
    """Bad input: an error naming the problem, an empty output, no crash."""
    n = noise_free()
    clean, clean_image = n.clean, n.image
    ft.expect_error(simple.ColonLumenSurface(Input=simple.Sphere()), "not a volume")
    no_arrays = simple.ProgrammableFilter(Input=clean, Script="output.CopyStructure(inputs[0].VTKObject)")
    ft.expect_error(simple.ColonLumenSurface(Input=no_arrays), "no scalars")
    ft.expect_error(simple.ColonLumenSurface(Input=clean, Scalars=["POINTS", "NoSuchArray"]), "NoSuchArray")
    flat = simple.ExtractSubset(Input=clean, VOI=[0, 79, 0, 79, 50, 50])
    ft.expect_error(simple.ColonLumenSurface(Input=flat, Scalars=["POINTS", "HU"]), "empty or flat")
    empty = simple.ProgrammableSource(OutputDataSetType="vtkImageData", Script="")
    ft.expect_error(simple.ColonLumenSurface(Input=empty), "empty or flat")
    ft.expect_error(simple.ColonLumenSurface(Input=clean, Scalars=["POINTS", "HU"], IsoValue=-1100.0), "no air")
    ft.expect_error(simple.ColonLumenSurface(Input=clean, Scalars=["POINTS", "HU"], IsoValue=4000.0), "no tissue")
    ft.expect_error(simple.ColonLumenSurface(Input=clean, Scalars=["POINTS", "HU"], UseSeedPoint=1,
                                             SeedPoint=[500.0, 0.0, 0.0]), "outside the volume")
    hu_volume = vtk_to_numpy(clean_image.GetPointData().GetArray("HU"))
    tissue_voxel = int(np.flatnonzero(hu_volume > 0)[len(np.flatnonzero(hu_volume > 0)) // 2])
    tissue_point = list(clean_image.GetPoint(tissue_voxel))
    ft.expect_error(simple.ColonLumenSurface(Input=clean, Scalars=["POINTS", "HU"], UseSeedPoint=1,
                                             SeedPoint=tissue_point), "in tissue")
    vectors = simple.Calculator(Input=clean, ResultArrayName="HUVector", Function="HU*iHat+HU*jHat")
    ft.expect_error(simple.ColonLumenSurface(Input=vectors, Scalars=["POINTS", "HUVector"]), "3 components")
    # A corner of the phantom without the colon: its only air is the air outside the body.
    body_corner = simple.ExtractSubset(Input=clean, VOI=[0, 15, 0, 15, 0, 99])
    ft.check(ft.point_array(ft.fetch(body_corner), "HU").min() < -900, "the corner block holds outside air")
    ft.expect_error(simple.ColonLumenSurface(Input=body_corner, Scalars=["POINTS", "HU"]), "corner")
    for angle in (-1.0, 45.0, 90.0, 180.0, 200.0):
        ft.expect_error(simple.ColonLumenSurface(Input=clean, Scalars=["POINTS", "HU"], MaximumTriangleAngle=angle),
                        "Maximum Triangle Angle")


ft.run_sections()
print("TestColonLumenSurface passed")
