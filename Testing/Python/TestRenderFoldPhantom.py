"""Rendering test: the "Paper Fig. 2a" Fold Phantom coloured by FeatureType, from a fixed
camera, compared with a committed baseline image."""
import os

import foldremoval_testing as ft

simple = ft.load_plugin()
phantom = simple.FoldPhantom(Preset="Paper Fig. 2a")
view = simple.CreateRenderView(ViewSize=[600, 400])
view.OrientationAxesVisibility = 0
view.Background = [1.0, 1.0, 1.0]
try:
    view.UseColorPaletteForBackground = 0
except AttributeError:
    pass
display = simple.Show(phantom, view)
simple.ColorBy(display, ("POINTS", "FeatureType"))
lut = simple.GetColorTransferFunction("FeatureType")
lut.ApplyPreset("Cool to Warm", True)
lut.RescaleTransferFunction(0.0, 2.0)
# paraview.simple resets the camera on a view's first render: render once, then place it.
simple.Render(view)
view.CameraPosition = [-14.0, -52.0, 60.0]
view.CameraFocalPoint = [40.0, 20.0, 1.0]
view.CameraViewUp = [0.0, 0.0, 1.0]
view.CameraViewAngle = 30.0
simple.Render(view)
image = os.path.join(ft.output_dir(), "FoldPhantomFig2a.png")
simple.SaveScreenshot(image, view, ImageResolution=[600, 400])
ft.compare_with_baseline(image, "FoldPhantomFig2a.png")
