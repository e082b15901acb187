// Renders the two cumulative distance histograms of vtkShapeSimDistanceHistogram
// as a chart like the paper's Fig. 7 (fraction of the other volume inside each
// offset hull, against the offset), off-screen, into an RGB image.
//
// Input: the histogram table (columns "offset", "h_A", "h_B"). Output: a
// vtkImageData of Width x Height RGB pixels, ready for vtkPNGWriter.
#ifndef vtkShapeSimHistogramChart_h
#define vtkShapeSimHistogramChart_h

#include "ShapeSimVisualizationModule.h"
#include "vtkShapeSimPictureAlgorithm.h"

class SHAPESIMVISUALIZATION_EXPORT vtkShapeSimHistogramChart : public vtkShapeSimPictureAlgorithm
{
public:
  static vtkShapeSimHistogramChart* New();
  vtkTypeMacro(vtkShapeSimHistogramChart, vtkShapeSimPictureAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  vtkSetStringMacro(Title);
  vtkGetStringMacro(Title);
  // Legend names of the two curves.
  vtkSetStringMacro(LabelA);
  vtkGetStringMacro(LabelA);
  vtkSetStringMacro(LabelB);
  vtkGetStringMacro(LabelB);

protected:
  vtkShapeSimHistogramChart();
  ~vtkShapeSimHistogramChart() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

private:
  vtkShapeSimHistogramChart(const vtkShapeSimHistogramChart&) = delete;
  void operator=(const vtkShapeSimHistogramChart&) = delete;

  char* Title = nullptr;
  char* LabelA = nullptr;
  char* LabelB = nullptr;
};

#endif
