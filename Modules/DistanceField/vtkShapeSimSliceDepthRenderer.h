// The one step of the z-buffer distance field (vtkShapeSimZBufferDistance)
// that needs a graphics context: render the distance geometry of several
// slices, one tile (viewport) each, with an orthographic camera, and read the
// depth buffer back. Declared here so that ShapeSim::DistanceField needs no
// OpenGL; an implementation module registers the override through VTK's object
// factory (ShapeSim::DistanceFieldOpenGL: vtkShapeSimOpenGLSliceDepthRenderer,
// on ShapeSim's off-screen OSMesa/EGL windows), as VTK::RenderingOpenGL2 does
// for VTK::RenderingCore.
//
// C++: link ShapeSim::DistanceFieldOpenGL and name it in vtk_module_autoinit;
// the override is registered by any source file that includes a
// ShapeSim::DistanceField header. Python: `import shapesim` imports it.
// Without it, New() returns nullptr (HasImplementation() says so beforehand).
//
// Use: Start() once, then per batch SetTileTriangles() for every tile and
// RenderDepth(), then Finish().
#ifndef vtkShapeSimSliceDepthRenderer_h
#define vtkShapeSimSliceDepthRenderer_h

#include "ShapeSimDistanceFieldModule.h"
#include "vtkObject.h"

#include <string>

class SHAPESIMDISTANCEFIELD_EXPORT vtkShapeSimSliceDepthRenderer : public vtkObject
{
public:
  // The registered implementation, or nullptr (and a VTK warning) when no
  // module overrides this class.
  static vtkShapeSimSliceDepthRenderer* New();
  vtkTypeMacro(vtkShapeSimSliceDepthRenderer, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // True when an implementation module registered its override in this
  // process, so New() will succeed.
  static bool HasImplementation();
  // The error a caller reports when HasImplementation() is false.
  static std::string GetMissingImplementationMessage();

  // Graphics backend name, passed on to the implementation ("osmesa", "egl",
  // "auto" or "" for vtkShapeSimRenderWindowFactory).
  vtkSetStdStringFromCharMacro(RenderBackend);
  vtkGetCharFromStdStringMacro(RenderBackend);

  // Makes a depth buffer for `tiles` tiles of tileWidth x tileHeight pixels,
  // `columns` side by side (fewer when there are fewer tiles) and as many rows
  // as they need: tile t at column t % columns, row t / columns (from the
  // bottom); the buffer is min(columns, tiles) * tileWidth pixels wide.
  // Every tile looks down -z from (0, 0, 1) at (0, 0, 0), y up, orthographic
  // with half height parallelScale, clipped to [nearPlane, farPlane]; depth 0
  // maps to nearPlane and 1 to farPlane. False when no context can be made,
  // after a VTK error (ErrorEvent) saying why; GetErrorCode() is then a
  // vtkShapeSimErrorCode.
  virtual bool Start(int tiles,
    int columns,
    int tileWidth,
    int tileHeight,
    double parallelScale,
    double nearPlane,
    double farPlane) = 0;

  // The triangles tile t shows until the next call: numberOfPoints / 3
  // triangles, their corners' x, y, z in `coordinates` (copied). None hides
  // the tile's geometry.
  virtual void SetTileTriangles(int tile, vtkIdType numberOfPoints, const float* coordinates) = 0;

  // Renders every tile and fills depth[x + y * width] (row 0 at
  // the bottom, width as in Start()) with the depth buffer in [0, 1]. False on failure, with an
  // error as for Start().
  virtual bool RenderDepth(float* depth) = 0;

  // Releases the context and everything Start() made.
  virtual void Finish() = 0;

  // The backend the context runs on ("osmesa", "egl"), once Start() succeeded.
  const char* GetBackendUsed() const { return this->BackendUsed.c_str(); }
  unsigned long GetErrorCode() const { return this->ErrorCode; }

protected:
  vtkShapeSimSliceDepthRenderer() = default;
  ~vtkShapeSimSliceDepthRenderer() override = default;

  std::string RenderBackend;
  std::string BackendUsed;
  unsigned long ErrorCode = 0;

private:
  vtkShapeSimSliceDepthRenderer(const vtkShapeSimSliceDepthRenderer&) = delete;
  void operator=(const vtkShapeSimSliceDepthRenderer&) = delete;
};

#endif
