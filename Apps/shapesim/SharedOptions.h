// Option groups that several subcommands share, each added by one function
// so that the commands agree on names, checks and the values' meaning: the
// collection lattice (index, matrix), the distance-field backend (sdf,
// compare) and the pose search of the surface commands (align, compare).
// (The descriptor matcher's options of matrix and search are
// AddMatcherOptions, CollectionSupport.h.) Help texts stay each command's.
#ifndef SharedOptions_h
#define SharedOptions_h

#include <CLI/CLI.hpp>

#include <string>

namespace shapesim
{
// --resolution (voxels per cbrt(volume), 4-1024) and --bins (at most 254,
// checked by CheckBins) of the collection lattice, defaults shown.
void AddLatticeOptions(CLI::App* sub,
  int& resolution,
  int& bins,
  const std::string& resolutionHelp);
// A UsageError unless 1 <= bins <= 254 (a descriptor's bin is a byte).
void CheckBins(int bins);

// --backend: exact or zbuffer (default shown).
void AddBackendOption(CLI::App* sub, std::string& backend, const std::string& help);
// --gl: osmesa, egl or auto (empty: $SHAPESIM_GL, else auto).
void AddGLOption(CLI::App* sub, std::string& gl, const std::string& help);
// --propagation: d3d or euclidean (default shown).
void AddPropagationOption(CLI::App* sub, std::string& propagation, const std::string& help);
// The vtkShapeSimSignedDistanceField constants of --backend and --propagation.
// DistanceBackend("zbuffer") loads the command module (CommandModule.h),
// whose VTK auto-initialisation registers the OpenGL renderer it needs.
int DistanceBackend(const std::string& backend);
int ZBufferPropagation(const std::string& propagation);

// --allow-reflection, --symmetry-tolerance and --sweep-step (--angle-step) of
// the pose search (vtkShapeSimPoseAlignment, vtkShapeSimShapeComparison);
// the numbers' defaults are shown when `showDefaults` (align: the filter's
// own; compare leaves them to its filter, -1).
struct PoseSearchOptions
{
  bool AllowReflection = false;
  double SymmetryTolerance = -1.0;
  double SweepStep = -1.0;
};
void AddPoseSearchOptions(CLI::App* sub,
  PoseSearchOptions& options,
  const std::string& reflectionHelp,
  const std::string& sweepHelp,
  bool showDefaults);
}

#endif
