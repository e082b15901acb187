// An off-screen render window on Mesa's OSMesa (software, llvmpipe) that
// creates its own OpenGL 3.2+ core context and never needs an X display.
// Ordinary vtkRenderer/vtkActor/vtkPolyDataMapper draw into it;
// GetZbufferData, GetPixelData and vtkWindowToImageFilter read back.
//
// Usage: vtkNew<vtkShapeSimOSMesaRenderWindow> w; w->SetSize(512, 512);
// w->AddRenderer(r); w->Render(); If no context can be made, Render() and
// Initialize() emit a VTK error (ErrorEvent) saying why and GetErrorCode() is
// vtkShapeSimErrorCode::NoGraphicsContext. libOSMesa is loaded (dlopen) when
// the first such window creates its context, not when the program starts.
//
// Measured on Debian 12 (Mesa 22.3.6): OSMesa and EGL windows work in the same
// process, one after the other and interleaved, because libOSMesa's exported
// GL entry points and Mesa's EGL both dispatch through the one shared
// libglapi, and vtkShapeSimGLCompatibility re-resolves GLEW's global pointers
// when the backend changes. Mesa 25.1 removed OSMesa: prefer EGL
// (vtkShapeSimRenderWindowFactory's "auto" does).
#ifndef vtkShapeSimOSMesaRenderWindow_h
#define vtkShapeSimOSMesaRenderWindow_h

#include "ShapeSimRenderingModule.h"
#include "vtkShapeSimHeadlessRenderWindow.h"

#include <memory>
#include <string>

class SHAPESIMRENDERING_EXPORT vtkShapeSimOSMesaRenderWindow
  : public vtkShapeSimHeadlessRenderWindow
{
public:
  static vtkShapeSimOSMesaRenderWindow* New();
  vtkTypeMacro(vtkShapeSimOSMesaRenderWindow, vtkShapeSimHeadlessRenderWindow);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  void MakeCurrent() override;
  bool IsCurrent() override;
  void ReleaseCurrent() override;
  // Releases VTK's graphics resources and destroys the context.
  void Finalize() override;
  void SetSize(int width, int height) override;
  using vtkShapeSimHeadlessRenderWindow::SetSize;
  int SupportsOpenGL() override;
  void* GetGenericContext() override;

protected:
  const char* GetBackendLabel() const override { return "OSMesa"; }
  bool HasContext() const override;
  bool CreateContext() override;
  vtkShapeSimOSMesaRenderWindow();
  ~vtkShapeSimOSMesaRenderWindow() override;

private:
  vtkShapeSimOSMesaRenderWindow(const vtkShapeSimOSMesaRenderWindow&) = delete;
  void operator=(const vtkShapeSimOSMesaRenderWindow&) = delete;

  // Binds the context to a colour buffer of the current window size.
  bool BindBuffer();

  struct Internals;
  std::unique_ptr<Internals> Internal;
};

#endif
