#include "vtkShapeSimHeadlessRenderWindow.h"

#include "vtkShapeSimGLCompatibility.h"

void vtkShapeSimHeadlessRenderWindow::Initialize()
{
  if (!this->HasContext())
  {
    // Before the first GL call: with VTK bound to the system's glewInit and GL
    // functions, initialising would fail (EGL) or crash (OSMesa).
    std::string why;
    const auto backend = std::string(this->GetBackendLabel()) == "OSMesa"
                           ? vtkShapeSimGLCompatibility::Backend::OSMesa
                           : vtkShapeSimGLCompatibility::Backend::EGL;
    if (!vtkShapeSimGLCompatibility::InterpositionInEffect(backend, why))
    {
      this->ContextError = std::string(this->GetBackendLabel()) + ": " + why;
      vtkErrorMacro(<< this->ContextError);
      return;
    }
  }
  if (!this->HasContext() && !this->CreateContext())
  {
    vtkErrorMacro(<< this->ContextError);
    return;
  }
  this->MakeCurrent();
  if (!this->IsCurrent())
  {
    vtkErrorMacro(<< this->ContextError);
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
    this->ContextError = std::string(this->GetBackendLabel()) + ": " +
                         (vtkShapeSimGLCompatibility::GetGlewInitCalls() == glewCalls
                             ? vtkShapeSimGLCompatibility::InterpositionFailureMessage()
                             : std::string("VTK refused the context (OpenGL 3.2 not available?)"));
    vtkErrorMacro(<< this->ContextError);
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
  os << indent << "ContextError: " << this->ContextError << "\n";
}
