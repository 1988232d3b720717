"""The main job's command line: its options and their defaults (also the settings
reproduce_paper.py and the tests run the job with)."""
import argparse
import os

from .volumes import PHANTOM_PRESETS


# The built-in phantom presets that hold tagged fluid: the job takes it for lumen by default.
PHANTOMS_WITH_TAGGED_FLUID = ("realistic", "realistic-benchmark")

# --mechanism: Quasistatic Stretch's Mechanism entries.
MECHANISMS = {"end-pull": "End Pull (paper)", "fold-growth": "Fold Growth + End Pull"}

# --circumferential-map: Colon Flatten's Circumferential Map entries.
CIRCUMFERENTIAL_MAPS = {"radial": 0, "local-frame": 1}


def parse_args(argv):
    """The job's settings from its command-line arguments (argv without the program's name);
    parse_args([]) gives the defaults."""
    parser = argparse.ArgumentParser(
        prog="main_job.py", description="Removes haustral folds from a CT colonography volume "
        "(default: the built-in Colon CT Phantom) and measures the folds and polyps before and after.")
    parser.add_argument("--input", help="CT volume: a DICOM series folder, .mha/.mhd, .nrrd/.nhdr, "
                        ".nii/.nii.gz or .vti (default: the built-in Colon CT Phantom)")
    parser.add_argument("--output", default=os.path.join(os.getcwd(), "results"),
                        help="results folder (created; files of the same name are replaced); with "
                        "--cohort, each study's results go into OUTPUT/<study name>/")
    parser.add_argument("--cohort", metavar="DIR_OR_LIST",
                        help="run every study of a folder (each entry a volume file or a DICOM series "
                        "folder) or of a text file listing one study path per line; finished studies are "
                        "skipped, one row per study in OUTPUT/cohort.csv; under mpiexec run pvbatch "
                        "--symmetric and the studies are shared out over the ranks (Documentation/MainJob.md)")
    parser.add_argument("--plugin", default=os.environ.get("FOLDREMOVAL_PLUGIN", ""),
                        help="path of FoldRemoval.so")
    parser.add_argument("--no-images", action="store_true", help="skip the PNG images and the state file")

    volume = parser.add_argument_group("volume")
    volume.add_argument("--phantom", choices=sorted(PHANTOM_PRESETS), default="test",
                        help="Colon CT Phantom preset when no --input is given (default test; "
                        "partial-folds: the test volume with 3 of its 4 folds partial; realistic: tagged fluid, a "
                        "collapsed segment, small bowel and a rectal catheter; whole-colon: about 1.5 m of colon, "
                        "512 x 512 x 600 voxels, 66 folds)")
    volume.add_argument("--phantom-seed", type=int, metavar="N",
                        help="the phantom's Random Seed (its noise; default the preset's, 1)")
    volume.add_argument("--scalars", help="point array in Hounsfield units (default: HU if present, "
                        "else the active scalars)")

    lumen = parser.add_argument_group("lumen surface")
    lumen.add_argument("--isovalue", type=float, default=-500.0, help="air-mucosa isovalue in HU (default -500)")
    lumen.add_argument("--seed", type=float, nargs=3, metavar=("X", "Y", "Z"),
                       help="a point in the lumen's air, in mm (default: the largest air component "
                       "touching no volume edge)")
    lumen.add_argument("--tagged-fluid", type=float, nargs="?", const=200.0, default=None, metavar="HU",
                       help="the lumen is its air plus the tagged fluid connected to it: voxels at or above "
                       "HU (default 200 when given without a value; when not given: on at 200 for the "
                       "realistic phantom presets, which hold tagged fluid, off otherwise)"),
    lumen.add_argument("--no-tagged-fluid", action="store_true",
                       help="the lumen is its air alone, also for the realistic phantom presets")
    lumen.add_argument("--segments", choices=("auto", "all", "largest"), default="auto",
                       help="which air components are processed: auto (default) every colon segment when "
                       "more than one is found (a collapsed segment splits the lumen), else the largest one as "
                       "before; all: every colon segment (an error naming each component's rule when there "
                       "is none); largest: the one-component rule. --seed, --start and --end imply largest "
                       "(Documentation/MainJob.md, colon segments)")
    lumen.add_argument("--smoothing", action="store_true", help="windowed-sinc smoothing of the surface")
    lumen.add_argument("--decimate", type=float, default=0.0, metavar="FRACTION",
                       help="quadric decimation: fraction of triangles to remove (default 0 = off)")

    centerline = parser.add_argument_group("centerline")
    centerline.add_argument("--start", type=float, nargs=3, metavar=("X", "Y", "Z"),
                            help="first end point of the centerline in mm (with --end; default automatic)")
    centerline.add_argument("--end", type=float, nargs=3, metavar=("X", "Y", "Z"), help="second end point in mm")

    flatten = parser.add_argument_group("flatten")
    flatten.add_argument("--cut-angle", type=float, default=0.0,
                         help="angle of the cut around the centerline in degrees (default 0)")
    flatten.add_argument("--trim-margin", type=float, default=1.0,
                         help="extra length in mm cut off each straightened end (Colon Flatten's "
                         "Trim Margin; default 1)")
    flatten.add_argument("--circumferential-map", choices=sorted(CIRCUMFERENTIAL_MAPS), default="radial",
                         help="radial (default, the paper's: angle times the reference radius) or "
                         "local-frame (polyp-like caps laid out at their 3-D width, so a polyp high on a "
                         "fold is not widened; Colon Flatten's Circumferential Map)")

    stretch = parser.add_argument_group("stretch (material, load, stop rule)")
    stretch.add_argument("--youngs-modulus", type=float, default=50000.0, help="Pa (default 50000, the paper's)")
    stretch.add_argument("--poisson-ratio", type=float, default=1e-10, help="(default 1e-10, the paper's)")
    stretch.add_argument("--thickness", type=float, default=1.0, help="wall thickness in mm (default 1)")
    stretch.add_argument("--bending-length", type=float, default=0.1,
                         help="regularising bending length in mm (default 0.1)")
    stretch.add_argument("--load-steps", type=int, default=20, help="number of load steps (default 20)")
    stretch.add_argument("--end-force", type=float, default=0.0,
                         help="force in N on each end (default 0 = automatic)")
    stretch.add_argument("--stretch-ratio", type=float,
                         help="prescribe the end-to-end stretch instead of end forces (e.g. 1.2)")
    stretch.add_argument("--end-band", type=float, default=2.0, help="width of the clamped end bands in mm (default 2)")
    stretch.add_argument("--stop-stretch", type=float, default=1.005,
                         help="automatic stop when the median principal stretch reaches this (default 1.005)")
    stretch.add_argument("--no-auto-stop", action="store_true", help="apply the whole load (no automatic stop)")
    stretch.add_argument("--mechanism", choices=sorted(MECHANISMS), default="fold-growth",
                         help="fold-growth (default: the folds found on the sheet grow flat, partial folds too, "
                              "then the end pull) or end-pull (the paper's); Quasistatic Stretch's Mechanism")
    stretch.add_argument("--polyp-stiffness", type=float, default=10.0,
                         help="with fold-growth, the polyps found on the sheet are this many times stiffer "
                              "than the wall (default 10; 1 = as stiff); Quasistatic Stretch's Polyp Stiffness Factor")

    metrics = parser.add_argument_group("metrics")
    metrics.add_argument("--curvature-radius", type=float, default=1.5,
                         help="neighbourhood radius of the curvature fit in mm (default 1.5)")
    metrics.add_argument("--detect-features", action="store_true",
                         help="detect folds and polyps by shape even when the volume carries FeatureId labels")
    args = parser.parse_args(argv)
    if args.no_tagged_fluid:
        args.tagged_fluid = None
    elif args.tagged_fluid is None and not args.input and args.phantom in PHANTOMS_WITH_TAGGED_FLUID:
        args.tagged_fluid = 200.0
    return args
