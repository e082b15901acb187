// Work-arounds for Debian 12's VTK 9.1 (built for X only, GL through the
// system libGLEW 2.2) with ShapeSim's own OSMesa and EGL contexts.
//
// Measured on Debian 12 (Mesa 22.3.6 llvmpipe, glvnd 1.6, GLEW 2.2.0):
//  1. VTK's vtkOpenGLRenderWindow::OpenGLInitContext calls glewInit() and
//     refuses the context unless it returns GLEW_OK. GLEW's glewInit first
//     resolves the GL entry points (codes 1, 2 mean that failed), then
//     glxewInit(), which without an X display returns
//     GLEW_ERROR_GLX_VERSION_11_ONLY (3, glXGetCurrentDisplay not resolvable)
//     or GLEW_ERROR_NO_GLX_DISPLAY (4). Those two only say "no GLX", which an
//     OSMesa/EGL context does not need, so the wrapper reports GLEW_OK.
//  2. GLEW resolves every function with glXGetProcAddressARB (libGLX/libGL,
//     glvnd). glvnd's answer dispatches through libGLdispatch, which knows
//     nothing of an OSMesa context: every call would be a silent no-op. Under
//     OSMesa the look-up must be OSMesaGetProcAddress. Under EGL, glvnd's
//     stubs are right (eglMakeCurrent sets libGLdispatch's table); we ask
//     eglGetProcAddress, which returns the same stubs.
//  3. GL 1.x functions VTK calls directly (glClear, glReadPixels, ...) bind to
//     the first library in load order that defines them. libOSMesa exports
//     them (dispatching through Mesa's shared libglapi), libGL/libOpenGL too
//     (through libGLdispatch). libOSMesa must come first; its entry points
//     also work under a Mesa EGL context, because Mesa's EGL driver sets the
//     same libglapi dispatch on eglMakeCurrent (measured by the
//     Rendering.BothBackends* tests).
//  4. Under EGL, glvnd's eglGetProcAddress also answers for glX* names, and
//     glxewInit then crashes in glXQueryVersion without a display; GLX
//     look-ups therefore answer "absent" while one of our contexts is current.
//  5. GLEW's pointers are global, not per context: after glewInit under EGL
//     they are glvnd stubs, useless under OSMesa (measured: glCreateShader
//     returns 0 through them while an OSMesa context is current, which VTK
//     reports as "Could not create shader object"). EnsureGlewFor() re-runs
//     glewInit when a window of the other backend becomes current.
// The wrappers below are found before libGLEW's/libGL's definitions because
// libShapeSimRendering precedes them in load order (see CMakeLists.txt).
#include "vtkShapeSimGLCompatibility.h"

#include "vtk_glew.h"

#define EGL_NO_X11
#define MESA_EGL_NO_X11_HEADERS
#include <EGL/egl.h>
// glew.h undefines GLAPI, which osmesa.h's declarations use.
#ifndef GLAPI
#define GLAPI extern
#endif
#ifndef GLAPIENTRY
#define GLAPIENTRY
#endif
#include <GL/osmesa.h>

#include <dlfcn.h>

#include <atomic>
#include <cstring>

namespace
{
using GlewInitFunction = GLenum (*)();
using ProcAddress = void (*)();
using GlxGetProcAddressFunction = ProcAddress (*)(const GLubyte*);

std::atomic<unsigned long> GlewInitCalls{ 0 };
std::atomic<unsigned long> ProcAddressCalls{ 0 };

// The context a ShapeSim window made current on this thread and its backend.
// OSMesaGetCurrentContext() cannot tell: with Mesa's shared libglapi it reads
// the thread's current Mesa context, whichever library made it current, and
// under an EGL context returns a non-null pointer that is no OSMesa context
// (measured; unbinding "it" then breaks the EGL context).
thread_local vtkShapeSimGLCompatibility::Backend CurrentBackend =
  vtkShapeSimGLCompatibility::Backend::None;
thread_local void* CurrentContext = nullptr;
// The backend GLEW's global pointers were last resolved for.
std::atomic<vtkShapeSimGLCompatibility::Backend> GlewBackend{
  vtkShapeSimGLCompatibility::Backend::None
};

GlewInitFunction RealGlewInit()
{
  static const auto real = reinterpret_cast<GlewInitFunction>(dlsym(RTLD_NEXT, "glewInit"));
  return real;
}

ProcAddress RealGlxLookup(const char* symbol, const GLubyte* name)
{
  // Resolved per symbol name so that glXGetProcAddress and the ARB variant
  // each forward to their own real definition.
  const auto real = reinterpret_cast<GlxGetProcAddressFunction>(dlsym(RTLD_NEXT, symbol));
  return real ? real(name) : nullptr;
}

vtkShapeSimGLCompatibility::Backend DetectCurrentBackend()
{
  using vtkShapeSimGLCompatibility::Backend;
  if (CurrentBackend == Backend::OSMesa && OSMesaGetCurrentContext() == CurrentContext)
  {
    return Backend::OSMesa;
  }
  // glvnd's answer is reliable, also for EGL contexts that are not ours.
  if (eglGetCurrentContext() != EGL_NO_CONTEXT)
  {
    return Backend::EGL;
  }
  return Backend::None;
}

ProcAddress LookUp(const char* symbol, const GLubyte* name)
{
  using vtkShapeSimGLCompatibility::Backend;
  ++ProcAddressCalls;
  if (!name)
  {
    return nullptr;
  }
  const auto backend = DetectCurrentBackend();
  if (backend != Backend::None && std::strncmp(reinterpret_cast<const char*>(name), "glX", 3) == 0)
  {
    // GLX belongs to X, which our contexts do not use. glvnd's
    // eglGetProcAddress would hand out a GLX entry point and glxewInit would
    // then call glXQueryVersion on a display that does not exist (measured:
    // a crash in libGLX). Answering "absent" makes glewInit return
    // GLEW_ERROR_GLX_VERSION_11_ONLY, which the wrapper accepts.
    return nullptr;
  }
  switch (backend)
  {
    case Backend::OSMesa:
      return reinterpret_cast<ProcAddress>(
        OSMesaGetProcAddress(reinterpret_cast<const char*>(name)));
    case Backend::EGL:
      return reinterpret_cast<ProcAddress>(eglGetProcAddress(reinterpret_cast<const char*>(name)));
    case Backend::None:
      break;
  }
  return RealGlxLookup(symbol, name);
}
}

// ---- interposed symbols (C linkage, exported from libShapeSimRendering) ----
extern "C"
{
  __attribute__((visibility("default"))) GLenum GLEWAPIENTRY glewInit()
  {
    ++GlewInitCalls;
    const GlewInitFunction real = RealGlewInit();
    if (!real)
    {
      return GLEW_ERROR_NO_GL_VERSION;
    }
    const GLenum result = real();
    const auto backend = DetectCurrentBackend();
    GlewBackend = backend;
    if (backend != vtkShapeSimGLCompatibility::Backend::None &&
        (result == GLEW_ERROR_NO_GLX_DISPLAY || result == GLEW_ERROR_GLX_VERSION_11_ONLY))
    {
      // The GL part succeeded; only GLX is missing, which we do not use.
      return GLEW_OK;
    }
    return result;
  }

  __attribute__((visibility("default"))) ProcAddress glXGetProcAddressARB(const GLubyte* name)
  {
    return LookUp("glXGetProcAddressARB", name);
  }

  __attribute__((visibility("default"))) ProcAddress glXGetProcAddress(const GLubyte* name)
  {
    return LookUp("glXGetProcAddress", name);
  }
}

namespace vtkShapeSimGLCompatibility
{
unsigned long GetGlewInitCalls()
{
  return GlewInitCalls;
}

unsigned long GetProcAddressCalls()
{
  return ProcAddressCalls;
}

void ReleaseOtherBackend(Backend backend)
{
  if (backend != Backend::OSMesa && CurrentBackend == Backend::OSMesa)
  {
    OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
  }
  if (backend != Backend::EGL && eglGetCurrentContext() != EGL_NO_CONTEXT)
  {
    eglMakeCurrent(eglGetCurrentDisplay(), EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }
  if (backend != CurrentBackend)
  {
    CurrentBackend = Backend::None;
    CurrentContext = nullptr;
  }
}

void NoteCurrent(Backend backend, void* context)
{
  CurrentBackend = backend;
  CurrentContext = context;
}

void NoteReleased(void* context)
{
  if (CurrentContext == context)
  {
    CurrentBackend = Backend::None;
    CurrentContext = nullptr;
  }
}

bool IsCurrent(Backend backend, void* context)
{
  return context && CurrentBackend == backend && CurrentContext == context;
}

bool EnsureGlewFor(Backend backend, std::string& errorMessage)
{
  if (GlewBackend == backend)
  {
    return true;
  }
  const GLenum result = glewInit();
  if (result != GLEW_OK)
  {
    errorMessage =
      std::string("glewInit failed: ") + reinterpret_cast<const char*>(glewGetErrorString(result));
    return false;
  }
  return true;
}

Backend GetGlewBackend()
{
  return GlewBackend;
}

bool OSMesaEntryPointsInEffect(std::string& errorMessage)
{
  // Which library the process-wide look-up of glClear lands in, against the
  // one that defines OSMesaCreateContextAttribs.
  Dl_info osmesa{}, first{};
  void* global = dlsym(RTLD_DEFAULT, "glClear");
  if (!dladdr(reinterpret_cast<void*>(&OSMesaCreateContextAttribs), &osmesa) || !global ||
      !dladdr(global, &first))
  {
    errorMessage = "cannot locate glClear/libOSMesa in this process";
    return false;
  }
  void* handle = dlopen(osmesa.dli_fname, RTLD_LAZY | RTLD_NOLOAD);
  void* own = handle ? dlsym(handle, "glClear") : nullptr;
  if (handle)
  {
    dlclose(handle);
  }
  if (own == global)
  {
    return true;
  }
  errorMessage =
    std::string("GL functions resolve to ") + (first.dli_fname ? first.dli_fname : "?") +
    " before " + osmesa.dli_fname +
    " (libOSMesa must be loaded before libGL/libOpenGL: link ShapeSim::Rendering before other "
    "GL libraries)";
  return false;
}

std::string InterpositionFailureMessage()
{
  return "ShapeSim's glewInit/glXGetProcAddressARB wrappers are not in effect "
         "(libShapeSimRendering must be loaded before libGLEW and libGL: link "
         "ShapeSim::Rendering directly, before VTK's rendering libraries)";
}
}
