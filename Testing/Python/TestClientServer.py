"""The plugin in client-server mode: pvpython connects to a pvserver on a free loopback port,
loads the plugin on both sides and runs the whole chain, Colon CT Phantom > Colon Lumen
Surface and Colon Centerline > Colon Flatten > Quasistatic Stretch > Fold Metrics, on a small
custom phantom. The same chain is run first in pvpython's own built-in session: the server's
surfaces, arrays and metrics table must equal it (within 1e-9 of each array's largest value),
and the measured fold heights before the stretch must match the phantom's nominal ones.

The script is its own harness: run plainly, it starts pvserver, runs itself as the client
(`pvpython TestClientServer.py --port N`) with a time limit (so a hung connection cannot hang
the test; it is not a speed limit), checks that the server exits by itself once the client
is gone, and stops it otherwise in a finally block. Both children also die with the harness
(PR_SET_PDEATHSIG) should ctest kill it."""
import ctypes
import os
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time

import numpy as np

import foldremoval_testing as ft

# A small phantom (about 4500 surface points) and one load step with a small end force keep
# the chain to seconds; the tests of each filter cover their accuracy.
PHANTOM = dict(Preset="Custom", Dimensions=[48, 48, 60], Spacing=[1.4, 1.4, 1.7], LumenRadius=9.0,
               NumberOfFolds=2, PartialFolds=0, PolypRadius=3.0)
STRETCH = dict(EndForce=0.005, NumberOfLoadSteps=1, AutomaticStop=0)
CURVATURE_RADIUS = 4.0  # a few of the surface's 1.4-1.7 mm spacings
SERVER_START_SECONDS = 60
CLIENT_SECONDS = 480  # far beyond the run's seconds; only a hang gets here
SERVER_EXIT_SECONDS = 30
# The ParaView executables: pvpython's folder (ctest gives its path), else the PATH.
PVPYTHON = os.environ.get("FOLDREMOVAL_PVPYTHON") or shutil.which("pvpython")
PVSERVER = os.path.join(os.path.dirname(PVPYTHON), "pvserver")
RELATIVE_TOLERANCE = 1e-9


def free_loopback_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def die_with_parent():
    PR_SET_PDEATHSIG = 1
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)


def start_server():
    """A pvserver listening on a free port of 127.0.0.1; returns (process, port)."""
    for attempt in range(3):
        port = free_loopback_port()
        log = open(os.path.join(ft.output_dir(), "pvserver.log"), "w")
        server = subprocess.Popen(
            [PVSERVER, "--server-port=%d" % port, "--hostname=127.0.0.1", "--timeout=10",
             "--force-offscreen-rendering"],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, preexec_fn=die_with_parent)
        deadline = time.time() + SERVER_START_SECONDS
        lines = []
        reader = threading.Thread(target=lambda: [lines.append(l) or log.write(l) or log.flush()
                                                  for l in server.stdout], daemon=True)
        reader.start()
        while time.time() < deadline and server.poll() is None:
            if any("Accepting connection" in l for l in lines):
                return server, port
            time.sleep(0.1)
        stop(server)
        print("pvserver did not start on port %d (attempt %d): %s" % (port, attempt + 1, "".join(lines)[-500:]))
    ft.fail("pvserver did not start")


def stop(server, grace=0.0):
    """Waits up to grace seconds for the server to exit by itself (it does when its client
    disconnects), then terminates it, then kills it."""
    try:
        server.wait(timeout=grace)
    except subprocess.TimeoutExpired:
        pass
    if server.poll() is None:
        server.terminate()
        try:
            server.wait(timeout=10)
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait(timeout=10)


def load_plugin(remote):
    from paraview import simple
    path = os.environ["FOLDREMOVAL_PLUGIN"]
    if remote:
        simple.LoadPlugin(path, remote=True, ns=simple.__dict__)
    simple.LoadPlugin(path, remote=False, ns=simple.__dict__)


def run_chain():
    """Builds the chain in the active session; returns its numbers (named numpy arrays)."""
    from paraview import simple, servermanager
    from vtkmodules.util.numpy_support import vtk_to_numpy
    ct = simple.ColonCTPhantom(**PHANTOM)
    lumen = simple.ColonLumenSurface(Input=ct)
    centerline = simple.ColonCenterline(Input=ct, Scalars=["POINTS", "HU"])
    flatten = simple.ColonFlatten(Input=lumen, Centerline=centerline)
    stretch = simple.QuasistaticStretch(Input=flatten, **STRETCH)
    metrics = simple.FoldMetrics(Input=stretch, Reference=flatten, CurvatureRadius=CURVATURE_RADIUS)
    out = {}
    for name, proxy in (("lumen", lumen), ("centerline", centerline), ("flatten", flatten),
                        ("stretch", stretch), ("metrics", metrics)):
        data = servermanager.Fetch(proxy)
        ft.check(data.GetNumberOfPoints() > 0, "%s: %d points" % (name, data.GetNumberOfPoints()))
        out[name + "/points"] = ft.points(data).astype(np.float64)
        out[name + "/cells"] = vtk_to_numpy(
            (data.GetPolys() if data.GetNumberOfPolys() else data.GetLines()).GetConnectivityArray()).copy()
        for a in range(data.GetPointData().GetNumberOfArrays()):
            array = data.GetPointData().GetArray(a)
            if array is not None:
                out["%s/point/%s" % (name, array.GetName())] = vtk_to_numpy(array).copy()
    status = servermanager.Fetch(stretch).GetFieldData().GetAbstractArray("Status").GetValue(0)
    ft.check(status == "ok", "the stretch converged (status %r)" % status)
    for proxy, port, name in ((metrics, 1, "metrics_table"), (ct, 2, "features")):
        for column, values in ft.table_columns(proxy, port).items():
            out["%s/%s" % (name, column)] = values
    for proxy in (metrics, stretch, flatten, centerline, lumen, ct):
        simple.Delete(proxy)
    return out


def check_fold_heights(numbers, where):
    """Every fold's measured height on the flat sheet (before the stretch) is its nominal
    height: the chain did its job, not only the same job on both sides."""
    nominal = dict(zip(numbers["features/FeatureId"], numbers["features/Height_mm"]))
    types = dict(zip(numbers["features/FeatureId"], numbers["features/FeatureType"]))
    measured = dict(zip(numbers["metrics_table/FeatureId"], numbers["metrics_table/HeightBefore_mm"]))
    folds = [f for f in measured if types.get(f) == 1]
    ft.check(len(folds) == 2, "%s: both folds measured (%s)" % (where, sorted(measured)))
    for f in folds:
        ft.check_close(measured[f], nominal[f], 0.15 * nominal[f], "%s: fold %d height before the stretch (mm)" % (where, f))


def client(port):
    from paraview import simple
    # 1. The built-in session: the reference.
    load_plugin(remote=False)
    builtin = run_chain()
    check_fold_heights(builtin, "built-in")
    # 2. The same chain on the server.
    simple.Disconnect()
    connection = simple.Connect("127.0.0.1", port, timeout=SERVER_START_SECONDS)
    ft.check(connection is not None and connection.IsRemote(), "pvpython is connected to pvserver on port %d" % port)
    load_plugin(remote=True)
    remote = run_chain()
    check_fold_heights(remote, "client-server")
    ft.check(sorted(remote) == sorted(builtin), "client-server gives the same arrays as built-in (%d)" % len(builtin))
    for key in sorted(builtin):
        a, b = remote[key], builtin[key]
        if a.shape != b.shape:
            ft.fail("%s: shape %s on the server, %s built-in" % (key, a.shape, b.shape))
        scale = float(np.nanmax(np.abs(b))) if b.size else 0.0
        difference = float(np.nanmax(np.abs(a.astype(float) - b.astype(float)))) if b.size else 0.0
        if not difference <= RELATIVE_TOLERANCE * scale:
            ft.fail("%s differs between client-server and built-in by %.3g (largest value %.3g)" % (key, difference, scale))
    ft.check(True, "client-server equals built-in: %d points on the stretched sheet, %d features measured"
             % (len(remote["stretch/points"]), len(remote["metrics_table/FeatureId"])))
    print("CLIENT DONE")


def harness():
    server, port = start_server()
    try:
        command = [PVPYTHON, "--force-offscreen-rendering", os.path.abspath(__file__), "--port", str(port)]
        try:
            run = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                 timeout=CLIENT_SECONDS, preexec_fn=die_with_parent)
            output, code = run.stdout, run.returncode
        except subprocess.TimeoutExpired as expired:
            output, code = (expired.stdout or b"").decode() if isinstance(expired.stdout, bytes) else (expired.stdout or ""), None
        # The client's log, with its failure marker neutralised: this harness reports instead.
        print(output.replace("FOLDREMOVAL TEST FAILED", "client failed").replace("Traceback", "client traceback")
              .replace("AssertionError", "client assertion"))
        ft.check(code is not None, "the client finished within %d s" % CLIENT_SECONDS)
        ft.check(code == 0 and "CLIENT DONE" in output, "the client ran the chain and its checks passed (exit code %s)" % code)
        stop(server, grace=SERVER_EXIT_SECONDS)
        ft.check(server.returncode == 0, "pvserver exited by itself once the client was gone (exit code %s)"
                 % server.returncode)
    finally:
        stop(server)


if "--port" in sys.argv:
    client(int(sys.argv[sys.argv.index("--port") + 1]))
else:
    harness()
