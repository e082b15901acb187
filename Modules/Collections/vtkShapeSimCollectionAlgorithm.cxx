#include "vtkShapeSimCollectionAlgorithm.h"

#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMultiProcessController.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkShapeSimDescriptorMatcher.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include <algorithm>

vtkCxxSetObjectMacro(vtkShapeSimCollectionAlgorithm, Matcher, vtkShapeSimDescriptorMatcher);
vtkCxxSetObjectMacro(vtkShapeSimCollectionAlgorithm, Controller, vtkMultiProcessController);

vtkShapeSimCollectionAlgorithm::vtkShapeSimCollectionAlgorithm()
{
  vtkNew<vtkShapeSimDescriptorMatcher> matcher;
  this->SetMatcher(matcher);
}

vtkShapeSimCollectionAlgorithm::~vtkShapeSimCollectionAlgorithm()
{
  this->SetMatcher(nullptr);
  this->SetController(nullptr);
}

vtkMTimeType vtkShapeSimCollectionAlgorithm::GetMTime()
{
  vtkMTimeType time = this->Superclass::GetMTime();
  return this->Matcher ? std::max(time, this->Matcher->GetMTime()) : time;
}

int vtkShapeSimCollectionAlgorithm::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
  return 1;
}

int vtkShapeSimCollectionAlgorithm::RequestUpdateExtent(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector*)
{
  for (int i = 0; i < inputVector[0]->GetNumberOfInformationObjects(); ++i)
  {
    vtkInformation* info = inputVector[0]->GetInformationObject(i);
    if (info->Has(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()))
    {
      info->Set(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(),
        info->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()),
        6);
    }
  }
  return 1;
}

int vtkShapeSimCollectionAlgorithm::GetLocalProcess() const
{
  return this->Controller ? this->Controller->GetLocalProcessId() : 0;
}

int vtkShapeSimCollectionAlgorithm::GetNumberOfProcesses() const
{
  return this->Controller ? std::max(1, this->Controller->GetNumberOfProcesses()) : 1;
}

int vtkShapeSimCollectionAlgorithm::Fail(const std::string& message)
{
  vtkErrorMacro(<< message);
  this->SetErrorCode(vtkShapeSimErrorCode::BadInput);
  return 0;
}

void vtkShapeSimCollectionAlgorithm::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Matcher: " << this->Matcher << "\n";
  os << indent << "Controller: " << this->Controller << "\n";
}
