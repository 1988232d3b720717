"""Colon Centerline on the Colon CT Phantom (default noise): distance to the phantom's true
centerline in both directions ("Test (small)" and "Sharp bend"), uniform arc length, radii,
orthonormal non-twisting frames, user end points, seed, sample spacing, a volume whose extent
does not start at 0, a rotated volume (direction matrix), integer scalar types, progress and
abort, and an error with an empty output for each kind of bad input."""
import math

import numpy as np

import foldremoval_testing as ft

simple = ft.load_plugin()
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402
from vtkmodules.vtkCommonCore import vtkCommand  # noqa: E402
from vtkmodules.vtkCommonDataModel import vtkImageData  # noqa: E402

VOXEL = 0.8  # mm, the smallest spacing of both presets (0.8 x 0.8 x 1.0)


def distance_to_polyline(points, line):
    """Distance from each point to the polyline (segments between consecutive line points)."""
    a, b = line[:-1], line[1:]
    ab = b - a
    ap = points[:, None, :] - a[None]
    t = np.clip((ap * ab[None]).sum(axis=2) / (ab ** 2).sum(axis=1)[None], 0.0, 1.0)
    return np.linalg.norm(ap - t[..., None] * ab[None], axis=2).min(axis=1)


def centerline_of(source, **properties):
    properties.setdefault("Scalars", ["POINTS", "HU"])
    proxy = simple.ColonCenterline(Input=source, **properties)
    return proxy, ft.fetch(proxy)


def check_accuracy(line, truth, what, mean_voxels=1.0, max_voxels=2.0):
    """The issue's bounds, measured both ways: every computed point to the true line and
    every true point to the computed line."""
    P, Q = ft.points(line), ft.points(truth)
    to_true = distance_to_polyline(P, Q) / VOXEL
    to_computed = distance_to_polyline(Q, P) / VOXEL
    print("%s: computed->true mean %.3f max %.3f voxel; true->computed mean %.3f max %.3f voxel"
          % (what, to_true.mean(), to_true.max(), to_computed.mean(), to_computed.max()))
    for name, d in (("computed->true", to_true), ("true->computed", to_computed)):
        ft.check(d.mean() <= mean_voxels, "%s: %s mean distance %.3f voxel <= %g" % (what, name, d.mean(), mean_voxels))
        ft.check(d.max() <= max_voxels, "%s: %s max distance %.3f voxel <= %g" % (what, name, d.max(), max_voxels))
    return to_true, to_computed


def check_polyline(line, spacing, what):
    P = ft.points(line)
    ft.check(line.GetNumberOfLines() == 1 and line.GetNumberOfCells() == 1
             and line.GetCell(0).GetNumberOfPoints() == len(P)
             and np.array_equal(vtk_to_numpy(line.GetLines().GetConnectivityArray()), np.arange(len(P))),
             "%s: one polyline through all %d points in order" % (what, len(P)))
    s = ft.point_array(line, "ArcLength")
    steps = np.linalg.norm(np.diff(P, axis=0), axis=1)
    ft.check(s[0] == 0.0 and np.allclose(np.diff(s), steps, atol=1e-9),
             "%s: ArcLength starts at 0 and is the cumulative length" % what)
    # Resampled at uniform arc length along the path, so the chords differ by a hair.
    ft.check(steps.max() <= spacing + 1e-9 and steps.min() >= 0.9 * spacing and np.ptp(steps) < 0.01 * spacing,
             "%s: uniform spacing %.4f mm (%.4f to %.4f; asked %.2f)"
             % (what, steps.mean(), steps.min(), steps.max(), spacing))
    for name in ("ArcLength", "Radius", "Tangent", "Normal", "Binormal"):
        array = line.GetPointData().GetArray(name)
        ft.check(array is not None and array.GetNumberOfComponents() == (3 if name in ("Tangent", "Normal", "Binormal") else 1),
                 "%s: point array %s" % (what, name))


def check_frames(line, what):
    """Unit, orthogonal, right-handed, tangent along the line, and rotation-minimizing: the
    Normal turns about the tangent by (almost) nothing from one point to the next."""
    P = ft.points(line)
    T, N, B = (ft.point_array(line, name) for name in ("Tangent", "Normal", "Binormal"))
    ortho = max(np.abs(np.linalg.norm(T, axis=1) - 1).max(), np.abs(np.linalg.norm(N, axis=1) - 1).max(),
                np.abs(np.linalg.norm(B, axis=1) - 1).max(), np.abs((T * N).sum(1)).max(),
                np.abs((T * B).sum(1)).max(), np.abs((N * B).sum(1)).max(),
                np.abs(np.cross(T, N) - B).max())
    ft.check(ortho < 1e-9, "%s: frames orthonormal and right-handed (worst deviation %.2g)" % (what, ortho))
    chord = P[2:] - P[:-2]
    along = np.degrees(np.arccos(np.clip((T[1:-1] * chord).sum(1) / np.linalg.norm(chord, axis=1), -1, 1)))
    ft.check(along.max() < 1.0, "%s: Tangent follows the line (max %.3f deg from the chord)" % (what, along.max()))
    # Move frame i onto tangent i+1 by the smallest rotation; the twist is the angle left
    # between the moved Normal and Normal i+1 about tangent i+1.
    twists = []
    for i in range(len(P) - 1):
        axis = np.cross(T[i], T[i + 1])
        sin, cos = np.linalg.norm(axis), np.dot(T[i], T[i + 1])
        n = N[i]
        if sin > 1e-12:
            k = axis / sin
            n = n * cos + np.cross(k, n) * sin + k * np.dot(k, n) * (1 - cos)
        twists.append(math.degrees(math.atan2(np.dot(np.cross(N[i + 1], n), T[i + 1]), np.dot(n, N[i + 1]))))
    # (Double reflection approximates the exact rotation-minimizing frame to third order in
    # the turn per step; a Frenet frame would turn by the torsion, tens of degrees here.)
    twists = np.array(twists)
    ft.check(np.abs(twists).max() < 0.25 and np.abs(twists).sum() < 2.0,
             "%s: no twist (max %.4f deg per step, %.3f deg summed over the line, net %.3f deg)"
             % (what, np.abs(twists).max(), np.abs(twists).sum(), twists.sum()))


def nearest_index(points, targets):
    return np.argmin(np.linalg.norm(points[:, None, :] - targets[None], axis=2), axis=1)


def abort_halfway(caller, event):
    if caller.GetProgress() > 0.3:
        caller.SetAbortExecute(1)


@ft.shared
def test_phantom():
    """The Test preset (default noise): (proxy, true centerline, its points, the true
    centerline sampled every 0.1 mm)."""
    test = ft.colon_ct_phantom()
    truth = ft.fetch(test, 1)
    Q = ft.points(truth)
    # The true centerline (samples every 0.5 mm) every 0.1 mm, so that its part inside a crop
    # starts and ends on the crop's faces.
    dense_truth = np.concatenate([Q[i] + np.linspace(0.0, 1.0, 5, endpoint=False)[:, None] * (Q[i + 1] - Q[i])
                                  for i in range(len(Q) - 1)] + [Q[-1:]])
    return test, truth, Q, dense_truth


@ft.shared
def default_line():
    """The Test preset's centerline with the default properties: (proxy, line)."""
    return centerline_of(test_phantom()[0])


@ft.shared
def user_end_points():
    """On the true axis at arc lengths 12 and 75 mm, on plain wall between folds."""
    _, truth, Q, _ = test_phantom()
    s_true = ft.point_array(truth, "ArcLength")
    return Q[np.argmin(np.abs(s_true - 12.0))], Q[np.argmin(np.abs(s_true - 75.0))]


@ft.section
def test_preset():
    """The Test preset with its default noise (25 HU): accuracy, arrays, frames."""
    test, truth, Q, _ = test_phantom()
    true_normal0 = ft.point_array(truth, "Normal")[0].tolist()
    proxy, line = default_line()
    ft.check(proxy.IsoValue == -500.0 and proxy.SampleSpacing == 1.0 and proxy.UseEndPoints == 0
             and proxy.UseSeedPoint == 0 and proxy.SmoothingSigma == 0.0 and proxy.Recenter == 1,
             "defaults: IsoValue -500 HU, SampleSpacing 1 mm, automatic end points, no seed, automatic smoothing, recentring")
    check_accuracy(line, truth, "Test preset")
    check_polyline(line, 1.0, "Test preset")
    check_frames(line, "Test preset")
    P = ft.points(line)
    ft.check(np.linalg.norm(P[0] - Q[0]) <= 2 * VOXEL and np.linalg.norm(P[-1] - Q[-1]) <= 2 * VOXEL,
             "Test preset: the ends lie on the true ends (%.3f and %.3f mm away)"
             % (np.linalg.norm(P[0] - Q[0]), np.linalg.norm(P[-1] - Q[-1])))
    length, true_length = ft.point_array(line, "ArcLength")[-1], ft.point_array(truth, "ArcLength")[-1]
    ft.check(abs(length - true_length) <= 0.01 * true_length,
             "Test preset: length %.2f mm vs true %.2f mm (within 1 %%)" % (length, true_length))
    ft.check(P[0][2] < P[-1][2], "automatic end points: the line starts at its lower end in z (%.2f, ends at %.2f mm)"
             % (P[0][2], P[-1][2]))
    method = line.GetFieldData().GetAbstractArray("EndPointMethod")
    ft.check(method is not None and method.GetValue(0) == "faces", "the end points were found on the volume's faces")
    # Radius: the distance to the wall, against the phantom's true radius at the same places.
    radius = ft.point_array(line, "Radius")
    true_radius = ft.point_array(truth, "Radius")[nearest_index(P, Q)]
    error = np.abs(radius - true_radius)
    print("radius: mean |error| %.3f mm, max %.3f mm (true radius %.2f to %.2f mm)"
          % (error.mean(), error.max(), true_radius.min(), true_radius.max()))
    ft.check(error.mean() <= 0.25 * VOXEL and error.max() <= VOXEL,
             "Radius within a quarter voxel on average (%.3f mm) and one voxel at worst (%.3f mm)" % (error.mean(), error.max()))

    # With the true centerline's first Normal, the frames follow the true frames: no twist
    # accumulates along the colon.
    aligned = ft.fetch(simple.ColonCenterline(Input=test, Scalars=["POINTS", "HU"], InitialNormal=true_normal0))
    match = nearest_index(ft.points(aligned), Q)
    N, Nt = ft.point_array(aligned, "Normal"), ft.point_array(truth, "Normal")[match]
    T = ft.point_array(aligned, "Tangent")
    Nt = Nt - (Nt * T).sum(1)[:, None] * T
    angle = np.degrees(np.arccos(np.clip((N * Nt).sum(1) / np.linalg.norm(Nt, axis=1), -1, 1)))
    ft.check(angle[0] < 2.0 and angle.max() < 3.0,
             "with InitialNormal = the true first Normal the Normals stay within %.2f deg of the true ones "
             "(%.2f deg at the start)" % (angle.max(), angle[0]))


@ft.section
def sharp_bend():
    """The Sharp bend preset (bend radius twice the lumen radius), default noise."""
    bend = ft.colon_ct_phantom(Preset=2)
    _, bend_line = centerline_of(bend)
    check_accuracy(bend_line, ft.fetch(bend, 1), "Sharp bend")
    check_polyline(bend_line, 1.0, "Sharp bend")
    check_frames(bend_line, "Sharp bend")


@ft.section
def spacing_end_points_seed():
    """Sample spacing, user end points, seed."""
    test, truth, Q, _ = test_phantom()
    P = ft.points(default_line()[1])
    _, fine = centerline_of(test, SampleSpacing=0.5)
    check_polyline(fine, 0.5, "SampleSpacing 0.5")
    ft.check(abs(fine.GetNumberOfPoints() - 2 * (len(P) - 1) - 1) <= 2,
             "SampleSpacing 0.5 gives twice the intervals (%d points vs %d)" % (fine.GetNumberOfPoints(), len(P)))
    check_accuracy(fine, truth, "SampleSpacing 0.5")

    s_true = ft.point_array(truth, "ArcLength")
    start, end = user_end_points()
    _, user = centerline_of(test, UseEndPoints=1, StartPoint=start.tolist(), EndPoint=end.tolist())
    U = ft.points(user)
    ft.check(user.GetFieldData().GetAbstractArray("EndPointMethod").GetValue(0) == "user", "user end points are used")
    ft.check(np.linalg.norm(U[0] - start) <= 2 * VOXEL and np.linalg.norm(U[-1] - end) <= 2 * VOXEL,
             "the line runs from the start point to the end point (%.3f, %.3f mm)"
             % (np.linalg.norm(U[0] - start), np.linalg.norm(U[-1] - end)))
    ft.check(abs(ft.point_array(user, "ArcLength")[-1] - 63.0) <= 1.5,
             "between true arc lengths 12 and 75 mm it is %.2f mm long" % ft.point_array(user, "ArcLength")[-1])
    section = Q[(s_true >= 12.0) & (s_true <= 75.0)]
    d = distance_to_polyline(U, section) / VOXEL
    ft.check(d.mean() <= 1.0 and d.max() <= 2.0, "user end points: mean %.3f, max %.3f voxel from the truth" % (d.mean(), d.max()))
    # End points on the flanks of folds (fold 1's crest is at s = 21.9 mm, fold 4's at 85.0,
    # 8 mm wide) and one on a flank next to a polyp: the line starts and ends there, centred.
    for s_a, s_b in ((19.5, 87.5), (24.0, 82.0)):
        a, b = Q[np.argmin(np.abs(s_true - s_a))], Q[np.argmin(np.abs(s_true - s_b))]
        _, flank = centerline_of(test, UseEndPoints=1, StartPoint=a.tolist(), EndPoint=b.tolist())
        F = ft.points(flank)
        part = Q[(s_true >= s_a) & (s_true <= s_b)]
        d, d_back = distance_to_polyline(F, Q) / VOXEL, distance_to_polyline(part, F) / VOXEL
        ft.check(d.mean() <= 1.0 and d.max() <= 2.0 and d_back.max() <= 2.0
                 and max(np.linalg.norm(F[0] - a), np.linalg.norm(F[-1] - b)) <= 2 * VOXEL,
                 "user end points on fold flanks (s = %.1f and %.1f mm): mean %.3f, max %.3f voxel from the truth, "
                 "truth to line max %.3f voxel; ends %.2f and %.2f mm from the points"
                 % (s_a, s_b, d.mean(), d.max(), d_back.max(), np.linalg.norm(F[0] - a), np.linalg.norm(F[-1] - b)))
    _, backwards = centerline_of(test, UseEndPoints=1, StartPoint=end.tolist(), EndPoint=start.tolist())
    B = ft.points(backwards)
    ft.check(np.linalg.norm(B[0] - end) <= 2 * VOXEL and np.linalg.norm(B[-1] - start) <= 2 * VOXEL,
             "user end points keep their order: swapped, the line runs the other way")
    _, seeded = centerline_of(test, UseSeedPoint=1, SeedPoint=Q[len(Q) // 2].tolist())
    ft.check(np.array_equal(ft.points(seeded), P), "a seed on the colon's axis gives the default line")


@ft.section
def extent_origin_direction():
    """A volume whose extent starts at z index 5 (Extract Subset keeps the indices), the same
    voxels with extent 0 and the origin moved instead, and a rotated volume."""
    test, truth, Q, dense_truth = test_phantom()
    _, line = default_line()
    P = ft.points(line)
    sub = simple.ExtractSubset(Input=test, VOI=[0, 79, 0, 79, 5, 94])
    sub.UpdatePipeline()
    ft.check(ft.fetch(sub).GetExtent()[4] == 5 and ft.fetch(sub).GetOrigin()[2] == 0.0,
             "the subset's extent starts at 5 (origin 0)")
    _, sub_line = centerline_of(sub)
    S = ft.points(sub_line)
    ft.check(abs(S[0][2] - 5.0) < 0.5 and abs(S[-1][2] - 94.0) < 0.5,
             "a volume from z = 5 to 94 mm gives a line from z %.2f to %.2f mm" % (S[0][2], S[-1][2]))
    part = Q[(Q[:, 2] >= 5.0) & (Q[:, 2] <= 94.0)]
    d, d_back = distance_to_polyline(S, part) / VOXEL, distance_to_polyline(part, S) / VOXEL
    ft.check(max(d.mean(), d_back.mean()) <= 1.0 and max(d.max(), d_back.max()) <= 2.0,
             "subset: mean %.3f / %.3f, max %.3f / %.3f voxel from the truth (both ways)"
             % (d.mean(), d_back.mean(), d.max(), d_back.max()))
    # Crops whose faces the colon crosses obliquely (16 to 30 degrees), through plain wall
    # (z 10 to 89), through a fold's flank (z 16 to 83) and across two fold crests (z 20 to 79):
    # the bounds over the whole length, and the ends on the true centerline where it
    # leaves the crop.
    for z0, z1 in ((10, 89), (16, 83), (20, 79)):
        _, crop_line = centerline_of(simple.ExtractSubset(Input=test, VOI=[0, 79, 0, 79, z0, z1]))
        inside = dense_truth[(dense_truth[:, 2] >= z0) & (dense_truth[:, 2] <= z1)]
        C = ft.points(crop_line)
        d, d_back = distance_to_polyline(C, inside) / VOXEL, distance_to_polyline(inside, C) / VOXEL
        ends = (np.linalg.norm(C[0] - inside[0]), np.linalg.norm(C[-1] - inside[-1]))
        ft.check(max(d.mean(), d_back.mean()) <= 1.0 and max(d.max(), d_back.max()) <= 2.0 and max(ends) <= 2 * VOXEL,
                 "crop z %d to %d: mean %.3f / %.3f, max %.3f / %.3f voxel from the truth (both ways); ends %.2f and "
                 "%.2f mm from where the true centerline leaves the crop"
                 % (z0, z1, d.mean(), d_back.mean(), d.max(), d_back.max(), ends[0], ends[1]))
    subset = ft.fetch(sub)
    e, o, h = subset.GetExtent(), subset.GetOrigin(), subset.GetSpacing()
    moved_origin = vtkImageData()
    moved_origin.SetSpacing(h)
    moved_origin.SetOrigin(o[0] + e[0] * h[0], o[1] + e[2] * h[1], o[2] + e[4] * h[2])
    moved_origin.SetExtent(0, e[1] - e[0], 0, e[3] - e[2], 0, e[5] - e[4])
    moved_origin.GetPointData().ShallowCopy(subset.GetPointData())
    shifted = simple.PVTrivialProducer()
    shifted.GetClientSideObject().SetOutput(moved_origin)
    shifted.UpdatePipeline()
    ft.check(ft.fetch(shifted).GetExtent()[4] == 0 and ft.fetch(shifted).GetOrigin()[2] == 5.0,
             "the same voxels with extent 0 and origin z = 5 mm")
    _, shifted_line = centerline_of(shifted)
    ft.check(np.array_equal(ft.points(shifted_line), S), "extent and origin are the same thing to the filter")

    rotated = simple.ProgrammableFilter(Input=test, Script="""
output.ShallowCopy(inputs[0].VTKObject)
output.SetDirectionMatrix(0, -1, 0, 1, 0, 0, 0, 0, 1)
""")
    rotated.UpdatePipeline()
    _, rot_line = centerline_of(rotated)
    D = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]], float)
    moved = np.abs(ft.points(rot_line) - P @ D.T).max()
    turned = np.abs(ft.point_array(rot_line, "Tangent") - ft.point_array(line, "Tangent") @ D.T).max()
    ft.check(rot_line.GetNumberOfPoints() == len(P) and moved < 1e-6 and turned < 1e-6,
             "a volume rotated by its direction matrix gives the rotated line (%.2g mm, tangents %.2g)" % (moved, turned))


@ft.section
def scalar_types():
    """Scalar types: int16 and int32 are read in place, int64 through a float copy; the same values
    give the same line."""
    test, truth, _, _ = test_phantom()
    lines = {}
    for type_name, vtk_type in (("Short", 4), ("Int", 6), ("Long", 8)):
        cast = simple.Calculator(Input=test, ResultArrayName="HUcast", Function="floor(HU+0.5)", ResultArrayType=type_name)
        ft.check(ft.fetch(cast).GetPointData().GetArray("HUcast").GetDataType() == vtk_type,
                 "Calculator gives a %s array" % type_name)
        lines[type_name] = ft.fetch(simple.ColonCenterline(Input=cast, Scalars=["POINTS", "HUcast"]))
    line16 = lines["Short"]
    ft.check(line16.GetNumberOfPoints() > 50 and np.array_equal(ft.points(line16), ft.points(lines["Int"]))
             and np.array_equal(ft.points(line16), ft.points(lines["Long"])),
             "int16, int32 (in place) and int64 (float copy) give the same line")
    check_accuracy(line16, truth, "int16")


@ft.section
def progress_and_abort():
    """Progress and abort."""
    test = test_phantom()[0]
    algorithm = simple.ColonCenterline(Input=test, Scalars=["POINTS", "HU"], SampleSpacing=0.75)
    vtk_object = algorithm.GetClientSideObject()
    progress = []
    tag = vtk_object.AddObserver(vtkCommand.ProgressEvent, lambda caller, event: progress.append(caller.GetProgress()))
    algorithm.UpdatePipeline()
    vtk_object.RemoveObserver(tag)
    ft.check(len(progress) > 5 and bool(np.all(np.diff(progress) >= 0)) and progress[-1] == 1.0,
             "progress is reported (%d events, monotone, ending at 1)" % len(progress))

    aborting = simple.ColonCenterline(Input=test, Scalars=["POINTS", "HU"], SampleSpacing=0.8)
    aborting.GetClientSideObject().AddObserver(vtkCommand.ProgressEvent, abort_halfway)
    with ft.CapturedMessages() as messages:
        aborting.UpdatePipeline()
    ft.check(ft.fetch(aborting).GetNumberOfPoints() == 0 and "ERROR" not in messages.text,
             "an abort during the run leaves an empty output and no error")


@ft.section
def bad_input():
    """Bad input: an error naming the problem, an empty output, no crash."""
    test = test_phantom()[0]
    start, end = user_end_points()
    surface = simple.ColonLumenSurface(Input=test, Scalars=["POINTS", "HU"])
    ft.expect_error(simple.ColonCenterline(Input=surface), "not a volume")
    no_arrays = simple.ProgrammableFilter(Input=test, Script="output.CopyStructure(inputs[0].VTKObject)")
    ft.expect_error(simple.ColonCenterline(Input=no_arrays), "no point array")
    ft.expect_error(simple.ColonCenterline(Input=test, Scalars=["POINTS", "NoSuchArray"]), "NoSuchArray")
    vectors = simple.Calculator(Input=test, ResultArrayName="HUVector", Function="HU*iHat+HU*jHat")
    ft.expect_error(simple.ColonCenterline(Input=vectors, Scalars=["POINTS", "HUVector"]), "3 components")
    flat = simple.ExtractSubset(Input=test, VOI=[0, 79, 0, 79, 50, 50])
    ft.expect_error(simple.ColonCenterline(Input=flat, Scalars=["POINTS", "HU"]), "too small")
    empty = simple.ProgrammableSource(OutputDataSetType="vtkImageData", Script="")
    ft.expect_error(simple.ColonCenterline(Input=empty), "empty")
    ft.expect_error(simple.ColonCenterline(Input=test, Scalars=["POINTS", "HU"], IsoValue=-2000.0), "no voxel is below")
    ft.expect_error(simple.ColonCenterline(Input=test, Scalars=["POINTS", "HU"], IsoValue=4000.0), "every voxel is below")
    ft.expect_error(simple.ColonCenterline(Input=test, Scalars=["POINTS", "HU"], UseEndPoints=1,
                                           StartPoint=[500.0, 0.0, 0.0], EndPoint=end.tolist()), "outside the volume")
    image = ft.fetch(test)
    hu = ft.point_array(image, "HU")
    clean_tissue = np.flatnonzero(hu > 0)
    tissue_point = list(image.GetPoint(int(clean_tissue[len(clean_tissue) // 2])))
    ft.expect_error(simple.ColonCenterline(Input=test, Scalars=["POINTS", "HU"], UseSeedPoint=1,
                                           SeedPoint=tissue_point), "tissue")
    bounds = image.GetBounds()
    corner = [bounds[0] + 0.8, bounds[2] + 0.8, bounds[4] + 1.0]  # the air outside the body
    ft.expect_error(simple.ColonCenterline(Input=test, Scalars=["POINTS", "HU"], UseEndPoints=1,
                                           StartPoint=start.tolist(), EndPoint=corner), "not connected")



@ft.section
def tagged_fluid():
    """Tagged Fluid on the Realistic preset (a pool of tagged fluid, a catheter, a collapse):
    the line is centred in the air and the fluid, as the surface's Tagged Fluid makes the
    lumen; with air alone it rides above the fluid. Measured from the computed line to the true
    one (the line covers the longer of the two segments the collapse leaves)."""
    realistic = ft.colon_ct_phantom(Preset="Realistic")
    truth = ft.points(ft.fetch(realistic, 1))
    distances = {}
    for tagged in (0, 1):
        _, line = centerline_of(realistic, TaggedFluid=tagged)
        distances[tagged] = distance_to_polyline(ft.points(line), truth) / VOXEL
        print("Realistic, Tagged Fluid %d: computed->true mean %.3f, 95th percentile %.3f, max %.3f voxel"
              % (tagged, distances[tagged].mean(), np.percentile(distances[tagged], 95), distances[tagged].max()))
    ft.check(distances[1].mean() <= 0.5 and np.percentile(distances[1], 95) <= 1.0,
             "with Tagged Fluid the line follows the true centerline (mean %.3f, 95th percentile %.3f voxel)"
             % (distances[1].mean(), np.percentile(distances[1], 95)))
    ft.check(distances[1].mean() < 0.7 * distances[0].mean(),
             "closer than the line through the air alone (mean %.3f against %.3f voxel)"
             % (distances[1].mean(), distances[0].mean()))
    ft.expect_error(simple.ColonCenterline(Input=realistic, Scalars=["POINTS", "HU"], TaggedFluid=1,
                                           TaggedFluidThreshold=-600.0), "TaggedFluidThreshold")

ft.run_sections()
print("TestColonCenterline passed")
