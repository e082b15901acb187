#include "SharedOptions.h"
#include "CommandModule.h"
#include "ShapeSimApp.h"

#include "vtkShapeSimSignedDistanceField.h"

namespace shapesim
{
void AddLatticeOptions(CLI::App* sub, int& resolution, int& bins, const std::string& resolutionHelp)
{
  sub->add_option("--resolution", resolution, resolutionHelp)
    ->capture_default_str()
    ->check(CLI::Range(4, 1024));
  sub->add_option("--bins", bins, "Histogram bins (at most 254)")->capture_default_str();
}

void CheckBins(int bins)
{
  if (bins < 1 || bins > 254)
  {
    throw UsageError("--bins must be between 1 and 254");
  }
}

void AddBackendOption(CLI::App* sub, std::string& backend, const std::string& help)
{
  sub->add_option("--backend", backend, help)
    ->check(CLI::IsMember({ "exact", "zbuffer" }))
    ->capture_default_str();
}

void AddGLOption(CLI::App* sub, std::string& gl, const std::string& help)
{
  sub->add_option("--gl", gl, help)->check(CLI::IsMember({ "osmesa", "egl", "auto" }));
}

void AddPropagationOption(CLI::App* sub, std::string& propagation, const std::string& help)
{
  sub->add_option("--propagation", propagation, help)
    ->check(CLI::IsMember({ "d3d", "euclidean" }))
    ->capture_default_str();
}

int DistanceBackend(const std::string& backend)
{
  if (backend == "zbuffer")
  {
    // The z-buffer's OpenGL renderer is registered with VTK's object factory
    // by the command module (CommandModule.h): `sdf` does not load it before.
    LoadCommandModule();
    return vtkShapeSimSignedDistanceField::ZBuffer;
  }
  return vtkShapeSimSignedDistanceField::Exact;
}

int ZBufferPropagation(const std::string& propagation)
{
  return propagation == "euclidean" ? vtkShapeSimSignedDistanceField::Euclidean
                                    : vtkShapeSimSignedDistanceField::PaperD3D;
}

void AddPoseSearchOptions(CLI::App* sub,
  PoseSearchOptions& options,
  const std::string& reflectionHelp,
  const std::string& sweepHelp,
  bool showDefaults)
{
  sub->add_flag("--allow-reflection", options.AllowReflection, reflectionHelp);
  CLI::Option* tolerance = sub
                             ->add_option("--symmetry-tolerance",
                               options.SymmetryTolerance,
                               "Relative difference below which two principal moments count "
                               "as equal")
                             ->check(CLI::Range(0.0, 1.0));
  CLI::Option* sweep = sub->add_option("--sweep-step,--angle-step", options.SweepStep, sweepHelp)
                         ->check(CLI::Range(0.1, 90.0));
  if (showDefaults)
  {
    tolerance->capture_default_str();
    sweep->capture_default_str();
  }
}
}
