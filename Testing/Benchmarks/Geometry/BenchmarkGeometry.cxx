// GeometryBenchmark: times vtkShapeSimMassProperties and vtkShapeSimPoseAlignment
// on shared bones, and measures what compensated summation buys.
//   GeometryBenchmark [bone.ply relative to the bones folder]
#include "GeometryTestShapes.h"

#include "vtkShapeSimMassProperties.h"
#include "vtkShapeSimPoseAlignment.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"

#include <chrono>
#include <iomanip>
#include <iostream>

using namespace geometrytest;

namespace
{
template<typename F>
double Seconds(F&& f, int repeat = 1)
{
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < repeat; ++i)
    f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / repeat;
}

// Six times the volume, summed naively in double and in long double, about
// the first vertex (what the filter does, minus the compensation).
void SummationError(vtkPolyData* mesh, double compensated)
{
  double origin[3];
  mesh->GetPoint(mesh->GetPolys()->GetData()->GetValue(1), origin);
  double plain = 0;
  long double wide = 0;
  auto it = vtk::TakeSmartPointer(mesh->GetPolys()->NewIterator());
  for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell())
  {
    vtkIdType n;
    const vtkIdType* ids;
    it->GetCurrentCell(n, ids);
    double p[3][3];
    for (int k = 0; k < 3; ++k)
    {
      mesh->GetPoint(ids[k], p[k]);
      for (int i = 0; i < 3; ++i)
        p[k][i] -= origin[i];
    }
    const double det = p[0][0] * (p[1][1] * p[2][2] - p[1][2] * p[2][1]) -
                       p[0][1] * (p[1][0] * p[2][2] - p[1][2] * p[2][0]) +
                       p[0][2] * (p[1][0] * p[2][1] - p[1][1] * p[2][0]);
    plain += det;
    wide += det;
  }
  const double reference = static_cast<double>(wide / 6);
  std::cout << std::setprecision(3) << "  volume rel. error vs long-double sum: plain "
            << std::abs(plain / 6 - reference) / reference << ", compensated "
            << std::abs(compensated - reference) / reference << "\n";
}
}

int main(int argc, char** argv)
{
  if (!HaveBones())
  {
    std::cerr << "no shared bone data at " << BonesDir() << "\n";
    return 1;
  }
  const std::string file = argc > 1 ? argv[1] : "TLEM2_MRI/femur_r.ply";
  auto bone = ReadBone(file);
  std::cout << file << ": " << bone->GetNumberOfPoints() << " points, " << bone->GetNumberOfPolys()
            << " triangles\n";

  vtkNew<vtkShapeSimMassProperties> mass;
  mass->SetInputData(bone);
  const double tMass = Seconds(
    [&]
    {
      mass->Modified();
      mass->Update();
    },
    10);
  std::cout << std::setprecision(4) << "mass properties: " << 1e3 * tMass << " ms\n";
  SummationError(bone, mass->GetVolume());
  auto far = Transformed(bone, Identity3(), 1.0, { 1e5, -2e5, 3e5 });
  vtkNew<vtkShapeSimMassProperties> farMass;
  farMass->SetInputData(far);
  farMass->Update();
  std::cout << "  translated by ~3.7e5: volume rel. change "
            << std::abs(farMass->GetVolume() - mass->GetVolume()) / mass->GetVolume() << "\n";

  std::mt19937_64 rng(5);
  const Mat3 R = RandomRotation(rng);
  auto moved = Transformed(bone, R, 1.3, { 100, -50, 20 });
  for (int resolution : { 64, 128 })
  {
    for (double tolerance : { 0.05, 0.0 })
    {
      vtkNew<vtkShapeSimPoseAlignment> align;
      align->SetMovingData(moved);
      align->SetFixedData(bone);
      align->SetResolution(resolution);
      align->SetSymmetryTolerance(tolerance);
      const double t = Seconds([&] { align->Update(); });
      std::cout << "align at " << resolution << " (symmetry tolerance " << tolerance << "): " << t
                << " s, case " << align->GetCaseName() << ", " << align->GetCandidates().size()
                << " candidates, grid " << align->GetGridDimensions()[0] << "x"
                << align->GetGridDimensions()[1] << "x" << align->GetGridDimensions()[2]
                << ", RMS/cbrt(V) "
                << VertexRms(align->GetOutput(), bone) / std::cbrt(mass->GetVolume()) << "\n";
    }
  }
  return 0;
}
