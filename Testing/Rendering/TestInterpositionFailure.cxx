// The interposition checked before the first GL call, forced to fail: run by
// ctest with a system GL library preloaded (LD_PRELOAD), so it precedes
// libShapeSimRendering in the process's symbol look-up order, as when a
// Python script imports vtkmodules.vtkRenderingOpenGL2 before shapesim.
//  - SHAPESIM_TEST_PRELOADED=glew: libGLEW's glewInit wins over ShapeSim's
//    wrapper; both backends must refuse cleanly (a message naming the binding
//    and the load order), the z-buffer field too, and nothing may crash.
//  - SHAPESIM_TEST_PRELOADED=opengl: glvnd's libOpenGL defines glClear & co.
//    first; OSMesa must refuse (its GL 1.x calls would be no-ops or crash),
//    EGL, whose calls go through glvnd anyway, must still render.
#include "ShapeSimTestGLBackends.h"

#include "vtkShapeSimEGLRenderWindow.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimGLCompatibility.h"
#include "vtkShapeSimRenderWindowFactory.h"
#include "vtkShapeSimSignedDistanceField.h"

#include "vtkCommand.h"
#include "vtkCubeSource.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkRenderWindow.h"
#include "vtkSmartPointer.h"
#include "vtkTriangleFilter.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <dlfcn.h>
#include <string>

namespace
{
// The factory's window for `backend`; the factory's error message in `error`.
vtkSmartPointer<vtkRenderWindow> CreateWindowFor(const std::string& backend, std::string& error)
{
  vtkNew<vtkShapeSimRenderWindowFactory> factory;
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(factory);
  auto window = factory->CreateRenderWindow(backend);
  error = errors->GetFirstError();
  return window;
}

std::string Preloaded()
{
  const char* value = std::getenv("SHAPESIM_TEST_PRELOADED");
  return value ? value : "";
}

// The file the process-wide look-up of `symbol` lands in.
std::string DefiningLibrary(const char* symbol)
{
  Dl_info info{};
  void* address = dlsym(RTLD_DEFAULT, symbol);
  return address && dladdr(address, &info) && info.dli_fname ? info.dli_fname : "";
}

struct FieldRun
{
  unsigned long ErrorCode = 0;
  std::string Error;
  bool HasField = false;
};

FieldRun ZBufferField(const std::string& gl)
{
  vtkNew<vtkCubeSource> cube;
  vtkNew<vtkTriangleFilter> triangles;
  triangles->SetInputConnection(cube->GetOutputPort());
  vtkNew<vtkShapeSimSignedDistanceField> field;
  vtkNew<vtkShapeSimErrorObserver> observer;
  observer->ObserveErrorsOf(field);
  field->SetInputConnection(triangles->GetOutputPort());
  field->SetResolution(16);
  field->SetBackendToZBuffer();
  field->SetRenderBackend(gl.c_str());
  field->Update();
  FieldRun run;
  run.ErrorCode = field->GetErrorCode();
  run.Error = observer->GetFirstError();
  run.HasField = field->GetOutput()->GetPointData()->GetArray("SignedDistance") != nullptr;
  return run;
}
}

TEST(InterpositionFailure, GlewFirstRefusesBothBackendsCleanly)
{
  if (Preloaded() != "glew")
  {
    GTEST_SKIP() << "run with SHAPESIM_TEST_PRELOADED=glew and libGLEW in LD_PRELOAD";
  }
  // The precondition the test forces: glewInit resolves to libGLEW, not ShapeSim.
  ASSERT_NE(DefiningLibrary("glewInit").find("libGLEW"), std::string::npos)
    << DefiningLibrary("glewInit");
  for (const std::string& backend : shapesim_testing::BuiltGLBackends())
  {
    std::string why;
    const auto which = backend == "osmesa" ? vtkShapeSimGLCompatibility::Backend::OSMesa
                                           : vtkShapeSimGLCompatibility::Backend::EGL;
    EXPECT_FALSE(vtkShapeSimGLCompatibility::InterpositionInEffect(which, why)) << backend;
    EXPECT_NE(why.find("glewInit is bound to"), std::string::npos) << why;
    EXPECT_NE(why.find("load order"), std::string::npos) << why;

    std::string error;
    const unsigned long lookUps = vtkShapeSimGLCompatibility::GetProcAddressCalls();
    auto window = CreateWindowFor(backend, error);
    EXPECT_EQ(window, nullptr) << backend;
    EXPECT_NE(error.find("glewInit is bound to"), std::string::npos) << error;
    // Refused before any GL initialisation: GLEW's glewInit would have looked
    // GL functions up through ShapeSim's glXGetProcAddressARB (still ours).
    EXPECT_EQ(vtkShapeSimGLCompatibility::GetProcAddressCalls(), lookUps);

    const FieldRun field = ZBufferField(backend);
    EXPECT_EQ(field.ErrorCode, static_cast<unsigned long>(vtkShapeSimErrorCode::NoGraphicsContext));
    EXPECT_NE(field.Error.find("load order"), std::string::npos) << field.Error;
    EXPECT_FALSE(field.HasField);
  }
  // A window made directly says it the way algorithms do: one ErrorEvent and
  // the NoGraphicsContext code.
  vtkNew<vtkShapeSimEGLRenderWindow> window;
  vtkNew<vtkShapeSimErrorObserver> errors;
  window->AddObserver(vtkCommand::ErrorEvent, errors);
  EXPECT_EQ(window->GetErrorCode(), 0u);
  window->Render();
  EXPECT_FALSE(window->IsInitialized());
  EXPECT_EQ(
    window->GetErrorCode(), static_cast<unsigned long>(vtkShapeSimErrorCode::NoGraphicsContext));
  ASSERT_EQ(errors->GetErrors().size(), 1u);
  EXPECT_EQ(
    errors->GetFirstError().rfind("EGL: libvtkRenderingOpenGL2's glewInit is bound to", 0), 0u)
    << errors->GetFirstError();
}

TEST(InterpositionFailure, LibOpenGLFirstRefusesOSMesaAndEGLStillRenders)
{
  if (Preloaded() != "opengl")
  {
    GTEST_SKIP() << "run with SHAPESIM_TEST_PRELOADED=opengl and libOpenGL in LD_PRELOAD";
  }
  ASSERT_NE(DefiningLibrary("glClear").find("libOpenGL"), std::string::npos)
    << DefiningLibrary("glClear");
  // glewInit is still ShapeSim's: the failure is OSMesa's alone.
  EXPECT_NE(DefiningLibrary("glewInit").find("libShapeSimRendering"), std::string::npos)
    << DefiningLibrary("glewInit");
  if (shapesim_testing::OSMesaBuilt())
  {
    std::string error;
    auto osmesa = CreateWindowFor("osmesa", error);
    EXPECT_EQ(osmesa, nullptr);
    EXPECT_NE(error.find("libOpenGL"), std::string::npos) << error;
    const FieldRun field = ZBufferField("osmesa");
    EXPECT_EQ(field.ErrorCode, static_cast<unsigned long>(vtkShapeSimErrorCode::NoGraphicsContext));
    EXPECT_FALSE(field.HasField);
  }
  const FieldRun egl = ZBufferField("egl");
  EXPECT_EQ(egl.ErrorCode, 0u) << egl.Error;
  EXPECT_TRUE(egl.HasField);
}
