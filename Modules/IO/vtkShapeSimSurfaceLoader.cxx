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
  // The inner filters' errors become this loader's one error (Fail); the
  // observer keeps VTK's multi-line copies of them off the terminal.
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
  return this->Run(path, surface) ? surface : nullptr;
}

int vtkShapeSimSurfaceLoader::RequestData(vtkInformation*,
  vtkInformationVector**,
  vtkInformationVector* outputVector)
{
  vtkPolyData* output = vtkPolyData::GetData(outputVector);
  if (!this->FileName || !*this->FileName)
  {
    vtkErrorMacro("no FileName set");
    this->SetErrorCode(vtkErrorCode::NoFileNameError);
    return 0;
  }
  if (!this->Run(this->FileName, output))
  {
    output->Initialize();
    return 0;
  }
  return 1;
}

bool vtkShapeSimSurfaceLoader::Run(const std::string& path, vtkPolyData* surface)
{
  this->SetErrorCode(vtkErrorCode::NoError);
  this->Observer->Clear();
  // The inner filter's message and code are the loader's.
  auto fail = [this](vtkAlgorithm* stage)
  {
    vtkErrorMacro(<< this->Observer->GetFirstError());
    this->SetErrorCode(stage->GetErrorCode());
    return false;
  };
  this->Reader->SetFileName(path.c_str());
  this->Reader->Update();
  if (this->Reader->GetErrorCode() != vtkErrorCode::NoError)
  {
    return fail(this->Reader);
  }
  this->Validator->SetInputConnection(this->Reader->GetOutputPort());
  this->Validator->Update();
  if (this->Validator->GetErrorCode() != vtkErrorCode::NoError)
  {
    return fail(this->Validator);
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
}
