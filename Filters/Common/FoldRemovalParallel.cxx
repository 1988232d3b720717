#include "FoldRemovalParallel.h"

#include "vtkAlgorithm.h"
#include "vtkAppendPolyData.h"
#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkExecutive.h"
#include "vtkFieldData.h"
#include "vtkIdList.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMultiProcessController.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include <algorithm>
#include <array>
#include <map>
#include <utility>
#include <vector>

namespace foldremoval
{
namespace
{
bool HasData(vtkPolyData* data)
{
  return data && (data->GetNumberOfPoints() > 0 || data->GetNumberOfCells() > 0);
}

/// A copy of `cells` with every point id replaced by newId[id].
vtkSmartPointer<vtkCellArray> Renumbered(vtkCellArray* cells, const std::vector<vtkIdType>& newId)
{
  auto renumbered = vtkSmartPointer<vtkCellArray>::New();
  renumbered->AllocateExact(cells->GetNumberOfCells(), cells->GetNumberOfConnectivityIds());
  std::vector<vtkIdType> ids;
  auto cell = vtk::TakeSmartPointer(cells->NewIterator());
  for (cell->GoToFirstCell(); !cell->IsDoneWithTraversal(); cell->GoToNextCell())
  {
    vtkIdType size;
    const vtkIdType* points;
    cell->GetCurrentCell(size, points);
    ids.resize(static_cast<std::size_t>(size));
    for (vtkIdType k = 0; k < size; ++k)
    {
      ids[k] = newId[points[k]];
    }
    renumbered->InsertNextCell(size, ids.data());
  }
  return renumbered;
}

/// The pieces appended in order, a point that several pieces share kept once. With global
/// point ids on every piece, points are shared by id and ordered by it (which restores a
/// split mesh exactly); otherwise shared by identical coordinates and kept at their first
/// occurrence (points that coincide within one piece stay apart, as in a serial run).
vtkSmartPointer<vtkPolyData> Join(const std::vector<vtkPolyData*>& pieces)
{
  vtkNew<vtkAppendPolyData> append;
  for (vtkPolyData* piece : pieces)
  {
    append->AddInputData(piece);
  }
  append->Update();
  vtkPolyData* appended = append->GetOutput();

  const vtkIdType n = appended->GetNumberOfPoints();
  std::vector<vtkIdType> newId(static_cast<std::size_t>(n));
  vtkNew<vtkIdList> kept;
  const bool haveGlobalIds = std::all_of(pieces.begin(), pieces.end(),
    [](vtkPolyData* piece) { return piece->GetPointData()->GetGlobalIds() != nullptr; });
  vtkDataArray* globalIds = appended->GetPointData()->GetGlobalIds();
  if (haveGlobalIds && globalIds)
  {
    std::map<vtkIdType, vtkIdType> point; // global id -> first point with it, then its new id
    for (vtkIdType v = 0; v < n; ++v)
    {
      point.emplace(static_cast<vtkIdType>(globalIds->GetComponent(v, 0)), v);
    }
    for (auto& entry : point)
    {
      kept->InsertNextId(entry.second);
      entry.second = kept->GetNumberOfIds() - 1;
    }
    for (vtkIdType v = 0; v < n; ++v)
    {
      newId[v] = point[static_cast<vtkIdType>(globalIds->GetComponent(v, 0))];
    }
  }
  else
  {
    // vtkAppendPolyData puts each piece's points after the previous piece's.
    std::map<std::array<double, 3>, std::pair<vtkIdType, std::size_t>>
      firstAt; // -> (new id, piece)
    vtkIdType next = 0;
    for (std::size_t p = 0; p < pieces.size(); ++p)
    {
      const vtkIdType end = next + pieces[p]->GetNumberOfPoints();
      for (vtkIdType v = next; v < end; ++v)
      {
        std::array<double, 3> x;
        appended->GetPoint(v, x.data());
        const auto found = firstAt.find(x);
        if (found != firstAt.end() && found->second.second != p)
        {
          newId[v] = found->second.first;
          continue;
        }
        newId[v] = kept->GetNumberOfIds();
        if (found == firstAt.end())
        {
          firstAt.emplace(x, std::make_pair(newId[v], p));
        }
        kept->InsertNextId(v);
      }
      next = end;
    }
  }

  auto whole = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPoints> points;
  points->SetDataType(appended->GetPoints()->GetDataType());
  appended->GetPoints()->GetPoints(kept, points);
  whole->SetPoints(points);
  whole->GetPointData()->CopyAllocate(appended->GetPointData(), kept->GetNumberOfIds());
  for (vtkIdType k = 0; k < kept->GetNumberOfIds(); ++k)
  {
    whole->GetPointData()->CopyData(appended->GetPointData(), kept->GetId(k), k);
  }
  whole->SetVerts(Renumbered(appended->GetVerts(), newId));
  whole->SetLines(Renumbered(appended->GetLines(), newId));
  whole->SetPolys(Renumbered(appended->GetPolys(), newId));
  whole->SetStrips(Renumbered(appended->GetStrips(), newId));
  whole->GetCellData()->ShallowCopy(appended->GetCellData());
  whole->GetFieldData()->ShallowCopy(pieces.front()->GetFieldData());
  return whole;
}
} // namespace

vtkMultiProcessController* ParallelController()
{
  vtkMultiProcessController* controller = vtkMultiProcessController::GetGlobalController();
  return controller && controller->GetNumberOfProcesses() > 1 ? controller : nullptr;
}

bool IsFirstProcess()
{
  vtkMultiProcessController* controller = ParallelController();
  return !controller || controller->GetLocalProcessId() == 0;
}

vtkSmartPointer<vtkPolyData> GatherPolyDataOnFirstProcess(vtkPolyData* piece)
{
  vtkMultiProcessController* controller = ParallelController();
  if (!controller || !piece)
  {
    return piece;
  }
  vtkSmartPointer<vtkPolyData> local = piece;
  if (piece->GetCellData()->GetGhostArray())
  {
    local = vtkSmartPointer<vtkPolyData>::New();
    local->DeepCopy(piece);
    local->RemoveGhostCells();
  }
  std::vector<vtkSmartPointer<vtkDataObject>> received;
  controller->Gather(local, received, 0);
  if (controller->GetLocalProcessId() != 0)
  {
    return nullptr;
  }
  std::vector<vtkPolyData*> pieces;
  for (std::size_t p = 0; p < received.size(); ++p)
  {
    vtkPolyData* data = p == 0 ? local.Get() : vtkPolyData::SafeDownCast(received[p]);
    if (HasData(data))
    {
      pieces.push_back(data);
    }
  }
  if (pieces.empty())
  {
    return local;
  }
  if (pieces.size() == 1)
  {
    return pieces.front();
  }
  return Join(pieces);
}

void UpdateLocalPiece(vtkAlgorithm* producer, int port)
{
  vtkMultiProcessController* controller = ParallelController();
  vtkStreamingDemandDrivenPipeline* executive =
    vtkStreamingDemandDrivenPipeline::SafeDownCast(producer->GetExecutive());
  if (!controller || !executive)
  {
    producer->Update(port);
    return;
  }
  vtkNew<vtkInformationVector> requests;
  requests->SetNumberOfInformationObjects(producer->GetNumberOfOutputPorts());
  vtkInformation* request = requests->GetInformationObject(port);
  request->Set(
    vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER(), controller->GetLocalProcessId());
  request->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES(),
    controller->GetNumberOfProcesses());
  request->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_GHOST_LEVELS(), 0);
  executive->Update(port, requests);
}

int BroadcastFromFirstProcess(int value)
{
  if (vtkMultiProcessController* controller = ParallelController())
  {
    controller->Broadcast(&value, 1, 0);
  }
  return value;
}
} // namespace foldremoval
