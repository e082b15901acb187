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
//  3. GL 1.x functions VTK calls directly (glClear, glReadPixels, ...; the
//     list is vtkShapeSimGLEntryPoints.h) bind to the first library in load
//     order that defines them. libOSMesa exports them (dispatching through
//     Mesa's shared libglapi), glvnd's libOpenGL/libGL too (through
//     libGLdispatch, a no-op under OSMesa). libShapeSimRendering defines them
//     first, as forwarders: to libOSMesa's entry while an OSMesa context of
//     ours is current on the thread, else to the next definition (glvnd's,
//     right under EGL). So libOSMesa is no dependency of any binary: it is
//     dlopen'ed (RTLD_LOCAL) when the first OSMesa window makes its context.
//     It pulls libLLVM-15, libz3 and more, whose relocation and page faults cost
//     every process 0.07 s at start-up when it was linked (measured).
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
#include "vtkShapeSimGLEntryPoints.h"

#include "vtk_glew.h"

#define EGL_NO_X11
#define MESA_EGL_NO_X11_HEADERS
#include <EGL/egl.h>

#include <dlfcn.h>
#include <elf.h>
#include <link.h>

#include <atomic>
#include <cstdlib>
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

// The GL entry points of SHAPESIM_GL_ENTRY_POINTS, by index.
enum EntryPoint : int
{
#define SHAPESIM_GL_ENTRY_INDEX(ret, name, params, args) Entry_##name,
  SHAPESIM_GL_ENTRY_POINTS(SHAPESIM_GL_ENTRY_INDEX)
#undef SHAPESIM_GL_ENTRY_INDEX
    EntryPointCount
};

const char* const EntryPointNames[] = {
#define SHAPESIM_GL_ENTRY_NAME(ret, name, params, args) #name,
  SHAPESIM_GL_ENTRY_POINTS(SHAPESIM_GL_ENTRY_NAME)
#undef SHAPESIM_GL_ENTRY_NAME
};

// The definitions after libShapeSimRendering's (glvnd's libOpenGL/libGL),
// looked up on first use.
std::atomic<ProcAddress> NextEntryPoints[EntryPointCount];

ProcAddress NextEntryPoint(int index)
{
  ProcAddress next = NextEntryPoints[index].load(std::memory_order_acquire);
  if (!next)
  {
    next = reinterpret_cast<ProcAddress>(dlsym(RTLD_NEXT, EntryPointNames[index]));
    NextEntryPoints[index].store(next, std::memory_order_release);
  }
  return next;
}

// libOSMesa, dlopen'ed by the first OSMesa window (see 3. above).
struct OSMesaLibrary
{
  vtkShapeSimGLCompatibility::OSMesaFunctions Functions;
  ProcAddress EntryPoints[EntryPointCount] = {};
  std::string Error;
};

// Set once libOSMesa loaded whole; read by the forwarders without a lock
// (CurrentBackend is OSMesa only after it was set).
std::atomic<const OSMesaLibrary*> LoadedOSMesa{ nullptr };

#if SHAPESIM_HAVE_OSMESA
template<typename Function>
bool Resolve(void* handle, const char* name, Function& function, std::string& error)
{
  function = reinterpret_cast<Function>(dlsym(handle, name));
  if (!function && error.empty())
  {
    error = std::string("libOSMesa has no ") + name;
  }
  return function != nullptr;
}

const OSMesaLibrary& LoadOSMesaLibrary()
{
  static const OSMesaLibrary library = []
  {
    OSMesaLibrary loaded;
    // The SONAME first (what the package installs), then the file CMake found.
    void* handle = nullptr;
    std::string failures;
    for (const char* file : { SHAPESIM_OSMESA_SONAME, SHAPESIM_OSMESA_FILE })
    {
      handle = dlopen(file, RTLD_LAZY | RTLD_LOCAL);
      if (handle)
      {
        break;
      }
      const char* why = dlerror();
      failures += std::string(failures.empty() ? "" : "; ") + (why ? why : file);
    }
    if (!handle)
    {
      loaded.Error = "cannot load libOSMesa (" + failures +
                     "; Debian: apt-get install libosmesa6, or use --gl egl)";
      return loaded;
    }
    auto& f = loaded.Functions;
    Resolve(handle, "OSMesaCreateContextAttribs", f.CreateContextAttribs, loaded.Error);
    Resolve(handle, "OSMesaDestroyContext", f.DestroyContext, loaded.Error);
    Resolve(handle, "OSMesaMakeCurrent", f.MakeCurrent, loaded.Error);
    Resolve(handle, "OSMesaGetCurrentContext", f.GetCurrentContext, loaded.Error);
    Resolve(handle, "OSMesaGetProcAddress", f.GetProcAddress, loaded.Error);
    for (int i = 0; i < EntryPointCount; ++i)
    {
      Resolve(handle, EntryPointNames[i], loaded.EntryPoints[i], loaded.Error);
    }
    // A partial library is never used (nor unloaded: nothing of it is bound).
    return loaded;
  }();
  if (library.Error.empty())
  {
    LoadedOSMesa.store(&library, std::memory_order_release);
  }
  return library;
}
#endif

const vtkShapeSimGLCompatibility::OSMesaFunctions* OSMesa()
{
  const OSMesaLibrary* library = LoadedOSMesa.load(std::memory_order_acquire);
  return library ? &library->Functions : nullptr;
}

// Where a forwarder sends its call: libOSMesa's entry while an OSMesa context
// of ours is current on this thread, else the next definition.
inline ProcAddress EntryPointTarget(int index)
{
  if (CurrentBackend == vtkShapeSimGLCompatibility::Backend::OSMesa)
  {
    return LoadedOSMesa.load(std::memory_order_relaxed)->EntryPoints[index];
  }
  return NextEntryPoint(index);
}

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
  const auto* osmesa = OSMesa();
  if (CurrentBackend == Backend::OSMesa && osmesa && osmesa->GetCurrentContext() == CurrentContext)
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

// ---- what the dynamic linker bound a library's calls to ----
#if defined(__x86_64__)
#define SHAPESIM_R_JUMP_SLOT R_X86_64_JUMP_SLOT
#define SHAPESIM_R_GLOB_DAT R_X86_64_GLOB_DAT
#elif defined(__aarch64__)
#define SHAPESIM_R_JUMP_SLOT R_AARCH64_JUMP_SLOT
#define SHAPESIM_R_GLOB_DAT R_AARCH64_GLOB_DAT
#endif

// One question: in the first loaded object whose file name contains Object,
// where does the relocation slot (GOT entry) for Symbol point?
struct BindingQuery
{
  const char* Object = nullptr;
  const char* Symbol = nullptr;
  bool ObjectFound = false;
  bool SlotFound = false;
  // The object's own PLT while a lazy binding has not been resolved yet.
  bool Unbound = false;
  void* Target = nullptr;
  // The object's name as the loader has it (compared with dladdr's after
  // dl_iterate_phdr: dladdr inside its callback takes the loader's lock in
  // the opposite order of a dlopen in another thread, and the two deadlocked
  // in `compare`, whose GL preload runs beside TBB's first dlopen).
  std::string ObjectName;
};

#ifdef SHAPESIM_R_JUMP_SLOT
int FindBinding(struct dl_phdr_info* info, size_t, void* data)
{
  auto* query = static_cast<BindingQuery*>(data);
  if (!info->dlpi_name || !std::strstr(info->dlpi_name, query->Object))
  {
    return 0;
  }
  const ElfW(Dyn)* dynamic = nullptr;
  for (int i = 0; i < info->dlpi_phnum; ++i)
  {
    if (info->dlpi_phdr[i].p_type == PT_DYNAMIC)
    {
      dynamic = reinterpret_cast<const ElfW(Dyn)*>(info->dlpi_addr + info->dlpi_phdr[i].p_vaddr);
    }
  }
  if (!dynamic)
  {
    return 0;
  }
  query->ObjectFound = true;
  // glibc relocates the dynamic section's addresses in place on these
  // architectures; an unrelocated (smaller than the load bias) one is an offset.
  const auto address = [info](ElfW(Addr) value)
  { return value < info->dlpi_addr ? value + info->dlpi_addr : value; };
  const ElfW(Sym)* symbols = nullptr;
  const char* strings = nullptr;
  const ElfW(Rela)* pltRelocations = nullptr;
  size_t pltBytes = 0;
  const ElfW(Rela)* relocations = nullptr;
  size_t bytes = 0;
  bool pltIsRela = true;
  for (const ElfW(Dyn)* entry = dynamic; entry->d_tag != DT_NULL; ++entry)
  {
    switch (entry->d_tag)
    {
      case DT_SYMTAB:
        symbols = reinterpret_cast<const ElfW(Sym)*>(address(entry->d_un.d_ptr));
        break;
      case DT_STRTAB:
        strings = reinterpret_cast<const char*>(address(entry->d_un.d_ptr));
        break;
      case DT_JMPREL:
        pltRelocations = reinterpret_cast<const ElfW(Rela)*>(address(entry->d_un.d_ptr));
        break;
      case DT_PLTRELSZ:
        pltBytes = entry->d_un.d_val;
        break;
      case DT_PLTREL:
        pltIsRela = entry->d_un.d_val == DT_RELA;
        break;
      case DT_RELA:
        relocations = reinterpret_cast<const ElfW(Rela)*>(address(entry->d_un.d_ptr));
        break;
      case DT_RELASZ:
        bytes = entry->d_un.d_val;
        break;
      default:
        break;
    }
  }
  if (!symbols || !strings || !pltIsRela)
  {
    return 1;
  }
  const auto search = [&](const ElfW(Rela) * first, size_t size)
  {
    for (size_t i = 0; first && i < size / sizeof(ElfW(Rela)); ++i)
    {
      const auto type = ELF64_R_TYPE(first[i].r_info);
      if (type != SHAPESIM_R_JUMP_SLOT && type != SHAPESIM_R_GLOB_DAT)
      {
        continue;
      }
      const char* name = strings + symbols[ELF64_R_SYM(first[i].r_info)].st_name;
      if (std::strcmp(name, query->Symbol) != 0)
      {
        continue;
      }
      query->SlotFound = true;
      query->Target = *reinterpret_cast<void* const*>(info->dlpi_addr + first[i].r_offset);
      query->ObjectName = info->dlpi_name;
      return true;
    }
    return false;
  };
  if (!search(pltRelocations, pltBytes))
  {
    search(relocations, bytes);
  }
  return 1;
}
#endif

// `file` without "..", symbolic links resolved (for messages and comparisons).
std::string RealPath(const char* file)
{
  char* resolved = file ? realpath(file, nullptr) : nullptr;
  const std::string path = resolved ? resolved : (file ? file : "");
  std::free(resolved);
  return path;
}

// The file of the object that calls of `symbol` from `object` reach: read
// from the slot when bound, else (lazy binding, not called yet) the
// process-wide look-up from here, which is the global load order the slot
// will be bound by. Empty when `object` is not loaded or makes no such call.
std::string BoundLibrary(const char* object, const char* symbol)
{
  BindingQuery query;
  query.Object = object;
  query.Symbol = symbol;
#ifdef SHAPESIM_R_JUMP_SLOT
  dl_iterate_phdr(&FindBinding, &query);
#endif
  if (!query.ObjectFound || !query.SlotFound)
  {
    return std::string();
  }
  Dl_info slot{};
  query.Unbound = !query.Target || (dladdr(query.Target, &slot) && slot.dli_fname &&
                                     query.ObjectName == slot.dli_fname);
  void* target = query.Unbound ? dlsym(RTLD_DEFAULT, symbol) : query.Target;
  Dl_info info{};
  if (!target || !dladdr(target, &info) || !info.dli_fname)
  {
    return "(unresolved)";
  }
  return RealPath(info.dli_fname);
}

std::string LibraryOf(const void* address)
{
  Dl_info info{};
  return dladdr(address, &info) && info.dli_fname ? RealPath(info.dli_fname) : std::string();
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
        OSMesa()->GetProcAddress(reinterpret_cast<const char*>(name)));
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

  // The GL 1.x forwarders (see 3. above). Without a next definition (no libGL
  // in the process) a call does nothing and returns zero.
#define SHAPESIM_GL_FORWARDER(ret, name, params, args)                                             \
  __attribute__((visibility("default"))) ret GLAPIENTRY name params                                \
  {                                                                                                \
    using Result = ret;                                                                            \
    const auto forwardTo =                                                                         \
      reinterpret_cast<Result(GLAPIENTRY*) params>(EntryPointTarget(Entry_##name));                \
    return forwardTo ? forwardTo args : Result();                                                  \
  }
  SHAPESIM_GL_ENTRY_POINTS(SHAPESIM_GL_FORWARDER)
#undef SHAPESIM_GL_FORWARDER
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
    OSMesa()->MakeCurrent(nullptr, nullptr, 0, 0, 0);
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

bool IsOSMesaBuilt()
{
  return SHAPESIM_HAVE_OSMESA != 0;
}

std::string OSMesaNotBuiltMessage()
{
  return "not built (ShapeSim was configured without OSMesa, SHAPESIM_ENABLE_OSMESA=OFF; "
         "Mesa 25.1 removed it): use egl";
}

const OSMesaFunctions* LoadOSMesa(std::string& errorMessage)
{
#if !SHAPESIM_HAVE_OSMESA
  errorMessage = "OSMesa is " + OSMesaNotBuiltMessage();
  return nullptr;
#else
  const OSMesaLibrary& library = LoadOSMesaLibrary();
  if (!library.Error.empty())
  {
    errorMessage = library.Error;
    return nullptr;
  }
  return &library.Functions;
#endif
}

const OSMesaFunctions* GetLoadedOSMesa()
{
  return OSMesa();
}

int GetForwardedEntryPointCount()
{
  return EntryPointCount;
}

const char* GetForwardedEntryPointName(int index)
{
  return index >= 0 && index < EntryPointCount ? EntryPointNames[index] : nullptr;
}

bool OSMesaEntryPointsInEffect(std::string& errorMessage)
{
#if !SHAPESIM_HAVE_OSMESA
  errorMessage = "OSMesa is " + OSMesaNotBuiltMessage();
  return false;
#else
  // The process-wide look-up of glClear must land in ShapeSim's forwarder,
  // which alone can reach libOSMesa (loaded RTLD_LOCAL, see 3. above).
  const std::string own = LibraryOf(reinterpret_cast<const void*>(&GetGlewInitCalls));
  void* global = dlsym(RTLD_DEFAULT, "glClear");
  const std::string first = global ? LibraryOf(global) : std::string();
  if (!first.empty() && first == own)
  {
    return true;
  }
  errorMessage = "GL functions resolve to " + (first.empty() ? std::string("?") : first) +
                 " before " + own +
                 " (libShapeSimRendering must be loaded before libGL/libOpenGL: link "
                 "ShapeSim::Rendering before other GL libraries)";
  return false;
#endif
}

bool InterpositionInEffect(Backend backend, std::string& errorMessage)
{
  static const char* const loadOrderAdvice =
    " (load order: libShapeSimRendering must be loaded before libvtkRenderingOpenGL2, libGLEW "
    "and libGL; in Python import shapesim before vtkmodules.vtkRenderingOpenGL2 or vtk, in C++ "
    "link ShapeSim::Rendering before VTK's rendering libraries)";
  const std::string own = LibraryOf(reinterpret_cast<const void*>(&GetGlewInitCalls));
  const struct
  {
    const char* Object;
    const char* Symbol;
  } wrapped[] = { { "libvtkRenderingOpenGL2", "glewInit" }, { "libGLEW", "glXGetProcAddressARB" } };
  for (const auto& call : wrapped)
  {
    const std::string bound = BoundLibrary(call.Object, call.Symbol);
    if (!bound.empty() && bound != own)
    {
      errorMessage = std::string(call.Object) + "'s " + call.Symbol + " is bound to " + bound +
                     ", not to ShapeSim's wrapper in " + own + loadOrderAdvice;
      return false;
    }
  }
  if (backend != Backend::OSMesa)
  {
    return true;
  }
#if !SHAPESIM_HAVE_OSMESA
  errorMessage = "OSMesa is " + OSMesaNotBuiltMessage();
  return false;
#else
  // GL 1.x entry points VTK calls directly must be ShapeSim's forwarders:
  // glvnd's would be no-ops under OSMesa.
  for (const char* symbol : { "glClear", "glReadPixels", "glGetIntegerv", "glViewport" })
  {
    const std::string bound = BoundLibrary("libvtkRenderingOpenGL2", symbol);
    if (!bound.empty() && bound != own)
    {
      errorMessage = std::string("libvtkRenderingOpenGL2's ") + symbol + " is bound to " + bound +
                     ", not to ShapeSim's forwarder in " + own + loadOrderAdvice;
      return false;
    }
  }
  return OSMesaEntryPointsInEffect(errorMessage);
#endif
}

std::string InterpositionFailureMessage()
{
  return "ShapeSim's glewInit/glXGetProcAddressARB wrappers are not in effect "
         "(libShapeSimRendering must be loaded before libGLEW and libGL: link "
         "ShapeSim::Rendering directly, before VTK's rendering libraries)";
}
}
