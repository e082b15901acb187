// The one place shapesim subcommands turn a mesh path into a validated, closed
// surface: read (vtkShapeSimMeshReader) + validate/repair
// (vtkShapeSimSurfaceValidator). A defect of the file throws InputError (exit 2)
// whose message names the file and the defect.
#ifndef LoadValidatedSurface_h
#define LoadValidatedSurface_h

#include "ShapeSimApp.h"

#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimMeshReader.h"
#include "vtkShapeSimSurfaceLoader.h"
#include "vtkShapeSimSurfaceReport.h"
#include "vtkShapeSimSurfaceValidator.h"
#include "vtkSmartPointer.h"

#include <array>
#include <string>
#include <utility>

namespace shapesim
{
// --strict of the subcommands that load meshes (AddStrictOption): refuse every
// surface that cannot be certified closed, as before the winding-number path.
inline bool& StrictSurfaces()
{
  static bool strict = false;
  return strict;
}

inline void AddStrictOption(CLI::App* sub)
{
  sub->add_flag("--strict",
    StrictSurfaces(),
    "Refuse surfaces that cannot be certified closed (large holes, non-orientable or "
    "unpaired non-manifold edges) instead of deciding inside/outside by winding number");
}

// Validator settings (defaults are vtkShapeSimSurfaceValidator's, except that
// surfaces not certified closed are kept with inside/outside by winding number
// unless --strict).
struct SurfaceOptions
{
  bool Strict = StrictSurfaces();
  double MergeTolerance = 1e-7;           // x bounding-box diagonal
  double MaxHolePerimeterFraction = 0.1;  // x component diagonal
  double MaxDebrisAreaFraction = 0.01;    // x total area
  double MaxDebrisVolumeFraction = 0.01;  // x total volume (closed far debris; 0: keep)
  double MinDebrisDistanceFraction = 0.5; // x body bounding-box diagonal
};

struct LoadedSurface
{
  std::string File;
  std::string Format;
  // Closed, consistently oriented triangles, or (Report.InsideOutsideByWindingNumber,
  // field-data flag of the same name) triangles whose inside is w > 1/2.
  vtkSmartPointer<vtkPolyData> Surface;
  vtkShapeSimSurfaceReport Report;
};

// The validator settings of `options` (also those vtkShapeSimCollectionValidator
// copies into every file of a collection).
inline void ConfigureValidator(vtkShapeSimSurfaceValidator* validator,
  const SurfaceOptions& options = SurfaceOptions())
{
  validator->SetMergeTolerance(options.MergeTolerance);
  validator->SetMaxHolePerimeterFraction(options.MaxHolePerimeterFraction);
  validator->SetMaxDebrisAreaFraction(options.MaxDebrisAreaFraction);
  validator->SetMaxDebrisVolumeFraction(options.MaxDebrisVolumeFraction);
  validator->SetMinDebrisDistanceFraction(options.MinDebrisDistanceFraction);
  validator->SetWindingNumberFallback(!options.Strict);
}

inline LoadedSurface LoadValidatedSurface(const std::string& path,
  const SurfaceOptions& options = SurfaceOptions())
{
  vtkNew<vtkShapeSimSurfaceLoader> loader;
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(loader);
  ConfigureValidator(loader->GetValidator(), options);
  LoadedSurface loaded;
  loaded.File = path;
  loaded.Surface = loader->Load(path);
  // The file at fault is the one given (the message names only the defect).
  ThrowIfFailed(loader, errors, path, path + ": ");
  loaded.Format = loader->GetFormat();
  loaded.Report = loader->GetReport();
  return loaded;
}

// Two surfaces read and validated at once (one core each; one after the
// other when no second thread can start), each one's wall-clock seconds into
// `seconds`. A's error when both fail, B's only when A is fine.
std::pair<LoadedSurface, LoadedSurface> LoadValidatedSurfaces(const std::string& fileA,
  const std::string& fileB,
  std::array<double, 2>& seconds);
}

#endif
