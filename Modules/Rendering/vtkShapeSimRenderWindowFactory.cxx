#include "vtkShapeSimRenderWindowFactory.h"

#include "vtkShapeSimEGLRenderWindow.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimGLCompatibility.h"
#if SHAPESIM_HAVE_OSMESA
#include "vtkShapeSimOSMesaRenderWindow.h"
#endif

#include "vtkCommand.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkRenderWindow.h"
#include "vtk_glew.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>

vtkStandardNewMacro(vtkShapeSimRenderWindowFactory);

namespace
{
// The last error `errors` collected, without VTK's "ERROR: In <file>, line
// <n>\n<class> (<ptr>): " header (as vtkShapeSimErrorObserver::GetFirstError).
std::string LastError(const vtkShapeSimErrorObserver* errors)
{
  std::string text = errors->GetErrors().empty() ? std::string() : errors->GetErrors().back();
  const auto newline = text.rfind('\n');
  if (newline != std::string::npos)
  {
    text = text.substr(newline + 1);
  }
  const auto colon = text.find("): ");
  return colon == std::string::npos ? text : text.substr(colon + 3);
}

// Creates and initialises one backend's window. Its errors are collected, not
// shown: the failure text is the window's last error (its summary, after any
// of VTK's own), which the factory's own error repeats.
template<typename Window>
vtkSmartPointer<vtkRenderWindow> TryCreate(std::string& errorMessage)
{
  vtkNew<vtkShapeSimErrorObserver> errors;
  auto window = vtkSmartPointer<Window>::New();
  const unsigned long tag = window->AddObserver(vtkCommand::ErrorEvent, errors);
  window->Initialize();
  window->RemoveObserver(tag);
  if (!window->IsInitialized())
  {
    errorMessage = LastError(errors);
    return nullptr;
  }
  errorMessage.clear();
  return window;
}

// OSMesa's window, or the reason there is none in a build without OSMesa.
vtkSmartPointer<vtkRenderWindow> TryCreateOSMesa(std::string& errorMessage)
{
#if SHAPESIM_HAVE_OSMESA
  return TryCreate<vtkShapeSimOSMesaRenderWindow>(errorMessage);
#else
  errorMessage = "OSMesa: " + vtkShapeSimGLCompatibility::OSMesaNotBuiltMessage();
  return nullptr;
#endif
}

std::string Lower(std::string text)
{
  std::transform(text.begin(),
    text.end(),
    text.begin(),
    [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

std::string JoinNames()
{
  std::string names;
  for (const auto& name : vtkShapeSimRenderWindowFactory::GetBackendNames())
  {
    names += (names.empty() ? "" : ", ") + name;
  }
  return names;
}
}

void vtkShapeSimRenderWindowFactory::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Backends: " << JoinNames() << "\n";
  os << indent << "OSMesaBuilt: " << (IsBackendBuilt("osmesa") ? "yes" : "no") << "\n";
}

std::vector<std::string> vtkShapeSimRenderWindowFactory::GetBackendNames()
{
  return { "osmesa", "egl", "auto" };
}

std::string vtkShapeSimRenderWindowFactory::ResolveBackend(const std::string& backend)
{
  if (!backend.empty())
  {
    return Lower(backend);
  }
  const char* environment = std::getenv("SHAPESIM_GL");
  if (environment && *environment)
  {
    return Lower(environment);
  }
  return "auto";
}

bool vtkShapeSimRenderWindowFactory::IsKnownBackend(const std::string& backend)
{
  const auto names = GetBackendNames();
  return std::find(names.begin(), names.end(), ResolveBackend(backend)) != names.end();
}

bool vtkShapeSimRenderWindowFactory::IsBackendBuilt(const std::string& backend)
{
  const std::string resolved = ResolveBackend(backend);
  if (!IsKnownBackend(resolved))
  {
    return false;
  }
  return resolved != "osmesa" || vtkShapeSimGLCompatibility::IsOSMesaBuilt();
}

vtkSmartPointer<vtkRenderWindow> vtkShapeSimRenderWindowFactory::CreateRenderWindow(
  const std::string& backend)
{
  const std::string resolved = ResolveBackend(backend);
  if (!IsKnownBackend(resolved))
  {
    const std::string origin = backend.empty() ? " (from SHAPESIM_GL)" : "";
    vtkErrorMacro(<< "unknown OpenGL backend '" << resolved << "'" << origin
                  << "; allowed: " << JoinNames());
    return nullptr;
  }
  std::string error;
  vtkSmartPointer<vtkRenderWindow> window;
  if (resolved == "osmesa")
  {
    window = TryCreateOSMesa(error);
  }
  else if (resolved == "egl")
  {
    window = TryCreate<vtkShapeSimEGLRenderWindow>(error);
  }
  else
  {
    // auto: EGL first, it is the long-term path (Mesa 25.1 dropped OSMesa).
    std::string eglError, osmesaError;
    window = TryCreate<vtkShapeSimEGLRenderWindow>(eglError);
    if (!window)
    {
      window = TryCreateOSMesa(osmesaError);
    }
    error = "no OpenGL context could be created: " + eglError + "; " + osmesaError;
  }
  if (!window)
  {
    vtkErrorMacro(<< error);
  }
  return window;
}

void vtkShapeSimRenderWindowFactory::PreloadBackend(const char* backend)
{
  vtkNew<vtkShapeSimRenderWindowFactory> factory;
  vtkNew<vtkShapeSimErrorObserver> quiet;
  quiet->ObserveErrorsOf(factory);
  factory->CreateRenderWindow(backend ? backend : "");
}

vtkRenderWindow* vtkShapeSimRenderWindowFactory::NewRenderWindow(const char* backend)
{
  vtkSmartPointer<vtkRenderWindow> window = this->CreateRenderWindow(backend ? backend : "");
  if (window)
  {
    window->Register(nullptr);
  }
  return window;
}

std::string vtkShapeSimRenderWindowFactory::DescribeGL(vtkRenderWindow* window)
{
  GLInfo info;
  if (!QueryGLInfo(window, info))
  {
    return std::string();
  }
  return info.Backend + "|" + info.Platform + "|" + info.Vendor + "|" + info.Renderer + "|" +
         info.Version;
}

std::string vtkShapeSimRenderWindowFactory::GetBackendOf(vtkRenderWindow* window)
{
#if SHAPESIM_HAVE_OSMESA
  if (vtkShapeSimOSMesaRenderWindow::SafeDownCast(window))
  {
    return "osmesa";
  }
#endif
  if (vtkShapeSimEGLRenderWindow::SafeDownCast(window))
  {
    return "egl";
  }
  return "";
}

bool vtkShapeSimRenderWindowFactory::QueryGLInfo(vtkRenderWindow* window, GLInfo& info)
{
  info = GLInfo();
  info.Backend = GetBackendOf(window);
  if (info.Backend.empty())
  {
    return false;
  }
  if (auto egl = vtkShapeSimEGLRenderWindow::SafeDownCast(window))
  {
    info.Platform = egl->GetPlatform();
  }
  window->MakeCurrent();
  if (!window->IsCurrent())
  {
    return false;
  }
  const auto text = [](GLenum name)
  {
    const auto* value = reinterpret_cast<const char*>(glGetString(name));
    return std::string(value ? value : "");
  };
  info.Vendor = text(GL_VENDOR);
  info.Renderer = text(GL_RENDERER);
  info.Version = text(GL_VERSION);
  return !info.Version.empty();
}
