#include "FoldRemovalAlgorithm.h"

#include "vtkAlgorithm.h"
#include "vtkCommand.h"
#include "vtkDataObject.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkPointData.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStringArray.h"

#include <algorithm>
#include <sstream>

namespace foldremoval
{
//------------------------------------------------------------------------------
int RequestedPiece(vtkInformation* outInfo)
{
  return outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER())
    ? outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER())
    : 0;
}

//------------------------------------------------------------------------------
int RequestedNumberOfPieces(vtkInformation* outInfo)
{
  return outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES())
    ? outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES())
    : 1;
}

//------------------------------------------------------------------------------
void RequestWholeVolumeOnFirstPiece(
  vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
  const bool firstPiece = RequestedPiece(outputVector->GetInformationObject(0)) == 0;
  if (!inInfo || !inInfo->Has(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()))
  {
    return;
  }
  static const int nothing[6] = { 0, -1, 0, -1, 0, -1 };
  inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(),
    firstPiece ? inInfo->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()) : nothing, 6);
  inInfo->Set(vtkStreamingDemandDrivenPipeline::EXACT_EXTENT(), 1);
  // A producer that makes sub-extents would turn a piece request into a part of the volume.
  if (firstPiece)
  {
    inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER(), 0);
    inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES(), 1);
  }
  else
  {
    inInfo->Remove(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER());
    inInfo->Remove(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES());
  }
}

//------------------------------------------------------------------------------
VolumeScalars ChooseVolumeScalars(
  vtkDataArray* selected, int association, vtkInformation* arrayInfo, vtkImageData* volume)
{
  VolumeScalars scalars;
  scalars.Array = selected;
  scalars.Association = association;
  scalars.Name = arrayInfo && arrayInfo->Has(vtkDataObject::FIELD_NAME())
    ? arrayInfo->Get(vtkDataObject::FIELD_NAME())
    : nullptr;
  if (!scalars.Array && (!scalars.Name || !*scalars.Name))
  {
    scalars.Array = volume->GetPointData()->GetScalars();
    scalars.Association = vtkDataObject::FIELD_ASSOCIATION_POINTS;
    scalars.Name = nullptr;
  }
  return scalars;
}

//------------------------------------------------------------------------------
std::function<bool(double)> CoreProgress(
  vtkAlgorithm* filter, double begin, double end, AbortTest test)
{
  return [filter, begin, end, test](double fraction)
  {
    filter->UpdateProgress(begin + (end - begin) * fraction);
    return test == AbortTest::Flag ? !filter->GetAbortExecute() : !filter->CheckAbort();
  };
}

//------------------------------------------------------------------------------
InnerFilterProgress::InnerFilterProgress(
  vtkAlgorithm* outer, vtkAlgorithm* inner, double begin, double end)
  : Outer(outer)
  , Inner(inner)
  , Begin(begin)
  , End(end)
{
  this->Callback->SetCallback(&InnerFilterProgress::Forward);
  this->Callback->SetClientData(this);
  this->Tag = inner->AddObserver(vtkCommand::ProgressEvent, this->Callback);
}

//------------------------------------------------------------------------------
InnerFilterProgress::~InnerFilterProgress()
{
  this->Inner->RemoveObserver(this->Tag);
}

//------------------------------------------------------------------------------
void InnerFilterProgress::Forward(
  vtkObject* caller, unsigned long, void* clientData, void* callData)
{
  auto* self = static_cast<InnerFilterProgress*>(clientData);
  self->Fraction = std::max(self->Fraction, callData ? *static_cast<double*>(callData) : 0.0);
  self->Outer->UpdateProgress(self->Begin + (self->End - self->Begin) * self->Fraction);
  if (self->Outer->GetAbortExecute())
  {
    static_cast<vtkAlgorithm*>(caller)->SetAbortExecute(1);
  }
}

//------------------------------------------------------------------------------
void AddFieldInteger(vtkFieldData* fieldData, const char* name, int value)
{
  vtkNew<vtkIntArray> array;
  array->SetName(name);
  array->InsertNextValue(value);
  fieldData->AddArray(array);
}

//------------------------------------------------------------------------------
void AddFieldDouble(vtkFieldData* fieldData, const char* name, double value)
{
  vtkNew<vtkDoubleArray> array;
  array->SetName(name);
  array->InsertNextValue(value);
  fieldData->AddArray(array);
}

//------------------------------------------------------------------------------
void AddFieldString(vtkFieldData* fieldData, const char* name, const std::string& value)
{
  vtkNew<vtkStringArray> array;
  array->SetName(name);
  array->InsertNextValue(value);
  fieldData->AddArray(array);
}

//------------------------------------------------------------------------------
bool IsFloatingPointType(int dataType)
{
  return dataType == VTK_FLOAT || dataType == VTK_DOUBLE;
}

//------------------------------------------------------------------------------
bool IsIntegerType(int dataType)
{
  switch (dataType)
  {
    case VTK_BIT:
    case VTK_CHAR:
    case VTK_SIGNED_CHAR:
    case VTK_UNSIGNED_CHAR:
    case VTK_SHORT:
    case VTK_UNSIGNED_SHORT:
    case VTK_INT:
    case VTK_UNSIGNED_INT:
    case VTK_LONG:
    case VTK_UNSIGNED_LONG:
    case VTK_LONG_LONG:
    case VTK_UNSIGNED_LONG_LONG:
    case VTK_ID_TYPE:
      return true;
    default:
      return false;
  }
}

//------------------------------------------------------------------------------
std::string DescribeVector(const double* v)
{
  std::ostringstream text;
  text << "(" << v[0] << ", " << v[1] << ", " << v[2] << ")";
  return text.str();
}
} // namespace foldremoval
