// Signed distance field of a closed surface (paper section 4): polydata in,
// vtkImageData out with the float point array "SignedDistance" (negative
// inside, world units) on a grid of cubic voxels.
//
// The grid is either computed from the surface (vtkShapeSimDistanceGrid:
// Resolution points along the longest side, Margin beyond the bounds,
// optionally symmetric about the origin) or taken from a reference image on
// input port 1 (SetReferenceGridData), so two shapes can be sampled on one
// common grid. A grid computed from the surface is in the pipeline
// information (RequestInformation) only when the surface already exists
// (given data, or an upstream that has run): the upstream is not updated
// from there. Otherwise RequestData publishes it (whole and update extent),
// which writers downstream see; an imaging filter downstream needs a
// reference grid or a surface updated first.
//
// Failures set an error code (vtkShapeSimErrorCode: BadInput for defects of
// the input or an impossible grid, NoGraphicsContext when no OpenGL context
// can be made) and fire ErrorEvent; the output then has no SignedDistance.
//
// Backends:
//  - Exact: Euclidean distance to the nearest triangle at every grid point,
//    sign by a vote of grid-line winding numbers (vtkShapeSimExactDistance).
//    Accepts surfaces with holes, with a warning.
//  - ZBuffer: the paper's method (vtkShapeSimZBufferDistance): per-slice 2D
//    distances rendered into an off-screen depth buffer, then the two sweeps
//    with D3D = d_xy + |dz| and the sign-change rule of Fig. 5. Needs a closed
//    surface, or one carrying the flag InsideOutsideByWindingNumber, and an
//    OpenGL context (RenderBackend "osmesa", "egl" or "auto") made by the
//    optional module ShapeSim::DistanceFieldOpenGL (vtkShapeSimSliceDepthRenderer;
//    without it: NoGraphicsContext, naming the module).
// A surface carrying that flag (vtkShapeSimSurfaceValidator sets it on
// surfaces it cannot certify closed) is signed by the generalised winding
// number (w > 1/2) with either backend, on the same grid points, so both
// backends give it the same inside/outside.
//    Propagation Euclidean replaces D3D by the exact Euclidean combination
//    of the same slice distances, min_k sqrt(d_k^2 + (z - z_k)^2).
#ifndef vtkShapeSimSignedDistanceField_h
#define vtkShapeSimSignedDistanceField_h

#include "ShapeSimDistanceFieldModule.h"
#include "vtkImageAlgorithm.h"

#include <limits>
#include <string>

class vtkImageData;
class vtkPolyData;

class SHAPESIMDISTANCEFIELD_EXPORT vtkShapeSimSignedDistanceField : public vtkImageAlgorithm
{
public:
  static vtkShapeSimSignedDistanceField* New();
  vtkTypeMacro(vtkShapeSimSignedDistanceField, vtkImageAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum BackendType
  {
    Exact = 0,
    ZBuffer = 1
  };
  vtkSetClampMacro(Backend, int, Exact, ZBuffer);
  vtkGetMacro(Backend, int);
  void SetBackendToExact() { this->SetBackend(Exact); }
  void SetBackendToZBuffer() { this->SetBackend(ZBuffer); }
  static const char* GetBackendName(int backend);

  // Grid points along the longest side of the grid (default 64).
  vtkSetClampMacro(Resolution, int, 2, VTK_INT_MAX);
  vtkGetMacro(Resolution, int);

  // Margin beyond the surface's bounds in world units; negative (default)
  // means cbrt(|volume|), the paper's d_max.
  vtkSetMacro(Margin, double);
  vtkGetMacro(Margin, double);

  // Grid points symmetric about the origin (for shapes in canonical pose).
  vtkSetMacro(SymmetricAboutOrigin, bool);
  vtkGetMacro(SymmetricAboutOrigin, bool);
  vtkBooleanMacro(SymmetricAboutOrigin, bool);

  // Exact backend: distances are exact up to MaximumDistance (world units);
  // farther points get +/- MaximumDistance without their distance being
  // computed. For consumers that only need d <= d_max (the histograms and
  // descriptors). Default +inf: exact everywhere.
  vtkSetMacro(MaximumDistance, double);
  vtkGetMacro(MaximumDistance, double);

  // Exact backend: compute only the z layers of piece Piece of
  // NumberOfPieces (vtkShapeSimExactDistance::PieceLayers); the other points
  // are 0. Each piece's values equal those of the whole field, so processes
  // can split one field and join the pieces. Default: one piece.
  vtkSetClampMacro(Piece, int, 0, VTK_INT_MAX);
  vtkGetMacro(Piece, int);
  vtkSetClampMacro(NumberOfPieces, int, 1, VTK_INT_MAX);
  vtkGetMacro(NumberOfPieces, int);

  // Upper bound on the number of grid points; the default follows the
  // machine's memory. Checked before anything is allocated.
  vtkSetMacro(MaximumNumberOfPoints, double);
  vtkGetMacro(MaximumNumberOfPoints, double);

  // OpenGL backend for ZBuffer: "osmesa", "egl", "auto" or "" (auto, or the
  // environment variable the render window factory reads).
  vtkSetStdStringFromCharMacro(RenderBackend);
  vtkGetCharFromStdStringMacro(RenderBackend);

  // ZBuffer: slices rendered side by side in one window per render (1 = one
  // slice a render, the default: fastest on Mesa's llvmpipe for N >= 128, see
  // Documentation/distance-fields.md; 0 = as many as fit a 2048 x 2048 window).
  vtkSetClampMacro(SlicesPerRender, int, 0, VTK_INT_MAX);
  vtkGetMacro(SlicesPerRender, int);

  // ZBuffer: how the slices' 2D distances extend to 3D. PaperD3D (default):
  // the paper's two sweeps with D3D = d_xy + |dz| (overestimates away from
  // the surface, up to sqrt(2) x); Euclidean: min over the slices k of
  // sqrt(d_k^2 + (z - z_k)^2), from the same renderings.
  enum PropagationType
  {
    PaperD3D = 0,
    Euclidean = 1
  };
  vtkSetClampMacro(Propagation, int, PaperD3D, Euclidean);
  vtkGetMacro(Propagation, int);
  void SetPropagationToPaperD3D() { this->SetPropagation(PaperD3D); }
  void SetPropagationToEuclidean() { this->SetPropagation(Euclidean); }
  static const char* GetPropagationName(int propagation);

  // Samples both shapes on the grid of `grid` (its geometry only).
  void SetReferenceGridData(vtkImageData* grid);
  void SetReferenceGridConnection(vtkAlgorithmOutput* output);

  // Wall-clock seconds of the last distance computation (without I/O).
  vtkGetMacro(ComputeSeconds, double);
  // ZBuffer: the GL backend the last run rendered with ("osmesa", "egl"), the
  // renders it took and the slices each carried.
  const std::string& GetRenderBackendUsed() const { return this->RenderBackendUsed; }
  vtkGetMacro(NumberOfRenders, int);
  vtkGetMacro(SlicesPerRenderUsed, int);
  // Exact: grid lines that passed through holes of the surface in the last run.
  vtkGetMacro(NumberOfInconsistentLines, long long);

protected:
  vtkShapeSimSignedDistanceField();
  ~vtkShapeSimSignedDistanceField() override = default;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  int Backend = Exact;
  int Resolution = 64;
  double Margin = -1.0;
  double MaximumDistance = std::numeric_limits<double>::infinity();
  int Piece = 0;
  int NumberOfPieces = 1;
  bool SymmetricAboutOrigin = false;
  double MaximumNumberOfPoints;
  std::string RenderBackend;
  int SlicesPerRender = 1;
  int Propagation = PaperD3D;
  double ComputeSeconds = 0.0;
  std::string RenderBackendUsed;
  int NumberOfRenders = 0;
  int SlicesPerRenderUsed = 0;
  long long NumberOfInconsistentLines = 0;
  std::string GridError;

private:
  vtkShapeSimSignedDistanceField(const vtkShapeSimSignedDistanceField&) = delete;
  // The grid of a surface (no reference grid): "" or why there is none.
  std::string ComputeSurfaceGrid(vtkPolyData* surface,
    int extent[6],
    double spacing[3],
    double origin[3]) const;
  void operator=(const vtkShapeSimSignedDistanceField&) = delete;
};

#endif
