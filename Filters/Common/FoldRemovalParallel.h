/**
 * @file FoldRemovalParallel.h
 * @brief How the plugin's filters behave when ParaView runs on several processes
 * (`mpiexec -n N pvbatch`, a parallel `pvserver`). Private to the Filters module.
 *
 * ParaView asks every process for its piece (piece = process id). The filters that need the
 * whole surface (Colon Flatten, Quasistatic Stretch, Fold Metrics) gather the pieces on the
 * first process, compute there once and leave the other processes' outputs empty; ParaView
 * shows, fetches and saves such a result like any other distributed data. Every function
 * here that communicates is collective: all processes must call it, in the same order, which
 * the symmetric pipeline updates of pvbatch and pvserver guarantee.
 */
#ifndef FoldRemovalParallel_h
#define FoldRemovalParallel_h

#include "vtkSmartPointer.h"

class vtkAlgorithm;
class vtkMultiProcessController;
class vtkPolyData;

namespace foldremoval
{
/// The global controller when the run has more than one process; null otherwise (serial,
/// the GUI's built-in server, a one-process pvserver).
vtkMultiProcessController* ParallelController();

/// Whether this process computes whole results: the first of a parallel run, or the only one.
bool IsFirstProcess();

/**
 * Collective. Every process passes its piece; the first process gets the whole surface: the
 * non-empty pieces in process order with ghost cells removed, a point that several pieces
 * share (identical coordinates) kept once, at its first occurrence, with its point data;
 * cells, cell data and the first piece's field data as they are. When only one piece has
 * data, that piece itself. The other processes get null. Null in (an unconnected optional
 * input: the same on every process) gives null; without a parallel controller the piece
 * itself is returned.
 */
vtkSmartPointer<vtkPolyData> GatherPolyDataOnFirstProcess(vtkPolyData* piece);

/**
 * Updates output `port` of `producer` for this process's piece (piece = process id of
 * ParallelController(), no ghost levels), or simply updates it in a serial run: for filters
 * that need their input's data already in RequestInformation. Collective when the producer's
 * pipeline is.
 */
void UpdateLocalPiece(vtkAlgorithm* producer, int port);

/**
 * Collective: the value of process 0 on every process (the value itself in a serial run).
 */
int BroadcastFromFirstProcess(int value);
} // namespace foldremoval

#endif
