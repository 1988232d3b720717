"""Benchmark (not a test) of the main job's stages before the stretch (volume, lumen, centerline,
flatten) on a Colon CT Phantom preset, with the job's own stage lines (time, CPU time, peak
resident memory), as pipeline.run runs them, and afterwards the time ParaView then takes to
gather the volume's data information (about zero when a stage already asked for it: the job
should not, see Documentation/Performance.md, "A whole colon").

Run:  pvbatch Testing/Benchmarks/benchmark_stages_before_stretch.py [--scripts DIR] [main job options]
e.g. `flock /tmp/bigmem.lock pvbatch ... --phantom whole-colon` (about 3 GB). --scripts takes the
main job's package from another checkout's Scripts folder (before/after comparisons; a
package without pipeline.volume_with_lumen is run as the job ran before it). FOLDREMOVAL_PLUGIN
is the default plugin.
"""
import os
import sys
import time

argv = sys.argv[1:]
scripts = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "Scripts")
if "--scripts" in argv:
    at = argv.index("--scripts")
    scripts = argv[at + 1]
    del argv[at:at + 2]
sys.path.insert(0, scripts)

from foldremoval_job import options, pipeline  # noqa: E402
from foldremoval_job.messages import run_stage, stage_clock  # noqa: E402


def main(argv):
    args = options.parse_args(argv)
    pipeline.load_plugin(args.plugin)
    start = time.perf_counter(), time.process_time()
    times = []
    if hasattr(pipeline, "volume_with_lumen"):
        volume, _, _, lumen, centerline = pipeline.volume_with_lumen(args, times)
        clock = stage_clock()
    else:
        volume, scalars, _ = pipeline.input_volume(args, times)
        clock = stage_clock()
        lumen, centerline = pipeline.lumen_and_centerline(volume, scalars, args)
    segments = pipeline.colon_segments(lumen, centerline, args)
    run_stage("lumen", lumen, started=clock)
    run_stage("centerline", centerline)
    if not segments:
        clock = stage_clock()
        pipeline.flattened_sheet(pipeline.opened_lumen(volume, lumen, centerline), centerline, args, times,
                                 started=clock)
    print("stages before the stretch: %.1f s, %.1f s CPU" % (time.perf_counter() - start[0],
                                                              time.process_time() - start[1]))
    clock = time.perf_counter(), time.process_time()
    volume.GetDataInformation().GetNumberOfPoints()
    print("the volume's data information afterwards: %.2f s, %.2f s CPU" % (time.perf_counter() - clock[0],
                                                                           time.process_time() - clock[1]))
    return 0


if __name__ == "__main__":
    sys.exit(main(argv))
