"""STUDY: issue 17's candidate mechanisms on the study sheet, switched by the FR_* environment
variables of this commit's solver (run_study.sh). Usage: FR_...=... pvbatch study_candidates.py PLUGIN LABEL MECHANISM POLYP_X [PROPERTY=VALUE ...]"""
import sys, time
from paraview.simple import *
from paraview import servermanager
plugin, label, mechanism, polyp_x = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
props = dict((kv.split("=")[0], (int if kv.split("=")[0] == "AutomaticStop" else float)(kv.split("=")[1])) for kv in sys.argv[5:])
LoadPlugin(plugin, remote=False, ns=globals())
sheet = FoldPhantom(Preset="Custom", SheetLength=120, SheetWidth=60, MeshSpacing=1.0,
                    Folds=[50, 20, 5, 1.0 / 3.0, -1], Polyps=[20, 30, 4, polyp_x, 30, 4])
t0 = time.perf_counter()
stretched = QuasistaticStretch(Input=sheet, Mechanism=mechanism, **props)
stretched.UpdatePipeline()
seconds = time.perf_counter() - t0
data = servermanager.Fetch(stretched)
fd = data.GetFieldData()
def col(name):
    a = fd.GetArray(name)
    return [a.GetValue(i) for i in range(a.GetNumberOfTuples())] if a else []
iters = sum(col("Iterations"))
acc = col("Accepted")
loads = col("LoadFraction") or col("Load")
names = [fd.GetArrayName(i) for i in range(fd.GetNumberOfArrays())]
table = servermanager.Fetch(FoldMetrics(Input=stretched, Reference=sheet, CurvatureRadius=2.5), idx=1)
row = {int(table.GetValueByName(r, "FeatureId").ToDouble()): r for r in range(table.GetNumberOfRows())}
def v(fid, c):
    return table.GetValueByName(row[fid], c).ToDouble()
cols = ["HeightChange_percent", "RimPlaneHeightChange_percent", "RimPlaneWidthChange_percent",
        "GeodesicDiameterChange_percent", "PolypAreaChange_percent", "MaxCurvatureChange_percent"]
print("RESULT %s x=%g fold %+.1f | wall polyp %s | fold polyp %s | Newton %d, %.1f s, stop %s" % (
    label, polyp_x, v(1, "HeightChange_percent"),
    " ".join("%+.1f" % v(2, c) for c in cols), " ".join("%+.1f" % v(3, c) for c in cols),
    iters, seconds, "%.3f sep %.4f" % ([l for l, a in zip(col("LoadFraction"), acc) if a][-1],
                                      [l for l, a in zip(col("SeparationRatio"), acc) if a][-1])) + " force %.4g" % col("TotalEndForce")[0])
