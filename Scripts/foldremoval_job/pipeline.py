"""The main job's filter chain, built from its options (options.parse_args) and run stage by
stage with one progress line each (the stages are listed in Scripts/main_job.py's
documentation).

run(args) builds and runs the whole chain and returns the job: a dict of its proxies, the
per-step fold heights, the phantom's feature descriptions, the stage times and the stretch's
one-line log, and job["segments"], one dict per colon segment processed (its sheet, stretch,
metrics, per-step heights, stretch log, distortion and wall proxies; one entry when the volume
is processed as one lumen), with job["coverage"] (the centerline's coverage field data) when
there are several.
"""
import os
import time

import numpy as np

from paraview import simple, servermanager

from .messages import (CapturedMessages, JobError, forget_stage_lines, note, print_warnings, quietly,
                       run_stage, stage_clock, stage_lines)
from . import options, progress
from .volumes import hounsfield_source, open_volume, phantom_feature_kinds, phantom_source, phantom_volume

# The names the Pipeline Browser shows for the job's proxies (also in the state file).
SOURCE_NAMES = {"volume": "CT volume", "lumen": "Lumen Surface", "centerline": "Centerline",
                "flatten": "Flattened Sheet", "stretch": "Stretched Sheet",
                "sheet_distortion": "Flattened Sheet Distortion", "stretch_distortion": "Stretched Sheet Distortion",
                "wall": "Stretched Sheet Wall HU"}


def load_plugin(path):
    """Loads FoldRemoval.so from path into paraview.simple unless it is loaded already."""
    if hasattr(simple, "FoldPhantom"):
        return  # already loaded (by PV_PLUGIN_PATH, or by a calling script)
    if path:
        if not os.path.isfile(path):
            raise JobError("plugin %s not found; build first (bash Scripts/setup.sh)" % path)
        simple.LoadPlugin(path, remote=False, ns=simple.__dict__)
    if not hasattr(simple, "FoldPhantom"):
        raise JobError("the FoldRemoval plugin is not loaded; pass --plugin PATH/FoldRemoval.so "
                       "or set PV_PLUGIN_PATH to its folder")


def table_columns(proxy, port):
    """The numeric columns of a table output as {name: numpy array} (copies), as the proxy's
    last update left them."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    table = servermanager.Fetch(proxy, idx=port)
    return {table.GetColumnName(c): vtk_to_numpy(table.GetColumn(c)).copy()
            for c in range(table.GetNumberOfColumns()) if table.GetColumn(c).IsNumeric()}


def input_volume(args, times):
    """The volume stage: (proxy, HU array name, {FeatureId: description}); descriptions only
    for the built-in phantom."""
    if args.input:
        reader, label = open_volume(os.path.abspath(args.input))
        volume, scalars, elapsed = hounsfield_source(reader, label, args.scalars)
        times.append(("volume", elapsed))
        return volume, scalars, {}
    volume, elapsed = phantom_volume(args.phantom, args.phantom_seed)
    times.append(("volume", elapsed))
    return volume, args.scalars or "HU", phantom_feature_kinds(volume)


def volume_with_lumen(args, times):
    """The volume stage with the lumen and centerline proxies made before it runs: (volume proxy
    in HU, HU array name, {FeatureId: description}, lumen, centerline). Made after the volume
    has data, the proxies' array and bounds domains would make ParaView gather the volume's
    data information, which computes the range and the finite range of every array (for the
    whole-colon phantom's 512 x 512 x 600 voxels, three arrays, about 18 s of CPU on one
    thread). Made before, their domains see an empty volume; the job then stops the volume's
    update from refreshing them (without_domain_updates) and takes the array names and sizes
    from the VTK data itself (messages.local_output)."""
    if args.input:
        reader, label = open_volume(os.path.abspath(args.input))
    else:
        reader, label = phantom_source(args.phantom, args.phantom_seed), None
    lumen, centerline = lumen_and_centerline(reader, None, args)
    without_domain_updates(reader)
    if label is None:
        volume, scalars, elapsed = reader, args.scalars or "HU", run_stage("volume", reader)
        features = phantom_feature_kinds(volume)
    else:
        volume, scalars, elapsed = hounsfield_source(reader, label, args.scalars)
        features = {}
    times.append(("volume", elapsed))
    for proxy in (lumen, centerline):
        if volume is not reader:  # a NIfTI header's rescaling: a Calculator in between
            proxy.Input = volume
        proxy.Scalars = ["POINTS", scalars]
    if volume is not reader:
        without_domain_updates(volume)
    return volume, scalars, features, lumen, centerline


def without_domain_updates(proxy):
    """Stops proxy's updates from refreshing its consumers' domains: ParaView observes a
    source's UpdateDataEvent to update the array and bounds domains of the filters that take
    it as input, from its data information (see volume_with_lumen). The job sets those filters'
    properties itself, so it needs no domain refreshed; a state file loaded in the GUI has its
    domains computed anew."""
    from vtkmodules.vtkCommonCore import vtkCommand
    proxy.SMProxy.RemoveObservers(vtkCommand.UpdateDataEvent)


def lumen_and_centerline(volume, scalars, args):
    """The Colon Lumen Surface and Colon Centerline proxies of the volume, set up from the
    lumen surface and centerline options (not run yet); scalars None: the HU array is set
    later."""
    given = dict(Scalars=["POINTS", scalars]) if scalars else {}
    lumen = quietly(simple.ColonLumenSurface, Input=volume, IsoValue=args.isovalue, **given)
    centerline = quietly(simple.ColonCenterline, Input=volume, IsoValue=args.isovalue, **given)
    if args.tagged_fluid is not None:
        for proxy in (lumen, centerline):
            proxy.TaggedFluid = 1
            proxy.TaggedFluidThreshold = args.tagged_fluid
    if args.seed:
        for proxy in (lumen, centerline):
            proxy.UseSeedPoint = 1
            proxy.SeedPoint = args.seed
    if args.smoothing:
        lumen.Smoothing = 1
    if args.decimate > 0.0:
        lumen.Decimation = 1
        lumen.TargetReduction = args.decimate
    if (args.start is None) != (args.end is None):
        raise JobError("give both --start and --end, or neither")
    if args.start:
        centerline.UseEndPoints = 1
        centerline.StartPoint = args.start
        centerline.EndPoint = args.end
    return lumen, centerline


def open_ends(sheet):
    """The points of a sheet's two open ends (its boundary without the long edges y = 0 and
    y = width), as two numpy arrays: the end at smaller x first. The tests check with it that
    Colon Flatten's Trim Ends cut the ends straight."""
    from vtkmodules.numpy_interface import dataset_adapter as dsa
    edges = simple.FeatureEdges(Input=sheet, BoundaryEdges=1, FeatureEdges=0, NonManifoldEdges=0, ManifoldEdges=0)
    points = dsa.WrapDataObject(servermanager.Fetch(edges)).Points
    simple.Delete(edges)
    width = sheet.GetDataInformation().GetBounds()[3]
    tolerance = 1e-6 * max(width, 1.0)
    ends = points[(points[:, 1] > tolerance) & (points[:, 1] < width - tolerance)]
    middle = 0.5 * (ends[:, 0].min() + ends[:, 0].max())
    return ends[ends[:, 0] < middle], ends[ends[:, 0] >= middle]


# Colon Flatten's rule for a closed end (FlattenClosedEnds.h, DefaultClosedEndFraction): it is
# opened where the lumen's radius falls to this fraction of the segment's typical radius.
CLOSED_END_FRACTION = 0.1


def opened_lumen(volume, lumen, centerline):
    """The lumen surface open at both ends, as Colon Flatten needs it. Where the lumen's air
    ends inside the volume (a collapsed segment), the surface closes over the centerline's end:
    no boundary edge of the surface lies about a lumen radius from that end (at an end on a face
    of the volume the surface's open rim does, whatever the volume's orientation). Such an end
    is clipped where the lumen narrows into the collapse, as Colon Flatten opens a segment's
    closed end (Design/Flatten.md): where the lumen's radius across the line falls below
    CLOSED_END_FRACTION of its typical radius (the median over up to 64 points of the line), beyond the line's end when it
    is still that wide there (the one-component rule's line stops short of the cap), else at
    the first point inwards from the end where it is; by the plane across the line there (the
    half beyond it is dropped, which assumes the colon does not come back into it). Returns the
    lumen itself when both ends are open."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    line = servermanager.Fetch(centerline)
    points = vtk_to_numpy(line.GetPoints().GetData())
    wall = vtk_to_numpy(servermanager.Fetch(lumen).GetPoints().GetData())
    edges = quietly(simple.FeatureEdges, Input=lumen, BoundaryEdges=1, FeatureEdges=0, NonManifoldEdges=0,
                    ManifoldEdges=0)
    rim_points = servermanager.Fetch(edges).GetPoints()
    simple.Delete(edges)
    rim = vtk_to_numpy(rim_points.GetData()) if rim_points is not None else np.zeros((0, 3))

    n = len(points)
    slab = 0.5 * float(np.sqrt((np.diff(points, axis=0) ** 2).sum(axis=1)).mean())

    def tangent_at(k):
        chord = points[min(k + 2, n - 1)] - points[max(k - 2, 0)]
        return chord / max(float((chord ** 2).sum()) ** 0.5, 1e-9)

    def radius_across(p, t):
        """The lumen's radius at p across t: the median distance of the wall points within slab
        of the plane there (a cap just ahead does not shorten it, as it does the nearest)."""
        offsets = wall - p
        near = np.abs(offsets @ t) <= slab
        return float(np.median(np.sqrt((offsets[near] ** 2).sum(axis=1)))) if near.any() else 0.0

    def to_wall(k):
        return radius_across(points[k], tangent_at(k))
    typical = float(np.median([to_wall(k) for k in np.linspace(0, n - 1, min(64, n)).astype(int)]))
    surface = lumen
    for end_id, inward in ((n - 1, -1), (0, 1)):
        end = points[end_id]
        radius = float(np.sqrt(((wall - end) ** 2).sum(axis=1).min()))
        to_rim = float(np.sqrt(((rim - end) ** 2).sum(axis=1).min())) if len(rim) else np.inf
        if to_rim <= 1.5 * radius + 2.0:
            continue
        # Where the radius falls below the fraction of the typical one: beyond the line's end (along its
        # end tangent) when the lumen is still that wide at the end, else inwards from the end.
        at = end_id
        for _ in range(n // 2):
            if to_wall(at) >= CLOSED_END_FRACTION * typical:
                break
            at += inward
        tangent = -inward * tangent_at(at)  # outwards, towards the closed end
        origin = points[at]
        if at == end_id:
            for k in range(1, int(4.0 * typical / slab) + 1):
                beyond = end + 2.0 * slab * k * tangent
                if radius_across(beyond, tangent) < CLOSED_END_FRACTION * typical:
                    break
                origin = beyond
        clip = quietly(simple.Clip, Input=surface, ClipType="Plane", Invert=1)
        clip.ClipType.Origin = [float(c) for c in origin]
        clip.ClipType.Normal = [float(c) for c in tangent]
        triangles = quietly(simple.Triangulate, Input=quietly(simple.ExtractSurface, Input=clip))
        surface = quietly(simple.Clean, Input=triangles)
        shift = float((origin - end) @ tangent)
        note("the lumen closes over the centerline's end %.1f mm beyond it (a collapsed segment?): its surface is "
             "clipped open %.1f mm %s that end, where the lumen narrows to %.0f %% of its typical radius (%.1f mm)" % (
                 radius, abs(shift), "beyond" if shift > 0.0 else "before", 100.0 * CLOSED_END_FRACTION,
                 typical))
    return surface


def flattened_sheet(lumen, centerline, args, times, started=None):
    """The flatten stage: the lumen cut open along the centerline, its ragged ends trimmed
    straight by Colon Flatten's Trim Ends (so that the stretch's end bands clamp the whole
    width). started: stage_clock() when the stage began earlier (opening the lumen's ends).
    Returns the sheet."""
    if args.trim_margin < 0.0:
        raise JobError("--trim-margin must be 0 mm or more (got %g)" % args.trim_margin)
    flat = quietly(simple.ColonFlatten, Input=lumen, Centerline=centerline, CutAngle=args.cut_angle,
                   TrimEnds=1, TrimMargin=args.trim_margin,
                   CircumferentialMap=options.CIRCUMFERENTIAL_MAPS[args.circumferential_map])
    simple.RenameSource(SOURCE_NAMES["flatten"], flat)
    times.append(("flatten", run_stage("flatten", flat, started=started)))
    kept = [flat.FieldData[name].GetRange()[0] for name in ("TrimStart", "TrimEnd")]
    note("kept arc length %.1f .. %.1f mm" % tuple(kept))
    return flat


def stretched_sheet(sheet, args, times):
    """The stretch stage; returns (proxy, the stretch's one-line log for the summary)."""
    # Timed from the proxy's creation: the stretch solves as soon as ParaView asks for its
    # time steps, which creating the proxy does.
    clock = stage_clock()
    start = clock[0]
    load = dict(LoadMode="Prescribed Stretch", StretchRatio=args.stretch_ratio) if args.stretch_ratio else {}
    # A line per load step while it solves (progress.py).
    load_steps = progress.LoadStepLines("stretch", args.load_steps, start)
    with CapturedMessages() as captured:
        stretch, tag = progress.create_observed(
            "QuasistaticStretch", load_steps,
            Input=sheet, YoungsModulus=args.youngs_modulus, PoissonRatio=args.poisson_ratio,
            Thickness=args.thickness, BendingLength=args.bending_length, NumberOfLoadSteps=args.load_steps,
            EndForce=args.end_force, EndBandWidth=args.end_band, StopStretch=args.stop_stretch,
            AutomaticStop=0 if args.no_auto_stop else 1, Mechanism=options.MECHANISMS[args.mechanism],
            PolypStiffnessFactor=args.polyp_stiffness, **load)
    if captured.messages("ERROR"):
        raise JobError("stretch failed: %s" % captured.messages("ERROR")[0])
    simple.RenameSource(SOURCE_NAMES["stretch"], stretch)
    times.append(("stretch", run_stage("stretch", stretch, started=clock)))
    progress.stop_observing(stretch, tag)
    # The solve ran when the proxy was created: its warnings (an unconverged load step) were
    # captured then.
    print_warnings(captured)
    return stretch, stretch_summary(stretch, args.load_steps)


def stretch_summary(stretch, requested_steps):
    """One line from the stretch's field-data log: how it stopped, after how many load steps,
    and the end-to-end stretch reached."""
    log = servermanager.Fetch(stretch).GetFieldData()
    steps = log.GetArray("LoadStep")
    final = steps.GetValue(steps.GetNumberOfTuples() - 1) if steps and steps.GetNumberOfTuples() else 0
    separation = log.GetArray("SeparationRatio")
    status = log.GetAbstractArray("Status").GetValue(0)
    if status != "ok":
        stop = "%s (%s)" % (status.upper(), log.GetAbstractArray("StatusMessage").GetValue(0))
    elif log.GetArray("StoppedAutomatically").GetValue(0):
        stop = "stopped automatically"
    else:
        stop = "whole load applied"
    return "stretch: %d points, %s after %d load steps (%d requested; a step that does not converge is halved), end-to-end stretch %.3f" % (
        stretch.GetDataInformation().GetNumberOfPoints(), stop, final, requested_steps,
        separation.GetValue(separation.GetNumberOfTuples() - 1) if separation else 1.0)


def measured_metrics(stretch, sheet, lumen, args, times):
    """The metrics stage: Fold Metrics of the stretched sheet against the sheet, and the fold
    heights at every load step. Returns (proxy, per-step heights)."""
    # Timed from the proxy's creation (ParaView sets up its inputs' domains then); the heights
    # at every load step first, inside the stage's line; its update at the final step then
    # checks the output.
    clock = stage_clock()
    metrics = quietly(simple.FoldMetrics, Input=stretch, Reference=sheet, CurvatureRadius=args.curvature_radius)
    if args.detect_features or "FeatureId" not in lumen.PointData.keys():
        metrics.FeatureSource = "Automatic Detection"
    per_step = fold_heights_per_step(metrics, stretch)
    times.append(("metrics", run_stage("metrics", metrics, started=clock)))
    return metrics, per_step


def tables_per_step(metrics, stretch, port=1):
    """[(step, time, table columns)] of a filter downstream of the stretch at every load step
    it stored; leaves the filter at the final step. VTK's messages are dropped (the final
    step's were printed by its stage already)."""
    rows = []
    times = list(stretch.TimestepValues) if stretch.TimestepValues else [0.0]
    with CapturedMessages():
        for step, t in enumerate(times):
            metrics.UpdatePipeline(time=t)
            rows.append((step, t, table_columns(metrics, port)))
        metrics.UpdatePipeline(time=times[-1])
    return rows


def fold_heights_per_step(metrics, stretch):
    """[(step, time, {fold id: height mm})] over every stored load step."""
    return [(step, t, {int(i): float(h) for i, ty, h in zip(table["FeatureId"], table["FeatureType"],
                                                            table["HeightAfter_mm"]) if int(ty) == 1})
            for step, t, table in tables_per_step(metrics, stretch)]


def distortion_and_wall(sheet, stretch, volume, scalars, times):
    """The distortion and wall stages: Sheet Distortion of the flattened and of the stretched
    sheet, both against the 3-D lumen surface (OriginalCoordinates; so the stretched sheet's
    values are flatten and stretch together), and Wall Intensity of the stretched sheet's
    distortion (the CT values in the wall, 0-2 mm under each point). Returns the proxies
    {"sheet_distortion", "stretch_distortion", "wall"}; "wall" is the stretched sheet with every
    array of both filters."""
    clock = stage_clock()  # the distortion stage, from its proxies' creation
    proxies = {"sheet_distortion": quietly(simple.SheetDistortion, Input=sheet)}
    proxies["stretch_distortion"] = quietly(simple.SheetDistortion, Input=stretch)
    proxies["wall"] = quietly(simple.WallIntensity, Input=proxies["stretch_distortion"], Volume=volume,
                              Scalars=["POINTS", scalars])
    for key, proxy in proxies.items():
        simple.RenameSource(SOURCE_NAMES[key], proxy)
    elapsed = run_stage("distortion", proxies["sheet_distortion"], started=clock)
    elapsed += run_stage("distortion", proxies["stretch_distortion"])
    times.append(("distortion", elapsed))
    times.append(("wall", run_stage("wall", proxies["wall"])))
    return proxies


def colon_segments(lumen, centerline, args):
    """How many colon segments the job processes: 0 for the one-component rule (Segments
    Largest on both proxies, as before), else the number found by Colon Lumen Surface's
    Segments All colon segments, which is then set on both proxies. --segments auto takes every
    segment only when there are two or more (one segment is processed as before, so its
    results do not change), all takes them whenever there is one, largest never; --seed,
    --start and --end pick one component. The lumen proxy has been updated when this returns
    a number above 0."""
    if args.segments == "largest" or args.seed or args.start:
        return 0
    lumen.Segments = 1
    with CapturedMessages() as captured:
        lumen.UpdatePipeline()
    errors = captured.messages("ERROR")
    if errors:
        if args.segments == "all":
            raise JobError("lumen failed: %s" % errors[0])
        lumen.Segments = 0
        note("no air component passes the colon segment rules; the largest component away from the volume's "
             "edges is processed (--segments all shows why each one was excluded)")
        return 0
    volumes = lumen.FieldData["SegmentVolume"]
    found = volumes.GetNumberOfTuples() if volumes is not None else 0
    if found >= 2 or (args.segments == "all" and found >= 1):
        centerline.Segments = 1
        return found
    lumen.Segments = 0
    return 0


def segment_chain(segment, volume, lumen, centerline, scalars, args, times):
    """Flatten, stretch, metrics, distortion and wall of one colon segment (Colon Flatten's
    Segment; the surface's closed ends are opened by the flatten itself). Returns the
    segment's part of the job."""
    label = "segment %d" % segment
    flat = quietly(simple.ColonFlatten, Input=lumen, Centerline=centerline, CutAngle=args.cut_angle,
                   TrimEnds=1, TrimMargin=args.trim_margin, Segment=segment,
                   CircumferentialMap=options.CIRCUMFERENTIAL_MAPS[args.circumferential_map])
    simple.RenameSource("%s %d" % (SOURCE_NAMES["flatten"], segment), flat)
    stage_times = []
    stage_times.append(("flatten", run_stage("flatten %d" % segment, flat)))
    kept = [flat.FieldData[name].GetRange()[0] for name in ("TrimStart", "TrimEnd")]
    note("%s: kept arc length %.1f .. %.1f mm" % (label, kept[0], kept[1]))
    stretch, stretch_log = stretched_sheet(flat, args, stage_times)
    simple.RenameSource("%s %d" % (SOURCE_NAMES["stretch"], segment), stretch)
    metrics, per_step = measured_metrics(stretch, flat, lumen, args, stage_times)
    part = dict(segment=segment, sheet=flat, stretch=stretch, metrics=metrics, per_step=per_step,
                stretch_log=stretch_log, kept=kept)
    part.update(distortion_and_wall(flat, stretch, volume, scalars, stage_times))
    for key in ("sheet_distortion", "stretch_distortion", "wall"):
        simple.RenameSource("%s %d" % (SOURCE_NAMES[key], segment), part[key])
    times.extend(("%s %d" % (name, segment), t) for name, t in stage_times)
    return part


def coverage(centerline):
    """The centerline's coverage field data: {SegmentLength, SegmentStart, GapLength: lists of
    mm, CoveredLength: mm}."""
    fields = servermanager.Fetch(centerline).GetFieldData()

    def values(name):
        array = fields.GetArray(name)
        return [array.GetValue(i) for i in range(array.GetNumberOfTuples())] if array is not None else []
    result = {name: values(name) for name in ("SegmentLength", "SegmentStart", "GapLength")}
    covered = values("CoveredLength")
    result["CoveredLength"] = covered[0] if covered else sum(result["SegmentLength"])
    return result


def run(args):
    """Builds and runs the whole chain; returns the job (see the module's documentation). With
    several colon segments (colon_segments) each gets its own sheet, stretch and metrics in
    job["segments"]; the job's sheet, stretch, metrics and distortion keys are then segment
    0's."""
    load_plugin(args.plugin)
    forget_stage_lines()
    job_start = time.perf_counter(), time.process_time()
    times = []
    volume, scalars, features, lumen, centerline = volume_with_lumen(args, times)
    clock = stage_clock()
    for proxy, stage in ((volume, "volume"), (lumen, "lumen"), (centerline, "centerline")):
        simple.RenameSource(SOURCE_NAMES[stage], proxy)
    # (Looking for colon segments updates the lumen: inside its stage too.)
    segments = colon_segments(lumen, centerline, args)
    times.append(("lumen", run_stage("lumen", lumen, started=clock)))
    times.append(("centerline", run_stage("centerline", centerline)))
    if segments:
        cover = coverage(centerline)
        note("%d colon segments, %.1f mm of colon covered; gaps %s mm" % (
            segments, cover["CoveredLength"], ", ".join("%.1f" % g for g in cover["GapLength"])))
        parts = [segment_chain(k, volume, lumen, centerline, scalars, args, times) for k in range(segments)]
        job = dict(volume=volume, lumen=lumen, centerline=centerline, features=features, times=times,
                   segments=parts, coverage=cover)
        for key in ("sheet", "stretch", "metrics", "per_step", "stretch_log", "sheet_distortion",
                    "stretch_distortion", "wall"):
            job[key] = parts[0][key]
        return job_timed(job, job_start)
    clock = stage_clock()
    sheet = flattened_sheet(opened_lumen(volume, lumen, centerline), centerline, args, times, started=clock)
    stretch, stretch_log = stretched_sheet(sheet, args, times)
    metrics, per_step = measured_metrics(stretch, sheet, lumen, args, times)
    job = dict(volume=volume, lumen=lumen, centerline=centerline, sheet=sheet, stretch=stretch,
               metrics=metrics, per_step=per_step, features=features, times=times, stretch_log=stretch_log)
    job.update(distortion_and_wall(sheet, stretch, volume, scalars, times))
    job["segments"] = [dict(segment=0, sheet=sheet, stretch=stretch, metrics=metrics, per_step=per_step,
                            stretch_log=stretch_log, sheet_distortion=job["sheet_distortion"],
                            stretch_distortion=job["stretch_distortion"], wall=job["wall"])]
    return job_timed(job, job_start)


def job_timed(job, job_start):
    """The job with its own time and CPU time since job_start (perf_counter, process_time), from
    the volume to the last wall stage, and its stage lines, to compare with each other."""
    job.update(elapsed=time.perf_counter() - job_start[0], cpu=time.process_time() - job_start[1],
               stage_lines=list(stage_lines))
    return job
