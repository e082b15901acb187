#include "vtkShapeSimEGLRenderWindow.h"

#include "vtkShapeSimGLCompatibility.h"

#include "vtkObjectFactory.h"
#include "vtk_glew.h"

#define EGL_NO_X11
#define MESA_EGL_NO_X11_HEADERS
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <algorithm>
#include <sstream>
#include <vector>

vtkStandardNewMacro(vtkShapeSimEGLRenderWindow);

namespace
{
std::string EGLErrorName(EGLint code)
{
  switch (code)
  {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_CURRENT_SURFACE:
      return "EGL_BAD_CURRENT_SURFACE";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_NATIVE_PIXMAP:
      return "EGL_BAD_NATIVE_PIXMAP";
    case EGL_BAD_NATIVE_WINDOW:
      return "EGL_BAD_NATIVE_WINDOW";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE:
      return "EGL_BAD_SURFACE";
    case EGL_CONTEXT_LOST:
      return "EGL_CONTEXT_LOST";
    default:
      break;
  }
  std::ostringstream text;
  text << "EGL error 0x" << std::hex << code;
  return text.str();
}

std::string Failed(const char* what)
{
  return std::string(what) + " failed (" + EGLErrorName(eglGetError()) + ")";
}

bool HasExtension(const char* extensions, const std::string& name)
{
  if (!extensions)
  {
    return false;
  }
  std::istringstream words(extensions);
  std::string word;
  while (words >> word)
  {
    if (word == name)
    {
      return true;
    }
  }
  return false;
}

// Displays are never terminated by a window. EGL hands every window of a
// process the same display, eglTerminate is not reference counted, and
// measured on Mesa 22.3: each initialise/terminate cycle reloads the driver
// (20-40 ms) and loses 112 bytes inside it, while a display kept initialised
// costs nothing further; Mesa and glvnd tear it down at process exit.
}

struct vtkShapeSimEGLRenderWindow::Internals
{
  EGLDisplay Display = EGL_NO_DISPLAY;
  EGLConfig Config = nullptr;
  EGLContext Context = EGL_NO_CONTEXT;
  EGLSurface Surface = EGL_NO_SURFACE;
  bool UsePbuffer = true;
  int SurfaceSize[2] = { 0, 0 };
};

vtkShapeSimEGLRenderWindow::vtkShapeSimEGLRenderWindow()
  : Internal(new Internals)
{
  this->SetWindowName("ShapeSim EGL");
  // No window to show: VTK renders into its framebuffer objects only.
  this->ShowWindow = false;
  this->UseOffScreenBuffers = true;
  // Depth read-back must be the rasterised depth, not a multisample resolve.
  this->MultiSamples = 0;
  this->ReadyForRendering = true;
  this->Mapped = 1;
}

vtkShapeSimEGLRenderWindow::~vtkShapeSimEGLRenderWindow()
{
  // The base destructor's Finalize() would run without our context.
  this->Finalize();
}

void vtkShapeSimEGLRenderWindow::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Platform: " << this->Platform << "\n";
  os << indent << "Context: " << this->Internal->Context << "\n";
}

bool vtkShapeSimEGLRenderWindow::CreateContext()
{
  auto& in = *this->Internal;
  const char* clientExtensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  const auto getPlatformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
    eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!clientExtensions || !getPlatformDisplay)
  {
    this->ReportFailure("EGL: libEGL offers no eglGetPlatformDisplayEXT (no EGL driver?)");
    return false;
  }

  // Candidate displays, best first: EGL devices (GPUs without X, or Mesa's
  // software device), then Mesa's surfaceless platform.
  std::vector<std::pair<std::string, EGLDisplay>> candidates;
  std::vector<std::string> failures;
  if (HasExtension(clientExtensions, "EGL_EXT_platform_device"))
  {
    const auto queryDevices =
      reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
    EGLint count = 0;
    if (queryDevices && queryDevices(0, nullptr, &count) && count > 0)
    {
      std::vector<EGLDeviceEXT> devices(static_cast<size_t>(count));
      if (queryDevices(count, devices.data(), &count))
      {
        for (EGLint i = 0; i < count; ++i)
        {
          EGLDisplay display = getPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
          if (display != EGL_NO_DISPLAY)
          {
            candidates.emplace_back("device", display);
          }
        }
      }
    }
    if (candidates.empty())
    {
      failures.push_back("device platform: no usable EGL device");
    }
  }
  if (HasExtension(clientExtensions, "EGL_MESA_platform_surfaceless"))
  {
    EGLDisplay display =
      getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display != EGL_NO_DISPLAY)
    {
      candidates.emplace_back("surfaceless", display);
    }
    else
    {
      failures.push_back("surfaceless platform: " + Failed("eglGetPlatformDisplayEXT"));
    }
  }
  if (candidates.empty() && failures.empty())
  {
    failures.push_back("libEGL supports neither EGL_EXT_platform_device nor "
                       "EGL_MESA_platform_surfaceless");
  }

  const EGLint configAttributes[] = { EGL_SURFACE_TYPE,
    EGL_PBUFFER_BIT,
    EGL_RED_SIZE,
    8,
    EGL_GREEN_SIZE,
    8,
    EGL_BLUE_SIZE,
    8,
    EGL_ALPHA_SIZE,
    8,
    EGL_DEPTH_SIZE,
    24,
    EGL_RENDERABLE_TYPE,
    EGL_OPENGL_BIT,
    EGL_NONE };
  // Same without a surface type, for displays that only render surfaceless.
  const EGLint* surfacelessConfigAttributes = configAttributes + 2;
  const EGLint contextAttributes[] = { EGL_CONTEXT_MAJOR_VERSION,
    3,
    EGL_CONTEXT_MINOR_VERSION,
    2,
    EGL_CONTEXT_OPENGL_PROFILE_MASK,
    EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
    EGL_NONE };

  for (const auto& candidate : candidates)
  {
    const std::string& platform = candidate.first;
    EGLDisplay display = candidate.second;
    EGLint major = 0, minor = 0;
    if (!eglInitialize(display, &major, &minor))
    {
      failures.push_back(platform + ": " + Failed("eglInitialize"));
      continue;
    }
    if (!eglBindAPI(EGL_OPENGL_API))
    {
      failures.push_back(platform + ": " + Failed("eglBindAPI(EGL_OPENGL_API)"));
      continue;
    }
    EGLConfig config = nullptr;
    EGLint configs = 0;
    bool pbuffer = true;
    if (!eglChooseConfig(display, configAttributes, &config, 1, &configs) || configs < 1)
    {
      pbuffer = false;
      const bool surfaceless =
        HasExtension(eglQueryString(display, EGL_EXTENSIONS), "EGL_KHR_surfaceless_context");
      if (!surfaceless ||
          !eglChooseConfig(display, surfacelessConfigAttributes, &config, 1, &configs) ||
          configs < 1)
      {
        failures.push_back(platform + ": no RGBA8/depth-24 OpenGL config");
        continue;
      }
    }
    EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, contextAttributes);
    if (context == EGL_NO_CONTEXT)
    {
      failures.push_back(platform + ": " + Failed("eglCreateContext (OpenGL 3.2 core)"));
      continue;
    }
    in.Display = display;
    in.Config = config;
    in.Context = context;
    in.UsePbuffer = pbuffer;
    this->Platform = platform;
    return true;
  }

  std::string message = "EGL:";
  for (size_t i = 0; i < failures.size(); ++i)
  {
    message += (i ? "; " : " ") + failures[i];
  }
  this->ReportFailure(message);
  return false;
}

bool vtkShapeSimEGLRenderWindow::Bind()
{
  auto& in = *this->Internal;
  const int width = std::max(1, this->Size[0]);
  const int height = std::max(1, this->Size[1]);
  const bool sizeOk = !in.UsePbuffer || (in.SurfaceSize[0] == width && in.SurfaceSize[1] == height);
  if (sizeOk && eglGetCurrentContext() == in.Context)
  {
    vtkShapeSimGLCompatibility::NoteCurrent(vtkShapeSimGLCompatibility::Backend::EGL, in.Context);
    return true;
  }
  // eglGetCurrentContext answers for the thread's bound API only.
  if (eglQueryAPI() != EGL_OPENGL_API)
  {
    eglBindAPI(EGL_OPENGL_API);
  }
  EGLSurface old = EGL_NO_SURFACE;
  if (!sizeOk)
  {
    const EGLint attributes[] = { EGL_WIDTH, width, EGL_HEIGHT, height, EGL_NONE };
    EGLSurface surface = eglCreatePbufferSurface(in.Display, in.Config, attributes);
    if (surface == EGL_NO_SURFACE)
    {
      this->ReportFailure("EGL: " + Failed("eglCreatePbufferSurface"));
      return false;
    }
    old = in.Surface;
    in.Surface = surface;
    in.SurfaceSize[0] = width;
    in.SurfaceSize[1] = height;
  }
  if (!eglMakeCurrent(in.Display, in.Surface, in.Surface, in.Context))
  {
    this->ReportFailure("EGL: " + Failed("eglMakeCurrent"));
    return false;
  }
  if (old != EGL_NO_SURFACE)
  {
    eglDestroySurface(in.Display, old);
  }
  vtkShapeSimGLCompatibility::NoteCurrent(vtkShapeSimGLCompatibility::Backend::EGL, in.Context);
  return true;
}

bool vtkShapeSimEGLRenderWindow::HasContext() const
{
  return this->Internal->Context != EGL_NO_CONTEXT;
}

void vtkShapeSimEGLRenderWindow::MakeCurrent()
{
  if (this->Internal->Context == EGL_NO_CONTEXT)
  {
    return;
  }
  vtkShapeSimGLCompatibility::ReleaseOtherBackend(vtkShapeSimGLCompatibility::Backend::EGL);
  if (!this->Bind())
  {
    return;
  }
  std::string message;
  if (this->Initialized &&
      !vtkShapeSimGLCompatibility::EnsureGlewFor(vtkShapeSimGLCompatibility::Backend::EGL, message))
  {
    this->ReportFailure("EGL: " + message);
  }
}

bool vtkShapeSimEGLRenderWindow::IsCurrent()
{
  return this->Internal->Context != EGL_NO_CONTEXT &&
         eglGetCurrentContext() == this->Internal->Context;
}

void vtkShapeSimEGLRenderWindow::ReleaseCurrent()
{
  if (this->IsCurrent())
  {
    eglMakeCurrent(this->Internal->Display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }
  vtkShapeSimGLCompatibility::NoteReleased(this->Internal->Context);
}

void vtkShapeSimEGLRenderWindow::Finalize()
{
  auto& in = *this->Internal;
  if (in.Context == EGL_NO_CONTEXT)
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
  eglDestroyContext(in.Display, in.Context);
  if (in.Surface != EGL_NO_SURFACE)
  {
    eglDestroySurface(in.Display, in.Surface);
  }
  in = Internals();
  this->Initialized = false;
}

void vtkShapeSimEGLRenderWindow::SetSize(int width, int height)
{
  this->Superclass::SetSize(width, height);
  // Keep the pbuffer the window's size (VTK sizes its framebuffers itself).
  if (this->IsCurrent())
  {
    this->Bind();
  }
}

int vtkShapeSimEGLRenderWindow::SupportsOpenGL()
{
  this->Initialize();
  return this->Initialized ? 1 : 0;
}

void* vtkShapeSimEGLRenderWindow::GetGenericDisplayId()
{
  return this->Internal->Display;
}

void* vtkShapeSimEGLRenderWindow::GetGenericContext()
{
  return this->Internal->Context;
}

void* vtkShapeSimEGLRenderWindow::GetGenericDrawable()
{
  return this->Internal->Surface;
}
