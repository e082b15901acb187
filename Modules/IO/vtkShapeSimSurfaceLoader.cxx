#include "vtkShapeSimSurfaceLoader.h"

#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimMeshReader.h"
#include "vtkShapeSimSurfaceValidator.h"

#include "vtkErrorCode.h"
#include "vtkObjectFactory.h"
#include "vtkPolyData.h"

vtkStandardNewMacro(vtkShapeSimSurfaceLoader);

vtkShapeSimSurfaceLoader::vtkShapeSimSurfaceLoader()
{
  // Failures come back as one line through GetErrorMessage(); an observer keeps
  // VTK's multi-line copy of it off the terminal.
  this->Observer->ObserveErrorsOf(this->Reader);
  this->Observer->ObserveErrorsOf(this->Validator);
}

vtkShapeSimSurfaceLoader::~vtkShapeSimSurfaceLoader() = default;

vtkSmartPointer<vtkPolyData> vtkShapeSimSurfaceLoader::Load(const std::string& path)
{
  this->ErrorMessage.clear();
  this->Defect.clear();
  this->Observer->Clear();
  this->Reader->SetFileName(path.c_str());
  this->Reader->Update();
  if (this->Reader->GetErrorCode() != vtkErrorCode::NoError)
  {
    this->Defect = this->Reader->GetDefect();
    this->ErrorMessage = this->Reader->GetErrorMessage();
    return nullptr;
  }
  this->Validator->SetInputConnection(this->Reader->GetOutputPort());
  this->Validator->Update();
  if (this->Validator->GetErrorCode() != vtkErrorCode::NoError)
  {
    this->Defect = this->Validator->GetErrorMessage();
    this->ErrorMessage = path + ": " + this->Defect;
    return nullptr;
  }
  auto surface = vtkSmartPointer<vtkPolyData>::New();
  surface->ShallowCopy(this->Validator->GetOutput());
  return surface;
}

const vtkShapeSimSurfaceReport& vtkShapeSimSurfaceLoader::GetReport() const
{
  return this->Validator->GetReport();
}

const std::string& vtkShapeSimSurfaceLoader::GetFormat() const
{
  return this->Reader->GetFormat();
}

void vtkShapeSimSurfaceLoader::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "ErrorMessage: " << this->ErrorMessage << "\n";
}
