"""GUI test of reading a case: the real `paraview` executable (under Xvfb) loads the main
job's state (main_job.pvsm, left by the MainJob test), the reader selects a polyp on the
stretched sheet as a user does (Select Points On in the sheet view's toolbar, then a
left-button drag over the polyp, as Qt mouse events), copies it into "Picked on sheet" with
the Extract Selection panel's "Copy Active Selection" button and presses Apply: the 3-D view
then shows Map To Colon's points on the phantom's polyp and the CT slice view the k plane
through it.

Run as:  paraview --dr --script=TestGUIReading.py --exit   (ctest does this under xvfb-run).
"""
import os
import sys
import traceback

report = sys.__stdout__  # print() goes to the GUI's Python shell


def say(text):
    report.write(text + "\n")
    report.flush()


def fail(text):
    say("FOLDREMOVAL TEST FAILED: " + text)
    os._exit(1)


def check(condition, text):
    if not condition:
        fail(text)
    say("ok:   " + text)


def show_layout(main_window, name):
    """Brings the layout tab of that name to the front (its views become visible)."""
    for bar in main_window.findChildren(QtWidgets.QTabBar):
        for index in range(bar.count()):
            if bar.tabText(index).replace("&", "") == name:
                bar.setCurrentIndex(index)
                return True
    return False


def frame_of(main_window, view_name):
    """The GUI's view frame (pqViewFrame) whose title is the view's name."""
    for frame in main_window.findChildren(QtWidgets.QWidget):
        if frame.metaObject().className() == "pqViewFrame" and any(
                view_name in label.text() for label in frame.findChildren(QtWidgets.QLabel)):
            return frame
    return None


def rubber_band_select(frame, view, world_points, app):
    """Select Points On in a view frame, then a left-button drag over the screen rectangle
    around the points, as a user does it; returns the rectangle (VTK display pixels)."""
    from PyQt5 import QtCore, QtGui
    from vtkmodules.vtkRenderingCore import vtkCoordinate
    action = [a for a in frame.actions() + frame.findChildren(QtWidgets.QAction)
              if a.objectName() == "actionSelectSurfacePoints"][0]
    widget = [c for c in frame.findChildren(QtWidgets.QWidget)
              if c.metaObject().className() == "QVTKOpenGLNativeWidget"][0]
    renderer = view.GetRenderer()
    coordinate = vtkCoordinate()
    coordinate.SetCoordinateSystemToWorld()
    screen = []
    for p in world_points:
        coordinate.SetValue(float(p[0]), float(p[1]), float(p[2]))
        screen.append(coordinate.GetComputedDoubleDisplayValue(renderer)[:2])
    screen = np.array(screen)
    ratio = widget.devicePixelRatioF()
    height = widget.height()
    lo, hi = screen.min(axis=0) / ratio, screen.max(axis=0) / ratio
    # Qt's y runs down from the top, VTK's up from the bottom.
    start = QtCore.QPointF(lo[0] - 1, height - hi[1] - 1)
    end = QtCore.QPointF(hi[0] + 1, height - lo[1] + 1)
    action.trigger()
    app.processEvents()
    left, none = QtCore.Qt.LeftButton, QtCore.Qt.NoModifier
    send = QtWidgets.QApplication.sendEvent
    send(widget, QtGui.QMouseEvent(QtCore.QEvent.MouseButtonPress, start, left, left, none))
    for f in np.linspace(0.0, 1.0, 6):
        send(widget, QtGui.QMouseEvent(QtCore.QEvent.MouseMove, start + (end - start) * float(f), QtCore.Qt.NoButton,
                                       left, none))
        app.processEvents()
    send(widget, QtGui.QMouseEvent(QtCore.QEvent.MouseButtonRelease, end, left, QtCore.Qt.NoButton, none))
    app.processEvents()
    return lo, hi


try:
    import numpy as np
    from PyQt5 import QtWidgets
    from paraview import simple, servermanager

    import foldremoval_testing as ft
    from foldremoval_job.pipeline import SOURCE_NAMES
    from foldremoval_job.report import READING_SOURCE_NAMES, READING_VIEW_NAMES, STATE_FILE

    ft.load_plugin()
    app = QtWidgets.QApplication.instance()
    main_window = [w for w in app.topLevelWidgets() if isinstance(w, QtWidgets.QMainWindow)][0]
    state = os.path.join(ft.output_dir(), "main_job", STATE_FILE)
    check(os.path.isfile(state), "the MainJob test left %s" % state)
    simple.LoadState(state)
    app.processEvents()

    stretched = simple.FindSource(SOURCE_NAMES["stretch"])
    volume = simple.FindSource(SOURCE_NAMES["volume"])
    pick = simple.FindSource(READING_SOURCE_NAMES["pick"])
    mapped = simple.FindSource(READING_SOURCE_NAMES["map"])
    check(None not in (stretched, volume, pick, mapped), "the state has the sheet, the volume, %r and %r"
          % tuple(READING_SOURCE_NAMES.values()))
    check(mapped.GetXMLName() == "MapToColon", "%r is a Map To Colon filter" % READING_SOURCE_NAMES["map"])
    pxm = servermanager.ProxyManager()
    views = [pxm.GetProxy("views", name) for name in READING_VIEW_NAMES]
    check(None not in views, "the state has the reading views %s" % (READING_VIEW_NAMES,))
    sheet_view, colon_view, slice_view = [servermanager._getPyProxy(v) for v in views]

    # The first pick of the state (a point near the sheet's centre) already maps.
    before = ft.points(ft.fetch(mapped))
    check(len(before) == 1, "the state's first pick is one point")

    # The polyp to pick: of the phantom's polyps the one least spread across the sheet (a
    # polyp on the cut lies on both long edges).
    check(show_layout(main_window, "Reading"), "the GUI shows the state's layout 'Reading'")
    app.processEvents()
    simple.SetActiveView(sheet_view)
    simple.SetActiveSource(stretched)
    simple.Render(sheet_view)
    app.processEvents()
    sheet = ft.fetch(stretched)  # at the sheet view's time, as drawn
    table = ft.feature_table(volume, 2)
    labels = ft.point_array(sheet, "FeatureId")
    polyps = [int(i) for i, ty in zip(table["FeatureId"], table["FeatureType"]) if ty == 2]
    spread = {i: np.ptp(ft.points(sheet)[labels == i][:, 1]) for i in polyps}
    fid = min(spread, key=spread.get)
    row = list(table["FeatureId"]).index(fid)
    centre = np.array([table[c][row] for c in ("CenterX_mm", "CenterY_mm", "CenterZ_mm")])
    ids = np.nonzero(labels == fid)[0]
    check(len(ids) > 20 and spread[fid] < 20.0, "polyp %d has %d points on the stretched sheet, %.1f mm across"
          % (fid, len(ids), spread[fid]))

    # The reader's selection: Select Points On, a drag over the polyp; then Copy Active
    # Selection and Apply on "Picked on sheet".
    frame = frame_of(main_window, READING_VIEW_NAMES[0])
    check(frame is not None, "the GUI has the view frame %r" % READING_VIEW_NAMES[0])
    lo, hi = rubber_band_select(frame, sheet_view, ft.points(sheet)[ids], app)
    say("dragged over pixels (%.0f, %.0f) .. (%.0f, %.0f) of the sheet view" % (lo[0], lo[1], hi[0], hi[1]))
    check(stretched.SMProxy.GetSelectionInput(0) is not None, "the drag made a selection on the Stretched Sheet")
    simple.SetActiveSource(pick)
    app.processEvents()
    buttons = [b for b in main_window.findChildren(QtWidgets.QPushButton)
               if b.text().replace("&", "") == "Copy Active Selection" and b.isVisible()]
    check(len(buttons) == 1, "the Extract Selection panel shows its Copy Active Selection button")
    buttons[0].click()
    app.processEvents()
    accept = main_window.findChild(QtWidgets.QPushButton, "Accept")
    check(accept is not None and accept.isEnabled(), "Apply is enabled after copying the selection")
    accept.click()
    app.processEvents()
    for view in (sheet_view, colon_view, slice_view):
        simple.Render(view)
    app.processEvents()

    sheet_shown = sheet_view.SMProxy.FindRepresentation(stretched.SMProxy, 0)
    check(sheet_shown is not None and servermanager._getPyProxy(sheet_shown).Visibility == 1,
          "the sheet view still shows the Stretched Sheet after Apply")
    data = ft.fetch(mapped)
    P = ft.points(data)
    on_polyp = ft.point_array(data, "FeatureId") == fid
    say("picked %d points, %d of them on polyp %d" % (len(P), on_polyp.sum(), fid))
    check(on_polyp.sum() >= 20 and on_polyp.sum() >= 0.3 * len(P),
          "Map To Colon now has the picked points, most of them the polyp's (%d of %d)" % (on_polyp.sum(), len(P)))
    fitted, radius, _ = ft.fitted_sphere(P[on_polyp])
    off = np.linalg.norm(fitted - centre)
    say("picked polyp %d: fitted centre %s (true %s), %.2f mm off, radius %.2f mm" % (fid, np.round(fitted, 2),
                                                                                     np.round(centre, 2), off, radius))
    check(off < 1.5, "the picked points sit on the phantom's polyp %d in 3-D (%.2f mm from its centre)" % (fid, off))
    near = np.median(np.linalg.norm(P - centre, axis=1))
    check(near < 6.0, "the picked points are around the polyp (median %.2f mm from its centre)" % near)
    def representation(port, view):
        found = view.SMProxy.FindRepresentation(mapped.SMProxy, port)
        return servermanager._getPyProxy(found) if found else None

    shown = representation(0, colon_view)
    check(shown is not None and shown.Visibility == 1, "the 3-D view shows Map To Colon's points")
    b = np.array(shown.GetRepresentedDataInformation().GetBounds()).reshape(3, 2)
    check(np.all(b[:, 0] > centre - 12.0) and np.all(b[:, 1] < centre + 12.0),
          "what the 3-D view draws of them lies within 12 mm of the polyp's centre (bounds %s)" % np.round(b.ravel(), 1))
    slice_shown = representation(1, slice_view)
    check(slice_shown is not None and slice_shown.Visibility == 1, "the slice view shows Map To Colon's slice")
    sb = slice_shown.GetRepresentedDataInformation().GetBounds()
    origin = volume.GetDataInformation().GetBounds()
    slice_data = ft.fetch(mapped, 1)
    k = int(slice_data.GetFieldData().GetArray("SliceIndex").GetValue(0))
    slice_origin = [slice_data.GetFieldData().GetArray("SliceOrigin").GetComponent(0, c) for c in range(3)]
    say("slice k = %d, origin %s, drawn z %.2f .. %.2f mm; polyp centre z %.2f mm" % (k, np.round(slice_origin, 2),
                                                                                     sb[4], sb[5], centre[2]))
    check(sb[4] == sb[5] and abs(sb[4] - centre[2]) <= 2.0,
          "the slice view draws the k plane through the polyp (z %.2f mm, polyp %.2f mm)" % (sb[4], centre[2]))
    check(abs(slice_origin[2] - sb[4]) < 1e-9 and abs(slice_origin[0] - origin[0]) < 1e-9,
          "SliceOrigin is the drawn plane's first voxel")

    # Pictures of the colon and slice views: not blank, with the green picked points in them.
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOImage import vtkPNGReader
    scale, height = slice_view.CameraParallelScale, sb[3] - sb[2]
    check(0.5 * height <= scale < 2.0 * height,
          "the slice view frames the whole slice (parallel scale %.1f mm, slice %.1f mm high)" % (scale, height))
    for name, view in ((READING_VIEW_NAMES[1], colon_view), (READING_VIEW_NAMES[2], slice_view)):
        image = os.path.join(ft.output_dir(), "gui_reading_%s.png" % name.split(": ")[1].replace(" ", "_"))
        view.OrientationAxesVisibility = 0  # its green axis is no picked point
        simple.SaveScreenshot(image, view, ImageResolution=[800, 600])
        reader = vtkPNGReader()
        reader.SetFileName(image)
        reader.Update()
        pixels = vtk_to_numpy(reader.GetOutput().GetPointData().GetScalars())[:, :3].astype(int)
        codes = pixels[:, 0] * 65536 + pixels[:, 1] * 256 + pixels[:, 2]
        colours = len(np.unique(codes))
        background = np.mean(codes == np.bincount(codes).argmax())
        # Green-dominated pixels: the picks, also where the half-transparent lumen covers them.
        green = np.sum(pixels[:, 1] - np.maximum(pixels[:, 0], pixels[:, 2]) > 40)
        say("%s: %d colours, %.0f %% background, %d green pixels (%s)" % (name, colours, 100 * background, green, image))
        check(colours > 50 and background < 0.95 and green > 30, "the %r picture is not blank and shows the picked points in green" % name)
    say("GUI reading test passed")
except SystemExit:
    raise
except BaseException:
    fail(traceback.format_exc())
