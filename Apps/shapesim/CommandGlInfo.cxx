// shapesim glinfo: creates an off-screen OpenGL context the way the z-buffer
// distance field does and reports what it runs on. Exit 1 when no context can
// be made (the machine's fault, not the input's), 2 for an unknown --gl value.
// A build without OSMesa (SHAPESIM_ENABLE_OSMESA=OFF) also lists it as not
// built ("not_built" in --json), and `--gl osmesa` fails saying so.
#include "ShapeSimApp.h"

#include "vtkNew.h"
#include "vtkRenderWindow.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimRenderWindowFactory.h"
#include "vtkSmartPointer.h"

#include <chrono>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

namespace shapesim
{
namespace
{
struct GlInfoOptions
{
  CommonOptions Common;
  std::string Backend;
};
}

Command RegisterGlInfoCommand(CLI::App& app)
{
  auto options = std::make_shared<GlInfoOptions>();
  CLI::App* sub = app.add_subcommand("glinfo",
    "Create an off-screen OpenGL context (no X display needed) and print its backend, "
    "vendor, renderer and version");
  sub->add_option("--gl",
    options->Backend,
    "OpenGL backend: osmesa, egl or auto (default: $SHAPESIM_GL, else auto = EGL, then "
    "OSMesa)");
  AddCommonOptions(sub, options->Common);

  auto run = [options]() -> int
  {
    const std::string backend = vtkShapeSimRenderWindowFactory::ResolveBackend(options->Backend);
    vtkNew<vtkShapeSimRenderWindowFactory> factory;
    vtkNew<vtkShapeSimErrorObserver> errors;
    errors->ObserveErrorsOf(factory);
    if (!vtkShapeSimRenderWindowFactory::IsKnownBackend(backend))
    {
      factory->CreateRenderWindow(options->Backend);
      throw UsageError("--gl: " + errors->GetFirstError());
    }
    const auto start = std::chrono::steady_clock::now();
    vtkSmartPointer<vtkRenderWindow> window = factory->CreateRenderWindow(backend);
    if (!window)
    {
      // Not bad input and not a bug: the machine offers no usable context.
      std::cerr << "shapesim: error: " << errors->GetFirstError() << std::endl;
      return ExitCode::InternalFailure;
    }
    const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    vtkShapeSimRenderWindowFactory::GLInfo info;
    if (!vtkShapeSimRenderWindowFactory::QueryGLInfo(window, info))
    {
      std::cerr << "shapesim: error: the " << backend
                << " context was created but does not answer glGetString" << std::endl;
      return ExitCode::InternalFailure;
    }
    Log(options->Common, "requested backend '" + backend + "', got '" + info.Backend + "'");
    // Backends this build left out (only OSMesa can be): listed only when
    // there are any, so a full build prints what it always did.
    std::vector<std::string> notBuilt;
    for (const auto& name : vtkShapeSimRenderWindowFactory::GetBackendNames())
    {
      if (!vtkShapeSimRenderWindowFactory::IsBackendBuilt(name))
      {
        notBuilt.push_back(name);
      }
    }
    if (options->Common.Json)
    {
      nlohmann::json report = { { "requested", backend },
        { "backend", info.Backend },
        { "platform", info.Platform.empty() ? nlohmann::json() : nlohmann::json(info.Platform) },
        { "vendor", info.Vendor },
        { "renderer", info.Renderer },
        { "version", info.Version },
        { "create_seconds", seconds } };
      if (!notBuilt.empty())
      {
        report["not_built"] = notBuilt;
      }
      PrintJson(report);
    }
    else
    {
      std::cout << "backend:  " << info.Backend
                << (info.Platform.empty() ? "" : " (" + info.Platform + ")") << "\n"
                << "vendor:   " << info.Vendor << "\n"
                << "renderer: " << info.Renderer << "\n"
                << "version:  " << info.Version << std::endl;
      for (const auto& name : notBuilt)
      {
        std::cout << "not built: " << name << " (configured with SHAPESIM_ENABLE_OSMESA=OFF)"
                  << std::endl;
      }
    }
    return ExitCode::Success;
  };
  return { sub, run };
}
}
