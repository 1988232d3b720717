"""Fold Metrics' Automatic Detection against the Colon CT Phantom's labels, on the main job's
chain (Scripts/foldremoval_job: lumen, centerline, flatten, stretch).

For each case the chain runs once; Fold Metrics then measures the stretched sheet against the
flattened sheet twice: with the phantom's labels (the main job without --detect-features) and
with Automatic Detection (the main job's --detect-features; the detector never reads the
labels). The labels are used only to score the detection:
  - every true fold is found once: one detected fold holds most of its points, no other
    detected fold holds 20 % or more of them (split), and no detected fold is the main one of
    two true folds (merged);
  - full and partial told apart (IsFullRing against the phantom's AngularExtent);
  - every polyp of 6 mm or more found (a detected polyp on its labelled points);
  - false polyps (a detected polyp on no polyp's labelled points) per 100 mm of colon;
  - each fold's height change, detected minus labelled, in percentage points.

    pvbatch Testing/Benchmarks/benchmark_feature_detection.py [--cases test,sharp-bend,...]
        [--seeds 1,2,3] [--mechanism end-pull|fold-growth] [--plugin PATH]
        [--save DIR | --load DIR] [--fold-height-percentile P]

--save DIR also writes each case's flattened and stretched sheets and the phantom's feature
table to DIR (<case>_<seed>_sheet.vtp, _stretch.vtp, _truth.json); --load DIR scores those
instead of running the chain, so a change of the detector alone is measured in seconds.
--fold-height-percentile P measures both with Fold Metrics' Fold Height Percentile P (100: a
fold's height is its highest point, as before the percentile).

Cases: test, sharp-bend, partial-folds, benchmark (the main job's presets) and custom-a,
custom-b, custom-c (hand-made Custom phantoms: other radius, fold count and width; custom-c
was not tuned on). It prints one
block per case and exits 1 when a target is missed. The pvbatch test TestFeatureDetection.py
checks the same on volumes written without labels.
"""
import argparse
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "Scripts"))

from paraview import simple  # noqa: E402

sys.path.insert(0, os.path.join(HERE, "..", "Python"))
from foldremoval_job import options, pipeline  # noqa: E402
from foldremoval_job.report import write_polydata  # noqa: E402
from foldremoval_job.messages import quietly  # noqa: E402
from foldremoval_job.volumes import PHANTOM_PRESETS  # noqa: E402
from feature_scoring import evaluate, truth  # noqa: E402

CUSTOM = {
    # Wider lumen, five narrow folds, small polyps.
    "custom-a": dict(Dimensions=[96, 96, 120], Spacing=[0.8, 0.8, 1.0], LumenRadius=14.0,
                     NumberOfFolds=5, FoldHeight=5.0, FoldWidth=6.0, PartialFolds=1, PolypRadius=3.0),
    # Narrow lumen, three wide low folds, no partial folds.
    "custom-b": dict(Dimensions=[72, 72, 110], Spacing=[0.8, 0.8, 1.0], LumenRadius=9.0,
                     NumberOfFolds=3, FoldHeight=3.0, FoldWidth=11.0, PartialFolds=0, PolypRadius=4.0),
    # Not tuned on (run once the detector's rules were fixed): a wide lumen, six folds, 7 mm polyps.
    "custom-c": dict(Dimensions=[88, 88, 150], Spacing=[0.8, 0.8, 1.0], LumenRadius=12.0,
                     NumberOfFolds=6, FoldHeight=4.5, FoldWidth=9.0, PartialFolds=1, PolypRadius=3.5),
}


def phantom(case, seed):
    if case in CUSTOM:
        return quietly(simple.ColonCTPhantom, Preset="Custom", RandomSeed=seed, **CUSTOM[case])
    return quietly(simple.ColonCTPhantom, Preset=PHANTOM_PRESETS[case], RandomSeed=seed)


def stored(directory, case, seed):
    return os.path.join(directory, "%s_%d_" % (case, seed))


def score(case, seed, args):
    job = options.parse_args(["--no-images", "--mechanism", args.mechanism])
    if args.load:
        prefix = stored(args.load, case, seed)
        with open(prefix + "truth.json") as f:
            features = {int(k): tuple(v) for k, v in json.load(f).items()}
        sheet = simple.XMLPolyDataReader(FileName=prefix + "sheet.vtp")
        stretch = simple.XMLPolyDataReader(FileName=prefix + "stretch.vtp")
        chain = (stretch, sheet)
    else:
        volume = phantom(case, seed)
        times = []
        lumen, centerline = pipeline.lumen_and_centerline(volume, "HU", job)
        sheet = pipeline.flattened_sheet(lumen, centerline, job, times)
        stretch, _ = pipeline.stretched_sheet(sheet, job, times)
        features = truth(volume)
        chain = (stretch, sheet, centerline, lumen, volume)
        if args.save:
            prefix = stored(args.save, case, seed)
            write_polydata(sheet, prefix + "sheet.vtp")
            write_polydata(stretch, prefix + "stretch.vtp")
            with open(prefix + "truth.json", "w") as f:
                json.dump(features, f)
    problems, lines = evaluate(features, sheet, stretch, job.curvature_radius,
                               fold_height_percentile=args.fold_height_percentile)
    print("%s seed %d %s" % (case, seed, lines[0]))
    print("\n".join(lines[1:]))
    for p in problems:
        print("  MISSED TARGET: " + p)
    for proxy in chain:
        simple.Delete(proxy)
    return problems


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cases", default="test,sharp-bend,partial-folds,custom-a,custom-b,custom-c")
    parser.add_argument("--seeds", default="1,2,3")
    parser.add_argument("--mechanism", default="end-pull", choices=sorted(options.MECHANISMS))
    parser.add_argument("--plugin", default=os.environ.get("FOLDREMOVAL_PLUGIN", ""))
    parser.add_argument("--fold-height-percentile", type=float, default=None, metavar="P",
                        help="Fold Metrics' Fold Height Percentile for both measurements (default the "
                             "filter's, 90; 100: a fold's highest point)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--save", metavar="DIR", help="also write the sheets and the feature table to DIR")
    where.add_argument("--load", metavar="DIR", help="score the sheets written by --save into DIR")
    args = parser.parse_args()
    pipeline.load_plugin(args.plugin)
    if args.save:
        os.makedirs(args.save, exist_ok=True)
    failed = 0
    for case in args.cases.split(","):
        for seed in [int(s) for s in args.seeds.split(",")]:
            failed += 1 if score(case, seed, args) else 0
    print("%d case(s) missed a target" % failed)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
