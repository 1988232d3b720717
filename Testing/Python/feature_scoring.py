"""Scoring of Fold Metrics' Automatic Detection against the Colon CT Phantom's labels, shared
by TestFeatureDetection.py and Testing/Benchmarks/benchmark_feature_detection.py.

The labels are used only to score: every true fold found once (one detected fold holds most of
its points, no other detected fold 20 % or more of them, no detected fold the main one of two
true folds), full and partial told apart (IsFullRing against the phantom's AngularExtent),
every polyp of 6 mm or more found (a detected polyp on its labelled points), at most one false
polyp (on no polyp's labelled points) per 100 mm of colon (at least one allowed), each fold's
height change within 5 percentage points of the labelled one.
"""
from paraview import servermanager, simple

from foldremoval_job import pipeline
from foldremoval_job.messages import quietly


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


def evaluate(features, sheet, stretch, curvature_radius=1.5, detected=None, fold_height_percentile=None):
    """Fold Metrics with the labels (the sheet's FeatureId and FeatureType, the Reference) and
    with Automatic Detection (detected, a Fold Metrics of the stretched sheet against a sheet
    with the same points; made here when None) scored against the phantom's features
    ({id: (type, angular extent, diameter mm, description)}). fold_height_percentile, when
    given, is the Fold Height Percentile of both (default: the filter's). Returns (problems,
    lines): the targets missed, and a report whose first line sums the case up."""
    import numpy as np
    extra = {} if fold_height_percentile is None else {"FoldHeightPercentile": fold_height_percentile}
    labelled = quietly(simple.FoldMetrics, Input=stretch, Reference=sheet, CurvatureRadius=curvature_radius, **extra)
    made = detected is None
    if made:
        detected = quietly(simple.FoldMetrics, Input=stretch, Reference=sheet, CurvatureRadius=curvature_radius,
                           FeatureSource="Automatic Detection", **extra)
    surface, labels = arrays(detected), arrays(sheet)
    true_id = np.asarray(labels.PointData["FeatureId"]).astype(int)
    true_type = np.asarray(labels.PointData["FeatureType"]).astype(int)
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
    for proxy in ((detected, labelled) if made else (labelled,)):
        simple.Delete(proxy)
    return problems, lines
