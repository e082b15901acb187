// shapesim align A B [-o A_aligned.vtp] [--json]: the pose of A that best
// matches B (paper section 3): canonical poses, then the rotation with the
// smallest symmetric difference of the two volumes.
#include "LoadValidatedSurface.h"
#include "ShapeSimApp.h"
#include "SharedOptions.h"
#include "SharedReports.h"

#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimPoseAlignment.h"

#include <chrono>
#include <iostream>
#include <memory>

namespace shapesim
{
Command RegisterAlignCommand(CLI::App& app)
{
  struct Options
  {
    CommonOptions Common;
    std::string Moving;
    std::string Fixed;
    std::string Output;
    int Resolution = 0;
    // The pose search's defaults, from a default-constructed filter below.
    PoseSearchOptions Pose;
    int SphericalSamples = 0;
  };
  auto options = std::make_shared<Options>();
  {
    vtkNew<vtkShapeSimPoseAlignment> defaults;
    options->Resolution = defaults->GetResolution();
    options->Pose.AllowReflection = defaults->GetAllowReflection();
    options->Pose.SymmetryTolerance = defaults->GetSymmetryTolerance();
    options->Pose.SweepStep = defaults->GetSweepStep();
    options->SphericalSamples = defaults->GetSphericalSamples();
  }
  Command command;
  command.Sub = app.add_subcommand(
    "align", "Pose of mesh A that matches mesh B (canonical poses + minimal symmetric difference)");
  command.Sub->add_option("A", options->Moving, "Moving surface mesh")->required();
  command.Sub->add_option("B", options->Fixed, "Fixed surface mesh")->required();
  command.Sub->add_option("-o,--output",
    options->Output,
    "Write A, aligned into B's frame (.vtp, .vtk, .stl, .ply, .obj)");
  command.Sub
    ->add_option("--resolution",
      options->Resolution,
      "Voxels along the longest side of the common occupancy grid")
    ->check(CLI::Range(8, 1024))
    ->capture_default_str();
  AddPoseSearchOptions(command.Sub,
    options->Pose,
    "Also consider mirror images (e.g. to match a left bone to a right one)",
    "Angular step (degrees) of the sweep about a near-symmetry axis",
    true);
  command.Sub
    ->add_option("--spherical-samples",
      options->SphericalSamples,
      "Rotations sampled when all three principal moments are close")
    ->check(CLI::Range(1, 100000))
    ->capture_default_str();
  AddCommonOptions(command.Sub, options->Common);
  AddStrictOption(command.Sub);

  command.Run = [options]()
  {
    // A read-only or missing target fails now, not after the work.
    if (!options->Output.empty())
    {
      CheckOutputPath(options->Output);
    }
    const LoadedSurface moving = LoadValidatedSurface(options->Moving);
    const LoadedSurface fixed = LoadValidatedSurface(options->Fixed);
    Log(options->Common, "aligning " + options->Moving + " onto " + options->Fixed);

    vtkNew<vtkShapeSimPoseAlignment> align;
    vtkNew<vtkShapeSimErrorObserver> errors;
    errors->ObserveErrorsOf(align);
    align->SetMovingData(moving.Surface);
    align->SetFixedData(fixed.Surface);
    align->SetResolution(options->Resolution);
    align->SetAllowReflection(options->Pose.AllowReflection);
    align->SetSymmetryTolerance(options->Pose.SymmetryTolerance);
    align->SetSweepStep(options->Pose.SweepStep);
    align->SetSphericalSamples(options->SphericalSamples);
    const auto start = std::chrono::steady_clock::now();
    align->Update();
    const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // The filter tells which input failed (its port); a failure that is not
    // one input's is the alignment's own.
    const int port = align->GetFailedInputPort();
    if (port < 0 && (align->GetErrorCode() != 0 || errors->HasErrors()))
    {
      throw InternalError("alignment failed: " + errors->GetFirstError());
    }
    ThrowIfFailed(
      align, errors, port == 0 ? options->Moving : options->Fixed, "alignment failed: ");
    for (const std::string& warning : align->GetWarnings())
    {
      // Not a progress line: shown even with --quiet.
      std::cerr << "shapesim: warning: " << warning << std::endl;
    }
    // Staged (written and checked) now, renamed into place after the report.
    OutputFiles output;
    if (!options->Output.empty())
    {
      output.Stage(options->Output, SurfaceBytes(options->Output, align->GetOutput()));
    }

    nlohmann::json json = AlignmentJson(align);
    json["moving"] = options->Moving;
    json["fixed"] = options->Fixed;
    json["seconds"] = seconds;
    if (!options->Output.empty())
    {
      json["output"] = options->Output;
    }
    output.Commit();
    if (!options->Output.empty())
    {
      Log(options->Common, "wrote " + options->Output);
    }
    if (options->Common.Json)
    {
      PrintJson(json);
    }
    else
    {
      std::cout << AlignmentText(align, options->Moving, options->Fixed);
    }
    return static_cast<int>(ExitCode::Success);
  };
  return command;
}
}
