// The one place that makes Debian 12's X-only VTK 9.1 work with contexts that
// ShapeSim creates itself (OSMesa, EGL) and no X display. See the .cxx for the
// measured facts behind each work-around.
//
// Internal plumbing of ShapeSim::Rendering's windows (a private header: not
// installed, not wrapped; the module's tests include it from the source tree).
//
// libShapeSimRendering defines symbols that shadow the system ones for the
// whole process (ELF interposition, first definition in load order wins):
//  - glewInit: forwards to libGLEW's and turns GLEW_ERROR_NO_GLX_DISPLAY and
//    GLEW_ERROR_GLX_VERSION_11_ONLY (GLX missing, returned only after the GL
//    part succeeded) into GLEW_OK, so VTK accepts the context;
//  - glXGetProcAddressARB / glXGetProcAddress: GLEW resolves every GL function
//    through it; they answer with OSMesaGetProcAddress when an OSMesa context
//    is current, eglGetProcAddress when an EGL context is current, and with
//    the real GLX look-up otherwise;
//  - the GL 1.x functions VTK calls directly (vtkShapeSimGLEntryPoints.h):
//    forwarders to libOSMesa's entry points while an OSMesa context of ours is
//    current on the thread, else to the next definition (glvnd's).
// libOSMesa is no link dependency: LoadOSMesa() dlopen's it when the first
// OSMesa window makes its context, so processes that never render through
// OSMesa do not pay for loading it and libLLVM (0.07 s per process, measured).
// For that, libShapeSimRendering must be loaded before libGLEW and libGL;
// ShapeSim::Rendering's CMake link interface puts it first for every target
// that links it (see CMakeLists.txt).
#ifndef vtkShapeSimGLCompatibility_h
#define vtkShapeSimGLCompatibility_h

#include "ShapeSimRenderingModule.h"

#include <string>

struct osmesa_context; // OSMesaContext is `struct osmesa_context*` (GL/osmesa.h)

namespace vtkShapeSimGLCompatibility
{
// Which kind of context a ShapeSim window made current.
enum class Backend
{
  None,
  OSMesa,
  EGL
};

// Number of calls that went through ShapeSim's glewInit / look-up wrappers in
// this process: zero after a window initialised means the interposition is
// not in effect (wrong link order), which the windows report as an error.
SHAPESIMRENDERING_EXPORT unsigned long GetGlewInitCalls();
SHAPESIMRENDERING_EXPORT unsigned long GetProcAddressCalls();

// Called by a window before it makes its context current: releases a
// context of the other backend that is still current on this thread, so the
// look-up wrapper and libglapi's dispatch never see two current contexts.
SHAPESIMRENDERING_EXPORT void ReleaseOtherBackend(Backend backend);

// Called by a window after it made `context` current / released or destroyed
// it. The look-up wrapper routes by what was noted here.
SHAPESIMRENDERING_EXPORT void NoteCurrent(Backend backend, void* context);
SHAPESIMRENDERING_EXPORT void NoteReleased(void* context);
// True when `context` of `backend` was the last one noted current on this
// thread (OSMesaGetCurrentContext alone cannot tell, see the .cxx).
SHAPESIMRENDERING_EXPORT bool IsCurrent(Backend backend, void* context);

// Called by a window after it made its context current. GLEW's function
// pointers are process-global and hold whatever the last glewInit resolved;
// when that was for the other backend, glewInit runs again so they dispatch
// to the right library. False (with a message) when glewInit fails.
SHAPESIMRENDERING_EXPORT bool EnsureGlewFor(Backend backend, std::string& errorMessage);

// The backend GLEW's pointers were last resolved for.
SHAPESIMRENDERING_EXPORT Backend GetGlewBackend();

// False when ShapeSim was configured without OSMesa (SHAPESIM_ENABLE_OSMESA
// OFF, e.g. for Mesa 25.1+, which removed it): only EGL windows exist then.
SHAPESIMRENDERING_EXPORT bool IsOSMesaBuilt();
// What the factory says about "osmesa" in such a build.
SHAPESIMRENDERING_EXPORT std::string OSMesaNotBuiltMessage();

// libOSMesa's functions a window needs (GL/osmesa.h's signatures; GLboolean,
// GLenum and GLint spelled as the types they are).
struct OSMesaFunctions
{
  osmesa_context* (*CreateContextAttribs)(const int* attributes, osmesa_context* share) = nullptr;
  void (*DestroyContext)(osmesa_context* context) = nullptr;
  unsigned char (*MakeCurrent)(osmesa_context* context,
    void* buffer,
    unsigned int type,
    int width,
    int height) = nullptr;
  osmesa_context* (*GetCurrentContext)() = nullptr;
  void (*(*GetProcAddress)(const char* name))() = nullptr;
};

// Loads libOSMesa on the first call (dlopen, RTLD_LOCAL; thread-safe) and
// returns its functions, or nullptr and a message (library missing, OSMesa
// not built). The GL forwarders reach libOSMesa from then on.
SHAPESIMRENDERING_EXPORT const OSMesaFunctions* LoadOSMesa(std::string& errorMessage);
// libOSMesa's functions when it was loaded whole, else nullptr (never loads).
SHAPESIMRENDERING_EXPORT const OSMesaFunctions* GetLoadedOSMesa();

// The GL 1.x functions libShapeSimRendering forwards (vtkShapeSimGLEntryPoints.h).
SHAPESIMRENDERING_EXPORT int GetForwardedEntryPointCount();
SHAPESIMRENDERING_EXPORT const char* GetForwardedEntryPointName(int index);

// True when the process-wide look-up of the GL 1.x functions VTK calls
// directly (glClear, ...) lands in ShapeSim's forwarders, as OSMesa needs;
// otherwise false and a message naming the library that comes first.
SHAPESIMRENDERING_EXPORT bool OSMesaEntryPointsInEffect(std::string& errorMessage);

// Checked by a window before it creates its context, so before the first GL
// call: true when the interposition is in effect for the libraries that will
// make the calls, i.e. libvtkRenderingOpenGL2's glewInit and libGLEW's
// glXGetProcAddressARB are bound to ShapeSim's wrappers and, for OSMesa, the
// GL 1.x functions VTK calls directly to ShapeSim's forwarders. Read from the dynamic
// linker's actual bindings (their GOT slots), which load order decides: a
// Python script that imported vtkmodules.vtkRenderingOpenGL2 before shapesim
// has VTK bound to libGLEW's and glvnd's definitions, and GL through them would
// fail (EGL) or crash the process (OSMesa). Otherwise false and a message
// saying which binding is wrong and what to do.
SHAPESIMRENDERING_EXPORT bool InterpositionInEffect(Backend backend, std::string& errorMessage);

// The message a window reports when VTK's glewInit was not ours.
SHAPESIMRENDERING_EXPORT std::string InterpositionFailureMessage();
}

#endif
