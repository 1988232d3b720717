"""Every source and filter of the plugin reports its progress while it runs and stops when
aborted, as the GUI's progress bar and its abort button need: the ProgressEvent values of its
VTK object (observed in pvbatch through GetClientSideObject, from before the proxy is set up)
rise from 0 to 1 with at least MIN_REPORTS values in between and no jump larger than
LARGEST_STEP; aborting at the first report above ABORT_AT stops it within a few reports with an
empty output. Quasistatic Stretch reports once per load step and names the step in its progress
text ("load step 3, 38 % of the load")."""
import math
import re

import foldremoval_testing as ft

simple = ft.load_plugin()
from foldremoval_job import progress  # noqa: E402

MIN_REPORTS = 6
LARGEST_STEP = 0.4
ABORT_AT = 0.2
# Reports an aborted filter may still make (its last Core report, the executive's 1.0, ...).
REPORTS_AFTER_ABORT = 10
CT_PHANTOM = dict(Preset="Custom", Dimensions=[48, 48, 60], Spacing=[1.4, 1.4, 1.7], LumenRadius=9.0,
                  NumberOfFolds=2, PolypRadius=3.0)
LOAD_STEPS = 8


class Reports:
    """A ProgressEvent observer keeping (progress, progress text); with abort, it aborts the
    filter at the first report above ABORT_AT."""

    def __init__(self, abort=False):
        self.values, self.texts, self.abort, self.aborted_at = [], [], abort, None

    def __call__(self, algorithm, event):
        self.values.append(algorithm.GetProgress())
        self.texts.append(algorithm.GetProgressText() or "")
        if self.abort and self.aborted_at is None and self.values[-1] > ABORT_AT:
            algorithm.SetAbortExecute(1)
            self.aborted_at = len(self.values)


def observed(name, abort=False, **properties):
    """The proxy `name` made and updated with a Reports observer; returns (proxy, reports)."""
    reports = Reports(abort)
    with ft.CapturedMessages():  # the aborted runs' warnings
        proxy, _ = progress.create_observed(name, reports, **properties)
        proxy.UpdatePipeline()
    return proxy, reports


def working_run(values):
    """The reports of the execution that did the work: VTK's executive reports 0 and 1 around
    every request, so the reports are split where they drop back, and the longest run kept."""
    runs, current = [], []
    for value in values:
        if current and value < current[-1]:
            runs.append(current)
            current = []
        current.append(value)
    runs.append(current)
    return max(runs, key=len)


def check_progress(name, **properties):
    """Checks the progress and the abort of one filter; returns its (normal) proxy."""
    proxy, reports = observed(name, **properties)
    run = working_run(reports.values)
    inside = sorted({v for v in run if 0.0 < v < 1.0})
    steps = [b - a for a, b in zip([0.0] + inside, inside + [1.0])]
    ft.check(run[0] == 0.0 and run[-1] == 1.0 and len(inside) >= MIN_REPORTS and max(steps) <= LARGEST_STEP,
             "%s reports its progress from 0 to 1 with %d values in between (at least %d), largest step %.3f "
             "(at most %.2f)" % (name, len(inside), MIN_REPORTS, max(steps), LARGEST_STEP))
    ft.check(proxy.GetDataInformation().GetNumberOfPoints() > 0, "%s has an output" % name)
    aborted, reports = observed(name, abort=True, **properties)
    ft.check(reports.aborted_at is not None, "%s reported a progress above %.1f, where it was aborted" % (name, ABORT_AT))
    after = len(reports.values) - reports.aborted_at
    ft.check(after <= REPORTS_AFTER_ABORT and aborted.GetDataInformation().GetNumberOfPoints() == 0,
             "aborted, %s stops: %d reports after the abort (at most %d), %d output points" % (
                 name, after, REPORTS_AFTER_ABORT, aborted.GetDataInformation().GetNumberOfPoints()))
    simple.Delete(aborted)
    return proxy


@ft.shared
def volume():
    return check_progress("ColonCTPhantom", **CT_PHANTOM)


@ft.section
def sources_report_progress_and_stop_when_aborted():
    volume()
    check_progress("FoldPhantom", Preset="Paper Fig. 2a")


@ft.shared
def colon_filters():
    lumen = check_progress("ColonLumenSurface", Input=volume(), Scalars=["POINTS", "HU"])
    centerline = check_progress("ColonCenterline", Input=volume(), Scalars=["POINTS", "HU"])
    sheet = check_progress("ColonFlatten", Input=lumen, Centerline=centerline, TrimEnds=1)
    stretch = check_progress("QuasistaticStretch", Input=sheet, NumberOfLoadSteps=LOAD_STEPS, AutomaticStop=0)
    check_progress("FoldMetrics", Input=stretch, Reference=sheet, CurvatureRadius=2.5)
    return sheet


@ft.section
def colon_filters_report_progress_and_stop_when_aborted():
    colon_filters()


@ft.section
def stretch_names_each_load_step():
    _, reports = observed("QuasistaticStretch", Input=colon_filters(), NumberOfLoadSteps=LOAD_STEPS, AutomaticStop=0)
    named = []
    for value, text in zip(reports.values, reports.texts):
        if text and (not named or named[-1][1] != text):
            named.append((value, text))
    expected = ["load step %d, %d %% of the load" % (k, math.floor(100.0 * k / LOAD_STEPS + 0.5))
                for k in range(1, LOAD_STEPS + 1)]
    ft.check([text for _, text in named] == expected,
             "the progress text names each of the %d load steps in turn (%s)" % (LOAD_STEPS, [t for _, t in named]))
    for value, text in named:
        fraction = int(re.search(r"(\d+) %", text).group(1)) / 100.0
        ft.check(abs(value - fraction) < 0.006, "%r is reported at progress %.3f" % (text, value))
    ft.check(reports.texts[-1] == "", "the text is cleared when the stretch ends")


ft.run_sections()
