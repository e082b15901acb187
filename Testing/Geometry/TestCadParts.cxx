// Mass properties of tessellated CAD parts from ../shared/data/meshes against
// figures computed by hand from the parts' design: the 7/8 cube is a 40 mm
// cube centred on the origin with the octant [0, 20]^3 cut away. Its STL
// stores coordinates as float, so agreement is to float precision (~1e-7).
#include "vtkShapeSimMassProperties.h"
#include "vtkShapeSimSurfaceLoader.h"

#include "vtkNew.h"
#include "vtkPolyData.h"

#include <gtest/gtest.h>

#include <filesystem>

TEST(CadParts, SevenEighthsCubeMatchesItsDesign)
{
  const std::string file = std::string(SHAPESIM_SHARED_DATA) + "/meshes/7_8ths_cube.stl";
  if (!std::filesystem::exists(file))
  {
    GTEST_SKIP() << "no " << file;
  }
  vtkNew<vtkShapeSimSurfaceLoader> loader;
  auto surface = loader->Load(file);
  ASSERT_NE(surface, nullptr) << "error code " << loader->GetErrorCode();
  vtkNew<vtkShapeSimMassProperties> mass;
  mass->SetInputData(surface);
  mass->Update();

  // Volume 40^3 - 20^3; centroid -(8000 * 10) / 56000 on each axis.
  EXPECT_NEAR(mass->GetVolume() / 56000.0, 1.0, 1e-6);
  for (int k = 0; k < 3; ++k)
  {
    EXPECT_NEAR(mass->GetCentroid()[k], -10.0 / 7.0, 1e-5);
  }
  // Inertia about the origin: cube M (40^2 + 40^2) / 12 on the diagonal minus
  // the octant's m (20^2 + 20^2) / 12 + m (10^2 + 10^2); products +m 10 10. Moved
  // to the centroid, the tensor is a E + b (J - E) with
  //   a = 14933333.33 - 56000 * 200/49, b = 800000 + 56000 * 100/49,
  // so the principal moments are a - b (twice) and a + 2b.
  const double a =
    64000.0 * 3200.0 / 12.0 - (8000.0 * 800.0 / 12.0 + 8000.0 * 200.0) - 56000.0 * 200.0 / 49.0;
  const double b = 8000.0 * 100.0 + 56000.0 * 100.0 / 49.0;
  const double expected[3] = { a - b, a - b, a + 2.0 * b };
  for (int k = 0; k < 3; ++k)
  {
    EXPECT_NEAR(mass->GetPrincipalMoments()[k] / expected[k], 1.0, 1e-6) << k;
  }
}

TEST(CadParts, UnitCubesAreExact)
{
  for (const char* name : { "cube.OBJ", "box.obj" })
  {
    const std::string file = std::string(SHAPESIM_SHARED_DATA) + "/meshes/" + name;
    if (!std::filesystem::exists(file))
    {
      GTEST_SKIP() << "no " << file;
    }
    vtkNew<vtkShapeSimSurfaceLoader> loader;
    auto surface = loader->Load(file);
    ASSERT_NE(surface, nullptr) << "error code " << loader->GetErrorCode();
    vtkNew<vtkShapeSimMassProperties> mass;
    mass->SetInputData(surface);
    mass->Update();
    // cube.OBJ is the unit cube, box.obj a cube of edge 2: moments V e^2 / 6.
    const double edge = std::string(name) == "box.obj" ? 2.0 : 1.0;
    const double volume = edge * edge * edge;
    EXPECT_NEAR(mass->GetVolume(), volume, 1e-12 * volume) << name;
    for (int k = 0; k < 3; ++k)
    {
      EXPECT_NEAR(mass->GetPrincipalMoments()[k], volume * edge * edge / 6.0, 1e-12) << name;
    }
  }
}
