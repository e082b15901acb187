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
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimSignedDistanceField.h"

#include <iostream>
#include <memory>

namespace shapesim
{
namespace
{
struct SdfOptions
{
  CommonOptions Common;
  std::string Mesh, Output;
  int Resolution = 64;
  std::string Backend = "exact", GL;
  double Margin = -1.0;
  int SlicesPerRender = 1;
  std::string Propagation = "d3d";
  bool Canonical = false;
};

int RunSdf(const SdfOptions& options)
{
  if (LowerCaseExtension(options.Output) != ".vti")
  {
    throw UsageError(options.Output + ": the field is written as VTK XML image data, use .vti");
  }
  // A read-only or missing target fails now, not after the work.
  CheckOutputPath(options.Output);
  const auto start = Clock::now();
  const LoadedSurface loaded = LoadValidatedSurface(options.Mesh);
  LogDefects(options.Common, loaded);
  const double readSeconds = SecondsSince(start);

  vtkNew<vtkShapeSimCanonicalPose> pose;
  if (options.Canonical)
  {
    pose->SetInputData(loaded.Surface);
    UpdateOrThrow(pose, options.Mesh);
  }

  vtkNew<vtkShapeSimSignedDistanceField> field;
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(field);
  field->SetInputData(options.Canonical ? pose->GetOutput() : loaded.Surface.Get());
  field->SetResolution(options.Resolution);
  field->SetMargin(options.Margin);
  field->SetSymmetricAboutOrigin(options.Canonical);
  field->SetBackend(DistanceBackend(options.Backend));
  field->SetRenderBackend(options.GL.c_str());
  field->SetSlicesPerRender(options.SlicesPerRender);
  field->SetPropagation(ZBufferPropagation(options.Propagation));
  {
    // Only grids that take more than a moment report progress.
    const double points = static_cast<double>(options.Resolution) * options.Resolution;
    TenthsLog progress(options.Common, field, "sdf: ", points * options.Resolution > 4e6);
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

  const nlohmann::json timings = { { "read", readSeconds },
    { "distance", field->GetComputeSeconds() },
    { "write", writeSeconds },
    { "total", SecondsSince(start) } };
  vtkShapeSimCanonicalPose* canonical = options.Canonical ? pose.Get() : nullptr;
  const std::string text =
    options.Common.Json
      ? JsonText(DistanceFieldJson(field, canonical, options.Mesh, options.Output, timings)) + "\n"
      : std::string();
  output.Commit();
  Log(options.Common, DistanceFieldSummary(field, options.Output));
  std::cout << text << std::flush;
  return ExitCode::Success;
}
}

Command RegisterSdfCommand(CLI::App& app)
{
  auto options = std::make_shared<SdfOptions>();
  CLI::App* sub = app.add_subcommand(
    "sdf", "Signed distance field of a closed surface (negative inside) as a .vti image");
  sub
    ->add_option(
      "MESH", options->Mesh, "Surface mesh: .stl (ascii/binary), .ply, .obj, .off, .vtp, .vtk")
    ->required();
  sub->add_option("-o,--output", options->Output, "Output field, VTK XML image (.vti)")->required();
  sub
    ->add_option("--resolution",
      options->Resolution,
      "Grid points along the grid's longest side (cubic voxels)")
    ->check(CLI::Range(8, 100000))
    ->capture_default_str();
  AddBackendOption(sub,
    options->Backend,
    "exact: Euclidean distance to the triangles; zbuffer: the paper's slice method");
  AddGLOption(
    sub, options->GL, "OpenGL for zbuffer: osmesa, egl or auto (default: $SHAPESIM_GL, else auto)");
  sub
    ->add_option("--margin",
      options->Margin,
      "Space beyond the surface's bounds, in its units (canonical units with --canonical; "
      "default: cbrt(volume), the paper's d_max)")
    ->check(CLI::NonNegativeNumber);
  sub
    ->add_option("--slices-per-render",
      options->SlicesPerRender,
      "zbuffer: slices drawn side by side per render (0: as many as fit a 2048x2048 window)")
    ->check(CLI::NonNegativeNumber)
    ->capture_default_str();
  AddPropagationOption(sub,
    options->Propagation,
    "zbuffer: slices to 3D by the paper's D3D = d_xy + |dz| sweeps (d3d) or by the exact "
    "Euclidean min_k sqrt(d_k^2 + dz^2) (euclidean)");
  sub->add_flag("--canonical",
    options->Canonical,
    "Sample the surface in its canonical pose (unit volume, principal axes) on a grid "
    "symmetric about the origin");
  AddCommonOptions(sub, options->Common);
  AddStrictOption(sub);
  return { sub, [options] { return RunSdf(*options); } };
}
}
