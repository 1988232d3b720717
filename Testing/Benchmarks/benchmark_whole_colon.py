"""Benchmark (not a test) of the main job on a whole colon (issue 20, point 3): the Colon CT
Phantom's Whole colon preset (512 x 512 x 600 voxels of 0.7 x 0.7 x 1.0 mm, about 1.5 m of colon,
66 folds) through every stage, with each stage's time, CPU time (all threads of this process)
and peak resident memory, against the goal of at most 3 minutes and 8 GB on this 2-core machine.

The job runs in this process as `main_job.py --phantom whole-colon --no-images` would (its own
stage lines and summary are printed as it goes); afterwards one table of the stage lines, their
sum, the job's own time and CPU time, the process's peak resident memory, and the shares of the
goal. On a machine shared with other work the times wait for cores and the CPU times do not:
quote both.

Run:  pvbatch Testing/Benchmarks/benchmark_whole_colon.py [--plugin SO] [main job options]
(FOLDREMOVAL_PLUGIN is the default plugin; any other argument goes to the job, e.g.
--no-auto-stop or --load-steps 10). It needs about 8 GB.
"""
import os
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "Scripts"))

from foldremoval_job import options, pipeline, report  # noqa: E402

GOAL_SECONDS, GOAL_MB = 180.0, 8192.0


def main(argv):
    args = options.parse_args(["--phantom", "whole-colon", "--no-images",
                               "--output", os.path.join(tempfile.gettempdir(), "benchmark_whole_colon")] + argv)
    job = pipeline.run(args)
    report.print_summary(job)
    lines = job["stage_lines"]
    print()
    print("Whole colon: the main job's stages")
    print("  %-12s %9s %9s %10s" % ("stage", "time s", "CPU s", "peak MB"))
    for label, seconds, cpu, peak in lines:
        print("  %-12s %9.2f %9.2f %10.0f" % (label, seconds, cpu, peak))
    total, cpu = sum(line[1] for line in lines), sum(line[2] for line in lines)
    # Each stage resets the process's peak (VmHWM, and so ru_maxrss): the job's peak is the
    # highest stage peak.
    peak = max(line[3] for line in lines)
    print("  %-12s %9.2f %9.2f %10.0f" % ("sum", total, cpu, peak))
    print("  the job from the volume to the wall stage: %.1f s, %.1f s CPU; peak %.0f MB"
          % (job["elapsed"], job["cpu"], peak))
    print("  goal: at most %.0f s and %.0f MB: time %.0f %% of it; the CPU time is at least %.0f s on two free "
          "cores, %.0f %% of it; peak memory %.0f %% of it"
          % (GOAL_SECONDS, GOAL_MB, 100.0 * job["elapsed"] / GOAL_SECONDS, 0.5 * job["cpu"],
             100.0 * 0.5 * job["cpu"] / GOAL_SECONDS, 100.0 * peak / GOAL_MB))


if __name__ == "__main__":
    main(sys.argv[1:])
