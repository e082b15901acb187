// An off-screen render window on EGL (glvnd's libEGL; Mesa's llvmpipe here, a
// GPU's driver where there is one) that creates its own OpenGL 3.2+ core
// context and never needs an X display. Ordinary vtkRenderer/vtkActor/
// vtkPolyDataMapper draw into it; GetZbufferData, GetPixelData and
// vtkWindowToImageFilter read back.
//
// The display is the first that initialises of: each EGL device
// (EGL_EXT_platform_device: a GPU without X, or Mesa's software device), then
// Mesa's surfaceless platform (EGL_MESA_platform_surfaceless). The context
// draws to a small pbuffer when the config offers one, else to no surface
// (EGL_KHR_surfaceless_context); VTK renders into its own framebuffer objects
// either way. Displays are shared by all windows of the process and stay
// initialised until exit (see the .cxx for why).
//
// Measured on Debian 12 (Mesa 22.3.6, glvnd 1.6): the device platform gives
// Mesa's software device with llvmpipe, pbuffer configs available. EGL and
// OSMesa windows work in one process, one after the other and interleaved
// (see vtkShapeSimOSMesaRenderWindow.h and vtkShapeSimGLCompatibility.cxx).
#ifndef vtkShapeSimEGLRenderWindow_h
#define vtkShapeSimEGLRenderWindow_h

#include "ShapeSimRenderingModule.h"
#include "vtkShapeSimHeadlessRenderWindow.h"

#include <memory>
#include <string>

class SHAPESIMRENDERING_EXPORT vtkShapeSimEGLRenderWindow : public vtkShapeSimHeadlessRenderWindow
{
public:
  static vtkShapeSimEGLRenderWindow* New();
  vtkTypeMacro(vtkShapeSimEGLRenderWindow, vtkShapeSimHeadlessRenderWindow);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // How the display was obtained: "device" or "surfaceless" (empty before).
  const std::string& GetPlatform() const { return this->Platform; }

  void MakeCurrent() override;
  bool IsCurrent() override;
  void ReleaseCurrent() override;
  // Releases VTK's graphics resources, destroys context and surface.
  void Finalize() override;
  void SetSize(int width, int height) override;
  using vtkShapeSimHeadlessRenderWindow::SetSize;
  int SupportsOpenGL() override;
  void* GetGenericDisplayId() override;
  void* GetGenericContext() override;
  void* GetGenericDrawable() override;

protected:
  const char* GetBackendLabel() const override { return "EGL"; }
  bool HasContext() const override;
  bool CreateContext() override;
  vtkShapeSimEGLRenderWindow();
  ~vtkShapeSimEGLRenderWindow() override;

private:
  vtkShapeSimEGLRenderWindow(const vtkShapeSimEGLRenderWindow&) = delete;
  void operator=(const vtkShapeSimEGLRenderWindow&) = delete;

  // Makes the context current on a pbuffer of the current window size.
  bool Bind();

  struct Internals;
  std::unique_ptr<Internals> Internal;
  std::string Platform;
};

#endif
