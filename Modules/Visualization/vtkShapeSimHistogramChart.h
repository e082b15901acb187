// Renders the two cumulative distance histograms of vtkShapeSimDistanceHistogram
// as a chart like the paper's Fig. 7 (fraction of the other volume inside each
// offset hull, against the offset), off-screen, into an RGB image.
//
// Input: the histogram table (columns "offset", "h_A", "h_B"). Output: a
// vtkImageData of Width x Height RGB pixels, ready for vtkPNGWriter.
#ifndef vtkShapeSimHistogramChart_h
#define vtkShapeSimHistogramChart_h

#include "ShapeSimVisualizationModule.h"
#include "vtkImageAlgorithm.h"

#include <string>

class SHAPESIMVISUALIZATION_EXPORT vtkShapeSimHistogramChart : public vtkImageAlgorithm
{
public:
  static vtkShapeSimHistogramChart* New();
  vtkTypeMacro(vtkShapeSimHistogramChart, vtkImageAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  vtkSetStringMacro(Title);
  vtkGetStringMacro(Title);
  // Legend names of the two curves.
  vtkSetStringMacro(LabelA);
  vtkGetStringMacro(LabelA);
  vtkSetStringMacro(LabelB);
  vtkGetStringMacro(LabelB);
  vtkSetClampMacro(Width, int, 64, 8192);
  vtkGetMacro(Width, int);
  vtkSetClampMacro(Height, int, 64, 8192);
  vtkGetMacro(Height, int);
  // Render window backend: "osmesa", "egl", "auto" or "" ($SHAPESIM_GL).
  vtkSetStringMacro(RenderBackend);
  vtkGetStringMacro(RenderBackend);

protected:
  vtkShapeSimHistogramChart();
  ~vtkShapeSimHistogramChart() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

private:
  vtkShapeSimHistogramChart(const vtkShapeSimHistogramChart&) = delete;
  void operator=(const vtkShapeSimHistogramChart&) = delete;

  char* Title = nullptr;
  char* LabelA = nullptr;
  char* LabelB = nullptr;
  char* RenderBackend = nullptr;
  int Width = 900;
  int Height = 600;
};

#endif
