"""GUI test: the real `paraview` executable (under Xvfb) loads the plugin, shows every source
and filter under one "Fold Removal" menu category, and each can be applied from the menu.

Run as:  paraview --dr --script=TestGUI.py --exit   (ctest does this under xvfb-run).
The script drives the Qt widgets through PyQt5 (same Qt libraries as ParaView's own).
"""
import os
import sys
import traceback

# In the GUI, print() goes to ParaView's Python shell; report on the process's real stdout.
report = sys.__stdout__


def say(text):
    report.write(text + "\n")
    report.flush()


def fail(text):
    say("FOLDREMOVAL TEST FAILED: " + text)
    os._exit(1)


try:
    from PyQt5 import QtWidgets
    from paraview import simple

    import foldremoval_testing as ft

    ft.load_plugin()
    app = QtWidgets.QApplication.instance()
    mains = [w for w in app.topLevelWidgets() if isinstance(w, QtWidgets.QMainWindow)]
    if not mains:
        fail("no ParaView main window")
    main_window = mains[0]

    def submenu(menu_object_name, category):
        menu = main_window.findChild(QtWidgets.QMenu, menu_object_name)
        if menu is None:
            fail("menu %s not found" % menu_object_name)
        for action in menu.actions():
            if action.menu() is not None and action.text().replace("&", "") == category:
                return action.menu()
        fail("no '%s' category in the %s menu" % (category, menu_object_name))

    def apply_properties():
        accept = main_window.findChild(QtWidgets.QPushButton, "Accept")
        if accept is None:
            fail("Apply button of the Properties panel not found")
        if not accept.isEnabled():
            fail("Apply button is disabled after creating a proxy")
        accept.click()
        app.processEvents()

    category = "Fold Removal"
    sources_menu = submenu("menuSources", category)
    labels = {a.text().replace("&", ""): a for a in sources_menu.actions() if a.text()}
    say("Sources > %s: %s" % (category, ", ".join(sorted(labels))))
    for label in ft.PROXY_LABELS["sources"]:
        if label not in labels:
            fail("source '%s' missing from Sources > %s" % (label, category))
        labels[label].trigger()
        app.processEvents()
        apply_properties()
        source = simple.GetActiveSource()
        if source is None or source.GetXMLLabel() != label:
            fail("triggering '%s' did not make it the active source" % label)
        info = source.GetDataInformation()
        if info.GetNumberOfPoints() <= 0:
            fail("'%s' produced no points after Apply" % label)
        say("ok:   '%s' applied from the menu: %d points, %d cells"
            % (label, info.GetNumberOfPoints(), info.GetNumberOfCells()))

    # How to feed each filter from the menu: the labels of the proxies for its input ports,
    # the first one selected in the Pipeline Browser before the menu action is triggered; the
    # other ports are set on the new proxy (property name: label) before Apply.
    recipes = {
        "Colon Lumen Surface": [("Input", "Colon CT Phantom")],
        "Colon Centerline": [("Input", "Colon CT Phantom")],
        "Colon Flatten": [("Input", "Colon Lumen Surface"), ("Centerline", "Colon Centerline")],
        "Quasistatic Stretch": [("Input", "Fold Phantom")],
        "Fold Metrics": [("Input", "Fold Phantom")],
        "Sheet Distortion": [("Input", "Colon Flatten")],
        "Wall Intensity": [("Input", "Colon Flatten"), ("Volume", "Colon CT Phantom")],
        "Map To Colon": [("Input", "Colon Flatten"), ("Volume", "Colon CT Phantom")],
    }
    created = {proxy.GetXMLLabel(): proxy for proxy in simple.GetSources().values()}

    def accept_input_dialog():
        # Filters with several input ports open a modal "Select Input" dialog: accept it.
        dialog = app.activeModalWidget()
        if dialog is not None:
            say("accepting dialog '%s'" % dialog.windowTitle())
            dialog.accept()

    filters = ft.PROXY_LABELS.get("filters", [])
    if filters:
        from PyQt5 import QtCore
        filters_menu = submenu("menuFilters", category)
        flabels = {a.text().replace("&", ""): a for a in filters_menu.actions() if a.text()}
        say("Filters > %s: %s" % (category, ", ".join(sorted(flabels))))
        # Apply in pipeline order, so that each filter's inputs exist.
        for label in [f for f in recipes if f in filters] + [f for f in filters if f not in recipes]:
            if label not in flabels:
                fail("filter '%s' missing from Filters > %s" % (label, category))
            if label not in recipes:
                fail("TestGUI.py has no input recipe for filter '%s'" % label)
            ports = recipes[label]
            primary = created.get(ports[0][1])
            if primary is None:
                fail("no '%s' to feed '%s'" % (ports[0][1], label))
            simple.SetActiveSource(primary)
            app.processEvents()
            QtCore.QTimer.singleShot(1500, accept_input_dialog)
            flabels[label].trigger()
            app.processEvents()
            new = simple.GetActiveSource()
            if new is None or new.GetXMLLabel() != label:
                fail("triggering '%s' did not create it" % label)
            for port, source_label in ports[1:]:
                setattr(new, port, created[source_label])
            apply_properties()
            info = new.GetDataInformation()
            if info.GetNumberOfPoints() <= 0:
                fail("'%s' produced no points after Apply" % label)
            created[label] = new
            say("ok:   '%s' applied from the menu: %d points, %d cells"
                % (label, info.GetNumberOfPoints(), info.GetNumberOfCells()))

    # The unfolding as the user sees it: the stretch's load steps are the animation's time
    # steps; the first frame is the rest state, the last the stopped stretch, and the view
    # of the last frame matches the baseline picture.
    stretch = created["Quasistatic Stretch"]
    phantom = created["Fold Phantom"]
    scene = simple.GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    steps = list(simple.GetTimeKeeper().TimestepValues)
    if len(steps) < 3 or steps[-1] != 0.0:
        fail("the animation does not have the stretch's load steps as time steps (%s)" % steps)
    view = simple.GetActiveViewOrCreate("RenderView")
    for proxy in simple.GetSources().values():
        simple.Hide(proxy, view)
    display = simple.Show(stretch, view)
    simple.ColorBy(display, ("POINTS", "FeatureType"))
    display.LookupTable = simple.GetColorTransferFunction("FeatureType")
    display.LookupTable.ApplyPreset("Rainbow Uniform", True)
    display.LookupTable.RescaleTransferFunction(0.0, 2.0)

    def shown_length(time_value):
        # What the view draws at this animation time (its representation updates on render).
        scene.AnimationTime = time_value
        app.processEvents()
        simple.Render(view)
        if abs(view.ViewTime - time_value) > 1e-12:
            fail("the view's time %g does not follow the animation time %g" % (view.ViewTime, time_value))
        bounds = display.GetRepresentedDataInformation().GetBounds()
        return bounds[1] - bounds[0]

    rest = phantom.GetDataInformation().GetBounds()
    rest_length = rest[1] - rest[0]
    first, last = shown_length(steps[0]), shown_length(steps[-1])
    if abs(first - rest_length) > 1e-9 * rest_length:
        fail("the first frame is not the rest state (length %.6f mm, phantom %.6f mm)" % (first, rest_length))
    if last < 1.003 * rest_length:  # the fold grows flat in place; the end pull adds 0.5 %
        fail("the last frame is not stretched (length %.3f mm, phantom %.3f mm)" % (last, rest_length))
    say("ok:   %d animation frames; the last is %.1f %% longer than the first" % (len(steps), 100 * (last / first - 1)))
    view.OrientationAxesVisibility = 0
    view.CameraPosition = [-30.0, -70.0, 70.0]
    view.CameraFocalPoint = [45.0, 20.0, 0.0]
    view.CameraViewUp = [0.0, 0.0, 1.0]
    view.ResetCamera()
    simple.Render(view)
    image = os.path.join(ft.output_dir(), "gui_stretched_fold_phantom.png")
    simple.SaveScreenshot(image, view, ImageResolution=[800, 500])
    ft.compare_with_baseline(image, "GUIStretchedFoldPhantom.png")
    say("ok:   the GUI's view of the stretched Fold Phantom matches the baseline")
    say("GUI test passed")
except SystemExit:
    raise
except BaseException:
    fail(traceback.format_exc())
