// The exact backend of vtkShapeSimSignedDistanceField: the Euclidean distance
// from every grid point to the nearest triangle (BVH query seeded with the
// previous point's nearest triangle), signed by a vote of six half-rays along
// the grid lines through the point (crossing parities from both ends of the
// x, y and z line). A line through a hole has an odd number of crossings and
// its two half-rays disagree, so only lines that cross the surface
// consistently decide; when none does, the nearest triangle's normal does.
// On a closed surface (SurfaceClosed, every edge shared by two triangles)
// every line crosses it an even number of times and all six votes agree, so
// one direction is counted, the others only if one of its lines is odd.
// Parity ignores the triangles' winding, so patches wound the wrong way are
// harmless; shapes that overlap themselves are not supported. Multithreaded
// with vtkSMPTools.
//
// SignByWindingNumber replaces the votes by the generalised winding number
// (vtkShapeSimWindingNumber, inside where w > 1/2): for surfaces that are not
// closed (large holes, non-orientable or non-manifold patches, overlapping
// shells), as flagged by vtkShapeSimSurfaceValidator.
#ifndef vtkShapeSimExactDistance_h
#define vtkShapeSimExactDistance_h

#include "ShapeSimDistanceFieldModule.h"
#include "vtkObject.h"
#include "vtkSmartPointer.h"

#include <limits>

class vtkDoubleArray;
class vtkPoints;
class vtkPolyData;

class SHAPESIMDISTANCEFIELD_EXPORT vtkShapeSimExactDistance : public vtkObject
{
public:
  static vtkShapeSimExactDistance* New();
  vtkTypeMacro(vtkShapeSimExactDistance, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // A surface of triangles (other cells are ignored).
  void SetSurface(vtkPolyData* surface);

  // The caller has checked that every edge of the surface is shared by
  // exactly two triangles (default off: all three directions are counted).
  vtkSetMacro(SurfaceClosed, bool);
  vtkGetMacro(SurfaceClosed, bool);
  vtkBooleanMacro(SurfaceClosed, bool);

  // Sign from the winding number instead of the crossing votes (default off).
  vtkSetMacro(SignByWindingNumber, bool);
  vtkGetMacro(SignByWindingNumber, bool);
  vtkBooleanMacro(SignByWindingNumber, bool);

  // Grid points in 2 x 2 x 2 bricks, eight a tree search, where the CPU has
  // AVX2 (default on; off, or without AVX2: one point a search). The values
  // are the same either way; only the time differs.
  vtkSetMacro(Bricks, bool);
  vtkGetMacro(Bricks, bool);
  vtkBooleanMacro(Bricks, bool);

  // Distances are exact up to MaximumDistance; points farther from the surface
  // get +/- MaximumDistance (their distance is not computed, which is what
  // makes a cut-off cheap). Default +inf: exact everywhere.
  vtkSetMacro(MaximumDistance, double);
  vtkGetMacro(MaximumDistance, double);

  // Compute fills only the z layers of piece Piece of NumberOfPieces (layers
  // [PieceLayers) of the grid) and leaves the rest of `values` as it was:
  // one field split over processes. Each piece's values are exactly those of
  // a whole computation (the sign votes still cover the whole grid; they are
  // cheap). Default: one piece.
  vtkSetClampMacro(Piece, int, 0, VTK_INT_MAX);
  vtkGetMacro(Piece, int);
  vtkSetClampMacro(NumberOfPieces, int, 1, VTK_INT_MAX);
  vtkGetMacro(NumberOfPieces, int);
  // The layers [first, end) of `layers` that piece `piece` of `numberOfPieces` has.
  static void PieceLayers(int layers, int piece, int numberOfPieces, int& first, int& end);

  // Compute invokes vtkCommand::ProgressEvent with the fraction done
  // (a double*) from the calling thread.

  // Fills values[i + dims[0]*(j + dims[1]*k)] with the signed distance of the
  // grid point origin + (i, j, k) * spacing, negative inside. False when the
  // surface has no triangles.
  bool Compute(const int dims[3], const double origin[3], double spacing, float* values);

  // The inside/outside of Compute alone: inside[i + dims[0]*(j + dims[1]*k)]
  // = 1 where Compute's value would be negative, else 0 (the votes, or the
  // winding number; the nearest triangle's normal only where the votes tie).
  // No distances are computed, so it costs a small part of Compute: for
  // occupancies that must agree with the field. Pieces do not apply. False
  // when the surface has no triangles.
  bool ComputeOccupancy(const int dims[3], const double origin[3], double spacing, unsigned char* inside);

  // The signed distance at each of `points` into `values` (one component,
  // resized), by Compute's rules: the exact distance to the nearest triangle
  // (cut off at MaximumDistance), signed by the winding number
  // (SignByWindingNumber) or else by the parity votes of the six half-rays
  // along the x, y and z lines through the point, counted by the grid lines'
  // crossing rule (one line on a SurfaceClosed surface unless its count is
  // odd), the nearest triangle's normal on a tie. For deviation maps: the
  // points of another surface. Multithreaded. False when the surface has no
  // triangles.
  bool ComputeAtPoints(vtkPoints* points, vtkDoubleArray* values);

  // Diagnostics of the last Compute: grid lines with an odd number of
  // crossings (they passed through a hole), and points where the ray vote tied
  // and the nearest triangle's normal gave the sign (ComputeAtPoints: lines
  // through its points).
  vtkGetMacro(NumberOfInconsistentLines, long long);
  vtkGetMacro(NumberOfNormalSigns, long long);

protected:
  vtkShapeSimExactDistance();
  ~vtkShapeSimExactDistance() override;

  vtkSmartPointer<vtkPolyData> Surface;
  bool SurfaceClosed = false;
  bool SignByWindingNumber = false;
  bool Bricks = true;
  double MaximumDistance = std::numeric_limits<double>::infinity();
  int Piece = 0;
  int NumberOfPieces = 1;
  long long NumberOfInconsistentLines = 0;
  long long NumberOfNormalSigns = 0;

private:
  vtkShapeSimExactDistance(const vtkShapeSimExactDistance&) = delete;
  void operator=(const vtkShapeSimExactDistance&) = delete;
};

#endif
