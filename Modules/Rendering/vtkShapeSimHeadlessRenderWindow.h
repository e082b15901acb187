// What ShapeSim's off-screen render windows (OSMesa, EGL) share: a
// vtkGenericOpenGLRenderWindow that creates its own context on first use,
// hands it to VTK, and keeps a readable reason when that fails. Subclasses
// create, bind and destroy the context of their backend.
#ifndef vtkShapeSimHeadlessRenderWindow_h
#define vtkShapeSimHeadlessRenderWindow_h

#include "ShapeSimRenderingModule.h"
#include "vtkGenericOpenGLRenderWindow.h"

#include <string>

class SHAPESIMRENDERING_EXPORT vtkShapeSimHeadlessRenderWindow : public vtkGenericOpenGLRenderWindow
{
public:
  vtkTypeMacro(vtkShapeSimHeadlessRenderWindow, vtkGenericOpenGLRenderWindow);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // Creates the context (if needed), makes it current and initialises VTK's
  // OpenGL state. On failure: a VTK error, and GetContextError() says why,
  // e.g. "EGL: eglInitialize failed (EGL_NOT_INITIALIZED)".
  void Initialize() override;
  // True once a context exists and VTK accepted it.
  bool IsInitialized() const { return this->Initialized; }
  const std::string& GetContextError() const { return this->ContextError; }

  // vtkGenericOpenGLRenderWindow::Render would initialise VTK's GL state
  // before any context exists.
  void Render() override;
  vtkTypeBool IsDirect() override { return 1; }

protected:
  vtkShapeSimHeadlessRenderWindow() = default;
  ~vtkShapeSimHeadlessRenderWindow() override = default;

  // The backend's name as it prefixes messages ("OSMesa", "EGL").
  virtual const char* GetBackendLabel() const = 0;
  virtual bool HasContext() const = 0;
  // Creates the context; on failure sets ContextError and returns false.
  virtual bool CreateContext() = 0;

  std::string ContextError;

private:
  vtkShapeSimHeadlessRenderWindow(const vtkShapeSimHeadlessRenderWindow&) = delete;
  void operator=(const vtkShapeSimHeadlessRenderWindow&) = delete;
};

#endif
