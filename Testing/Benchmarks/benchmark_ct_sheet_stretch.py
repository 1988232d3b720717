"""Benchmark (not a test) of Quasistatic Stretch on a sheet flattened from CT against a smooth
sheet with the same number of points, in the same run (issue 20, point 1).

The CT sheet is the main job's flattened sheet of a Colon CT Phantom preset (default:
benchmark, 512 x 512 x 400 voxels, about 81k points), or a saved sheet (--sheet FILE.vtp). The
smooth sheet is the paper's Fig. 2a fold phantom at the mesh spacing that gives the same number
of points. Each sheet is stretched with the defaults, and the CT sheet also with Multilevel
Solve off (every load step on the input mesh, what CT sheets got before their coarse levels
were accepted). Printed per run: wall and CPU time, the mesh levels, the Newton iterations on
the input mesh, the stop load, per level the Newton, CG and projected Newton iterations and the
failed solves (exact stiffness not positive definite); the multilevel run's fold and polyp
figures, one line each (to compare builds); then the CT sheet's ratios to the smooth sheet, and its fold and
polyp figures (Fold Metrics against the labels) with and without the multilevel solve.

Run:  pvbatch Testing/Benchmarks/benchmark_ct_sheet_stretch.py [--preset test|benchmark|...]
      [--sheet FILE.vtp] [--save-sheet FILE.vtp] [--mechanism end-pull|fold-growth]
      [--no-single-level] [--solver-maximum-triangle-angle DEGREES] [--plugin SO]
(FOLDREMOVAL_PLUGIN is the default plugin). The benchmark preset needs about 3 GB.
--save-sheet writes the preset's flattened sheet (binary VTP) and stops: later runs with
--sheet then cost the stretch only (the whole-colon preset's stages before the stretch take
about 45 s of CPU and 2.5 GB).
"""
import argparse
import os
import resource
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "Scripts"))

from paraview import servermanager, simple  # noqa: E402

from foldremoval_job import options, pipeline  # noqa: E402


def cpu_seconds():
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def ct_sheet(args):
    """The CT sheet: a saved one, or the main job's flattened sheet of the phantom preset."""
    if args.sheet:
        return simple.XMLPolyDataReader(FileName=args.sheet)
    job_args = options.parse_args(["--phantom", args.preset, "--no-images"])
    times = []
    volume, scalars, _ = pipeline.input_volume(job_args, times)
    lumen, centerline = pipeline.lumen_and_centerline(volume, scalars, job_args)
    return pipeline.flattened_sheet(lumen, centerline, job_args, times)


def smooth_sheet(points):
    """Fig. 2a at the mesh spacing that gives about that many points."""
    phantom = simple.FoldPhantom(Preset="Paper Fig. 2a", MeshSpacing=1.0)
    phantom.UpdatePipeline()
    at_one = phantom.GetDataInformation().GetNumberOfPoints()
    phantom.MeshSpacing = (at_one / float(points)) ** 0.5
    phantom.UpdatePipeline()
    return phantom


def stretch(sheet, mechanism, multilevel=True, tolerance=None, polyp_stiffness=None, cap_angle=None):
    """Runs the stretch; returns (proxy, {figures})."""
    start, cpu = time.perf_counter(), cpu_seconds()
    proxy = simple.QuasistaticStretch(Input=sheet, Mechanism=options.MECHANISMS[mechanism],
                                      MultilevelSolve=1 if multilevel else 0)
    if tolerance is not None:
        proxy.Tolerance = tolerance
    if polyp_stiffness is not None:
        proxy.PolypStiffnessFactor = polyp_stiffness
    if cap_angle is not None:
        proxy.SolverMaximumTriangleAngle = cap_angle
    proxy.UpdatePipeline()
    wall, cpu = time.perf_counter() - start, cpu_seconds() - cpu
    log = servermanager.Fetch(proxy).GetFieldData()
    level, iterations, accepted = (log.GetArray(n) for n in ("MeshLevel", "Iterations", "Accepted"))
    load = log.GetArray("LoadFraction")
    rows = range(level.GetNumberOfTuples())
    fine = sum(int(iterations.GetValue(r)) for r in rows if level.GetValue(r) == 0)
    levels = sorted({int(level.GetValue(r)) for r in rows})

    def per_level(name, kind=int):
        array = log.GetArray(name)
        if array is None:  # a plugin built before the log had this column
            return None
        return [kind(sum(array.GetValue(r) for r in rows if level.GetValue(r) == k)) for k in levels]
    stop = max((load.GetValue(r) for r in rows if accepted.GetValue(r) and level.GetValue(r) == 0), default=0.0)
    flips = log.GetArray("SolverCapFlips")
    return proxy, dict(wall=wall, cpu=cpu, fine=fine, levels=levels, per_level=per_level("Iterations"),
                       krylov=per_level("KrylovIterations"), projected=per_level("ProjectedIterations"),
                       failures=per_level("FactorizationFailures"), truncated=per_level("TruncatedSolves"),
                       seconds=per_level("Seconds", lambda s: round(s, 1)), stop=stop,
                       flips=int(flips.GetValue(0)) if flips is not None else None,
                       points=proxy.GetDataInformation().GetNumberOfPoints())


def report(name, figures):
    print("%-28s %8d points  wall %7.1f s  cpu %7.1f s  levels %s  Newton iterations on the input mesh %3d "
          "(per level %s)  stop at load %.3f" % (name, figures["points"], figures["wall"], figures["cpu"],
                                                 figures["levels"], figures["fine"], figures["per_level"],
                                                 figures["stop"]))
    if figures["krylov"] is not None:
        print("%-28s per level: CG iterations %s, projected Newton iterations %s, failed solves %s, "
              "truncated solves %s" % ("", figures["krylov"], figures["projected"], figures["failures"],
                                       figures["truncated"]))
    if figures["seconds"] is not None:
        print("%-28s per level: wall seconds %s" % ("", figures["seconds"]))
    if figures["flips"] is not None:
        print("%-28s the solver's copy: %d cap edges flipped" % ("", figures["flips"]))


def print_feature_rows(name, rows):
    """One line per feature (the figures to compare between runs and builds)."""
    print("%s: feature  type  height change %%  width along axis change %%  max curvature change %%" % name)
    for r, fid in enumerate(rows["FeatureId"]):
        print("%s: %7d  %4d  %7.2f %7.2f %7.2f" % (
            name, fid, rows["FeatureType"][r], rows["HeightChange_percent"][r],
            rows["WidthAlongAxisChange_percent"][r], rows["MaxCurvatureChange_percent"][r]))


def feature_rows(stretched, sheet):
    metrics = simple.FoldMetrics(Input=stretched, Reference=sheet)
    metrics.UpdatePipeline()
    table = pipeline.table_columns(metrics, 1)
    simple.Delete(metrics)
    return table


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="benchmark")
    parser.add_argument("--sheet")
    parser.add_argument("--save-sheet", metavar="FILE.vtp")
    parser.add_argument("--mechanism", choices=sorted(options.MECHANISMS), default="end-pull")
    parser.add_argument("--no-single-level", action="store_true")
    parser.add_argument("--tolerance", type=float, help="the stretch's Tolerance (relative force residual) "
                        "for every run; the filter's default when not given")
    parser.add_argument("--polyp-stiffness", type=float, help="the stretch's Polyp Stiffness Factor for every run; "
                        "the filter's default when not given")
    parser.add_argument("--solver-maximum-triangle-angle", type=float, dest="cap_angle",
                        help="the stretch's Solver Maximum Triangle Angle (degrees; 0: solve on the sheet's own "
                        "triangles) for every run; the filter's default when not given")
    parser.add_argument("--plugin", default=os.environ.get("FOLDREMOVAL_PLUGIN", ""))
    args = parser.parse_args(argv)
    pipeline.load_plugin(args.plugin)

    sheet = ct_sheet(args)
    sheet.UpdatePipeline()
    points = sheet.GetDataInformation().GetNumberOfPoints()
    if args.save_sheet:
        simple.XMLPolyDataWriter(Input=sheet, FileName=args.save_sheet, DataMode="Binary").UpdatePipeline()
        print("saved the %s preset's flattened sheet (%d points) to %s" % (args.preset, points, args.save_sheet))
        return 0
    smooth = smooth_sheet(points)

    _, smooth_figures = stretch(smooth, args.mechanism, tolerance=args.tolerance, polyp_stiffness=args.polyp_stiffness,
                               cap_angle=args.cap_angle)
    report("smooth sheet (Fig. 2a)", smooth_figures)
    ct, ct_figures = stretch(sheet, args.mechanism, tolerance=args.tolerance, polyp_stiffness=args.polyp_stiffness,
                               cap_angle=args.cap_angle)
    report("CT sheet, multilevel", ct_figures)
    print("CT sheet / smooth sheet: wall %.2f, cpu %.2f" % (
        ct_figures["wall"] / smooth_figures["wall"], ct_figures["cpu"] / smooth_figures["cpu"]))
    multilevel_rows = feature_rows(ct, sheet)
    print_feature_rows("multilevel", multilevel_rows)
    if args.no_single_level:
        return 0
    single, single_figures = stretch(sheet, args.mechanism, multilevel=False, tolerance=args.tolerance, polyp_stiffness=args.polyp_stiffness,
                               cap_angle=args.cap_angle)
    report("CT sheet, single level", single_figures)
    print("CT sheet multilevel / single level: wall %.2f, cpu %.2f" % (
        ct_figures["wall"] / single_figures["wall"], ct_figures["cpu"] / single_figures["cpu"]))
    single_rows = feature_rows(single, sheet)
    print("feature  type  height change % (multilevel, single level, difference in points)  "
          "width along axis change %  max curvature change %")
    worst = 0.0
    for r, fid in enumerate(multilevel_rows["FeatureId"]):
        pairs = [(multilevel_rows[c][r], single_rows[c][r]) for c in
                 ("HeightChange_percent", "WidthAlongAxisChange_percent", "MaxCurvatureChange_percent")]
        worst = max(worst, max(abs(a - b) for a, b in pairs))
        print("%7d  %4d  " % (fid, multilevel_rows["FeatureType"][r]) +
              "  ".join("%7.1f %7.1f %+5.1f" % (a, b, a - b) for a, b in pairs))
    print("largest difference, multilevel against single level: %.2f points" % worst)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
