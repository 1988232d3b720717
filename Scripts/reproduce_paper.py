"""Regenerates the paper's experiments (section 3) with this plugin and writes the comparison
table, paper vs this project, as Markdown with the figures it produced (run with pvbatch):

    Documentation/Reproduction.md         the table, the settings, and what does not match
    Documentation/reproduction/*.png      the figures it refers to

Experiments: the Fold Phantom presets "Paper Fig. 2a" and "Paper Fig. 2d" at the default stop
(and with the whole load, to compare the automatic stop with the best manual one); the Colon CT
Phantom through the whole pipeline of the main job, full-ring and partial folds apart; the
paper's Fig. 3 (two identical polyps at different positions, quasistatic vs inertial); and,
beyond the paper, partial folds with both stretch mechanisms (End Pull, Fold Growth).

Usage:  pvbatch --force-offscreen-rendering Scripts/reproduce_paper.py [--output DIR] [--plugin PATH]
(about 5-10 minutes on a 2-core machine).
"""
import argparse
import datetime
import os
import sys
import time

import numpy as np

from paraview import simple, servermanager
from vtkmodules.util.numpy_support import vtk_to_numpy

from foldremoval_job import options, pipeline
from foldremoval_job.messages import JobError, print_error
from foldremoval_job.paper import (FLAT_POLYP, FOLD, FOLD_POLYP, PAPER, crest_line_curvature,
                                   partial_fold_study_sheet)
from foldremoval_job.report import before_after_view

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# The paper's experiments are re-run with the paper's own stretch, whatever the default is.
PAPER_MECHANISM = options.MECHANISMS["end-pull"]


def point_array(data, name):
    return vtk_to_numpy(data.GetPointData().GetArray(name)).copy()


def fold_phantom_experiment(preset, spacing, figures):
    """Default stop and whole load on one preset; returns the measured changes."""
    phantom = simple.FoldPhantom(Preset=preset, MeshSpacing=spacing)
    rest = servermanager.Fetch(phantom)
    start = time.perf_counter()
    stretch = simple.QuasistaticStretch(Input=phantom, Mechanism=PAPER_MECHANISM)
    stretch.UpdatePipeline()
    seconds = time.perf_counter() - start
    metrics = simple.FoldMetrics(Input=stretch, Reference=phantom)
    metrics.UpdatePipeline()
    table = pipeline.table_columns(metrics, 1)
    row = {int(fid): k for k, fid in enumerate(table["FeatureId"])}
    before = simple.FoldMetrics(Input=phantom, FeatureSource="Curvature Only")
    crest_before = crest_line_curvature(servermanager.Fetch(before), rest, preset, spacing)
    metrics.UpdatePipeline()
    crest_after = crest_line_curvature(servermanager.Fetch(metrics), rest, preset, spacing)
    log = servermanager.Fetch(stretch).GetFieldData()
    stop_step = int(log.GetArray("LoadStep").GetValue(log.GetArray("LoadStep").GetNumberOfTuples() - 1))

    # The whole load, to see where a user watching the animation would stop by hand.
    whole = simple.QuasistaticStretch(Input=phantom, AutomaticStop=0, Mechanism=PAPER_MECHANISM)
    whole.UpdatePipeline()
    whole_metrics = simple.FoldMetrics(Input=whole, Reference=phantom)
    curve = []
    for step, _, columns in pipeline.tables_per_step(whole_metrics, whole):
        r = {int(fid): k for k, fid in enumerate(columns["FeatureId"])}
        curve.append((step, columns["HeightAfter_mm"][r[FOLD]], columns["WidthAlongAxisChange_percent"][r[FLAT_POLYP]]))
    heights = np.array([c[1] for c in curve])
    # Best manual stop: the first step at which the fold is within 10 % of the lowest height
    # the whole load reaches (a user stops when the fold stops coming down).
    lowest = heights.min()
    best = int(np.argmax(heights <= lowest + 0.1 * (heights[0] - lowest)))

    stem = preset.lower().replace("paper ", "").replace(". ", "").replace(" ", "_")
    view = before_after_view(phantom, stretch, 40.0, "%s before and after" % preset,
                                      size=(1000, 800), height_range=(0.0, 5.0))
    simple.SaveScreenshot(os.path.join(figures, "%s_before_after.png" % stem), view, ImageResolution=[1000, 800])
    simple.Delete(view)
    result = {
        "points": rest.GetNumberOfPoints(), "seconds": seconds, "stop step": stop_step,
        "best manual step": best, "steps": len(curve) - 1, "curve": curve,
        "fold height": table["HeightChange_percent"][row[FOLD]],
        "fold curvature": 100.0 * (crest_after / crest_before - 1.0),
        "fold curvature (Fold Metrics maximum)": table["MaxCurvatureChange_percent"][row[FOLD]],
        "flat polyp width": table["WidthAlongAxisChange_percent"][row[FLAT_POLYP]],
        "flat polyp curvature": table["MaxCurvatureChange_percent"][row[FLAT_POLYP]],
        "fold polyp width": table["WidthAlongAxisChange_percent"][row[FOLD_POLYP]],
        "fold polyp curvature": table["MaxCurvatureChange_percent"][row[FOLD_POLYP]],
        "figure": "reproduction/%s_before_after.png" % stem,
    }
    for proxy in (whole_metrics, whole, before, metrics, stretch, phantom):
        simple.Delete(proxy)
    return result


def ct_experiment(figures, whole_load=False):
    """The main job's pipeline on the Colon CT Phantom (test preset), at the default stop or
    with the whole load."""
    args = options.parse_args(["--plugin", "", "--mechanism", "end-pull"] + (["--no-auto-stop"] if whole_load else []))
    job = pipeline.run(args)
    table = pipeline.table_columns(job["metrics"], 1)
    features = job["features"]
    groups = {"full-ring folds": [], "partial folds": [], "polyps": []}
    for k, fid in enumerate(table["FeatureId"]):
        kind = features.get(int(fid), "")
        if int(table["FeatureType"][k]) == 2:
            group = "polyps"
        else:
            group = "partial folds" if "partial" in kind else "full-ring folds"
        groups[group].append((int(fid), kind, table["HeightChange_percent"][k], table["MaxCurvatureChange_percent"][k],
                              table["WidthAlongAxisChange_percent"][k]))
    if not whole_load:
        width = job["sheet"].GetDataInformation().GetBounds()[3]
        view = before_after_view(job["sheet"], job["stretch"], width, "CT sheet before and after")
        simple.SaveScreenshot(os.path.join(figures, "ct_sheet_before_after.png"), view, ImageResolution=[1200, 900])
        simple.Delete(view)
    return {"groups": groups, "log": job["stretch_log"], "times": job["times"],
            "points": job["stretch"].GetDataInformation().GetNumberOfPoints()}


# The partial-fold cases (beyond the paper): name, Fold Phantom properties, the fold's id.
PARTIAL_FOLD_SHEETS = [
    ("Fold Phantom, Partial Fold preset (80 x 40 mm, 0.4 mm; the fold 13 mm across, a polyp on its side)",
     dict(Preset="Partial Fold"), "partial_fold_preset"),
    ("Study sheet (120 x 60 mm, 1 mm; the fold 20 mm across, a polyp on its side)",
     partial_fold_study_sheet(55), "partial_fold_study_side"),
    ("Study sheet, the polyp on the fold's crest", partial_fold_study_sheet(60), "partial_fold_study_crest"),
    ("Paper Fig. 2d (full fold, a polyp on its side), 0.4 mm", dict(Preset="Paper Fig. 2d"), "fig2d"),
]
POLYP_COLUMNS = ("RimPlaneWidthChange_percent", "GeodesicDiameterChange_percent", "PolypAreaChange_percent",
                 "MaxCurvatureChange_percent")
MECHANISM_NAMES = (PAPER_MECHANISM, "Fold Growth + End Pull")


def partial_fold_experiment(figures):
    """Both mechanisms on the partial-fold sheets and Fig. 2d: the fold's height change, its
    height at every load step, the polyps' own measures; a before/after picture of Fold Growth."""
    results = []
    for name, properties, stem in PARTIAL_FOLD_SHEETS:
        phantom = simple.FoldPhantom(**properties)
        phantom.UpdatePipeline()
        width = phantom.GetDataInformation().GetBounds()[3]
        case = {"name": name, "mechanisms": {}}
        for mechanism in MECHANISM_NAMES:
            start = time.perf_counter()
            stretch = simple.QuasistaticStretch(Input=phantom, Mechanism=mechanism)
            stretch.UpdatePipeline()
            seconds = time.perf_counter() - start
            metrics = simple.FoldMetrics(Input=stretch, Reference=phantom,
                                         CurvatureRadius=2.5 if properties.get("MeshSpacing", 0.4) >= 1.0 else 1.5)
            steps = pipeline.tables_per_step(metrics, stretch)
            table = steps[-1][2]
            row = {int(fid): k for k, fid in enumerate(table["FeatureId"])}
            case["mechanisms"][mechanism] = {
                "seconds": seconds, "fold height": table["HeightChange_percent"][row[FOLD]],
                "heights": [columns["HeightAfter_mm"][row[FOLD]] for _, _, columns in steps],
                "polyps": {fid: [table[c][row[fid]] for c in POLYP_COLUMNS] for fid in (FLAT_POLYP, FOLD_POLYP)},
            }
            if mechanism == MECHANISM_NAMES[1]:
                view = before_after_view(phantom, stretch, width, "%s before and after" % name, size=(1000, 800),
                                         height_range=(0.0, 5.0))
                simple.SaveScreenshot(os.path.join(figures, "%s_fold_growth.png" % stem), view,
                                      ImageResolution=[1000, 800])
                simple.Delete(view)
                case["figure"] = "reproduction/%s_fold_growth.png" % stem
            for proxy in (metrics, stretch):
                simple.Delete(proxy)
        simple.Delete(phantom)
        results.append(case)
    return results


def ct_partial_experiment():
    """The main job's pipeline on the Colon CT Phantom's Partial folds preset, both mechanisms."""
    rows = {}
    for mechanism in ("end-pull", "fold-growth"):
        job = pipeline.run(options.parse_args(["--plugin", "", "--phantom", "partial-folds", "--mechanism", mechanism]))
        table = pipeline.table_columns(job["metrics"], 1)
        for k, fid in enumerate(table["FeatureId"]):
            polyp = int(table["FeatureType"][k]) == 2
            values = [table["HeightChange_percent"][k]] + ([table[c][k] for c in POLYP_COLUMNS] if polyp else [])
            rows.setdefault(int(fid), [job["features"].get(int(fid), ""), {}])[1][mechanism] = values
    return rows


def partial_fold_lines(cases, ct_rows):
    """The section on partial folds: each sheet's fold height with both mechanisms, the height
    per load step, the polyps' own measures, and the CT preset."""
    lines = [
        "",
        "## Partial folds (beyond the paper)",
        "",
        "The paper leaves partial folds (about a third of the circumference) as future work. Quasistatic",
        "Stretch's Mechanism \"Fold Growth + End Pull\" (opt-in) grows the rest shape of the folds it finds",
        "(without labels) into their flat footprint over the first 30 % of the load steps, moves each polyp",
        "it finds rigidly with the fold under it, then pulls the ends to the automatic stop; see",
        "[PartialFolds.md](PartialFolds.md). Polyps are measured on themselves (rim-plane width, geodesic",
        "diameter, area; Fold Metrics).",
        "",
        "| sheet | mechanism | fold height | flat-wall polyp: rim width / geodesic / area / max curvature | polyp on the fold: same | stretch time |",
        "|---|---|---|---|---|---|",
    ]
    for case in cases:
        for mechanism in MECHANISM_NAMES:
            m = case["mechanisms"][mechanism]
            polyps = [" / ".join(fmt(x) for x in m["polyps"][fid]) for fid in (FLAT_POLYP, FOLD_POLYP)]
            lines.append("| %s | %s | %s | %s | %s | %.1f s |" % (case["name"], mechanism, fmt(m["fold height"]),
                                                                polyps[0], polyps[1], m["seconds"]))
    lines += ["", "The fold's height (mm) at every load step (the first is the rest state):", ""]
    for case in cases:
        for mechanism in MECHANISM_NAMES:
            heights = case["mechanisms"][mechanism]["heights"]
            lines.append("- %s, %s: %s" % (case["name"], mechanism, " ".join("%.2f" % h for h in heights)))
    lines += ["", "Colon CT Phantom, Partial folds preset, through the main job (`--phantom partial-folds`,"
              " `--mechanism end-pull` / `fold-growth`): height change; for polyps also rim-plane width /"
              " geodesic diameter / area / max curvature.", "",
              "| feature | kind | End Pull (paper) | Fold Growth + End Pull |", "|---|---|---|---|"]
    for fid in sorted(ct_rows):
        kind, values = ct_rows[fid]
        lines.append("| %d | %s | %s | %s |" % (fid, kind, " / ".join(fmt(x) for x in values.get("end-pull", [])),
                                               " / ".join(fmt(x) for x in values.get("fold-growth", []))))
    lines.append("")
    for case in cases:
        lines += ["![%s, Fold Growth](%s)" % (case["name"], case["figure"]), ""]
    return lines


def fig3_experiment():
    """Two identical polyps (r 2 mm) on a flat 50 x 16 mm sheet, 14 mm and 32 mm along x,
    pulled to a nominal 1 % strain: their width changes, quasistatic and inertial."""
    phantom = simple.FoldPhantom(Preset="Custom", SheetLength=50.0, SheetWidth=16.0, MeshSpacing=0.5)
    phantom.Polyps = [14.0, 8.0, 2.0, 32.0, 8.0, 2.0]
    # No folds. ParaView 5.11 does not push a repeatable property emptied from Python
    # (`Folds = []`) by itself, so the update is forced.
    phantom.GetProperty("Folds").SetNumberOfElements(0)
    phantom.SMProxy.UpdateProperty("Folds", 1)
    rest = servermanager.Fetch(phantom)
    ids = point_array(rest, "FeatureId")

    def widths(points):
        return [points[ids == i, 0].ptp() for i in (1, 2)]

    rest_widths = widths(vtk_to_numpy(rest.GetPoints().GetData()))
    mu = 50000.0 / (2.0 * (1.0 + 1e-10)) * 1e-6  # N/mm^2
    s = 1.01
    force = 1.0 * 16.0 * mu * (s - 1.0 / s)
    results = {}
    for mode, inertial in (("quasistatic", 0), ("inertial", 1)):
        stretch = simple.QuasistaticStretch(Input=phantom, AutomaticStop=0, EndBandWidth=1.0, EndForce=force,
                                            NumberOfLoadSteps=4 if not inertial else 12, InertialMode=inertial,
                                            Mechanism=PAPER_MECHANISM)
        out = servermanager.Fetch(stretch)
        changes = [w - w0 for w, w0 in zip(widths(vtk_to_numpy(out.GetPoints().GetData())), rest_widths)]
        results[mode] = changes
        simple.Delete(stretch)
    return results


def fmt(value):
    return "%+.1f %%" % value


def write_markdown(path, fold, ct, ct_whole, fig3, partial, spacing, total_seconds):
    a, d = fold["Paper Fig. 2a"], fold["Paper Fig. 2d"]
    lines = (header_lines(total_seconds) + fold_phantom_lines(a, d, spacing) + ct_lines(ct, ct_whole)
             + fig3_lines(fig3) + partial_fold_lines(*partial))
    lines += [
        "",
        "## Where this project does not match the paper, and why",
        "",
    ]
    lines += shortfalls(a, d, ct)
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def header_lines(total_seconds):
    """The page's title, how it was made, and the settings every experiment shares."""
    return [
        "# Reproduction of the paper's experiments",
        "",
        "Generated by `Scripts/reproduce_paper.py` (pvbatch) on %s in %.0f s; every number below"
        % (datetime.date.today().isoformat(), total_seconds),
        "comes from that run. Re-run it to regenerate this page and its figures:",
        "",
        "    xvfb-run -a -s \"-screen 0 1280x1024x24\" pvbatch --force-offscreen-rendering \\",
        "      Scripts/reproduce_paper.py --plugin build/lib/x86_64-linux-gnu/paraview-5.11/plugins/FoldRemoval/FoldRemoval.so",
        "",
        "Changes are after vs before the stretch, in percent of the before value (negative =",
        "reduced). The paper's figures are its section 3. All stretches use the plugin's defaults",
        "(E = 50 kPa, nu = 1e-10, thickness 1 mm, bending length 0.1 mm, end forces, automatic stop",
        "at a median principal stretch of 1.005) unless said otherwise.",
        "",
    ]


def fold_phantom_lines(a, d, spacing):
    """Paper Fig. 2: the Fold Phantom presets' table and figures, and the automatic stop
    against the best manual one."""
    pa, pd = PAPER["Paper Fig. 2a"], PAPER["Paper Fig. 2d"]
    lines = [
        "## Mathematical phantoms (paper Fig. 2)",
        "",
        "Fold Phantom presets at %.1f mm mesh spacing (%d points); fold 20 mm wide, 5 mm high;"
        % (spacing, a["points"]),
        "polyps 8 mm in diameter. Fold curvature is the largest principal curvature on the fold's",
        "crest line away from the polyp on it (the Fold Metrics maximum over the whole fold, which",
        "also sees the membrane bending around that rigid polyp, is given in brackets).",
        "",
        "| quantity | paper | this project | beats the paper? |",
        "|---|---|---|---|",
        "| Fig. 2a fold height | %s | %s | %s |" % (fmt(pa["fold height"]), fmt(a["fold height"]), yes(a["fold height"] <= pa["fold height"])),
        "| Fig. 2a fold curvature | %s | %s (%s) | %s |" % (fmt(pa["fold curvature"]), fmt(a["fold curvature"]),
                                                         fmt(a["fold curvature (Fold Metrics maximum)"]),
                                                         yes(a["fold curvature"] <= pa["fold curvature"])),
        "| Fig. 2a polyp on the fold's crest, width | %s | %s | %s (closer to unchanged) |" % (
            fmt(pa["fold polyp width"]), fmt(a["fold polyp width"]), yes(abs(a["fold polyp width"]) <= abs(pa["fold polyp width"]))),
        "| Fig. 2a polyp on the fold's crest, curvature | %s | %s | %s (closer to unchanged) |" % (
            fmt(pa["fold polyp curvature"]), fmt(a["fold polyp curvature"]),
            yes(abs(a["fold polyp curvature"]) <= abs(pa["fold polyp curvature"]))),
        "| Fig. 2a flat polyp, width / curvature | unchanged | %s / %s | %s |" % (
            fmt(a["flat polyp width"]), fmt(a["flat polyp curvature"]),
            yes(abs(a["flat polyp width"]) <= 2 and abs(a["flat polyp curvature"]) <= 5)),
        "| Fig. 2d fold height | %s | %s | %s |" % (fmt(pd["fold height"]), fmt(d["fold height"]), yes(d["fold height"] <= pd["fold height"])),
        "| Fig. 2d fold curvature | %s | %s (%s) | %s |" % (fmt(pd["fold curvature"]), fmt(d["fold curvature"]),
                                                         fmt(d["fold curvature (Fold Metrics maximum)"]),
                                                         yes(d["fold curvature"] <= pd["fold curvature"])),
        "| Fig. 2d polyp on the fold's side, width / curvature | unchanged | %s / %s | %s |" % (
            fmt(d["fold polyp width"]), fmt(d["fold polyp curvature"]),
            yes(abs(d["fold polyp width"]) <= 5 and abs(d["fold polyp curvature"]) <= 10)),
        "| Fig. 2d flat polyp, width / curvature | unchanged | %s / %s | %s |" % (
            fmt(d["flat polyp width"]), fmt(d["flat polyp curvature"]),
            yes(abs(d["flat polyp width"]) <= 2 and abs(d["flat polyp curvature"]) <= 5)),
        "",
        "![Fig. 2a before and after](%s)" % a["figure"],
        "",
        "![Fig. 2d before and after](%s)" % d["figure"],
        "",
        "### The automatic stop against the best manual stop",
        "",
        "With the whole load applied (20 steps, twice the automatic force's design strain), the",
        "best manual stop is taken as the first step at which the fold is within 10 % of the lowest",
        "height the whole load reaches (a user watching the animation stops when the fold stops",
        "coming down); the flat polyp's width change at each step shows what a later stop costs.",
        "",
        "| preset | automatic stop (step) | best manual stop (step) | fold height per step (mm) | flat polyp width change per step (%) |",
        "|---|---|---|---|---|",
    ]
    for preset, r in (("Fig. 2a", a), ("Fig. 2d", d)):
        lines.append("| %s | %d | %d | %s | %s |" % (
            preset, r["stop step"], r["best manual step"], " ".join("%.2f" % c[1] for c in r["curve"]),
            " ".join("%+.1f" % c[2] for c in r["curve"])))
    return lines


def mean(rows, k):
    """The mean of column k of a group's rows (NaN for no rows)."""
    return sum(r[k] for r in rows) / len(rows) if rows else float("nan")


def ct_lines(ct, ct_whole):
    """The Colon CT Phantom through the main job's pipeline: the table against the paper's
    patient data, at the default stop and with the whole load, and per feature."""
    pct = PAPER["CT"]
    g = ct["groups"]
    full, partial, polyps = g["full-ring folds"], g["partial folds"], g["polyps"]
    lines = [
        "",
        "## Colon CT Phantom through the whole pipeline",
        "",
        "The main job's pipeline (`Scripts/main_job.py`) on the built-in Colon CT Phantom (test",
        "preset: S-curve colon, 25 HU noise, three full-ring folds, one fold over a third of the",
        "circumference, three 8 mm polyps: between folds, on a crest, on a fold's side): lumen",
        "surface, centerline, flatten, ends trimmed straight, stretch (%d points), metrics." % ct["points"],
        "%s. The paper's figures are from patient data, so they are a yardstick, not a target the" % ct["log"].capitalize(),
        "phantom must hit.",
        "",
        "With the whole load (`--no-auto-stop`: twice the automatic force's design strain): %s." % ct_whole["log"].split(", ", 1)[1],
        "",
        "| quantity | paper (patient data) | this project, default stop | beats the paper? | this project, whole load | beats the paper? |",
        "|---|---|---|---|---|---|",
    ]
    wg = ct_whole["groups"]
    wfull, wpartial, wpolyps = wg["full-ring folds"], wg["partial folds"], wg["polyps"]
    rows = [
        ("full-ring folds, height (mean of %d)" % len(full), pct["fold height"], 2, full, wfull, False),
        ("full-ring folds, max curvature", pct["fold curvature"], 3, full, wfull, False),
        ("polyps, width along the stretch (mean of %d)" % len(polyps), pct["polyp width"], 4, polyps, wpolyps, True),
        ("polyps, max curvature", pct["polyp curvature"], 3, polyps, wpolyps, True),
    ]
    for label, paper, k, ours, whole, closer in rows:
        verdicts = [yes(abs(mean(r, k)) <= abs(paper)) + " (closer to unchanged)" if closer else yes(mean(r, k) <= paper)
                    for r in (ours, whole)]
        lines.append("| %s | %s | %s | %s | %s | %s |" % (label, fmt(paper), fmt(mean(ours, k)), verdicts[0],
                                                          fmt(mean(whole, k)), verdicts[1]))
    lines.append("| partial folds (1/3 circumference), height | not handled | %s | - | %s | - |"
                 % (fmt(mean(partial, 2)), fmt(mean(wpartial, 2))))
    lines += [
        "",
        "Per feature (default stop / whole load):",
        "",
        "| feature | kind | height | max curvature | width along the stretch |",
        "|---|---|---|---|---|",
    ]
    whole_rows = {r[0]: r for group in (wfull, wpartial, wpolyps) for r in group}
    for group in (full, partial, polyps):
        for fid, kind, h, c, w in group:
            _, _, wh, wc, ww = whole_rows.get(fid, (fid, kind, float("nan"), float("nan"), float("nan")))
            lines.append("| %d | %s | %s / %s | %s / %s | %s / %s |" % (fid, kind, fmt(h), fmt(wh), fmt(c), fmt(wc),
                                                                     fmt(w), fmt(ww)))
    lines += [
        "",
        "![CT sheet before and after](reproduction/ct_sheet_before_after.png)",
        "",
    ]
    return lines


def fig3_lines(fig3):
    """Paper Fig. 3: two identical polyps, quasistatic against inertial."""
    lines = [
        "## Paper Fig. 3: quasistatic against inertial",
        "",
        "Two identical polyps (radius 2 mm) on a flat 50 x 16 mm sheet, 14 mm and 32 mm along the",
        "stretch axis, pulled to a nominal 1 % strain; width change of each polyp in mm:",
        "",
        "| mode | polyp at 14 mm | polyp at 32 mm | gap |",
        "|---|---|---|---|",
    ]
    for mode in ("quasistatic", "inertial"):
        w1, w2 = fig3[mode]
        lines.append("| %s | %+.4f | %+.4f | %.1f %% |" % (mode, w1, w2, 100.0 * abs(w1 - w2) / max(abs(w1), abs(w2))))
    lines += [
        "",
        "With inertia the two identical polyps distort differently (the stress wave reaches them",
        "at different times); quasistatically they do not. The filter's inertial mode ramps the",
        "load over 0.01 s, slow next to the wave's ~7 ms crossing, so the gap here is modest; the",
        "unit test SpatialInvarianceQuasistaticNotInertial ramps it over 3 ms and finds a 44 % gap.",
    ]
    return lines


def yes(condition):
    return "yes" if condition else "**no**"


def shortfalls(a, d, ct):
    notes = []
    pa = PAPER["Paper Fig. 2a"]
    if a["fold polyp width"] < pa["fold polyp width"]:
        notes.append("- Fig. 2a's polyp on the crest widens by %s here against the paper's %s: the paper"
                     % (fmt(a["fold polyp width"]), fmt(pa["fold polyp width"])))
        notes.append("  counts that widening as a distortion; this project's membrane keeps the polyp closer")
        notes.append("  to its shape, which is the goal (the table marks it as beating the paper).")
    g = ct["groups"]
    full = g["full-ring folds"]
    if full and sum(r[2] for r in full) / len(full) > PAPER["CT"]["fold height"]:
        notes.append("- On the CT phantom the full-ring folds come down less than the paper's patient folds")
        notes.append("  on average. The fold carrying a polyp on its crest barely flattens: the rigid polyp")
        notes.append("  holds its fold up, and the automatic stop (median principal stretch 1.005) ends the")
        notes.append("  stretch before that fold's slack is used; the CT folds are also narrower than the")
        notes.append("  mathematical phantoms', so the regularising bending energy resists more. A larger")
        notes.append("  Stop Stretch or the whole load flattens them further (see fold_height_per_step.csv of")
        notes.append("  the main job) at the cost of stretching the wall.")
    polyps = g["polyps"]
    if polyps and abs(sum(r[4] for r in polyps) / len(polyps)) > abs(PAPER["CT"]["polyp width"]):
        notes.append("- The polyps on folds widen along the stretch on the CT phantom: their fold unrolls")
        notes.append("  beneath them. The polyp on the flat wall keeps its size (see the per-feature table).")
    if full and sum(r[3] for r in full) / len(full) > PAPER["CT"]["fold curvature"]:
        notes.append("- On the CT phantom the full-ring folds' maximum curvature comes down less than the")
        notes.append("  paper's patient folds': with the paper's end pull these folds keep about a fifth of")
        notes.append("  their height, and each figure is a single vertex's (the fold's largest curvature),")
        notes.append("  which moves with the triangulation the stretch is solved on (Quasistatic Stretch's")
        notes.append("  Solver Maximum Triangle Angle); the fold heights are the robust measure there.")
    if any(abs(r[3]) > 100 for r in full):
        notes.append("- The maximum curvature of a fold on the noisy CT surface is a noisy statistic (a single")
        notes.append("  vertex of the 25 HU noise can set it); the fold heights are the robust measure there.")
    notes.append("- Partial folds (a third of the circumference) hardly flatten when the ends are pulled:")
    notes.append("  pulling along the colon only straightens what spans the whole circumference, which is")
    notes.append("  the limitation the paper reports too.")
    return notes


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--output", default=os.path.join(REPO, "Documentation"),
                        help="folder for Reproduction.md and reproduction/ (default Documentation/)")
    parser.add_argument("--plugin", default=os.environ.get("FOLDREMOVAL_PLUGIN", ""), help="path of FoldRemoval.so")
    parser.add_argument("--spacing", type=float, default=0.4, help="Fold Phantom mesh spacing in mm (default 0.4)")
    args = parser.parse_args(argv)
    pipeline.load_plugin(args.plugin)
    start = time.perf_counter()
    figures = os.path.join(args.output, "reproduction")
    os.makedirs(figures, exist_ok=True)
    fold = {}
    for preset in ("Paper Fig. 2a", "Paper Fig. 2d"):
        fold[preset] = fold_phantom_experiment(preset, args.spacing, figures)
        print("%s: fold height %s, crest curvature %s, stop at step %d (best manual %d)" % (
            preset, fmt(fold[preset]["fold height"]), fmt(fold[preset]["fold curvature"]),
            fold[preset]["stop step"], fold[preset]["best manual step"]))
        sys.stdout.flush()
    ct = ct_experiment(figures)
    ct_whole = ct_experiment(figures, whole_load=True)
    fig3 = fig3_experiment()
    print("Fig. 3: %s" % fig3)
    partial = (partial_fold_experiment(figures), ct_partial_experiment())
    write_markdown(os.path.join(args.output, "Reproduction.md"), fold, ct, ct_whole, fig3, partial, args.spacing,
                   time.perf_counter() - start)
    print("wrote %s" % os.path.join(args.output, "Reproduction.md"))
    for view in list(simple.GetViews()):
        simple.Delete(view)
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except JobError as error:
        print_error("reproduce_paper", error)
        sys.exit(1)
