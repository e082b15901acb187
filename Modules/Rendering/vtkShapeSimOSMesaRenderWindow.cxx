#include "vtkShapeSimOSMesaRenderWindow.h"

#include "vtkShapeSimGLCompatibility.h"

#include "vtkObjectFactory.h"
#include "vtk_glew.h"

// glew.h undefines GLAPI, which osmesa.h's declarations use.
#ifndef GLAPI
#define GLAPI extern
#endif
#ifndef GLAPIENTRY
#define GLAPIENTRY
#endif
#include <GL/osmesa.h>

#include <algorithm>
#include <vector>

vtkStandardNewMacro(vtkShapeSimOSMesaRenderWindow);

struct vtkShapeSimOSMesaRenderWindow::Internals
{
  // libOSMesa's functions, set when the first context is made (it is loaded
  // then, see vtkShapeSimGLCompatibility.h).
  const vtkShapeSimGLCompatibility::OSMesaFunctions* OSMesa = nullptr;
  OSMesaContext Context = nullptr;
  // OSMesa renders the default framebuffer into client memory; VTK itself
  // draws into its own framebuffer objects, so this only has to exist and
  // follow the window size.
  std::vector<unsigned char> ColorBuffer;
  int BoundSize[2] = { 0, 0 };
};

vtkShapeSimOSMesaRenderWindow::vtkShapeSimOSMesaRenderWindow()
  : Internal(new Internals)
{
  this->SetWindowName("ShapeSim OSMesa");
  // No window to show: VTK renders into its framebuffer objects only.
  this->ShowWindow = false;
  this->UseOffScreenBuffers = true;
  // Depth read-back must be the rasterised depth, not a multisample resolve.
  this->MultiSamples = 0;
  this->ReadyForRendering = true;
  this->Mapped = 1;
}

vtkShapeSimOSMesaRenderWindow::~vtkShapeSimOSMesaRenderWindow()
{
  // The base destructor's Finalize() would run without our context.
  this->Finalize();
}

void vtkShapeSimOSMesaRenderWindow::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Context: " << this->Internal->Context << "\n";
}

bool vtkShapeSimOSMesaRenderWindow::CreateContext()
{
  // Without this every GL call VTK makes directly would be a silent no-op.
  std::string order;
  if (!vtkShapeSimGLCompatibility::OSMesaEntryPointsInEffect(order))
  {
    this->ReportFailure("OSMesa: " + order);
    return false;
  }
  auto& in = *this->Internal;
  in.OSMesa = vtkShapeSimGLCompatibility::LoadOSMesa(order);
  if (!in.OSMesa)
  {
    this->ReportFailure("OSMesa: " + order);
    return false;
  }
  // OSMesa only gives a core profile when asked with attributes; VTK 9.1's
  // shaders need 3.2.
  const int attributes[] = { OSMESA_FORMAT,
    OSMESA_RGBA,
    OSMESA_DEPTH_BITS,
    24,
    OSMESA_STENCIL_BITS,
    8,
    OSMESA_ACCUM_BITS,
    0,
    OSMESA_PROFILE,
    OSMESA_CORE_PROFILE,
    OSMESA_CONTEXT_MAJOR_VERSION,
    3,
    OSMESA_CONTEXT_MINOR_VERSION,
    2,
    0 };
  in.Context = in.OSMesa->CreateContextAttribs(attributes, nullptr);
  if (!in.Context)
  {
    this->ReportFailure(
      "OSMesa: OSMesaCreateContextAttribs failed for an OpenGL 3.2 core profile context");
    return false;
  }
  return true;
}

bool vtkShapeSimOSMesaRenderWindow::BindBuffer()
{
  auto& in = *this->Internal;
  const int width = std::max(1, this->Size[0]);
  const int height = std::max(1, this->Size[1]);
  if (this->IsCurrent() && in.BoundSize[0] == width && in.BoundSize[1] == height)
  {
    return true;
  }
  const size_t bytes = static_cast<size_t>(width) * static_cast<size_t>(height) * 4;
  if (in.ColorBuffer.size() != bytes)
  {
    in.ColorBuffer.assign(bytes, 0);
  }
  if (!in.OSMesa->MakeCurrent(in.Context, in.ColorBuffer.data(), GL_UNSIGNED_BYTE, width, height))
  {
    in.BoundSize[0] = in.BoundSize[1] = 0;
    this->ReportFailure("OSMesa: OSMesaMakeCurrent failed");
    return false;
  }
  in.BoundSize[0] = width;
  in.BoundSize[1] = height;
  vtkShapeSimGLCompatibility::NoteCurrent(vtkShapeSimGLCompatibility::Backend::OSMesa, in.Context);
  return true;
}

bool vtkShapeSimOSMesaRenderWindow::HasContext() const
{
  return this->Internal->Context != nullptr;
}

void vtkShapeSimOSMesaRenderWindow::MakeCurrent()
{
  if (!this->Internal->Context)
  {
    return;
  }
  vtkShapeSimGLCompatibility::ReleaseOtherBackend(vtkShapeSimGLCompatibility::Backend::OSMesa);
  if (!this->BindBuffer())
  {
    return;
  }
  std::string message;
  if (this->Initialized && !vtkShapeSimGLCompatibility::EnsureGlewFor(
                             vtkShapeSimGLCompatibility::Backend::OSMesa, message))
  {
    this->ReportFailure("OSMesa: " + message);
  }
}

bool vtkShapeSimOSMesaRenderWindow::IsCurrent()
{
  return vtkShapeSimGLCompatibility::IsCurrent(
           vtkShapeSimGLCompatibility::Backend::OSMesa, this->Internal->Context) &&
         this->Internal->OSMesa->GetCurrentContext() == this->Internal->Context;
}

void vtkShapeSimOSMesaRenderWindow::ReleaseCurrent()
{
  if (this->IsCurrent())
  {
    this->Internal->OSMesa->MakeCurrent(nullptr, nullptr, 0, 0, 0);
    this->Internal->BoundSize[0] = this->Internal->BoundSize[1] = 0;
    vtkShapeSimGLCompatibility::NoteReleased(this->Internal->Context);
  }
}

void vtkShapeSimOSMesaRenderWindow::Finalize()
{
  auto& in = *this->Internal;
  if (!in.Context)
  {
    return;
  }
  if (this->Initialized)
  {
    this->MakeCurrent();
    // Frees VBOs, shaders, textures and framebuffers while the context lives.
    this->ReleaseGraphicsResources(this);
  }
  this->ReleaseCurrent();
  vtkShapeSimGLCompatibility::NoteReleased(in.Context);
  in.OSMesa->DestroyContext(in.Context);
  in.Context = nullptr;
  in.ColorBuffer = std::vector<unsigned char>();
  in.BoundSize[0] = in.BoundSize[1] = 0;
  this->Initialized = false;
}

void vtkShapeSimOSMesaRenderWindow::SetSize(int width, int height)
{
  this->Superclass::SetSize(width, height);
  // A bound colour buffer must follow the size before the next GL call.
  if (this->IsCurrent())
  {
    this->BindBuffer();
  }
}

int vtkShapeSimOSMesaRenderWindow::SupportsOpenGL()
{
  this->Initialize();
  return this->Initialized ? 1 : 0;
}

void* vtkShapeSimOSMesaRenderWindow::GetGenericContext()
{
  return this->Internal->Context;
}
