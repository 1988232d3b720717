"""FoldRemoval main job: CT volume in, fold-free flattened colon out (run with pvbatch).

Stages, each a filter of the plugin (or of ParaView), timed and printed one per line:

    volume        the built-in Colon CT Phantom, or --input (DICOM series folder, .mha/.mhd,
                  .nrrd/.nhdr, .nii/.nii.gz, .vti)
    lumen         Colon Lumen Surface   (air-mucosa isosurface of the lumen)
    centerline    Colon Centerline      (minimal path through the lumen's distance map)
    flatten       Colon Flatten         (cut open along the centerline, laid out as a sheet,
                  its ragged ends trimmed where the full circumference begins: Trim Ends)
    stretch       Quasistatic Stretch   (neo-Hookean membrane, automatic stop)
    metrics       Fold Metrics          (fold/polyp height, curvature, width before vs after,
                  and the fold heights at every load step)
    distortion    Sheet Distortion      (area ratio and angle distortion of the flattened and
                  of the stretched sheet against the 3-D lumen surface)
    wall          Wall Intensity        (mean and maximum HU 0-2 mm into the wall under each
                  point of the stretched sheet)

When the lumen is split into two or more colon segments (a collapsed segment; --segments),
flatten to wall run once per segment ("flatten 0", "stretch 0", ..., "flatten 1", ...).

Results (in --output, default ./results; written to a scratch folder first and moved in only
when every stage succeeded, so a failure leaves nothing half-written):

    lumen_surface.vtp          the lumen surface (inline binary VTK XML)
    centerline.vtp             the centerline with ArcLength, Radius and its frame
    sheet.vtp                  the flattened, trimmed sheet before stretching, with its
                               distortion (AreaRatio, AngleDistortion; summary in field data)
    sheet_stretched.vtp        the same points after the stretch (default stop), with its
                               distortion and the wall's WallMeanHU and WallMaxHU
    metrics.csv                Fold Metrics: one row per fold and polyp, before / after / change,
                               and its colon segment (Segment, the last column)
    fold_height_per_step.csv   every fold's height (mm) at every load step
    distortion.csv             the distortion summary of both sheets, one row each
    colon_3d.png               the lumen surface in 3-D with its centerline
    sheet_before_after.png     the sheet before (top) and after (bottom), same scale, coloured
                               by height above the sheet
    fold_height_per_step.png   the fold heights against the load step
    distortion.png             the stretched sheet coloured by its area ratio, with a legend
    main_job.pvsm              ParaView state: the whole pipeline with those three views
    candidates.csv             one row per polyp candidate: size, height, curvature, shape index,
                               its apex in 3-D (mm), the CT voxel (i, j, k) there, its place on
                               the stretched sheet (also written with --no-images)
    dissection.png             the whole stretched sheet, shaded, in strips, the candidates ringed
                               and numbered as in candidates.csv
    candidate_<n>.png          a close-up of candidate n on the stretched sheet
    sheet_segment<k>.vtp,      with several colon segments, segment k's sheets (k >= 1; the
    sheet_stretched_segment<k>.vtp  files above are segment 0's)

Usage:  pvbatch --force-offscreen-rendering Scripts/main_job.py [--input VOLUME] [--output DIR]
        [stage options; --help lists them]
Many studies: main_job.py --cohort DIR_OR_LIST [--output DIR] [options], serially or under
        mpiexec -n N pvbatch --symmetric ... (foldremoval_job/cohort.py, Documentation/MainJob.md):
        OUTPUT/<study>/ per study, finished studies skipped, one row per study in OUTPUT/cohort.csv,
        exit status 1 when a study failed.
The plugin is found from --plugin, else $FOLDREMOVAL_PLUGIN, else by name in PV_PLUGIN_PATH.
Any error prints one line "main_job: error: ..." and exits with status 1.
"""
import os
import sys

from foldremoval_job import cohort, options, pipeline, report
from foldremoval_job.messages import JobError, forget_pending_errors, print_error


def main(argv):
    """Runs the job with the command line's arguments (argv without the program's name);
    returns the exit status: 0, or 1 after printing the one-line error."""
    args = options.parse_args(argv)
    output = os.path.abspath(args.output)
    forget_pending_errors()
    try:
        if args.cohort:
            return cohort.run(args)
        job = pipeline.run(args)
        report.save_results(job, output, not args.no_images)
        report.print_summary(job)
    except JobError as error:
        print_error("main_job", error)
        return 1
    return 0


if __name__ == "__main__":
    status = main(sys.argv[1:])
    # sys.exit ends pvbatch at once, without finalizing MPI: under mpiexec a rank that
    # succeeded ends its script normally instead.
    if status:
        sys.exit(status)
