// Base of ShapeSim's picture filters: an image source of Width x Height RGB
// pixels rendered off-screen through vtkShapeSimRenderWindowFactory, so no
// display is needed. Subclasses build their scene in RequestData with
// CreateRenderWindow() and end with CaptureInto().
#ifndef vtkShapeSimPictureAlgorithm_h
#define vtkShapeSimPictureAlgorithm_h

#include "ShapeSimVisualizationModule.h"
#include "vtkImageAlgorithm.h"
#include "vtkSmartPointer.h"

class vtkRenderWindow;

class SHAPESIMVISUALIZATION_EXPORT vtkShapeSimPictureAlgorithm : public vtkImageAlgorithm
{
public:
  vtkTypeMacro(vtkShapeSimPictureAlgorithm, vtkImageAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  vtkSetClampMacro(Width, int, 64, 8192);
  vtkGetMacro(Width, int);
  vtkSetClampMacro(Height, int, 64, 8192);
  vtkGetMacro(Height, int);
  // Render window backend: "osmesa", "egl", "auto" or "" ($SHAPESIM_GL).
  vtkSetStringMacro(RenderBackend);
  vtkGetStringMacro(RenderBackend);

protected:
  vtkShapeSimPictureAlgorithm();
  ~vtkShapeSimPictureAlgorithm() override;

  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  // A window of the picture's size, or nullptr after reporting the error
  // (error code NoGraphicsContext) for `what` is being drawn.
  vtkSmartPointer<vtkRenderWindow> CreateRenderWindow(const char* what);
  // Renders `window` and copies its RGB pixels into `output`.
  static void CaptureInto(vtkRenderWindow* window, vtkImageData* output);

  int Width = 900;
  int Height = 600;
  char* RenderBackend = nullptr;

private:
  vtkShapeSimPictureAlgorithm(const vtkShapeSimPictureAlgorithm&) = delete;
  void operator=(const vtkShapeSimPictureAlgorithm&) = delete;
};

#endif
