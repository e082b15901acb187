// vtkShapeSimSliceDepthRenderer on an off-screen window of
// vtkShapeSimRenderWindowFactory (EGL or OSMesa, no X display): one
// vtkRenderer per tile, its geometry drawn by an ordinary vtkPolyDataMapper,
// depth read back with vtkRenderWindow::GetZbufferData. Registered as the
// override of vtkShapeSimSliceDepthRenderer by this module's object factory;
// create it through vtkShapeSimSliceDepthRenderer::New().
#ifndef vtkShapeSimOpenGLSliceDepthRenderer_h
#define vtkShapeSimOpenGLSliceDepthRenderer_h

#include "ShapeSimDistanceFieldOpenGLModule.h"
#include "vtkShapeSimSliceDepthRenderer.h"

#include <memory>

class SHAPESIMDISTANCEFIELDOPENGL_EXPORT vtkShapeSimOpenGLSliceDepthRenderer
  : public vtkShapeSimSliceDepthRenderer
{
public:
  static vtkShapeSimOpenGLSliceDepthRenderer* New();
  vtkTypeMacro(vtkShapeSimOpenGLSliceDepthRenderer, vtkShapeSimSliceDepthRenderer);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  bool Start(int tiles,
    int columns,
    int tileWidth,
    int tileHeight,
    double parallelScale,
    double nearPlane,
    double farPlane) override;
  void SetTileTriangles(int tile, vtkIdType numberOfPoints, const float* coordinates) override;
  bool RenderDepth(float* depth) override;
  void Finish() override;

protected:
  vtkShapeSimOpenGLSliceDepthRenderer();
  ~vtkShapeSimOpenGLSliceDepthRenderer() override;

private:
  vtkShapeSimOpenGLSliceDepthRenderer(const vtkShapeSimOpenGLSliceDepthRenderer&) = delete;
  void operator=(const vtkShapeSimOpenGLSliceDepthRenderer&) = delete;

  struct Internals;
  std::unique_ptr<Internals> Internal;
};

#endif
