// ShapeSim::DistanceField alone, without ShapeSim::DistanceFieldOpenGL: the
// exact backend works, no OpenGL library is loaded, and asking for the
// z-buffer backend is a clean NoGraphicsContext error naming the missing
// module (no crash, no null dereference, no field).
#include "DistanceFieldTestShapes.h"

#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimSignedDistanceField.h"
#include "vtkShapeSimSliceDepthRenderer.h"

#include "vtkPointData.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

using namespace shapesim_test;

namespace
{
// The shared objects of this process whose path contains `name`.
bool Loaded(const std::string& name)
{
  std::ifstream maps("/proc/self/maps");
  std::string line;
  while (std::getline(maps, line))
  {
    if (line.find(name) != std::string::npos)
    {
      return true;
    }
  }
  return false;
}
}

TEST(ZBufferWithoutOpenGL, NoGraphicsLibraryIsLoaded)
{
  for (const char* library : { "libShapeSimRendering",
         "libShapeSimDistanceFieldOpenGL",
         "libvtkRenderingCore",
         "libvtkRenderingOpenGL2",
         "libGLEW",
         "libEGL",
         "libOSMesa",
         "libGL.so",
         "libOpenGL" })
  {
    EXPECT_FALSE(Loaded(library)) << library << " is loaded by ShapeSim::DistanceField alone";
  }
}

TEST(ZBufferWithoutOpenGL, NoRendererIsRegistered)
{
  EXPECT_FALSE(vtkShapeSimSliceDepthRenderer::HasImplementation());
  const std::string message = vtkShapeSimSliceDepthRenderer::GetMissingImplementationMessage();
  EXPECT_NE(message.find("ShapeSim::DistanceFieldOpenGL"), std::string::npos) << message;
}

TEST(ZBufferWithoutOpenGL, ZBufferIsACleanGraphicsError)
{
  const AnalyticShape box = MakeBox();
  vtkNew<vtkShapeSimSignedDistanceField> field;
  vtkNew<vtkShapeSimErrorObserver> observer;
  observer->ObserveErrorsOf(field);
  field->SetInputData(box.Surface);
  field->SetResolution(24);
  field->SetBackendToZBuffer();
  field->SetRenderBackend("egl");
  field->Update();
  EXPECT_EQ(
    field->GetErrorCode(), static_cast<unsigned long>(vtkShapeSimErrorCode::NoGraphicsContext));
  ASSERT_TRUE(observer->HasErrors());
  EXPECT_NE(observer->GetFirstError().find("ShapeSim::DistanceFieldOpenGL"), std::string::npos)
    << observer->GetFirstError();
  // Checked before New(): no "no override found" warning besides the error.
  EXPECT_TRUE(observer->GetWarnings().empty());
  EXPECT_EQ(field->GetOutput()->GetPointData()->GetArray("SignedDistance"), nullptr);

  // The exact backend needs no renderer.
  observer->Clear();
  field->SetBackendToExact();
  field->Update();
  EXPECT_EQ(field->GetErrorCode(), 0u) << observer->GetFirstError();
  EXPECT_NE(field->GetOutput()->GetPointData()->GetArray("SignedDistance"), nullptr);
}
