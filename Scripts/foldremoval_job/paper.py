"""The paper's Fold Phantom experiments (section 3, Fig. 2), shared by reproduce_paper.py and
the Quasistatic Stretch test: the changes the paper reports, the presets' feature ids and
fold crest, the curvature along that crest, and the partial-fold study sheet."""
import numpy as np

# Paper section 3: percent changes (negative = reduction).
PAPER = {
    "Paper Fig. 2a": {"fold height": -70.0, "fold curvature": -86.1, "fold polyp width": +16.0,
                      "fold polyp curvature": -20.2, "flat polyp width": 0.0},
    "Paper Fig. 2d": {"fold height": -70.3, "fold curvature": -73.5, "fold polyp width": 0.0,
                      "flat polyp width": 0.0},
    "CT": {"fold height": -54.4, "fold curvature": -36.3, "polyp width": +10.0, "polyp curvature": -10.0},
}
# The Fold Phantom presets' feature ids: the fold, the polyp on the flat wall, the polyp on the
# fold (its crest in Fig. 2a, its flank in Fig. 2d).
FOLD, FLAT_POLYP, FOLD_POLYP = 1, 2, 3
CREST_X = 50.0  # the presets' fold crest (x0 40 mm + w/2)
FOLD_POLYP_CENTER = {"Paper Fig. 2a": (50.0, 20.0), "Paper Fig. 2d": (45.0, 20.0)}


def partial_fold_study_sheet(polyp_x):
    """Fold Phantom properties of issue 17's study sheet (beyond the paper): 120 x 60 mm at 1 mm,
    a paper-sized fold (x0 50, w 20, h 5 mm) over the middle third of the width, a polyp
    (r 4 mm) on the flat wall at (20, 30) and one on the fold at (polyp_x, 30): 55 its side,
    60 its crest. Feature ids as the presets'."""
    return dict(Preset="Custom", SheetLength=120, SheetWidth=60, MeshSpacing=1.0,
                Folds=[50, 20, 5, 1.0 / 3.0, -1], Polyps=[20, 30, 4, polyp_x, 30, 4])


def crest_line_curvature(surface, rest, preset, spacing):
    """Largest MaxPrincipalCurvature of surface on the fold's crest line (the rest points within
    one mesh spacing of the crest), away from the polyp on the fold (7 mm from its centre) and
    from the sheet's sides (3 mm): the paper's crest curvature. Fold Metrics' feature-wide
    maximum excludes only the points within the curvature radius of the polyp, the wall and the
    border, and after stretching the membrane still bends around the rigid polyp on the crest
    some millimetres beyond its rim; so the crest curvature is read off the crest line."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    p = vtk_to_numpy(rest.GetPoints().GetData())
    cx, cy = FOLD_POLYP_CENTER[preset]
    feature_id = vtk_to_numpy(rest.GetPointData().GetArray("FeatureId"))
    crest = ((feature_id == FOLD) & (np.abs(p[:, 0] - CREST_X) <= spacing)
             & (np.hypot(p[:, 0] - cx, p[:, 1] - cy) > 7.0) & (p[:, 1] > 3.0) & (p[:, 1] < 37.0))
    return vtk_to_numpy(surface.GetPointData().GetArray("MaxPrincipalCurvature"))[crest].max()
