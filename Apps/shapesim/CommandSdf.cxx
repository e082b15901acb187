// shapesim sdf MESH -o FIELD.vti: the signed distance field of one surface
// (paper section 4) as XML image data with the point array SignedDistance
// (negative inside), in the mesh's own coordinates or, with --canonical, in
// its canonical pose on a grid symmetric about the origin.
#include "LoadValidatedSurface.h"
#include "ShapeSimApp.h"

#include "vtkCallbackCommand.h"
#include "vtkImageData.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkShapeSimCanonicalPose.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimSignedDistanceField.h"

#include <algorithm>
#include <cctype>
#include <chrono>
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

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point start)
{
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Progress lines on stderr every 10%, for grids large enough to take a while.
struct ProgressPrinter
{
  const CommonOptions* Options = nullptr;
  int NextTenth = 1;
};

void PrintProgress(vtkObject*, unsigned long, void* clientData, void* callData)
{
  auto* printer = static_cast<ProgressPrinter*>(clientData);
  const double fraction = *static_cast<double*>(callData);
  while (printer->NextTenth <= 10 && fraction >= printer->NextTenth / 10.0 - 1e-9)
  {
    Log(*printer->Options, "sdf: " + std::to_string(10 * printer->NextTenth) + "%");
    ++printer->NextTenth;
  }
}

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
  const double readSeconds = Since(start);

  vtkSmartPointer<vtkPolyData> surface = loaded.Surface;
  vtkNew<vtkShapeSimCanonicalPose> pose;
  nlohmann::json canonical = nullptr;
  if (options.Canonical)
  {
    pose->SetInputData(surface);
    UpdateOrThrow(pose, options.Mesh);
    surface = pose->GetOutput();
    nlohmann::json matrix = nlohmann::json::array();
    for (int i = 0; i < 4; ++i)
    {
      for (int j = 0; j < 4; ++j)
      {
        matrix.push_back(pose->GetMatrix()->GetElement(i, j));
      }
    }
    canonical = { { "matrix", matrix }, { "scale", pose->GetScale() } };
  }

  vtkNew<vtkShapeSimSignedDistanceField> field;
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(field);
  field->SetInputData(surface);
  field->SetResolution(options.Resolution);
  field->SetMargin(options.Margin);
  field->SetSymmetricAboutOrigin(options.Canonical);
  field->SetBackend(options.Backend == "zbuffer" ? vtkShapeSimSignedDistanceField::ZBuffer
                                                 : vtkShapeSimSignedDistanceField::Exact);
  field->SetRenderBackend(options.GL.c_str());
  field->SetSlicesPerRender(options.SlicesPerRender);
  field->SetPropagation(options.Propagation == "euclidean"
                          ? vtkShapeSimSignedDistanceField::Euclidean
                          : vtkShapeSimSignedDistanceField::PaperD3D);
  ProgressPrinter printer;
  printer.Options = &options.Common;
  vtkNew<vtkCallbackCommand> progress;
  progress->SetCallback(PrintProgress);
  progress->SetClientData(&printer);
  // Only grids that take more than a moment report progress.
  if (static_cast<double>(options.Resolution) * options.Resolution * options.Resolution > 4e6)
  {
    field->AddObserver(vtkCommand::ProgressEvent, progress);
  }
  field->Update();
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
  const double writeSeconds = Since(writeStart);

  const int* dims = image->GetDimensions();
  const double* spacing = image->GetSpacing();
  const double* origin = image->GetOrigin();
  double range[2];
  image->GetPointData()->GetArray("SignedDistance")->GetRange(range);
  std::string text;
  if (options.Common.Json)
  {
    nlohmann::json json;
    json["file"] = options.Mesh;
    json["output"] = options.Output;
    json["array"] = "SignedDistance";
    json["dims"] = { dims[0], dims[1], dims[2] };
    json["spacing"] = { spacing[0], spacing[1], spacing[2] };
    json["origin"] = { origin[0], origin[1], origin[2] };
    json["resolution"] = options.Resolution;
    json["backend"] = options.Backend;
    json["gl"] = options.Backend == "zbuffer" ? nlohmann::json(field->GetRenderBackendUsed())
                                              : nlohmann::json(nullptr);
    if (options.Backend == "zbuffer")
    {
      json["renders"] = field->GetNumberOfRenders();
      json["slices_per_render"] = field->GetSlicesPerRenderUsed();
    }
    json["canonical"] = canonical;
    json["range"] = { range[0], range[1] };
    json["timings"] = { { "read", readSeconds },
      { "distance", field->GetComputeSeconds() },
      { "write", writeSeconds },
      { "total", Since(start) } };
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
  command.Sub
    ->add_option("--backend",
      options->Backend,
      "exact: Euclidean distance to the triangles; zbuffer: the paper's slice method")
    ->check(CLI::IsMember({ "exact", "zbuffer" }))
    ->capture_default_str();
  command.Sub
    ->add_option("--gl",
      options->GL,
      "OpenGL for zbuffer: osmesa, egl or auto (default: $SHAPESIM_GL, else auto)")
    ->check(CLI::IsMember({ "osmesa", "egl", "auto" }));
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
  command.Sub
    ->add_option("--propagation",
      options->Propagation,
      "zbuffer: slices to 3D by the paper's D3D = d_xy + |dz| sweeps (d3d) or by the exact "
      "Euclidean min_k sqrt(d_k^2 + dz^2) (euclidean)")
    ->check(CLI::IsMember({ "d3d", "euclidean" }))
    ->capture_default_str();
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
