"""Every source and filter of the plugin gives the serial result when ParaView runs on two
processes (`mpiexec -n 2 pvbatch`).

Run once serially (ctest ParallelSerialReference): the pipelines' results are written to
parallel_reference.npz in the test output folder. Run under `mpiexec -n 2 pvbatch` (ctest
ParallelTwoRanks): the same pipelines are built, their distributed results fetched and joined,
and compared with the reference: the same points and cells in the same order, coordinates and
floating-point arrays within 1e-9 of the array's largest magnitude, integer and string arrays
and the tables' numbers equal. Also checked under MPI: the sources hand out real pieces (the
Colon CT Phantom a z-slab per process, the Fold Phantom half of its triangles each, with
global point ids; their centerline and tables only once), the filters that need the whole
surface or volume leave the second process empty, and surfaces read back from a parallel
.pvtp file (one piece per process, with and without global point ids) are measured as the
serial surface.

Both runs use one BLAS thread (ctest sets OPENBLAS_NUM_THREADS=1): the arithmetic is then the
same and every number, the stretch's Newton iteration counts included, comes out identical.
With multithreaded BLAS the summation order differs between the runs (one process per core
under mpiexec), and so may an iteration count and the residuals' last digits."""
import os

import numpy as np

import foldremoval_testing as ft

simple = ft.load_plugin()
from paraview import servermanager
from vtkmodules.util.numpy_support import vtk_to_numpy

RANKS = servermanager.ActiveConnection.GetNumberOfDataPartitions()
REFERENCE = os.path.join(ft.output_dir(), "parallel_reference.npz")
# The Fold Phantom's pieces carry global point ids; a serial run has no such array.
PIECE_IDS = "GlobalPointIds"
WALL_TIME = "Seconds"  # Quasistatic Stretch's log of each attempt's wall time: no two runs share it
RELATIVE_TOLERANCE = 1e-9
CELL_TYPES = ("Verts", "Lines", "Polys", "Strips")
# Small cases: a coarse CT phantom (48 x 48 x 60 voxels, a 4000-point lumen surface), a coarse
# Fold Phantom and four load steps keep every stage to a second or two.
CT_PHANTOM = dict(Preset="Custom", Dimensions=[48, 48, 60], Spacing=[1.4, 1.4, 1.7], LumenRadius=9.0,
                  NumberOfFolds=2, PolypRadius=3.0)
FOLD_PHANTOM = dict(Preset="Paper Fig. 2a", MeshSpacing=1.0)
STRETCH = dict(AutomaticStop=0, NumberOfLoadSteps=4)
SHEET_STRETCH = dict(EndForce=0.005, NumberOfLoadSteps=1, AutomaticStop=0)
CURVATURE_RADIUS = 2.5
EARLIER_TIME = -2.0


# --- Records: the numbers of a data object, as named numpy arrays --------------------------
def array_values(array):
    if array.IsNumeric():
        return vtk_to_numpy(array).copy()
    return np.array([str(array.GetValue(k)) for k in range(array.GetNumberOfValues())])


def record_attributes(prefix, attributes, out):
    for a in range(attributes.GetNumberOfArrays()):
        array = attributes.GetAbstractArray(a)
        if array.GetName() not in (PIECE_IDS, WALL_TIME):
            out[prefix + array.GetName()] = array_values(array)


def record_polydata(name, data, out):
    out[name + "/points"] = ft.points(data).astype(np.float64)
    for cell_type in CELL_TYPES:
        cells = getattr(data, "Get" + cell_type)()
        out["%s/%s/offsets" % (name, cell_type)] = vtk_to_numpy(cells.GetOffsetsArray()).astype(np.int64)
        out["%s/%s/connectivity" % (name, cell_type)] = vtk_to_numpy(cells.GetConnectivityArray()).astype(np.int64)
    record_attributes(name + "/point/", data.GetPointData(), out)
    record_attributes(name + "/cell/", data.GetCellData(), out)
    record_attributes(name + "/field/", data.GetFieldData(), out)


def record_table(name, table, out):
    out[name + "/rows"] = np.array([table.GetNumberOfRows()])
    for c in range(table.GetNumberOfColumns()):
        out[name + "/column/" + table.GetColumnName(c)] = array_values(table.GetColumn(c))


def compare(name, got, reference):
    """Asserts that every array of reference named name/... is in got with the same values."""
    keys = sorted(k for k in reference if k == name or k.startswith(name + "/"))
    got_keys = sorted(k for k in got if k == name or k.startswith(name + "/"))
    ft.check(len(keys) > 0, "%s: the serial reference has it" % name)
    ft.check(got_keys == keys, "%s: the same arrays as in serial (missing %s, extra %s)"
             % (name, sorted(set(keys) - set(got_keys)), sorted(set(got_keys) - set(keys))))
    worst = 0.0
    for key in keys:
        a, b = got[key], reference[key]
        if a.shape != b.shape:
            ft.fail("%s: shape %s, serial %s" % (key, a.shape, b.shape))
        if b.dtype.kind in "fc":
            scale = float(np.nanmax(np.abs(b))) if b.size and np.isfinite(b).any() else 0.0
            difference = float(np.nanmax(np.abs(a - b))) if b.size else 0.0
            same_nan = np.array_equal(np.isnan(a), np.isnan(b))
            if not (same_nan and difference <= RELATIVE_TOLERANCE * scale):
                ft.fail("%s differs from serial by %.3g (largest value %.3g, tolerance %.1e relative)"
                        % (key, difference, scale, RELATIVE_TOLERANCE))
            worst = max(worst, difference / scale if scale > 0 else difference)
        elif not np.array_equal(a, b):
            ft.fail("%s differs from serial (%d of %d values)" % (key, int(np.sum(a != b)), b.size))
    points = reference.get(name + "/points")
    sizes = ("%d points, %d polygons" % (len(points), len(reference[name + "/Polys/offsets"]) - 1)
             if points is not None else "%d arrays" % len(keys))
    ft.check(True, "%s equals the serial result (%s; largest relative difference %.2g)" % (name, sizes, worst))


# --- Fetching distributed results ----------------------------------------------------------
def piece(proxy, rank, port=0):
    return servermanager.Fetch(proxy, rank, idx=port)


def whole_polydata(proxy):
    """The output of a filter that computes on the first process: rank 0's piece, after
    checking that the other processes have none."""
    proxy.UpdatePipeline()
    for rank in range(1, RANKS):
        other = piece(proxy, rank)
        ft.check(other.GetNumberOfPoints() == 0 and other.GetNumberOfCells() == 0,
                 "%s: process %d's output is empty (%d points)" % (proxy.GetXMLLabel(), rank, other.GetNumberOfPoints()))
    return piece(proxy, 0) if RANKS > 1 else ft.fetch(proxy)


def whole_table(proxy, port):
    for rank in range(1, RANKS):
        ft.check(piece(proxy, rank, port).GetNumberOfRows() == 0,
                 "%s: process %d's table output %d is empty" % (proxy.GetXMLLabel(), rank, port))
    return piece(proxy, 0, port) if RANKS > 1 else ft.fetch(proxy, port)


def join_by_global_ids(pieces):
    """The pieces as one record-able surface: points shared by pieces (same global id) once,
    in global-id order; triangles in piece order."""
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkPolyData
    from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray
    ids = np.concatenate([ft.point_array(p, PIECE_IDS) for p in pieces]).astype(np.int64)
    unique, first = np.unique(ids, return_index=True)
    ft.check(np.array_equal(unique, np.arange(len(unique))), "the pieces' global ids are 0..%d" % (len(unique) - 1))
    points = np.concatenate([ft.points(p) for p in pieces])[first]
    joined = vtkPolyData()
    vtk_points = vtkPoints()
    vtk_points.SetData(numpy_to_vtk(points, deep=True))
    joined.SetPoints(vtk_points)
    connectivity, offsets, start = [], [0], 0
    for p in pieces:
        local_ids = ft.point_array(p, PIECE_IDS).astype(np.int64)
        polys = p.GetPolys()
        connectivity.append(local_ids[vtk_to_numpy(polys.GetConnectivityArray())])
        offsets.extend((vtk_to_numpy(polys.GetOffsetsArray())[1:] + start).tolist())
        start += len(connectivity[-1])
    cells = vtkCellArray()
    cells.SetData(numpy_to_vtkIdTypeArray(np.array(offsets, dtype=np.int64), deep=True),
                  numpy_to_vtkIdTypeArray(np.concatenate(connectivity), deep=True))
    joined.SetPolys(cells)
    attributes = pieces[0].GetPointData()
    for a in range(attributes.GetNumberOfArrays()):
        name = attributes.GetArrayName(a)
        values = np.concatenate([ft.point_array(p, name) for p in pieces])[first]
        array = numpy_to_vtk(values, deep=True, array_type=attributes.GetArray(a).GetDataType())
        array.SetName(name)
        joined.GetPointData().AddArray(array)
    return joined


def sorted_by_coordinates(record, name):
    """The record's points, point arrays and triangles in lexicographic order of the
    coordinates, for surfaces whose points a gather without global ids reorders."""
    points = record[name + "/points"]
    order = np.lexsort(points.T[::-1])
    new_index = np.empty(len(order), dtype=np.int64)
    new_index[order] = np.arange(len(order))
    result = {}
    for key, values in record.items():
        if not key.startswith(name + "/"):
            continue
        if key == name + "/points" or key.startswith(name + "/point/"):
            result[key] = values[order]
        elif key == name + "/Polys/connectivity":
            triangles = np.sort(new_index[values].reshape(-1, 3), axis=1)
            result[key] = triangles[np.lexsort(triangles.T[::-1])].ravel()
        else:
            result[key] = values
    return result


# --- The pipelines -------------------------------------------------------------------------
results = {}

# Colon CT Phantom: the volume, its true centerline and feature table.
ct_pieces = simple.ColonCTPhantom(**CT_PHANTOM)
ct_pieces.UpdatePipeline()
if RANKS == 1:
    volume = ft.fetch(ct_pieces, 0)
    results["ct/extent"] = np.array(volume.GetExtent())
    record_attributes("ct/volume/", volume.GetPointData(), results)
else:
    ft.check(os.path.isfile(REFERENCE), "the serial reference %s exists (ctest runs ParallelSerialReference "
             "first; by hand: pvbatch TestParallel.py)" % REFERENCE)
    reference = dict(np.load(REFERENCE, allow_pickle=False))
    whole = reference["ct/extent"]
    dims = whole[1::2] - whole[0::2] + 1
    covered = np.zeros(dims[::-1], dtype=int)
    for rank in range(RANKS):
        image = piece(ct_pieces, rank)
        e = np.array(image.GetExtent())
        ft.check(image.GetNumberOfPoints() > 0 and image.GetNumberOfPoints() < int(np.prod(dims)),
                 "Colon CT Phantom: process %d has part of the volume (extent %s)" % (rank, e.tolist()))
        block = (slice(e[4] - whole[4], e[5] - whole[4] + 1), slice(e[2] - whole[2], e[3] - whole[2] + 1),
                 slice(e[0] - whole[0], e[1] - whole[0] + 1))
        covered[block] += 1
        for name in ("HU", "FeatureId", "FeatureType"):
            serial = reference["ct/volume/" + name].reshape(dims[::-1])[block]
            ft.check(np.array_equal(ft.point_array(image, name).reshape(serial.shape), serial),
                     "Colon CT Phantom: process %d's %s equals the serial volume's voxels" % (rank, name))
    ft.check(covered.min() >= 1, "Colon CT Phantom: the processes' pieces cover the whole volume")
    ft.check(covered.max() <= 2 and (covered == 2).sum() < covered.size / 10,
             "Colon CT Phantom: pieces overlap by one slab of points at most")
record_polydata("ct_centerline", piece(ct_pieces, 0, 1) if RANKS > 1 else ft.fetch(ct_pieces, 1), results)
for rank in range(1, RANKS):
    ft.check(piece(ct_pieces, rank, 1).GetNumberOfPoints() == 0,
             "Colon CT Phantom: the true centerline is on process 0 only")
record_table("ct_features", whole_table(ct_pieces, 2), results)

# Colon Lumen Surface, Colon Centerline and Colon Flatten on the volume.
ct = simple.ColonCTPhantom(**CT_PHANTOM)
lumen = simple.ColonLumenSurface(Input=ct)
centerline = simple.ColonCenterline(Input=ct, Scalars=["POINTS", "HU"])
flatten = simple.ColonFlatten(Input=lumen, Centerline=centerline)
# The stretch of the flattened sheet: its upstream gathers too, inside the stretch's
# RequestInformation (where the time steps are solved for).
sheet_stretch = simple.QuasistaticStretch(Input=flatten, **SHEET_STRETCH)
for name, proxy in (("lumen", lumen), ("centerline", centerline), ("flatten", flatten),
                    ("sheet_stretch", sheet_stretch)):
    record_polydata(name, whole_polydata(proxy), results)

# Fold Phantom, Quasistatic Stretch (two time steps) and Fold Metrics.
fold = simple.FoldPhantom(**FOLD_PHANTOM)
fold.UpdatePipeline()
if RANKS == 1:
    record_polydata("fold", ft.fetch(fold), results)
else:
    pieces = [piece(fold, rank) for rank in range(RANKS)]
    serial_cells = len(reference["fold/Polys/offsets"]) - 1
    for rank, p in enumerate(pieces):
        ft.check(0 < p.GetNumberOfCells() < serial_cells,
                 "Fold Phantom: process %d has part of the triangles (%d of %d)" % (rank, p.GetNumberOfCells(), serial_cells))
    ft.check(sum(p.GetNumberOfCells() for p in pieces) == serial_cells, "Fold Phantom: every triangle in one piece")
    record_polydata("fold", join_by_global_ids(pieces), results)
record_table("fold_features", whole_table(fold, 1), results)

stretch = simple.QuasistaticStretch(Input=fold, **STRETCH)
results["stretch_times"] = np.array(stretch.TimestepValues, dtype=np.float64)
record_polydata("stretch", whole_polydata(stretch), results)
stretch.UpdatePipeline(time=EARLIER_TIME)
record_polydata("stretch_earlier", stretch.GetClientSideObject().GetOutputDataObject(0), results)
stretch.UpdatePipeline(time=0.0)

metrics = simple.FoldMetrics(Input=stretch, Reference=fold, CurvatureRadius=CURVATURE_RADIUS)
record_polydata("metrics", whole_polydata(metrics), results)
record_table("metrics_table", whole_table(metrics, 1), results)
alone = simple.FoldMetrics(Input=fold, CurvatureRadius=CURVATURE_RADIUS)
record_polydata("metrics_alone", whole_polydata(alone), results)
record_table("metrics_alone_table", whole_table(alone, 1), results)

if RANKS == 1:
    np.savez_compressed(REFERENCE, **results)
    print("serial reference written to %s (%d arrays)" % (REFERENCE, len(results)))
    raise SystemExit(0)

# --- Two processes: compare ----------------------------------------------------------------
for name in ("ct_centerline", "ct_features", "lumen", "centerline", "flatten", "sheet_stretch", "fold", "fold_features",
             "stretch_times", "stretch", "stretch_earlier", "metrics", "metrics_table", "metrics_alone",
             "metrics_alone_table"):
    compare(name, results, reference)

# A surface read back from a parallel .pvtp file: one piece per process, with global ids (the
# Fold Phantom's) and without them (points then shared by coordinates, so reordered).
path = os.path.join(ft.output_dir(), "parallel_fold_phantom.pvtp")
simple.SaveData(path, proxy=fold, DataMode="Binary")
reader = simple.OpenDataFile(path)
reader.UpdatePipeline()
for rank in range(RANKS):
    ft.check(piece(reader, rank).GetNumberOfCells() > 0, "the .pvtp reader gives process %d a piece" % rank)
ft.check(piece(reader, 1).GetPointData().GetGlobalIds() is not None, "the .pvtp pieces have global point ids")
read_metrics = simple.FoldMetrics(Input=reader, CurvatureRadius=CURVATURE_RADIUS)
read = {}
record_polydata("metrics_alone", whole_polydata(read_metrics), read)
record_table("metrics_alone_table", whole_table(read_metrics, 1), read)
compare("metrics_alone", read, reference)
compare("metrics_alone_table", read, reference)

no_ids = simple.PassArrays(Input=reader, PointDataArrays=["FeatureId", "FeatureType", "Normals"])
no_ids_piece = piece(no_ids, 1)
ft.check(no_ids_piece.GetPointData().GetGlobalIds() is None and no_ids_piece.GetPointData().GetArray(PIECE_IDS) is None,
         "Pass Arrays removed the global point ids")
no_ids_metrics = simple.FoldMetrics(Input=no_ids, CurvatureRadius=CURVATURE_RADIUS)
read = {}
record_polydata("metrics_alone", whole_polydata(no_ids_metrics), read)
record_table("metrics_alone_table", whole_table(no_ids_metrics, 1), read)
ft.check(len(read["metrics_alone/points"]) == len(reference["metrics_alone/points"]),
         "without global ids the pieces' shared points are merged (%d points)" % len(read["metrics_alone/points"]))
compare("metrics_alone", sorted_by_coordinates(read, "metrics_alone"), sorted_by_coordinates(reference, "metrics_alone"))
compare("metrics_alone_table", read, reference)
