// Creates ShapeSim's off-screen render windows by backend name, for filters
// and programs that must render with no X display.
//
//   vtkNew<vtkShapeSimRenderWindowFactory> factory;
//   vtkNew<vtkShapeSimErrorObserver> errors; // or any ErrorEvent observer
//   errors->ObserveErrorsOf(factory);
//   auto window = factory->CreateRenderWindow("");
//   if (!window) { /* errors->GetFirstError() names what failed for each backend tried */ }
//   window->SetSize(512, 512); window->AddRenderer(renderer); window->Render();
//
// Backend names: "osmesa", "egl", "auto"; "" reads the environment variable
// SHAPESIM_GL and falls back to "auto". "auto" tries EGL first (Mesa 25.1
// removed OSMesa; EGL also reaches a GPU without X), then OSMesa.
// A build configured with SHAPESIM_ENABLE_OSMESA=OFF has no OSMesa window:
// "osmesa" is still a known name, but creating it fails with "OSMesa: not
// built (...)" and "auto" means EGL alone (IsBackendBuilt tells beforehand).
#ifndef vtkShapeSimRenderWindowFactory_h
#define vtkShapeSimRenderWindowFactory_h

#include "ShapeSimRenderingModule.h"
#include "vtkObject.h"
#include "vtkSmartPointer.h"

#include <string>
#include <vector>

class vtkRenderWindow;

class SHAPESIMRENDERING_EXPORT vtkShapeSimRenderWindowFactory : public vtkObject
{
public:
  static vtkShapeSimRenderWindowFactory* New();
  vtkTypeMacro(vtkShapeSimRenderWindowFactory, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // The backend names accepted by CreateRenderWindow (besides "").
  static std::vector<std::string> GetBackendNames();

  // "" -> $SHAPESIM_GL, or "auto" when that is unset or empty; any other
  // name is returned lower-cased and unchecked.
  static std::string ResolveBackend(const std::string& backend);

  // True when `backend` (after ResolveBackend) is one of GetBackendNames().
  static bool IsKnownBackend(const std::string& backend);

  // True when `backend` (after ResolveBackend) is known and compiled into
  // this build: false for "osmesa" without OSMesa, and for unknown names.
  static bool IsBackendBuilt(const std::string& backend);

  // An off-screen window with a current, initialised OpenGL 3.2+ context, or
  // nullptr after a VTK error (ErrorEvent on this factory) naming what failed,
  // e.g. "no OpenGL context could be created: EGL: device: eglInitialize
  // failed (EGL_NOT_INITIALIZED); OSMesa: ...". An unknown name is an error
  // listing the allowed values. The caller sizes the window with SetSize (a
  // 1x1 default until then).
  VTK_WRAPEXCLUDE vtkSmartPointer<vtkRenderWindow> CreateRenderWindow(const std::string& backend);

  // Loads what a first window of `backend` loads (the driver: 0.07-0.09 s of
  // the first window's 0.09 s for Mesa's llvmpipe here) by making and
  // dropping one window, silently: a failure is reported again by the window
  // that needs it. For a worker thread while no other thread makes OpenGL
  // calls or windows, so the load overlaps other work.
  static void PreloadBackend(const char* backend);

  // The same for wrapped languages: a new window the caller owns, or nullptr
  // after the same VTK error.
  //   window = shapesim.vtkShapeSimRenderWindowFactory().NewRenderWindow("egl")
  VTK_NEWINSTANCE vtkRenderWindow* NewRenderWindow(const char* backend);

  // What a window made here runs on, as one line "backend|platform|vendor|
  // renderer|version" ("" when QueryGLInfo fails); for wrapped languages.
  static std::string DescribeGL(vtkRenderWindow* window);

  // What a created window runs on.
  struct GLInfo
  {
    std::string Backend;  // "osmesa" or "egl"
    std::string Platform; // EGL display platform ("device", "surfaceless"), else empty
    std::string Vendor;   // GL_VENDOR
    std::string Renderer; // GL_RENDERER
    std::string Version;  // GL_VERSION
  };
  // Fills `info` from a window made by CreateRenderWindow (makes it current);
  // false when the window is not one of ShapeSim's or has no context.
  VTK_WRAPEXCLUDE static bool QueryGLInfo(vtkRenderWindow* window, GLInfo& info);

  // The backend name of a ShapeSim window ("osmesa", "egl"), else "".
  static std::string GetBackendOf(vtkRenderWindow* window);

protected:
  vtkShapeSimRenderWindowFactory() = default;
  ~vtkShapeSimRenderWindowFactory() override = default;

private:
  vtkShapeSimRenderWindowFactory(const vtkShapeSimRenderWindowFactory&) = delete;
  void operator=(const vtkShapeSimRenderWindowFactory&) = delete;
};

#endif
