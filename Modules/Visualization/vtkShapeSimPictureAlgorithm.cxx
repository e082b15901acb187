#include "vtkShapeSimPictureAlgorithm.h"

#include "vtkAutoInit.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkRenderWindow.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimRenderWindowFactory.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkWindowToImageFilter.h"

// Pictures need the OpenGL renderers and FreeType text whoever links us.
VTK_MODULE_INIT(vtkRenderingFreeType);
VTK_MODULE_INIT(vtkRenderingOpenGL2);

vtkShapeSimPictureAlgorithm::vtkShapeSimPictureAlgorithm()
{
  this->SetNumberOfInputPorts(1);
}

vtkShapeSimPictureAlgorithm::~vtkShapeSimPictureAlgorithm()
{
  this->SetRenderBackend(nullptr);
}

int vtkShapeSimPictureAlgorithm::RequestInformation(vtkInformation*,
  vtkInformationVector**,
  vtkInformationVector* outputVector)
{
  int extent[6] = { 0, this->Width - 1, 0, this->Height - 1, 0, 0 };
  vtkInformation* info = outputVector->GetInformationObject(0);
  info->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent, 6);
  vtkDataObject::SetPointDataActiveScalarInfo(info, VTK_UNSIGNED_CHAR, 3);
  return 1;
}

vtkSmartPointer<vtkRenderWindow> vtkShapeSimPictureAlgorithm::CreateRenderWindow(const char* what)
{
  vtkNew<vtkShapeSimRenderWindowFactory> factory;
  vtkNew<vtkShapeSimErrorObserver> factoryErrors;
  factoryErrors->ObserveErrorsOf(factory);
  auto window = factory->CreateRenderWindow(this->RenderBackend ? this->RenderBackend : "");
  if (!window)
  {
    this->SetErrorCode(vtkShapeSimErrorCode::NoGraphicsContext);
    vtkErrorMacro(
      "No off-screen OpenGL context for the " << what << ": " << factoryErrors->GetFirstError());
    return nullptr;
  }
  window->SetSize(this->Width, this->Height);
  return window;
}

void vtkShapeSimPictureAlgorithm::CaptureInto(vtkRenderWindow* window, vtkImageData* output)
{
  window->Render();
  vtkNew<vtkWindowToImageFilter> capture;
  capture->SetInput(window);
  capture->SetInputBufferTypeToRGB();
  capture->ReadFrontBufferOff();
  capture->Update();
  output->ShallowCopy(capture->GetOutput());
  output->GetPointData()->GetScalars()->SetName("RGB");
}

void vtkShapeSimPictureAlgorithm::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Size: " << this->Width << " x " << this->Height << "\n";
  os << indent << "RenderBackend: " << (this->RenderBackend ? this->RenderBackend : "") << "\n";
}
