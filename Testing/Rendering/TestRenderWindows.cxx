// ShapeSim's off-screen render windows (OSMesa, EGL) with no X display:
// read-back depth against the analytic depth of a sphere under an
// orthographic camera, colour read-back, resizing, both backends in one
// process, many windows in a loop, backend selection and its errors.
#include "vtkShapeSimEGLRenderWindow.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimGLCompatibility.h"
#if SHAPESIM_HAVE_OSMESA
#include "vtkShapeSimOSMesaRenderWindow.h"
#endif
#include "vtkShapeSimRenderWindowFactory.h"

#include "ShapeSimTestGLBackends.h"

#include "vtkActor.h"
#include "vtkCamera.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPolyDataMapper.h"
#include "vtkProperty.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSmartPointer.h"
#include "vtkSphereSource.h"
#include "vtkWindowToImageFilter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <dlfcn.h>
#include <fstream>
#include <link.h>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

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

// Scene: a unit sphere at the origin, camera on +z looking down -z,
// orthographic, clipping range [Near, Far] along the view direction.
constexpr double Radius = 1.0;
constexpr double CameraDistance = 5.0;
constexpr double Near = 3.0;
constexpr double Far = 7.0;
constexpr double ParallelScale = 1.25; // half the view height in world units

// Tolerance on the distance along the view direction, in units of Radius.
// The flat facets of the 512x256 latitude/longitude tessellation lie inside
// the sphere by at most R(1 - cos(d/2)) ~ 4e-5 R for the angular step d =
// 2*pi/512; seen at the steepest compared point (r <= 0.95 R, where the
// surface normal is 72 degrees off the view direction) that becomes ~1.3e-4 R
// along the view direction. Depth quantisation (24 bits or more over a range
// of 4 R) adds < 3e-7 R. A half-pixel misplacement would exceed 5e-3 R.
constexpr double DepthTolerance = 5e-4;

struct SphereScene
{
  vtkNew<vtkRenderer> Renderer;
  vtkNew<vtkActor> Actor;
  vtkNew<vtkCamera> Camera;

  SphereScene()
  {
    vtkNew<vtkSphereSource> sphere;
    sphere->SetRadius(Radius);
    sphere->SetThetaResolution(512);
    sphere->SetPhiResolution(256);
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputConnection(sphere->GetOutputPort());
    this->Actor->SetMapper(mapper);
    // Unlit colour, so the colour read-back is exact.
    this->Actor->GetProperty()->SetColor(1.0, 0.5, 0.25);
    this->Actor->GetProperty()->SetAmbient(1.0);
    this->Actor->GetProperty()->SetDiffuse(0.0);
    this->Actor->GetProperty()->SetSpecular(0.0);
    this->Renderer->AddActor(this->Actor);
    this->Renderer->SetBackground(0.1, 0.2, 0.3);
    this->Camera->ParallelProjectionOn();
    this->Camera->SetPosition(0, 0, CameraDistance);
    this->Camera->SetFocalPoint(0, 0, 0);
    this->Camera->SetViewUp(0, 1, 0);
    this->Camera->SetParallelScale(ParallelScale);
    this->Camera->SetClippingRange(Near, Far);
    // A camera we set is not re-fitted by the renderer.
    this->Renderer->SetActiveCamera(this->Camera);
  }
};

struct DepthComparison
{
  double MaxError = 0;      // max |measured - analytic| distance, inside r <= 0.95 R
  int Compared = 0;         // pixels compared against the analytic depth
  int CoverageErrors = 0;   // pixels inside 0.98 R not covered, or outside 1.02 R covered
  bool ReadBackOk = false;  // GetZbufferData returned VTK_OK
  std::vector<float> Depth; // window depth in [0, 1], row 0 at the bottom
};

// Renders the scene into `window` at width x height and compares the
// read-back depth with the analytic depth of the sphere at each pixel centre.
DepthComparison RenderAndCompare(vtkRenderWindow* window, SphereScene& scene, int width, int height)
{
  DepthComparison result;
  if (!window->HasRenderer(scene.Renderer))
  {
    window->AddRenderer(scene.Renderer);
  }
  window->SetSize(width, height);
  window->Render();
  result.Depth.assign(static_cast<size_t>(width) * height, -1.0f);
  result.ReadBackOk =
    window->GetZbufferData(0, 0, width - 1, height - 1, result.Depth.data()) == VTK_OK;

  const double halfHeight = ParallelScale;
  const double halfWidth = ParallelScale * width / height;
  for (int j = 0; j < height; ++j)
  {
    for (int i = 0; i < width; ++i)
    {
      const double x = -halfWidth + (i + 0.5) * 2 * halfWidth / width;
      const double y = -halfHeight + (j + 0.5) * 2 * halfHeight / height;
      const double r2 = x * x + y * y;
      const double depth = result.Depth[static_cast<size_t>(j) * width + i];
      if (r2 <= 0.95 * 0.95 * Radius * Radius)
      {
        // Orthographic: window depth is linear in the eye-space distance.
        const double measured = Near + depth * (Far - Near);
        const double analytic = CameraDistance - std::sqrt(Radius * Radius - r2);
        result.MaxError = std::max(result.MaxError, std::abs(measured - analytic));
        ++result.Compared;
      }
      if ((r2 < 0.98 * 0.98 * Radius * Radius && !(depth < 1.0)) ||
          (r2 > 1.02 * 1.02 * Radius * Radius && depth != 1.0))
      {
        ++result.CoverageErrors;
      }
    }
  }
  return result;
}

void ExpectSphereDepth(const DepthComparison& result, int width, int height, const char* what)
{
  EXPECT_TRUE(result.ReadBackOk) << what;
  // Pixels within 0.95 R: pi * (0.95 R)^2 / (pixel area), i.e. about 45% of
  // a square view of half-size 1.25 R.
  const double pixelArea = (2 * ParallelScale / height) * (2 * ParallelScale / height);
  const double expected = M_PI * 0.95 * 0.95 / pixelArea;
  EXPECT_NEAR(result.Compared, expected, 0.02 * expected) << what;
  EXPECT_EQ(result.CoverageErrors, 0) << what << " (" << width << "x" << height << ")";
  EXPECT_LT(result.MaxError, DepthTolerance * Radius) << what;
}

vtkSmartPointer<vtkRenderWindow> Create(const std::string& backend)
{
  std::string error;
  auto window = CreateWindowFor(backend, error);
  EXPECT_TRUE(window) << backend << ": " << error;
  EXPECT_TRUE(error.empty()) << error;
  return window;
}

bool DisplayUnset()
{
  const char* display = std::getenv("DISPLAY");
  return !display || !*display;
}

long ResidentKiB()
{
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
  {
    if (line.rfind("VmRSS:", 0) == 0)
    {
      return std::stol(line.substr(6));
    }
  }
  return -1;
}

// True when a library whose file name contains `name` is loaded in this process.
bool IsLoaded(const char* name)
{
  struct Query
  {
    const char* Name;
    bool Found;
  } query{ name, false };
  dl_iterate_phdr(
    [](struct dl_phdr_info* info, size_t, void* data)
    {
      auto* q = static_cast<Query*>(data);
      q->Found = q->Found || (info->dlpi_name && std::strstr(info->dlpi_name, q->Name));
      return 0;
    },
    &query);
  return query.Found;
}

// The file that defines the process-wide `symbol`.
std::string DefiningLibrary(const char* symbol)
{
  Dl_info info{};
  void* address = dlsym(RTLD_DEFAULT, symbol);
  return address && dladdr(address, &info) && info.dli_fname ? info.dli_fname : "";
}

class RenderWindowBackend : public ::testing::TestWithParam<std::string>
{
};
}

TEST_P(RenderWindowBackend, DepthOfSphereMatchesAnalyticDepth)
{
  ASSERT_TRUE(DisplayUnset()) << "DISPLAY must be unset for this test";
  auto window = Create(GetParam());
  ASSERT_TRUE(window);
  EXPECT_EQ(vtkShapeSimRenderWindowFactory::GetBackendOf(window), GetParam());
  EXPECT_TRUE(window->IsCurrent());
  SphereScene scene;
  const auto result = RenderAndCompare(window, scene, 256, 256);
  ExpectSphereDepth(result, 256, 256, GetParam().c_str());
  std::cerr << GetParam() << ": max depth error " << result.MaxError << " over " << result.Compared
            << " pixels" << std::endl;
}

TEST_P(RenderWindowBackend, ColourAndWindowToImageReadBack)
{
  ASSERT_TRUE(DisplayUnset());
  auto window = Create(GetParam());
  ASSERT_TRUE(window);
  SphereScene scene;
  const int size = 96;
  const auto depth = RenderAndCompare(window, scene, size, size);
  ExpectSphereDepth(depth, size, size, GetParam().c_str());

  // Centre pixel: the sphere's unlit colour; corner: the background.
  for (int front : { 0, 1 })
  {
    unsigned char* centre = window->GetPixelData(size / 2, size / 2, size / 2, size / 2, front);
    EXPECT_NEAR(centre[0], 255, 1) << "front=" << front;
    EXPECT_NEAR(centre[1], 128, 1) << "front=" << front;
    EXPECT_NEAR(centre[2], 64, 1) << "front=" << front;
    delete[] centre;
    unsigned char* corner = window->GetPixelData(0, 0, 0, 0, front);
    EXPECT_NEAR(corner[0], 26, 1) << "front=" << front;
    EXPECT_NEAR(corner[1], 51, 1) << "front=" << front;
    EXPECT_NEAR(corner[2], 76, 1) << "front=" << front;
    delete[] corner;
  }

  vtkNew<vtkWindowToImageFilter> colour;
  colour->SetInput(window);
  colour->SetInputBufferTypeToRGB();
  colour->Update();
  int dims[3];
  colour->GetOutput()->GetDimensions(dims);
  EXPECT_EQ(dims[0], size);
  EXPECT_EQ(dims[1], size);
  vtkDataArray* rgb = colour->GetOutput()->GetPointData()->GetScalars();
  ASSERT_NE(rgb, nullptr);
  const vtkIdType centreId = (size / 2) * size + size / 2;
  EXPECT_NEAR(rgb->GetComponent(centreId, 0), 255, 1);
  EXPECT_NEAR(rgb->GetComponent(centreId, 2), 64, 1);
  EXPECT_NEAR(rgb->GetComponent(0, 2), 76, 1);

  vtkNew<vtkWindowToImageFilter> z;
  z->SetInput(window);
  z->SetInputBufferTypeToZBuffer();
  z->Update();
  vtkDataArray* zValues = z->GetOutput()->GetPointData()->GetScalars();
  ASSERT_NE(zValues, nullptr);
  ASSERT_EQ(zValues->GetNumberOfTuples(), static_cast<vtkIdType>(size * size));
  double maxDifference = 0;
  for (vtkIdType k = 0; k < zValues->GetNumberOfTuples(); ++k)
  {
    maxDifference = std::max(maxDifference, std::abs(zValues->GetTuple1(k) - depth.Depth[k]));
  }
  EXPECT_LT(maxDifference, 1e-6);
}

TEST_P(RenderWindowBackend, ResizeKeepsDepthCorrect)
{
  ASSERT_TRUE(DisplayUnset());
  auto window = Create(GetParam());
  ASSERT_TRUE(window);
  SphereScene scene;
  ExpectSphereDepth(RenderAndCompare(window, scene, 64, 64), 64, 64, "64x64");
  // Wider than high, then larger: the view keeps its height, gains width.
  ExpectSphereDepth(RenderAndCompare(window, scene, 200, 120), 200, 120, "200x120");
  ExpectSphereDepth(RenderAndCompare(window, scene, 300, 330), 300, 330, "300x330");
  const int* size = window->GetSize();
  EXPECT_EQ(size[0], 300);
  EXPECT_EQ(size[1], 330);
}

TEST_P(RenderWindowBackend, DirectConstructionAndFinalize)
{
  ASSERT_TRUE(DisplayUnset());
  vtkSmartPointer<vtkRenderWindow> window;
#if SHAPESIM_HAVE_OSMESA
  if (GetParam() == "osmesa")
  {
    window = vtkSmartPointer<vtkShapeSimOSMesaRenderWindow>::New();
  }
#endif
  if (!window)
  {
    window = vtkSmartPointer<vtkShapeSimEGLRenderWindow>::New();
  }
  EXPECT_FALSE(window->IsCurrent());
  SphereScene scene;
  ExpectSphereDepth(RenderAndCompare(window, scene, 80, 80), 80, 80, "first context");
  EXPECT_TRUE(window->IsCurrent());
  window->Finalize();
  EXPECT_FALSE(window->IsCurrent());
  // A finalised window makes a new context on the next render.
  ExpectSphereDepth(RenderAndCompare(window, scene, 80, 80), 80, 80, "after Finalize");
  EXPECT_GT(vtkShapeSimGLCompatibility::GetGlewInitCalls(), 0u)
    << "ShapeSim's glewInit wrapper was not used";
  EXPECT_GT(vtkShapeSimGLCompatibility::GetProcAddressCalls(), 0u)
    << "ShapeSim's glXGetProcAddressARB wrapper was not used";
}

// What compare --out does: the driver loaded on a worker thread while the
// main thread does other work, then the windows made and used here.
TEST_P(RenderWindowBackend, PreloadedOnAWorkerThenRenderedHere)
{
  std::thread worker(
    [backend = GetParam()] { vtkShapeSimRenderWindowFactory::PreloadBackend(backend.c_str()); });
  worker.join();
  auto window = Create(GetParam());
  ASSERT_TRUE(window);
  SphereScene scene;
  ExpectSphereDepth(RenderAndCompare(window, scene, 128, 128), 128, 128, GetParam().c_str());
}

INSTANTIATE_TEST_SUITE_P(Rendering,
  RenderWindowBackend,
  ::testing::ValuesIn(shapesim_testing::BuiltGLBackends()),
  [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

// libOSMesa (and the libLLVM it pulls) is no dependency: it is loaded by the
// first OSMesa window, not by linking ShapeSim::Rendering or by EGL windows.
// gtest_discover_tests runs this test in a process of its own.
TEST(Rendering, OSMesaLoadedOnlyByAnOSMesaWindow)
{
  ASSERT_TRUE(DisplayUnset());
  EXPECT_FALSE(IsLoaded("libOSMesa"));
  EXPECT_FALSE(IsLoaded("libLLVM"));
  EXPECT_EQ(vtkShapeSimGLCompatibility::GetLoadedOSMesa(), nullptr);
  // The GL 1.x functions VTK calls directly are ShapeSim's forwarders.
  for (int i = 0; i < vtkShapeSimGLCompatibility::GetForwardedEntryPointCount(); ++i)
  {
    const char* name = vtkShapeSimGLCompatibility::GetForwardedEntryPointName(i);
    EXPECT_NE(DefiningLibrary(name).find("libShapeSimRendering"), std::string::npos)
      << name << " is defined first by " << DefiningLibrary(name);
  }
  {
    auto window = Create("egl");
    ASSERT_TRUE(window);
    SphereScene scene;
    ExpectSphereDepth(RenderAndCompare(window, scene, 64, 64), 64, 64, "egl");
  }
  EXPECT_FALSE(IsLoaded("libOSMesa"));
  EXPECT_EQ(vtkShapeSimGLCompatibility::GetLoadedOSMesa(), nullptr);
  if (!shapesim_testing::OSMesaBuilt())
  {
    GTEST_SKIP() << "OSMesa not built (SHAPESIM_ENABLE_OSMESA=OFF)";
  }
  auto window = Create("osmesa");
  ASSERT_TRUE(window);
  EXPECT_TRUE(IsLoaded("libOSMesa"));
  EXPECT_NE(vtkShapeSimGLCompatibility::GetLoadedOSMesa(), nullptr);
  SphereScene scene;
  ExpectSphereDepth(RenderAndCompare(window, scene, 64, 64), 64, 64, "osmesa");
}

TEST(Rendering, BothBackendsOneAfterTheOther)
{
  if (!shapesim_testing::OSMesaBuilt())
  {
    GTEST_SKIP() << "OSMesa not built (SHAPESIM_ENABLE_OSMESA=OFF)";
  }
  ASSERT_TRUE(DisplayUnset());
  for (const char* backend : { "osmesa", "egl", "osmesa", "egl" })
  {
    auto window = Create(backend);
    ASSERT_TRUE(window);
    SphereScene scene;
    ExpectSphereDepth(RenderAndCompare(window, scene, 64, 64), 64, 64, backend);
  }
}

TEST(Rendering, BothBackendsInterleaved)
{
  if (!shapesim_testing::OSMesaBuilt())
  {
    GTEST_SKIP() << "OSMesa not built (SHAPESIM_ENABLE_OSMESA=OFF)";
  }
  ASSERT_TRUE(DisplayUnset());
  auto osmesa = Create("osmesa");
  auto egl = Create("egl");
  ASSERT_TRUE(osmesa && egl);
  SphereScene osmesaScene, eglScene;
  for (int round = 0; round < 3; ++round)
  {
    ExpectSphereDepth(RenderAndCompare(osmesa, osmesaScene, 72, 64), 72, 64, "osmesa");
    ExpectSphereDepth(RenderAndCompare(egl, eglScene, 64, 72), 64, 72, "egl");
  }
}

TEST(Rendering, ManyWindowsCreatedAndDestroyed)
{
  if (!shapesim_testing::OSMesaBuilt())
  {
    GTEST_SKIP() << "OSMesa not built (SHAPESIM_ENABLE_OSMESA=OFF)";
  }
  ASSERT_TRUE(DisplayUnset());
  long residentAfterWarmUp = 0;
  const int rounds = 24;
  for (int round = 0; round < rounds; ++round)
  {
    const char* backend = (round % 2) ? "egl" : "osmesa";
    auto window = Create(backend);
    ASSERT_TRUE(window) << "round " << round;
    SphereScene scene;
    const auto result = RenderAndCompare(window, scene, 48, 48);
    ASSERT_EQ(result.CoverageErrors, 0) << backend << " round " << round;
    ASSERT_LT(result.MaxError, DepthTolerance) << backend << " round " << round;
    if (round == 3)
    {
      residentAfterWarmUp = ResidentKiB();
    }
  }
  // Measured: each window kept alive (context, framebuffers, this scene's
  // buffers) holds ~38 MiB; destroyed ones leave the resident size flat. So
  // a window leaked even every third round fails this over 20 rounds.
  const long growth = ResidentKiB() - residentAfterWarmUp;
  EXPECT_LT(growth, 48 * 1024) << "resident memory grew by " << growth << " KiB";
}

TEST(Rendering, BackendSelection)
{
  if (!shapesim_testing::OSMesaBuilt())
  {
    GTEST_SKIP() << "OSMesa not built (SHAPESIM_ENABLE_OSMESA=OFF)";
  }
  std::string error;
  EXPECT_EQ(vtkShapeSimRenderWindowFactory::ResolveBackend("EGL"), "egl");
  EXPECT_EQ(vtkShapeSimRenderWindowFactory::ResolveBackend("osmesa"), "osmesa");

  unsetenv("SHAPESIM_GL");
  EXPECT_EQ(vtkShapeSimRenderWindowFactory::ResolveBackend(""), "auto");
  setenv("SHAPESIM_GL", "osmesa", 1);
  EXPECT_EQ(vtkShapeSimRenderWindowFactory::ResolveBackend(""), "osmesa");
  auto fromEnvironment = CreateWindowFor("", error);
  EXPECT_EQ(vtkShapeSimRenderWindowFactory::GetBackendOf(fromEnvironment), "osmesa") << error;
  // An explicit name wins over the environment.
  auto explicitEgl = CreateWindowFor("egl", error);
  EXPECT_EQ(vtkShapeSimRenderWindowFactory::GetBackendOf(explicitEgl), "egl") << error;
  setenv("SHAPESIM_GL", "metal", 1);
  EXPECT_EQ(CreateWindowFor("", error), nullptr);
  EXPECT_NE(error.find("'metal'"), std::string::npos) << error;
  EXPECT_NE(error.find("SHAPESIM_GL"), std::string::npos) << error;
  unsetenv("SHAPESIM_GL");

  // auto prefers EGL where it works (it does here).
  auto automatic = CreateWindowFor("auto", error);
  EXPECT_EQ(vtkShapeSimRenderWindowFactory::GetBackendOf(automatic), "egl") << error;
}

TEST(Rendering, UnknownBackendIsAClearError)
{
  std::string error;
  EXPECT_EQ(CreateWindowFor("vulkan", error), nullptr);
  EXPECT_NE(error.find("unknown OpenGL backend 'vulkan'"), std::string::npos) << error;
  for (const char* allowed : { "osmesa", "egl", "auto" })
  {
    EXPECT_NE(error.find(allowed), std::string::npos) << error;
  }
  EXPECT_FALSE(vtkShapeSimRenderWindowFactory::IsKnownBackend("vulkan"));
  EXPECT_TRUE(vtkShapeSimRenderWindowFactory::IsKnownBackend("OSMesa"));
}

// A backend that cannot be loaded says nothing when preloaded; the window
// that needs it reports the error.
TEST(Rendering, PreloadOfAnUnusableBackendIsSilent)
{
  testing::internal::CaptureStderr();
  vtkShapeSimRenderWindowFactory::PreloadBackend("vulkan");
  vtkShapeSimRenderWindowFactory::PreloadBackend(nullptr);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  std::string error;
  EXPECT_EQ(CreateWindowFor("vulkan", error), nullptr);
  EXPECT_NE(error.find("unknown OpenGL backend 'vulkan'"), std::string::npos) << error;
}

TEST(Rendering, GLInfoOfBothBackends)
{
  for (const std::string& backend : shapesim_testing::BuiltGLBackends())
  {
    auto window = Create(backend);
    ASSERT_TRUE(window);
    vtkShapeSimRenderWindowFactory::GLInfo info;
    ASSERT_TRUE(vtkShapeSimRenderWindowFactory::QueryGLInfo(window, info)) << backend;
    EXPECT_EQ(info.Backend, backend);
    EXPECT_FALSE(info.Vendor.empty());
    EXPECT_FALSE(info.Renderer.empty());
    // A 3.2+ core context, as requested.
    int major = 0, minor = 0;
    ASSERT_EQ(std::sscanf(info.Version.c_str(), "%d.%d", &major, &minor), 2) << info.Version;
    EXPECT_GE(major * 10 + minor, 32) << info.Version;
    EXPECT_EQ(info.Platform.empty(), backend == "osmesa");
  }
  vtkNew<vtkRenderWindow> notOurs;
  vtkShapeSimRenderWindowFactory::GLInfo info;
  EXPECT_FALSE(vtkShapeSimRenderWindowFactory::QueryGLInfo(notOurs, info));
}

// A build without OSMesa (SHAPESIM_ENABLE_OSMESA=OFF, for Mesa 25.1+): "osmesa"
// stays a known name but is a clear "not built" error, and "auto" is EGL.
TEST(Rendering, OSMesaNotBuiltIsAClearError)
{
  EXPECT_EQ(
    vtkShapeSimRenderWindowFactory::IsBackendBuilt("osmesa"), shapesim_testing::OSMesaBuilt());
  EXPECT_EQ(vtkShapeSimGLCompatibility::IsOSMesaBuilt(), shapesim_testing::OSMesaBuilt());
  EXPECT_TRUE(vtkShapeSimRenderWindowFactory::IsBackendBuilt("egl"));
  EXPECT_TRUE(vtkShapeSimRenderWindowFactory::IsBackendBuilt("auto"));
  EXPECT_FALSE(vtkShapeSimRenderWindowFactory::IsBackendBuilt("vulkan"));
  if (shapesim_testing::OSMesaBuilt())
  {
    GTEST_SKIP() << "OSMesa is built";
  }
  std::string error;
  EXPECT_TRUE(vtkShapeSimRenderWindowFactory::IsKnownBackend("osmesa"));
  EXPECT_EQ(CreateWindowFor("osmesa", error), nullptr);
  EXPECT_NE(error.find("OSMesa: not built"), std::string::npos) << error;
  EXPECT_NE(error.find("SHAPESIM_ENABLE_OSMESA"), std::string::npos) << error;
  auto automatic = CreateWindowFor("auto", error);
  EXPECT_EQ(vtkShapeSimRenderWindowFactory::GetBackendOf(automatic), "egl") << error;
  std::string why;
  EXPECT_FALSE(vtkShapeSimGLCompatibility::InterpositionInEffect(
    vtkShapeSimGLCompatibility::Backend::OSMesa, why));
  EXPECT_NE(why.find("not built"), std::string::npos) << why;
}
