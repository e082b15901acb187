// The z-buffer backend of vtkShapeSimSignedDistanceField, after Klein,
// Schilling and Strasser as used by Novotni and Klein (paper section 4.2):
//  1. slices along the grid's shortest axis; each cuts the surface into
//     closed contour polygons (plane-triangle intersection, joined by the
//     mesh edges the contour points lie on);
//  2. per contour segment two quadrilaterals whose depth is the distance to
//     the segment, per contour vertex the sector of a cone (apex at the
//     vertex) between the normals of its two segments on the convex side;
//  3. rendered with an orthographic camera into a depth buffer by a
//     vtkShapeSimSliceDepthRenderer, the one step that needs a graphics
//     context, implemented in the optional module ShapeSim::DistanceFieldOpenGL
//     (off-screen OSMesa/EGL windows; without it Compute fails with
//     NoGraphicsContext); optionally several slices side by side, one
//     viewport per slice, so one render and one read-back serve them all;
//     depth maps linearly to distance through the clipping range;
//  4. each pixel signed by the parity of contour crossings along its row, or,
//     with SignByWindingNumber (surfaces the validator could not certify
//     closed, whose contours need not be closed polygons), by the generalised
//     winding number of the grid point (w > 1/2, vtkShapeSimWindingNumber),
//     the same occupancy the exact backend signs by;
//  5. every voxel also knows, from the mesh, where the surface crosses its
//     grid column (the column runs across the slices): the distance along the
//     column to the nearest crossing bounds its value, which puts the surface
//     exactly where Fig. 5's rule could only infer it (faces parallel to the
//     slices, between two slices), and within each slice a voxel so bounded
//     bounds its neighbours too (beside such a face, e.g. a box's edge);
//  6. the 3D extension, either the paper's (PaperD3D, default): two sweeps
//     across the slices, ascending then descending, propagating
//     D3D = d_xy + |dz| and applying the sign-change rule of Fig. 5; or
//     Euclidean: D = min_k sqrt(d_k^2 + (z - z_k)^2) over the slices k (and
//     the crossings of step 5 as further sites), the lower envelope of parabolas
//     (Felzenszwalb & Huttenlocher 2012), O(slices) per column; sign from
//     the voxel's own slice.
#ifndef vtkShapeSimZBufferDistance_h
#define vtkShapeSimZBufferDistance_h

#include "ShapeSimDistanceFieldModule.h"
#include "vtkObject.h"
#include "vtkSmartPointer.h"

#include <string>

class vtkPolyData;

class SHAPESIMDISTANCEFIELD_EXPORT vtkShapeSimZBufferDistance : public vtkObject
{
public:
  static vtkShapeSimZBufferDistance* New();
  vtkTypeMacro(vtkShapeSimZBufferDistance, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // A closed surface of triangles.
  void SetSurface(vtkPolyData* surface);

  // "osmesa", "egl", "auto" or "" (the renderer's graphics backend, see
  // vtkShapeSimRenderWindowFactory in ShapeSim::Rendering).
  void SetRenderBackend(const std::string& backend) { this->RenderBackend = backend; }
  // Slices per render (1 = one at a time; 0 = as many as fit MaximumWindowSize).
  void SetSlicesPerRender(int slices) { this->SlicesPerRender = slices; }
  // Largest side of the off-screen window in pixels.
  void SetMaximumWindowSize(int pixels) { this->MaximumWindowSize = pixels; }

  // How the per-slice 2D distances become 3D (step 6 above).
  enum PropagationType
  {
    PaperD3D = 0,
    Euclidean = 1
  };
  void SetPropagation(int propagation) { this->Propagation = propagation; }
  int GetPropagation() const { return this->Propagation; }

  // Inside/outside from the winding number instead of the slices' parity
  // (step 4). Default off: closed surfaces keep the paper's parity.
  vtkSetMacro(SignByWindingNumber, bool);
  vtkGetMacro(SignByWindingNumber, bool);
  vtkBooleanMacro(SignByWindingNumber, bool);

  // Compute invokes vtkCommand::ProgressEvent with the fraction done
  // (a double*) from the calling thread.

  // Fills values[i + dims[0]*(j + dims[1]*k)] with the signed distance of grid
  // point origin + (i, j, k) * spacing. False on failure, after a VTK error
  // (ErrorEvent) saying why; GetErrorCode() is then a vtkShapeSimErrorCode.
  bool Compute(const int dims[3], const double origin[3], double spacing, float* values);

  unsigned long GetErrorCode() const { return this->ErrorCode; }

  // What the last Compute did.
  const std::string& GetBackendUsed() const { return this->BackendUsed; }
  int GetSliceAxis() const { return this->SliceAxis; }
  int GetNumberOfRenders() const { return this->NumberOfRenders; }
  int GetSlicesPerRenderUsed() const { return this->SlicesPerRenderUsed; }
  double GetRenderSeconds() const { return this->RenderSeconds; }
  double GetSweepSeconds() const { return this->SweepSeconds; }
  // Seconds of the winding-number occupancy (0 without SignByWindingNumber).
  double GetSignSeconds() const { return this->SignSeconds; }

protected:
  vtkShapeSimZBufferDistance();
  ~vtkShapeSimZBufferDistance() override;

  vtkSmartPointer<vtkPolyData> Surface;
  std::string RenderBackend;
  int SlicesPerRender = 1;
  int MaximumWindowSize = 2048;
  int Propagation = PaperD3D;
  bool SignByWindingNumber = false;

  unsigned long ErrorCode = 0;
  std::string BackendUsed;
  int SliceAxis = 2;
  int NumberOfRenders = 0;
  int SlicesPerRenderUsed = 0;
  double RenderSeconds = 0.0;
  double SweepSeconds = 0.0;
  double SignSeconds = 0.0;

private:
  vtkShapeSimZBufferDistance(const vtkShapeSimZBufferDistance&) = delete;
  void operator=(const vtkShapeSimZBufferDistance&) = delete;
};

#endif
