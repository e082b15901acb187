// The z-buffer distance field on surfaces the validator cannot certify
// closed: its per-slice inside test comes from the winding-number occupancy
// (the exact backend's sign), so on corrupted bones both backends agree on
// inside/outside and `compare --backend zbuffer` of a corrupted bone against
// its clean original gives an NVE close to the exact backend's.
#include "CorruptedMeshes.h"

#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimSignedDistanceField.h"
#include "vtkShapeSimSurfaceLoader.h"
#include "vtkShapeSimSurfaceValidator.h"
#include "vtkShapeSimWindingNumber.h"

#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkXMLPolyDataWriter.h"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <unistd.h>

using namespace shapesim_test;
namespace fs = std::filesystem;

namespace
{
const fs::path Out =
  fs::path(SHAPESIM_TEST_OUTPUT) / ("imperfect_zbuffer-" + std::to_string(getpid()));

vtkSmartPointer<vtkPolyData> ValidateWithFallback(const TriangleMesh& mesh, std::string& message)
{
  vtkNew<vtkShapeSimSurfaceValidator> validator;
  validator->SetWindingNumberFallback(true);
  // Holes left open, so the winding number signs (filled, they take the
  // parity path, which the z-buffer tests cover elsewhere).
  validator->SetFillLargeHoles(false);
  validator->SetInputData(ToPolyData(mesh));
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(validator);
  validator->Update();
  message = errors->GetFirstError();
  if (validator->GetErrorCode() != 0)
  {
    return nullptr;
  }
  auto output = vtkSmartPointer<vtkPolyData>::New();
  output->DeepCopy(validator->GetOutput());
  return output;
}

struct Field
{
  vtkSmartPointer<vtkImageData> Image;
  unsigned long ErrorCode = 0;
};

Field Compute(vtkPolyData* surface, int backend, int resolution)
{
  vtkNew<vtkShapeSimSignedDistanceField> field;
  field->SetInputData(surface);
  field->SetBackend(backend);
  field->SetResolution(resolution);
  field->SetRenderBackend("auto");
  vtkObject::GlobalWarningDisplayOff();
  field->Update();
  vtkObject::GlobalWarningDisplayOn();
  Field result;
  result.ErrorCode = field->GetErrorCode();
  if (result.ErrorCode == 0)
  {
    result.Image = vtkSmartPointer<vtkImageData>::New();
    result.Image->DeepCopy(field->GetOutput());
  }
  return result;
}

vtkFloatArray* Values(vtkImageData* image)
{
  return vtkFloatArray::SafeDownCast(image->GetPointData()->GetArray("SignedDistance"));
}

struct CommandRun
{
  int Code = -1;
  std::string Stdout;
};

CommandRun Shapesim(const std::string& arguments)
{
  CommandRun run;
  FILE* pipe = popen((std::string(SHAPESIM_EXECUTABLE) + " " + arguments).c_str(), "r");
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
  {
    run.Stdout.append(buffer.data(), n);
  }
  const int status = pclose(pipe);
  run.Code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

struct Case
{
  std::string Bone;
  std::string Name;
  TriangleMesh (*Corrupt)(const TriangleMesh&);
};

TriangleMesh Holes10(const TriangleMesh& m)
{
  return PunchHoles(m, 0.10);
}
TriangleMesh Flipped5(const TriangleMesh& m)
{
  return FlipPatches(m, 0.05);
}
TriangleMesh Copies(const TriangleMesh& m)
{
  return OverlappingCopies(m, 0.5);
}

const Case Cases[] = {
  { "JIA_MRI/patella_r.ply", "holes 10 %", Holes10 },
  { "TLEM2_MRI/calcn_r.ply", "5 % faces flipped in patches", Flipped5 },
  { "JIA_MRI/patella_r.ply", "two overlapping copies", Copies },
};
}

namespace
{
// How a z-buffer field differs from the exact one on the same grid: points
// whose sign differs, and the mean |difference| (in voxels) near the surface
// (exact |d| < 3 voxels), where the offset hulls of the NVE lie closest and
// the z-buffer's D3D is not yet the far-field overestimate.
struct Difference
{
  vtkIdType Points = 0, Inside = 0, SignsDiffer = 0, Near = 0;
  double NearMean = 0.0; // voxels
  bool Computed = false, NoContext = false;
};

Difference Differ(vtkPolyData* surface, int resolution)
{
  Difference d;
  const Field exact = Compute(surface, vtkShapeSimSignedDistanceField::Exact, resolution);
  const Field zbuffer = Compute(surface, vtkShapeSimSignedDistanceField::ZBuffer, resolution);
  if (zbuffer.ErrorCode == vtkShapeSimErrorCode::NoGraphicsContext)
  {
    d.NoContext = true;
    return d;
  }
  if (exact.ErrorCode || zbuffer.ErrorCode ||
      exact.Image->GetNumberOfPoints() != zbuffer.Image->GetNumberOfPoints())
  {
    return d;
  }
  vtkFloatArray* e = Values(exact.Image);
  vtkFloatArray* z = Values(zbuffer.Image);
  const double h = exact.Image->GetSpacing()[0];
  d.Points = e->GetNumberOfValues();
  double sum = 0.0;
  for (vtkIdType i = 0; i < d.Points; ++i)
  {
    const float a = e->GetValue(i), b = z->GetValue(i);
    if (std::isnan(b))
    {
      return d;
    }
    d.SignsDiffer += (a < 0.0f) != (b < 0.0f);
    d.Inside += a < 0.0f;
    if (std::abs(a) < 3.0 * h)
    {
      ++d.Near;
      sum += std::abs(a - b) / h;
    }
  }
  d.NearMean = d.Near ? sum / d.Near : 0.0;
  d.Computed = true;
  return d;
}
}

TEST(ImperfectZBuffer, SignAgreesWithTheExactBackendOnCorruptedBones)
{
  for (const Case& c : Cases)
  {
    const std::string path = std::string(SHAPESIM_SHARED_DATA) + "/bones/" + c.Bone;
    if (!fs::exists(path))
    {
      GTEST_SKIP() << "shared data absent: " << path;
    }
    vtkNew<vtkShapeSimSurfaceLoader> loader;
    auto clean = loader->Load(path);
    ASSERT_TRUE(clean) << "error code " << loader->GetErrorCode();
    std::string message;
    auto corrupted = ValidateWithFallback(c.Corrupt(FromPolyData(clean)), message);
    ASSERT_TRUE(corrupted) << c.Name << ": " << message;
    ASSERT_TRUE(vtkShapeSimWindingNumber::IsFlagged(corrupted)) << c.Name;

    const Difference bad = Differ(corrupted, 64);
    if (bad.NoContext)
    {
      GTEST_SKIP() << "no OpenGL context";
    }
    // The clean bone on today's path (parity), for scale.
    const Difference good = Differ(clean, 64);
    ASSERT_TRUE(bad.Computed && good.Computed) << c.Name;
    std::cout << c.Bone << ", " << c.Name << ": " << bad.Points << " points, " << bad.Inside
              << " inside; signs differ at " << bad.SignsDiffer << "; near the surface ("
              << bad.Near << " points) mean |exact - zbuffer| " << bad.NearMean
              << " voxels; clean bone: " << good.Points << " points, " << good.Inside
              << " inside, signs differ at " << good.SignsDiffer << ", near mean " << good.NearMean
              << " voxels\n";
    EXPECT_GT(bad.Inside, 1000) << c.Name;
    EXPECT_LE(bad.SignsDiffer, bad.Points / 1000) << c.Name; // almost everywhere: 99.9 %
    // Magnitudes as close to the exact ones as on the clean bone.
    EXPECT_LT(bad.NearMean, 1.5 * good.NearMean + 0.1) << c.Name;
  }
}

TEST(ImperfectZBuffer, CompareWithTheZBufferBackendIsCloseToTheExactOne)
{
  const std::string path = std::string(SHAPESIM_SHARED_DATA) + "/bones/JIA_MRI/patella_r.ply";
  if (!fs::exists(path))
  {
    GTEST_SKIP() << "shared data absent: " << path;
  }
  fs::remove_all(Out);
  fs::create_directories(Out);
  vtkNew<vtkShapeSimSurfaceLoader> loader;
  auto clean = loader->Load(path);
  ASSERT_TRUE(clean) << "error code " << loader->GetErrorCode();
  const fs::path holed = Out / "patella_r_holes10.vtp";
  {
    vtkNew<vtkXMLPolyDataWriter> writer;
    writer->SetInputData(ToPolyData(PunchHoles(FromPolyData(clean), 0.10)));
    writer->SetFileName(holed.string().c_str());
    ASSERT_EQ(writer->Write(), 1);
  }
  double nve[2] = { 0.0, 0.0 };
  const char* backends[2] = { "exact", "zbuffer" };
  for (int b = 0; b < 2; ++b)
  {
    const CommandRun run = Shapesim("compare " + holed.string() + " " + path + " --backend " +
                                    backends[b] + " --resolution 64 --json -q");
    if (b == 1 && run.Code == 1)
    {
      GTEST_SKIP() << "no OpenGL context";
    }
    ASSERT_EQ(run.Code, 0) << backends[b];
    nve[b] = nlohmann::json::parse(run.Stdout)["nve"].get<double>();
  }
  std::cout << "JIA_MRI/patella_r, holes 10 %, resolution 64: NVE exact " << nve[0] << ", zbuffer "
            << nve[1] << "\n";
  EXPECT_GT(nve[0], 0.0);
  EXPECT_LT(nve[1], 1.0);
  EXPECT_NEAR(nve[1], nve[0], 0.5 * nve[0] + 0.05);
  // --strict still refuses it, with either backend.
  EXPECT_EQ(Shapesim("compare " + holed.string() + " " + path +
                     " --backend zbuffer --resolution 64 --strict -q 2>/dev/null")
              .Code,
    2);
  fs::remove_all(Out);
}
