"""Progress lines while a long filter runs (the stretch's load steps), read from the filter's
own ProgressEvent in this process (pvbatch and pvpython's built-in server run the filters here).

Quasistatic Stretch names each load step in its progress text ("load step 7, 35 % of the
load") as it reaches it; LoadStepLines prints one line per step with the time since the stage
began, e.g. "stretch: load step 7 (20 requested), 35 % of the load, 12.3 s".
"""
import sys
import time

import paraview
from paraview import servermanager, simple


class LoadStepLines:
    """A ProgressEvent observer printing a line whenever the filter's progress text names a new
    load step."""

    def __init__(self, label, requested_steps, started):
        from vtkmodules.vtkCommonCore import vtkOutputWindow
        self.label, self.requested, self.started = label, requested_steps, started
        self.text = None
        self.lines = []
        # pvbatch prints through VTK's output window, which the stage's CapturedMessages
        # replaces while the filter runs: the lines go to the window of the observer's making.
        self.window = vtkOutputWindow.GetInstance()

    def __call__(self, algorithm, event):
        text = algorithm.GetProgressText()
        if not text or not text.startswith("load step ") or text == self.text:
            return
        self.text = text
        step, rest = text[len("load step "):].split(",", 1)
        line = "%s: load step %s (%d requested),%s, %.1f s" % (
            self.label, step, self.requested, rest, time.perf_counter() - self.started)
        self.lines.append(line)
        from vtkmodules.vtkCommonCore import vtkOutputWindow
        capturing = vtkOutputWindow.GetInstance()
        vtkOutputWindow.SetInstance(self.window)
        try:
            print(line)
            sys.stdout.flush()
        finally:
            vtkOutputWindow.SetInstance(capturing)


def create_observed(name, observer, **properties):
    """paraview.simple.<name>(**properties), with observer watching the filter's ProgressEvent
    from before any property reaches it: a filter that computes while its proxy is set up (the
    stretch solves when ParaView first asks for its time steps) reports from the start.
    Returns (proxy, observer tag on its VTK object)."""
    controller = servermanager.ParaViewPipelineController()
    module = servermanager.filters if hasattr(servermanager.filters, name) else servermanager.sources
    proxy = paraview._backwardscompatibilityhelper.GetProxy(module, name, no_update=True)
    controller.PreInitializeProxy(proxy)
    algorithm = proxy.GetClientSideObject()
    tag = algorithm.AddObserver("ProgressEvent", observer)
    simple.SetProperties(proxy, **properties)
    controller.PostInitializeProxy(proxy)
    controller.RegisterPipelineProxy(proxy, None)
    return proxy, tag


def stop_observing(proxy, tag):
    proxy.GetClientSideObject().RemoveObserver(tag)
