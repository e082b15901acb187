// What ShapeSim's off-screen render windows (OSMesa, EGL) share: a
// vtkGenericOpenGLRenderWindow that creates its own context on first use and
// hands it to VTK. A failure is reported as ShapeSim's algorithms report
// theirs: a VTK error (ErrorEvent) whose text says why, and an error code
// (vtkShapeSimErrorCode::NoGraphicsContext) that GetErrorCode() returns.
// Subclasses create, bind and destroy the context of their backend.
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
  // OpenGL state. On failure: a VTK error (ErrorEvent) saying why, e.g. "EGL:
  // device: eglInitialize failed (EGL_NOT_INITIALIZED)", and GetErrorCode()
  // is vtkShapeSimErrorCode::NoGraphicsContext.
  void Initialize() override;
  // True once a context exists and VTK accepted it.
  bool IsInitialized() const { return this->Initialized; }
  // vtkShapeSimErrorCode::NoGraphicsContext after the last Initialize,
  // MakeCurrent or Render failed to give a usable context, else 0.
  vtkGetMacro(ErrorCode, unsigned long);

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
  // Creates the context; on failure reports it (ReportFailure) and returns false.
  virtual bool CreateContext() = 0;

  // A failure to give a usable context: the error code and a VTK error.
  void ReportFailure(const std::string& message);

  unsigned long ErrorCode = 0;

private:
  vtkShapeSimHeadlessRenderWindow(const vtkShapeSimHeadlessRenderWindow&) = delete;
  void operator=(const vtkShapeSimHeadlessRenderWindow&) = delete;
};

#endif
