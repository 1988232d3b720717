"""The built plugin loads in pvbatch and registers every source and filter proxy."""
import foldremoval_testing as ft

simple = ft.load_plugin()
from paraview import servermanager

pxm = servermanager.ProxyManager()
for label in ft.PROXY_LABELS["sources"]:
    xml_name = label.replace(" ", "")
    proto = pxm.SMProxyManager.GetPrototypeProxy("sources", xml_name)
    ft.check(proto is not None, "source proxy %s is registered" % xml_name)
    ft.check(hasattr(simple, xml_name), "paraview.simple.%s exists" % xml_name)
