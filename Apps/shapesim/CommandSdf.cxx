// shapesim sdf MESH -o FIELD.vti: the signed distance field of one surface
// (paper section 4) as XML image data with the point array SignedDistance
// (negative inside), in the mesh's own coordinates or, with --canonical, in
// its canonical pose on a grid symmetric about the origin.
#include "LoadValidatedSurface.h"
#include "ShapeSimApp.h"
#include "SharedOptions.h"
#include "SharedReports.h"

#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkShapeSimCanonicalPose.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimSignedDistanceField.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <iostream>
#include <memory>

namespace shapesim
{
namespace
{
struct SdfOptions
{
  CommonOptions Common;
  std::string Mesh;
  std::string Output;
  int Resolution = 64;
  std::string Backend = "exact";
  std::string GL;
  double Margin = -1.0;
  int SlicesPerRender = 1;
  std::string Propagation = "d3d";
  bool Canonical = false;
};

int RunSdf(const SdfOptions& options)
{
  std::string extension = std::filesystem::path(options.Output).extension().string();
  std::transform(extension.begin(),
    extension.end(),
    extension.begin(),
    [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension != ".vti")
  {
    throw UsageError(options.Output + ": the field is written as VTK XML image data, use .vti");
  }
  // A read-only or missing target fails now, not after the work.
  CheckOutputPath(options.Output);
  const auto start = Clock::now();
  const LoadedSurface loaded = LoadValidatedSurface(options.Mesh);
  for (const auto& d : loaded.Report.Defects)
  {
    Log(options.Common,
      options.Mesh + ": " + d.Kind + " x" + std::to_string(d.Count) + ": " + d.Action);
  }
  const double readSeconds = SecondsSince(start);

  vtkSmartPointer<vtkPolyData> surface = loaded.Surface;
  vtkNew<vtkShapeSimCanonicalPose> pose;
  nlohmann::json canonical = nullptr;
  if (options.Canonical)
  {
    pose->SetInputData(surface);
    UpdateOrThrow(pose, options.Mesh);
    surface = pose->GetOutput();
    canonical = { { "matrix", RowMajorJson(pose->GetMatrix()) }, { "scale", pose->GetScale() } };
  }

  vtkNew<vtkShapeSimSignedDistanceField> field;
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(field);
  field->SetInputData(surface);
  field->SetResolution(options.Resolution);
  field->SetMargin(options.Margin);
  field->SetSymmetricAboutOrigin(options.Canonical);
  field->SetBackend(DistanceBackend(options.Backend));
  field->SetRenderBackend(options.GL.c_str());
  field->SetSlicesPerRender(options.SlicesPerRender);
  field->SetPropagation(ZBufferPropagation(options.Propagation));
  {
    // Only grids that take more than a moment report progress.
    std::unique_ptr<TenthsLog> progress;
    if (static_cast<double>(options.Resolution) * options.Resolution * options.Resolution > 4e6)
    {
      progress = std::make_unique<TenthsLog>(options.Common, field, "sdf: ");
    }
    field->Update();
  }
  ThrowIfFailed(field, errors, options.Mesh);
  vtkImageData* image = field->GetOutput();
  if (!image->GetPointData()->GetArray("SignedDistance"))
  {
    throw InternalError("the distance field could not be computed");
  }
  for (const auto& warning : errors->GetWarnings())
  {
    Log(options.Common, options.Mesh + ": " + warning);
  }

  // Written and checked into a temporary now, renamed into place only once
  // everything else has succeeded: no output unless the command succeeds.
  const auto writeStart = Clock::now();
  OutputFiles output;
  output.Stage(options.Output, ImageXmlBytes(image, options.Output));
  const double writeSeconds = SecondsSince(writeStart);

  const int* dims = image->GetDimensions();
  std::string text;
  if (options.Common.Json)
  {
    nlohmann::json json = DistanceFieldJson(field, options.Backend == "zbuffer");
    json["file"] = options.Mesh;
    json["output"] = options.Output;
    json["resolution"] = options.Resolution;
    json["backend"] = options.Backend;
    json["canonical"] = canonical;
    json["timings"] = { { "read", readSeconds },
      { "distance", field->GetComputeSeconds() },
      { "write", writeSeconds },
      { "total", SecondsSince(start) } };
    text = JsonText(json);
  }
  output.Commit();
  Log(options.Common,
    "sdf: " + options.Output + ": " + std::to_string(dims[0]) + " x " + std::to_string(dims[1]) +
      " x " + std::to_string(dims[2]) + " points, " + options.Backend + " backend, " +
      std::to_string(field->GetComputeSeconds()) + " s");
  if (!text.empty())
  {
    std::cout << text << std::endl;
  }
  return ExitCode::Success;
}
}

Command RegisterSdfCommand(CLI::App& app)
{
  auto options = std::make_shared<SdfOptions>();
  Command command;
  command.Sub = app.add_subcommand(
    "sdf", "Signed distance field of a closed surface (negative inside) as a .vti image");
  command.Sub
    ->add_option(
      "MESH", options->Mesh, "Surface mesh: .stl (ascii/binary), .ply, .obj, .off, .vtp, .vtk")
    ->required();
  command.Sub->add_option("-o,--output", options->Output, "Output field, VTK XML image (.vti)")
    ->required();
  command.Sub
    ->add_option("--resolution",
      options->Resolution,
      "Grid points along the grid's longest side (cubic voxels)")
    ->check(CLI::Range(8, 100000))
    ->capture_default_str();
  AddBackendOption(command.Sub,
    options->Backend,
    "exact: Euclidean distance to the triangles; zbuffer: the paper's slice method");
  AddGLOption(command.Sub,
    options->GL,
    "OpenGL for zbuffer: osmesa, egl or auto (default: $SHAPESIM_GL, else auto)");
  command.Sub
    ->add_option("--margin",
      options->Margin,
      "Space beyond the surface's bounds, in its units (canonical units with --canonical; "
      "default: cbrt(volume), the paper's d_max)")
    ->check(CLI::NonNegativeNumber);
  command.Sub
    ->add_option("--slices-per-render",
      options->SlicesPerRender,
      "zbuffer: slices drawn side by side per render (0: as many as fit a 2048x2048 window)")
    ->check(CLI::NonNegativeNumber)
    ->capture_default_str();
  AddPropagationOption(command.Sub,
    options->Propagation,
    "zbuffer: slices to 3D by the paper's D3D = d_xy + |dz| sweeps (d3d) or by the exact "
    "Euclidean min_k sqrt(d_k^2 + dz^2) (euclidean)");
  command.Sub->add_flag("--canonical",
    options->Canonical,
    "Sample the surface in its canonical pose (unit volume, principal axes) on a grid "
    "symmetric about the origin");
  AddCommonOptions(command.Sub, options->Common);
  AddStrictOption(command.Sub);
  command.Run = [options]() { return RunSdf(*options); };
  return command;
}
}
