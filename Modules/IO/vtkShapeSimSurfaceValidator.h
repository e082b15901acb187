// Checks that a triangle surface encloses a volume, repairs what has an
// unambiguous repair, and refuses the rest.
//
// Found (on an edge map of the triangles: OpenMesh's half-edge mesh cannot hold
// the non-manifold input this filter has to judge): boundary edges, non-manifold
// edges and vertices, inconsistently oriented faces, degenerate, zero-area and
// duplicate faces, edge-connected components with their share of the volume,
// and the sign of the enclosed volume.
//
// Repairs, each listed in the report with a note:
// - points closer than MergeTolerance x bounding-box diagonal are merged
//   (vtkCleanPolyData); faces that collapse, or repeat a vertex, are removed;
// - duplicate faces: copies of the same winding are removed; a pair wound
//   opposite ways is an internal wall (its volume contributions cancel) and both
//   are removed;
// - orientation is made consistent over each patch of manifold edges (the
//   minority of faces is flipped);
// - holes whose perimeter is at most MaxHolePerimeterFraction x the diagonal of
//   their component's bounding box are closed with a fan around their centroid;
// - with WindingNumberFallback, larger holes are filled with a faired patch
//   where that is safe (FillLargeHoles);
// - open components (with a larger hole) that carry less than MaxDebrisAreaFraction
//   of the total area are removed as debris;
// - closed components that carry at most MaxDebrisVolumeFraction of the total
//   volume and whose bounding box is farther than MinDebrisDistanceFraction x
//   the body's bounding-box diagonal from the body's box (the body: the largest
//   component and every component above that fraction) are removed as far
//   debris, unless together they carry more than that fraction;
// - components with a negative volume are reversed unless nested inside another
//   component (a cavity, kept inward-facing).
// Zero-area faces with three distinct vertices are kept: removing them would open
// a crack, and they add nothing to volume or area.
//
// Refused (a one-line VTK error naming the defect, error code
// vtkShapeSimErrorCode::BadInput, empty output, RequestData returns 0): no
// faces, non-finite points, open surfaces (sheets, large holes), non-orientable
// patches, non-manifold edges whose faces do not pair up into a closed surface,
// and a non-positive total volume. With
// WindingNumberFallback on, only surfaces that enclose nothing are refused
// among these; the others keep their triangles (oriented as consistently as
// possible) and are flagged for inside/outside by winding number.
//
// Output: the repaired triangles (points in double precision, cell array
// "ComponentId") with the report as field data (Watertight, Reoriented, Volume,
// Area, Component*, Defect* arrays); the same report is GetReport().
#ifndef vtkShapeSimSurfaceValidator_h
#define vtkShapeSimSurfaceValidator_h

#include "ShapeSimIOModule.h"
#include "vtkPolyDataAlgorithm.h"
#include "vtkShapeSimSurfaceReport.h"

#include <string>

class SHAPESIMIO_EXPORT vtkShapeSimSurfaceValidator : public vtkPolyDataAlgorithm
{
public:
  static vtkShapeSimSurfaceValidator* New();
  vtkTypeMacro(vtkShapeSimSurfaceValidator, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // Points closer than this fraction of the bounding-box diagonal are merged.
  // Default 1e-7 (about the resolution of single-precision coordinates).
  vtkSetClampMacro(MergeTolerance, double, 0.0, 1e-2);
  vtkGetMacro(MergeTolerance, double);

  // Holes with a perimeter up to this fraction of their component's
  // bounding-box diagonal are filled; larger ones make the surface open.
  // Default 0.1.
  vtkSetClampMacro(MaxHolePerimeterFraction, double, 0.0, 100.0);
  vtkGetMacro(MaxHolePerimeterFraction, double);

  // Open components carrying at most this fraction of the total area are removed
  // as debris; larger open components make the surface refused. Default 0.01.
  vtkSetClampMacro(MaxDebrisAreaFraction, double, 0.0, 1.0);
  vtkGetMacro(MaxDebrisAreaFraction, double);

  // Closed components carrying at most this fraction of the total volume are
  // removed when they lie far from the body (see MinDebrisDistanceFraction).
  // Default 0.01; 0 keeps every closed component.
  vtkSetClampMacro(MaxDebrisVolumeFraction, double, 0.0, 1.0);
  vtkGetMacro(MaxDebrisVolumeFraction, double);

  // "Far": the gap between a small component's bounding box and the body's box
  // exceeds this fraction of the body's box diagonal. Default 0.5 (on the shared
  // bones the pieces kept lie within 0.048, the far debris at 4.1 and more).
  vtkSetClampMacro(MinDebrisDistanceFraction, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(MinDebrisDistanceFraction, double);

  // Off (default): surfaces that cannot be certified closed are refused. On:
  // large holes, non-orientable patches and non-manifold edges that do not
  // pair up are reported (each defect names the repair) and the surface is
  // kept with inside/outside by generalised winding number
  // (vtkShapeSimWindingNumber; report flag InsideOutsideByWindingNumber);
  // refused only when it encloses nothing (w never exceeds 1/2).
  vtkSetMacro(WindingNumberFallback, bool);
  vtkGetMacro(WindingNumberFallback, bool);
  vtkBooleanMacro(WindingNumberFallback, bool);

  // On (default), and only with WindingNumberFallback: a hole above
  // MaxHolePerimeterFraction in a component that is kept open is filled with a
  // patch that continues the surface (Liepa 2003: triangulated, refined to the
  // rim's edge density and faired; vtkShapeSimHoleFiller, by CGAL) unless its
  // boundary is not a simple loop of a manifold neighbourhood, the patch would
  // cut the surface or cover more than MaxFilledAreaFraction of the
  // component's area; the small holes of such a component get their fan. A
  // component whose holes all close is closed and takes the exact path.
  vtkSetMacro(FillLargeHoles, bool);
  vtkGetMacro(FillLargeHoles, bool);
  vtkBooleanMacro(FillLargeHoles, bool);

  // A faired patch may cover at most this fraction of its component's area
  // (a lone sheet's rim would otherwise be "filled" by a copy of the sheet).
  // Default 0.25.
  vtkSetClampMacro(MaxFilledAreaFraction, double, 0.0, 10.0);
  vtkGetMacro(MaxFilledAreaFraction, double);

  // Cells along the longest side of the grid on which the volume of {w > 1/2}
  // is summed for such surfaces. Default 128 (as compare's grid).
  vtkSetClampMacro(OccupancyResolution, int, 8, 4096);
  vtkGetMacro(OccupancyResolution, int);

  // Takes every setting above from `other` (not its report).
  void CopySettings(vtkShapeSimSurfaceValidator* other);

  // The report of the last update.
  const vtkShapeSimSurfaceReport& GetReport() const { return this->Report; }
  bool GetWatertight() const { return this->Report.Watertight; }
  bool GetReoriented() const { return this->Report.Reoriented; }
  bool GetInsideOutsideByWindingNumber() const { return this->Report.InsideOutsideByWindingNumber; }
  double GetVolume() const { return this->Report.Volume; }
  double GetArea() const { return this->Report.Area; }
  vtkIdType GetNumberOfComponents() const
  {
    return static_cast<vtkIdType>(this->Report.Components.size());
  }

protected:
  vtkShapeSimSurfaceValidator() = default;
  ~vtkShapeSimSurfaceValidator() override = default;

  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

private:
  vtkShapeSimSurfaceValidator(const vtkShapeSimSurfaceValidator&) = delete;
  void operator=(const vtkShapeSimSurfaceValidator&) = delete;

  double MergeTolerance = 1e-7;
  double MaxHolePerimeterFraction = 0.1;
  double MaxDebrisAreaFraction = 0.01;
  double MaxDebrisVolumeFraction = 0.01;
  double MinDebrisDistanceFraction = 0.5;
  bool WindingNumberFallback = false;
  int OccupancyResolution = 128;
  bool FillLargeHoles = true;
  double MaxFilledAreaFraction = 0.25;
  vtkShapeSimSurfaceReport Report;
};

#endif
