#include "vtkShapeSimHeadlessRenderWindow.h"

#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimGLCompatibility.h"

void vtkShapeSimHeadlessRenderWindow::ReportFailure(const std::string& message)
{
  this->ErrorCode = vtkShapeSimErrorCode::NoGraphicsContext;
  vtkErrorMacro(<< message);
}

void vtkShapeSimHeadlessRenderWindow::Initialize()
{
  this->ErrorCode = 0;
  const std::string label = this->GetBackendLabel();
  if (!this->HasContext())
  {
    // Before the first GL call: with VTK bound to the system's glewInit and GL
    // functions, initialising would fail (EGL) or crash (OSMesa).
    std::string why;
    const auto backend = label == "OSMesa" ? vtkShapeSimGLCompatibility::Backend::OSMesa
                                           : vtkShapeSimGLCompatibility::Backend::EGL;
    if (!vtkShapeSimGLCompatibility::InterpositionInEffect(backend, why))
    {
      this->ReportFailure(label + ": " + why);
      return;
    }
  }
  if (!this->HasContext() && !this->CreateContext())
  {
    return;
  }
  this->MakeCurrent();
  if (!this->IsCurrent())
  {
    if (!this->ErrorCode)
    {
      this->ReportFailure(label + ": the context could not be made current");
    }
    return;
  }
  if (this->Initialized)
  {
    return;
  }
  const unsigned long glewCalls = vtkShapeSimGLCompatibility::GetGlewInitCalls();
  this->OpenGLInit();
  if (!this->Initialized)
  {
    // No call reached our glewInit: the interposition is not in effect.
    this->ReportFailure(label + ": " +
                        (vtkShapeSimGLCompatibility::GetGlewInitCalls() == glewCalls
                            ? vtkShapeSimGLCompatibility::InterpositionFailureMessage()
                            : std::string("VTK refused the context (OpenGL 3.2 not available?)")));
  }
}

void vtkShapeSimHeadlessRenderWindow::Render()
{
  this->Initialize();
  if (!this->Initialized)
  {
    return;
  }
  this->Superclass::Render();
}

void vtkShapeSimHeadlessRenderWindow::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "ErrorCode: " << this->ErrorCode << "\n";
}
