// shapesim generate: writes a closed test shape of known geometry, optionally
// in a random pose (rotation, translation, uniform scale), for demos, tests and
// benchmarks. The paper's banana and apple are among the shapes.
#include "ShapeSimApp.h"

#include "vtkMatrix4x4.h"
#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkShapeSimShapeSource.h"
#include "vtkTransform.h"
#include "vtkTransformPolyDataFilter.h"

#include <memory>

namespace shapesim
{
namespace
{
struct GenerateOptions
{
  CommonOptions Common;
  std::string Shape;
  std::string Output;
  double Radius = 0.5;
  double Length = 1.0;
  std::vector<double> Size{ 1.0, 1.0, 1.0 };
  double BendAngle = 1.2;
  double Taper = 0.4;
  double DimpleDepth = 0.2;
  int Resolution = 64;
  long long RandomPoseSeed = -1;
};
}

Command RegisterGenerateCommand(CLI::App& app)
{
  auto options = std::make_shared<GenerateOptions>();
  CLI::App* sub = app.add_subcommand("generate",
    "Write a closed test shape of known geometry (box, sphere, ellipsoid, torus, capsule, "
    "banana, apple), optionally in a random pose");
  sub->add_option("shape", options->Shape, "Shape name")
    ->required()
    ->check(CLI::IsMember({ "box", "sphere", "ellipsoid", "torus", "capsule", "banana", "apple" }));
  sub->add_option("-o,--output", options->Output, "Output surface (.vtp, .vtk, .stl, .ply, .obj)")
    ->required();
  sub
    ->add_option(
      "--radius", options->Radius, "Radius (sphere, apple, capsule, banana) or tube radius (torus)")
    ->check(CLI::PositiveNumber)
    ->capture_default_str();
  sub
    ->add_option("--length",
      options->Length,
      "Middle length (capsule, banana) or centre-circle radius (torus)")
    ->check(CLI::NonNegativeNumber)
    ->capture_default_str();
  sub->add_option("--size", options->Size, "Edge lengths (box) or semi-axes (ellipsoid)")
    ->expected(3)
    ->check(CLI::PositiveNumber);
  sub->add_option("--bend", options->BendAngle, "Banana: bend angle in radians, end to end")
    ->check(CLI::Range(0.0, 6.0))
    ->capture_default_str();
  sub->add_option("--taper", options->Taper, "Banana: relative radius loss at the ends")
    ->check(CLI::Range(0.0, 0.95))
    ->capture_default_str();
  sub->add_option("--dimple", options->DimpleDepth, "Apple: stem dimple depth / radius")
    ->check(CLI::Range(0.0, 0.45))
    ->capture_default_str();
  sub->add_option("--segments", options->Resolution, "Segments around a circle")
    ->check(CLI::Range(8, 4096))
    ->capture_default_str();
  sub
    ->add_option("--random-pose",
      options->RandomPoseSeed,
      "Apply a random rotation, translation (within 100) and scale (0.5 to 2) from this seed")
    ->check(CLI::NonNegativeNumber);
  AddCommonOptions(sub, options->Common);

  auto run = [options]() -> int
  {
    vtkNew<vtkShapeSimShapeSource> source;
    source->SetShapeByName(options->Shape.c_str());
    source->SetRadius(options->Radius);
    source->SetLength(options->Length);
    source->SetSize(options->Size.data());
    source->SetBendAngle(options->BendAngle);
    source->SetTaper(options->Taper);
    source->SetDimpleDepth(options->DimpleDepth);
    source->SetResolution(options->Resolution);
    if (options->Shape == "torus" && options->Radius >= options->Length)
    {
      throw UsageError("torus: --radius (tube) must be smaller than --length (centre circle)");
    }
    source->Update();
    vtkSmartPointer<vtkPolyData> surface = source->GetOutput();

    nlohmann::json pose = nullptr;
    if (options->RandomPoseSeed >= 0)
    {
      vtkNew<vtkTransform> transform;
      vtkShapeSimShapeSource::RandomPose(
        static_cast<vtkTypeUInt64>(options->RandomPoseSeed), transform);
      vtkNew<vtkTransformPolyDataFilter> move;
      move->SetInputData(surface);
      move->SetTransform(transform);
      move->Update();
      surface = move->GetOutput();
      std::vector<double> matrix(16);
      vtkMatrix4x4::DeepCopy(matrix.data(), transform->GetMatrix());
      pose = matrix;
    }
    WriteSurface(options->Output, surface);
    Log(options->Common, "wrote " + options->Output);
    if (options->Common.Json)
    {
      PrintJson({ { "file", options->Output },
        { "shape", options->Shape },
        { "points", surface->GetNumberOfPoints() },
        { "faces", surface->GetNumberOfCells() },
        { "pose", pose } });
    }
    return ExitCode::Success;
  };
  return { sub, run };
}
}
