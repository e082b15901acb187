// On the real bones: every subject's right femur is nearer (by NVE) to another
// subject's femur than to any tibia, patella or talus.
#include "vtkShapeSimShapeComparison.h"
#include "vtkShapeSimSurfaceLoader.h"

#include "vtkNew.h"
#include "vtkPolyData.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace fs = std::filesystem;

TEST(CompareBones, FemurIsNearestToAnotherFemur)
{
  const fs::path bones = fs::path(SHAPESIM_SHARED_DATA) / "bones";
  if (!fs::exists(bones))
  {
    GTEST_SKIP() << "no " << bones;
  }
  std::map<std::string, vtkSmartPointer<vtkPolyData>> loaded;
  auto load = [&](const fs::path& path) -> vtkPolyData*
  {
    auto& slot = loaded[path.string()];
    if (!slot)
    {
      vtkNew<vtkShapeSimSurfaceLoader> loader;
      slot = loader->Load(path.string());
      EXPECT_NE(slot, nullptr) << "error code " << loader->GetErrorCode();
    }
    return slot;
  };
  std::vector<fs::path> femurs, others;
  for (const char* subject : { "TLEM2_MRI", "MC22", "JIA_MRI", "LHDL_CT" })
  {
    for (const char* name : { "femur_r.ply", "tibia_r.ply", "patella_r.ply", "talus_r.ply" })
    {
      const fs::path path = bones / subject / name;
      if (fs::exists(path))
      {
        (std::string(name) == "femur_r.ply" ? femurs : others).push_back(path);
      }
    }
  }
  ASSERT_GE(femurs.size(), 3u);
  for (const fs::path& query : femurs)
  {
    double nearestFemur = 1e300, nearestOther = 1e300;
    std::string other;
    for (const auto* candidates : { &femurs, &others })
    {
      for (const fs::path& candidate : *candidates)
      {
        if (candidate == query)
        {
          continue;
        }
        vtkNew<vtkShapeSimShapeComparison> comparison;
        comparison->SetMovingData(load(query));
        comparison->SetFixedData(load(candidate));
        comparison->SetResolution(48);
        comparison->SetAlignmentResolution(40);
        comparison->Update();
        ASSERT_EQ(comparison->GetErrorCode(), 0UL) << query << " vs " << candidate;
        const double nve = comparison->GetNormalizedVolumeError();
        if (candidates == &femurs)
        {
          nearestFemur = std::min(nearestFemur, nve);
        }
        else if (nve < nearestOther)
        {
          nearestOther = nve;
          other = candidate.string();
        }
      }
    }
    EXPECT_LT(nearestFemur, nearestOther) << query << ": nearest non-femur " << other;
    std::cout << query.parent_path().filename().string() << "/femur_r: nearest femur NVE "
              << nearestFemur << ", nearest other NVE " << nearestOther << " (" << other << ")\n";
  }
}
