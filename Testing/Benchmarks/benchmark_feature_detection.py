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

Cases: test, sharp-bend, partial-folds, benchmark (the main job's presets) and custom-a,
custom-b (hand-made Custom phantoms: other radius, fold count and width). It prints one
block per case and exits 1 when a target is missed. The pvbatch test TestFeatureDetection.py
checks the same on volumes written without labels.
"""
import argparse
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "Scripts"))

from paraview import servermanager, simple  # noqa: E402

from foldremoval_job import options, pipeline  # noqa: E402
from foldremoval_job.messages import quietly  # noqa: E402
from foldremoval_job.volumes import PHANTOM_PRESETS  # noqa: E402

CUSTOM = {
    # Wider lumen, five narrow folds, small polyps.
    "custom-a": dict(Dimensions=[96, 96, 120], Spacing=[0.8, 0.8, 1.0], LumenRadius=14.0,
                     NumberOfFolds=5, FoldHeight=5.0, FoldWidth=6.0, PartialFolds=1, PolypRadius=3.0),
    # Narrow lumen, three wide low folds, no partial folds.
    "custom-b": dict(Dimensions=[72, 72, 110], Spacing=[0.8, 0.8, 1.0], LumenRadius=9.0,
                     NumberOfFolds=3, FoldHeight=3.0, FoldWidth=11.0, PartialFolds=0, PolypRadius=4.0),
}


def phantom(case, seed):
    if case in CUSTOM:
        return quietly(simple.ColonCTPhantom, Preset="Custom", RandomSeed=seed, **CUSTOM[case])
    return quietly(simple.ColonCTPhantom, Preset=PHANTOM_PRESETS[case], RandomSeed=seed)


def arrays(proxy, port=0):
    from vtkmodules.numpy_interface import dataset_adapter as dsa
    return dsa.WrapDataObject(servermanager.Fetch(proxy, idx=port))


def columns(proxy):
    return pipeline.table_columns(proxy, 1)


def truth(volume):
    """{id: (type, angular extent, diameter mm, description)} from the phantom's table."""
    table = servermanager.Fetch(volume, idx=2)
    col = lambda name: table.GetColumnByName(name)
    out = {}
    for r in range(table.GetNumberOfRows()):
        fid = int(col("FeatureId").GetValue(r))
        if fid > 0:
            out[fid] = (int(col("FeatureType").GetValue(r)), float(col("AngularExtent").GetValue(r)),
                        float(col("Width_mm").GetValue(r)), col("Description").GetValue(r))
    return out


def evaluate(features, sheet, stretch, curvature_radius=1.5):
    """Fold Metrics with the labels and with Automatic Detection on (stretch, sheet), scored
    against the phantom's features ({id: (type, angular extent, diameter, description)}).
    Returns (problems, report lines, detector name, detected fold and polyp counts)."""
    import numpy as np
    labelled = quietly(simple.FoldMetrics, Input=stretch, Reference=sheet, CurvatureRadius=curvature_radius)
    detected = quietly(simple.FoldMetrics, Input=stretch, Reference=sheet, CurvatureRadius=curvature_radius,
                       FeatureSource="Automatic Detection")
    surface = arrays(detected)
    true_id = np.asarray(surface.PointData["FeatureId"]).astype(int)
    true_type = np.asarray(surface.PointData["FeatureType"]).astype(int)
    det_id = np.asarray(surface.PointData["DetectedFeatureId"]).astype(int)
    det_type = np.asarray(surface.PointData["DetectedFeatureType"]).astype(int)
    lab, det = columns(labelled), columns(detected)
    detector = servermanager.Fetch(detected, idx=1).GetFieldData().GetAbstractArray("Detector").GetValue(0)
    length = float(np.ptp(np.asarray(arrays(sheet).Points)[:, 0]))
    problems, lines = [], []
    main_of = {}
    for fid, (ftype, extent, width, text) in sorted(features.items()):
        if ftype != 1:
            continue
        on = (true_id == fid)
        hits = {d: int(np.count_nonzero(on & (det_id == d) & (det_type == 1))) for d in np.unique(det_id[on & (det_type == 1)])}
        total = int(np.count_nonzero(on))
        big = [int(d) for d, c in hits.items() if c >= 0.2 * total]
        if not hits:
            problems.append("fold %d (%s) not found" % (fid, text))
            lines.append("  fold %d %-40s NOT FOUND" % (fid, text[:40]))
            continue
        main = int(max(hits, key=hits.get))
        if len(big) > 1:
            problems.append("fold %d split into %s" % (fid, big))
        if main in main_of:
            problems.append("folds %d and %d merged into detected %d" % (main_of[main], fid, main))
        main_of[main] = fid
        r = list(det["FeatureId"]).index(main)
        full = int(det["IsFullRing"][r]) == 1 if "IsFullRing" in det else False
        fraction = det["CircumferentialFraction"][r] if "CircumferentialFraction" in det else float("nan")
        if full != (extent >= 0.99):
            problems.append("fold %d: full ring %s detected as %s" % (fid, extent >= 0.99, full))
        lr = list(lab["FeatureId"]).index(fid)
        dh = det["HeightChange_percent"][r] - lab["HeightChange_percent"][lr]
        if not abs(dh) <= 5.0:
            problems.append("fold %d: height change %+.1f %% detected, %+.1f %% labelled" % (
                fid, det["HeightChange_percent"][r], lab["HeightChange_percent"][lr]))
        lines.append("  fold %d %-40s -> detected %d (%s, fraction %.2f): height change %+.1f %% (labels %+.1f %%, %+.1f pp)" % (
            fid, text[:40], main, "full" if full else "partial", fraction,
            det["HeightChange_percent"][r], lab["HeightChange_percent"][lr], dh))
    detected_folds = {int(i) for i, t in zip(det["FeatureId"], det["FeatureType"]) if int(t) == 1}
    extra = sorted(detected_folds - set(main_of))
    if extra:
        problems.append("detected folds %s match no true fold" % extra)
    polyp_points = true_type == 2
    for fid, (ftype, extent, width, text) in sorted(features.items()):
        if ftype != 2:
            continue
        found = np.count_nonzero((true_id == fid) & (det_type == 2)) > 0
        lines.append("  polyp %d %-39s %.1f mm: %s" % (fid, text[:39], width, "found" if found else "MISSED"))
        if width >= 6.0 and not found:
            problems.append("polyp %d (%.1f mm, %s) missed" % (fid, width, text))
    false = [int(d) for d in np.unique(det_id[det_type == 2])
             if np.count_nonzero((det_id == d) & polyp_points) == 0]
    if len(false) > max(1.0, length / 100.0):
        problems.append("%d false polyps over %.0f mm of colon" % (len(false), length))
    lines.insert(0, "(%s detector; %d folds and %d polyps detected, %d false polyps over %.0f mm)" % (
        detector, len(detected_folds), sum(1 for t in det["FeatureType"] if int(t) == 2), len(false), length))
    for proxy in (detected, labelled):
        simple.Delete(proxy)
    return problems, lines


def score(case, seed, args):
    volume = phantom(case, seed)
    job = options.parse_args(["--no-images", "--mechanism", args.mechanism])
    times = []
    lumen, centerline = pipeline.lumen_and_centerline(volume, "HU", job)
    sheet = pipeline.flattened_sheet(lumen, centerline, job, times)
    stretch, _ = pipeline.stretched_sheet(sheet, job, times)
    problems, lines = evaluate(truth(volume), sheet, stretch, job.curvature_radius)
    print("%s seed %d %s" % (case, seed, lines[0]))
    print("\n".join(lines[1:]))
    for p in problems:
        print("  MISSED TARGET: " + p)
    for proxy in (stretch, sheet, centerline, lumen, volume):
        simple.Delete(proxy)
    return problems


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cases", default="test,sharp-bend,partial-folds,custom-a,custom-b")
    parser.add_argument("--seeds", default="1,2,3")
    parser.add_argument("--mechanism", default="end-pull", choices=sorted(options.MECHANISMS))
    parser.add_argument("--plugin", default=os.environ.get("FOLDREMOVAL_PLUGIN", ""))
    args = parser.parse_args()
    pipeline.load_plugin(args.plugin)
    failed = 0
    for case in args.cases.split(","):
        for seed in [int(s) for s in args.seeds.split(",")]:
            failed += 1 if score(case, seed, args) else 0
    print("%d case(s) missed a target" % failed)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
