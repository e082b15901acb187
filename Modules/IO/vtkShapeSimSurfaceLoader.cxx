#include "vtkShapeSimSurfaceLoader.h"

#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimMeshReader.h"
#include "vtkShapeSimSurfaceValidator.h"

#include "vtkErrorCode.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkPolyData.h"

vtkStandardNewMacro(vtkShapeSimSurfaceLoader);

vtkShapeSimSurfaceLoader::vtkShapeSimSurfaceLoader()
{
  // Failures come back as one line through GetErrorMessage(); an observer keeps
  // VTK's multi-line copy of it off the terminal.
  this->Observer->ObserveErrorsOf(this->Reader);
  this->Observer->ObserveErrorsOf(this->Validator);
  this->SetNumberOfInputPorts(0);
}

vtkShapeSimSurfaceLoader::~vtkShapeSimSurfaceLoader()
{
  this->SetFileName(nullptr);
}

vtkSmartPointer<vtkPolyData> vtkShapeSimSurfaceLoader::Load(const std::string& path)
{
  auto surface = vtkSmartPointer<vtkPolyData>::New();
  unsigned long errorCode = vtkErrorCode::NoError;
  return this->Run(path, surface, errorCode) ? surface : nullptr;
}

int vtkShapeSimSurfaceLoader::RequestData(vtkInformation*,
  vtkInformationVector**,
  vtkInformationVector* outputVector)
{
  vtkPolyData* output = vtkPolyData::GetData(outputVector);
  this->SetErrorCode(vtkErrorCode::NoError);
  if (!this->FileName || !*this->FileName)
  {
    this->ErrorMessage = "no FileName set";
    this->Defect = this->ErrorMessage;
    vtkErrorMacro(<< this->ErrorMessage);
    this->SetErrorCode(vtkErrorCode::NoFileNameError);
    return 0;
  }
  unsigned long errorCode = vtkErrorCode::NoError;
  if (!this->Run(this->FileName, output, errorCode))
  {
    output->Initialize();
    vtkErrorMacro(<< this->ErrorMessage);
    this->SetErrorCode(errorCode);
    return 0;
  }
  return 1;
}

bool vtkShapeSimSurfaceLoader::Run(const std::string& path,
  vtkPolyData* surface,
  unsigned long& errorCode)
{
  errorCode = vtkErrorCode::NoError;
  this->ErrorMessage.clear();
  this->Defect.clear();
  this->Observer->Clear();
  this->Reader->SetFileName(path.c_str());
  this->Reader->Update();
  if (this->Reader->GetErrorCode() != vtkErrorCode::NoError)
  {
    this->Defect = this->Reader->GetDefect();
    this->ErrorMessage = this->Reader->GetErrorMessage();
    errorCode = this->Reader->GetErrorCode();
    return false;
  }
  this->Validator->SetInputConnection(this->Reader->GetOutputPort());
  this->Validator->Update();
  if (this->Validator->GetErrorCode() != vtkErrorCode::NoError)
  {
    this->Defect = this->Validator->GetErrorMessage();
    this->ErrorMessage = path + ": " + this->Defect;
    errorCode = this->Validator->GetErrorCode();
    return false;
  }
  surface->ShallowCopy(this->Validator->GetOutput());
  return true;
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
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "ErrorMessage: " << this->ErrorMessage << "\n";
}
