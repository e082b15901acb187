// Every bone of /work/shared/data/bones (LABELS Data): exact mass-property
// agreement with VTK, and the alignment round trip (random similarity,
// then align back: vertex RMS below 0.5% of cbrt(volume)), plain, mirrored,
// and from a copy decimated to half its triangles (so A is not B exactly; topology-preserving
// decimation).
#include "GeometryTestShapes.h"

#include "vtkShapeSimMassProperties.h"
#include "vtkShapeSimPoseAlignment.h"

#include "vtkDecimatePro.h"
#include "vtkMassProperties.h"
#include "vtkMatrix4x4.h"
#include "vtkTriangleFilter.h"

#include <gtest/gtest.h>

#include <chrono>
#include <map>

using namespace geometrytest;

namespace
{
struct Stats
{
  int Count = 0;
  double WorstRms = 0; // relative to cbrt(volume)
  double WorstMirrorRms = 0;
  double WorstDecimatedRms = 0;
};
}

TEST(PoseAlignmentBones, EveryBoneComesBack)
{
  if (!HaveBones())
    GTEST_SKIP() << "no shared bone data";
  std::map<std::string, Stats> perClass;
  uint64_t seed = 1000;
  const auto start = std::chrono::steady_clock::now();
  for (const auto& e : ReadBoneLabels())
  {
    SCOPED_TRACE(e.File);
    auto bone = ReadBone(e.File);
    vtkNew<vtkShapeSimMassProperties> mass;
    mass->SetInputData(bone);
    mass->Update();
    ASSERT_EQ(mass->GetErrorCode(), 0u);
    vtkNew<vtkTriangleFilter> triangles;
    triangles->SetInputData(bone);
    vtkNew<vtkMassProperties> reference;
    reference->SetInputConnection(triangles->GetOutputPort());
    reference->Update();
    EXPECT_NEAR(mass->GetVolume(), reference->GetVolume(), 1e-9 * reference->GetVolume());
    const double size = std::cbrt(mass->GetVolume());

    for (bool mirror : { false, true })
    {
      std::mt19937_64 rng(++seed);
      Mat3 R = RandomRotation(rng);
      if (mirror)
        for (int i = 0; i < 3; ++i)
          R[i][0] = -R[i][0];
      const double s = std::uniform_real_distribution<double>(0.5, 2.0)(rng);
      std::uniform_real_distribution<double> shift(-500.0, 500.0);
      auto moved = Transformed(bone, R, s, { shift(rng), shift(rng), shift(rng) });
      vtkNew<vtkShapeSimPoseAlignment> align;
      align->SetMovingData(moved);
      align->SetFixedData(bone);
      align->SetAllowReflection(mirror);
      align->Update();
      ASSERT_EQ(align->GetErrorCode(), 0u);
      const double rms = VertexRms(align->GetOutput(), bone) / size;
      EXPECT_LT(rms, 0.005) << (mirror ? "mirrored, " : "") << "case " << align->GetCaseName();
      EXPECT_EQ(align->GetReflected(), mirror);
      auto& st = perClass[e.Class];
      (mirror ? st.WorstMirrorRms : st.WorstRms) =
        std::max(mirror ? st.WorstMirrorRms : st.WorstRms, rms);
    }
    {
      // Decimated moved copy as A; the transform is judged on the full copy.
      std::mt19937_64 rng(++seed);
      const Mat3 R = RandomRotation(rng);
      const double s = std::uniform_real_distribution<double>(0.5, 2.0)(rng);
      auto moved = Transformed(bone, R, s, { 10.0, -20.0, 30.0 });
      // Topology-preserving, so every component (also tiny debris) survives:
      // the moments of a shape that lost a far piece are those of another shape.
      vtkNew<vtkDecimatePro> decimate;
      decimate->SetInputData(moved);
      decimate->SetTargetReduction(0.5);
      decimate->PreserveTopologyOn();
      vtkNew<vtkShapeSimPoseAlignment> align;
      align->SetMovingConnection(decimate->GetOutputPort());
      align->SetFixedData(bone);
      align->Update();
      ASSERT_EQ(align->GetErrorCode(), 0u);
      double sum = 0;
      for (vtkIdType i = 0; i < moved->GetNumberOfPoints(); ++i)
      {
        double p[4] = { 0, 0, 0, 1 }, q[4], o[3];
        moved->GetPoint(i, p);
        align->GetMatrix()->MultiplyPoint(p, q);
        bone->GetPoint(i, o);
        sum += (q[0] - o[0]) * (q[0] - o[0]) + (q[1] - o[1]) * (q[1] - o[1]) +
               (q[2] - o[2]) * (q[2] - o[2]);
      }
      const double rms = std::sqrt(sum / moved->GetNumberOfPoints()) / size;
      // The decimated copy has (slightly) other principal axes, so the pose
      // moves with them: 50% decimation moves small bones by up to ~1% of
      // cbrt(V). A wrong flip, swap or sweep angle costs >= 10%: 2% tells them
      // apart.
      EXPECT_LT(rms, 0.02) << "decimated, case " << align->GetCaseName();
      auto& st = perClass[e.Class];
      st.WorstDecimatedRms = std::max(st.WorstDecimatedRms, rms);
    }
    ++perClass[e.Class].Count;
  }
  const double seconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (const auto& [cls, st] : perClass)
    std::cout << "[ class    ] " << cls << ": " << st.Count << " bones, worst RMS/cbrt(V) "
              << st.WorstRms << ", mirrored " << st.WorstMirrorRms << ", decimated "
              << st.WorstDecimatedRms << std::endl;
  std::cout << "[ time     ] " << seconds << " s for all bones" << std::endl;
}
