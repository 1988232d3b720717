"""What the main job tells its user: one progress line per stage, VTK's warnings under it, and
a failure as one line.

VTK's own error and warning text is captured while a stage runs (CapturedMessages) and kept
off the terminal, so that a failure is reported once, by the job: run_stage raises JobError
with the filter's first error message, and main_job.py prints it as "main_job: error: ...".
"""
import re
import sys
import time

# Under the stage column of the progress line: a stage's warnings and notes.
NOTE_INDENT = " " * 13


class JobError(Exception):
    """A failure the user can act on; printed as one line."""


class CapturedMessages:
    """Collects VTK's error and warning text while a stage runs, and keeps VTK's logger off
    the terminal meanwhile, so that a failure is reported once, by this script. (Python's
    print also goes through vtkOutputWindow in pvbatch, so the original window is restored
    before anything is printed.)"""

    def __enter__(self):
        from vtkmodules.vtkCommonCore import vtkLogger, vtkOutputWindow, vtkStringOutputWindow
        self._previous = vtkOutputWindow.GetInstance()
        self._window = vtkStringOutputWindow()
        vtkOutputWindow.SetInstance(self._window)
        self._verbosity = vtkLogger.GetCurrentVerbosityCutoff()
        vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_OFF)
        return self

    def __exit__(self, *exc):
        from vtkmodules.vtkCommonCore import vtkLogger, vtkOutputWindow
        vtkLogger.SetStderrVerbosity(self._verbosity)
        vtkOutputWindow.SetInstance(self._previous)
        self.text = self._window.GetOutput()
        return False

    def messages(self, kind):
        """The messages of one kind ('ERROR' or 'Warning'), without VTK's location prefix."""
        found = []
        lines = self.text.splitlines()
        for number, line in enumerate(lines):
            if not line.startswith(kind + ": In ") or number + 1 >= len(lines):
                continue
            message = re.sub(r"^\w+ \(0x[0-9a-f]+\): ", "", lines[number + 1]).strip()
            if message and "returned failure for request" not in message:
                found.append(message)
        return found


# Errors VTK reported while proxies were created or set up (ParaView may run a filter's
# RequestInformation then); the next stage reports them as its own.
pending_errors = []


def forget_pending_errors():
    """Drops the errors kept for the next stage (a new job starts)."""
    del pending_errors[:]


def quietly(function, *args, **kwargs):
    """Calls function with VTK's messages captured; keeps its errors for the next stage."""
    with CapturedMessages() as captured:
        result = function(*args, **kwargs)
    pending_errors.extend(captured.messages("ERROR"))
    return result


def reset_peak_memory():
    """Starts a new stage's peak of resident memory (Linux: writing 5 to /proc/self/clear_refs
    resets VmHWM); elsewhere the peaks are the process's since its start."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
    except OSError:
        pass


# The highest stage peak printed since start_job_peak(): a whole job's peak resident memory
# (each stage resets the process's own peak).
job_peak = [0.0]


def start_job_peak():
    """Starts a new job's peak (job_peak_memory_mb)."""
    reset_peak_memory()
    job_peak[0] = 0.0


def job_peak_memory_mb():
    """The highest peak resident memory of any stage since start_job_peak(), in MB."""
    return max(job_peak[0], peak_memory_mb())


def resident_memory_mb():
    """Resident memory now (VmRSS), in MB; 0 if unknown."""
    return _status_mb("VmRSS:")


def peak_memory_mb():
    """Peak resident memory (VmHWM) since the last reset_peak_memory(), in MB; 0 if unknown."""
    return _status_mb("VmHWM:")


def _status_mb(field):
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith(field):
                    return int(line.split()[1]) / 1024.0
    except (OSError, ValueError, IndexError):
        pass
    return 0.0


# One entry per stage line printed since forget_stage_lines(): (label, seconds, CPU seconds,
# peak MB). The job's summary compares their sum with the job's own time.
stage_lines = []


def forget_stage_lines():
    """Starts a new job's list of stage lines."""
    del stage_lines[:]


def stage_clock():
    """Starts a stage whose work begins before its proxy's update (a proxy that computes when it
    is created, or work the stage does first): resets the peak memory and returns the clock to
    pass to run_stage as started."""
    reset_peak_memory()
    return time.perf_counter(), time.process_time()


def run_stage(label, proxy, expect_points=True, port=0, new_peak=True, started=None):
    """Updates proxy (UpdatePipeline, so that the stage's own work is done and timed here and
    not in a later stage), prints the stage's time, CPU time (all threads of this process), peak
    resident memory and warnings; raises JobError with the filter's own first error message if
    it failed or produced nothing. started: stage_clock() when the stage began earlier than this
    update (its peak memory was reset then); a bare perf_counter() value also works (its CPU time
    is then counted from this update). new_peak=False: the peak memory was reset when the stage
    began. Returns the stage's time."""
    if isinstance(started, tuple):
        start, cpu_start = started
    else:
        if new_peak:
            reset_peak_memory()
        start = time.perf_counter() if started is None else started
        cpu_start = time.process_time()
    with CapturedMessages() as captured:
        proxy.UpdatePipeline()
        points, size = output_size(proxy, port)
    elapsed = time.perf_counter() - start
    cpu = time.process_time() - cpu_start
    errors = pending_errors + captured.messages("ERROR")
    forget_pending_errors()
    if errors or (expect_points and points == 0):
        reason = errors[0] if errors else "the output is empty"
        raise JobError("%s failed: %s" % (label, reason))
    peak = peak_memory_mb()
    job_peak[0] = max(job_peak[0], peak)
    stage_lines.append((label, elapsed, cpu, peak))
    print("%-12s %7.2f s %7.2f s CPU %7.0f MB peak   %s" % (label, elapsed, cpu, peak, size))
    print_warnings(captured)
    sys.stdout.flush()
    return elapsed


def one_process():
    """Whether this process runs its pipelines alone (pvbatch, or a rank of a cohort run, whose
    controller is a one-process one), so that a proxy's VTK output is the whole data set."""
    from vtkmodules.vtkParallelCore import vtkMultiProcessController
    controller = vtkMultiProcessController.GetGlobalController()
    return controller is None or controller.GetNumberOfProcesses() == 1


def local_output(proxy, port=0):
    """The proxy's VTK output in this process (one_process), else None. Reading sizes, extents
    and array names from it avoids ParaView's data information, which also computes the range
    of every array (for the 512 x 512 x 600 voxels of the whole-colon phantom about 18 s of
    CPU, on one thread)."""
    if not one_process():
        return None
    algorithm = proxy.GetClientSideObject()
    data = algorithm.GetOutputDataObject(port) if algorithm is not None else None
    return data if data is not None and data.IsA("vtkDataSet") else None


def output_size(proxy, port=0):
    """(number of points, describe()'s text) of a proxy's output: from the VTK output itself
    (local_output) when it is here, otherwise (the data split over ranks) from the data
    information."""
    data = local_output(proxy, port)
    if data is None:
        info = proxy.GetDataInformation(port)
        return info.GetNumberOfPoints(), describe(info)
    if data.IsA("vtkImageData"):
        e = data.GetExtent()
        return data.GetNumberOfPoints(), "%d x %d x %d voxels" % (e[1] - e[0] + 1, e[3] - e[2] + 1, e[5] - e[4] + 1)
    return data.GetNumberOfPoints(), "%d points, %d cells" % (data.GetNumberOfPoints(), data.GetNumberOfCells())


def describe(info):
    """The size of a stage's output: voxels of a volume, else points and cells."""
    if info.GetDataSetTypeAsString() == "vtkImageData":
        e = info.GetExtent()
        return "%d x %d x %d voxels" % (e[1] - e[0] + 1, e[3] - e[2] + 1, e[5] - e[4] + 1)
    return "%d points, %d cells" % (info.GetNumberOfPoints(), info.GetNumberOfCells())


def note(text):
    """Prints a line under the last stage's progress line."""
    print(NOTE_INDENT + text)


def print_warnings(captured):
    """Prints the warnings VTK reported while captured, under the stage's progress line."""
    for warning in captured.messages("Warning"):
        note("warning: %s" % warning)


def print_error(program, error):
    """The one line a failure prints, on stderr."""
    print("%s: error: %s" % (program, error), file=sys.stderr)
