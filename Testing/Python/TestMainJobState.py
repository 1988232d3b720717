"""The main job's ParaView state (main_job.pvsm, written by the MainJob test) opens the whole
pipeline: every stage comes back as a proxy with the job's properties, the stretched sheet
has the same points as the job's sheet_stretched.vtp, and the state's sheet view renders the
same picture as the job's sheet_before_after.png."""
import os

import foldremoval_testing as ft

simple = ft.load_plugin()
from foldremoval_job.pipeline import SOURCE_NAMES  # noqa: E402
from foldremoval_job.report import STATE_FILE, VIEW_NAMES  # noqa: E402
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader  # noqa: E402

results = os.path.join(ft.output_dir(), "main_job")
state = os.path.join(results, STATE_FILE)
ft.check(os.path.isfile(state), "the MainJob test left %s" % state)
simple.LoadState(state)

proxies = {"volume": "ColonCTPhantom", "lumen": "ColonLumenSurface", "centerline": "ColonCenterline",
           "flatten": "ColonFlatten", "stretch": "QuasistaticStretch"}
for stage, xml in proxies.items():
    name = SOURCE_NAMES[stage]
    proxy = simple.FindSource(name)
    ft.check(proxy is not None and proxy.GetXMLName() == xml, "the state holds %s (%s)" % (name, xml))

stretch = simple.FindSource(SOURCE_NAMES["stretch"])
stretch.UpdatePipeline(max(stretch.TimestepValues))
reader = vtkXMLPolyDataReader()
reader.SetFileName(os.path.join(results, "sheet_stretched.vtp"))
reader.Update()
written = reader.GetOutput()
again = simple.servermanager.Fetch(stretch)
ft.check(again.GetNumberOfPoints() == written.GetNumberOfPoints() > 0,
         "the state's stretch has the job's %d points" % written.GetNumberOfPoints())
difference = abs(ft.points(again) - ft.points(written)).max()
ft.check(difference < 1e-6, "the state's stretch reproduces sheet_stretched.vtp (max difference %.2e mm)" % difference)

pxm = simple.servermanager.ProxyManager()
for name in VIEW_NAMES:
    ft.check(pxm.GetProxy("views", name) is not None, "the state has the view %r" % name)
view = pxm.GetProxy("views", VIEW_NAMES[1])
image = os.path.join(ft.output_dir(), "main_job_state_sheets.png")
simple.SaveScreenshot(image, view, ImageResolution=[1200, 900])
ft.compare_with_baseline(image, os.path.join(results, "sheet_before_after.png"))

# The reading views: the state's first pick on the sheet maps onto the lumen surface.
from foldremoval_job.report import READING_SOURCE_NAMES, READING_VIEW_NAMES  # noqa: E402
for name in READING_VIEW_NAMES:
    ft.check(pxm.GetProxy("views", name) is not None, "the state has the reading view %r" % name)
mapped = simple.FindSource(READING_SOURCE_NAMES["map"])
ft.check(mapped is not None and mapped.GetXMLName() == "MapToColon", "the state has Map To Colon")
lumen = simple.servermanager.Fetch(simple.FindSource(SOURCE_NAMES["lumen"]))
picked = ft.fetch(mapped)
ft.check(picked.GetNumberOfPoints() == 1, "the state's first pick is one point")
lumen_id = int(ft.point_array(picked, "LumenPointId")[0])
gap = abs(ft.points(picked)[0] - ft.points(lumen)[lumen_id]).max()
ft.check(gap < 1.5, "it lands on the lumen surface's point LumenPointId %d (%.2g mm)" % (lumen_id, gap))
ft.check(ft.fetch(mapped, 1).GetNumberOfCells() > 0, "and the state's CT slice has cells")
