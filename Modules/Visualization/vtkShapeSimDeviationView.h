// Renders two surfaces side by side, each coloured by a signed point array
// (by default "SignedDistance": the distance of each point to the other
// surface, negative inside it), with one diverging colour map centred on 0
// and a colour bar, off-screen, into an RGB image. Input port 0 and 1: the two
// surfaces, in one frame (e.g. A aligned into B's frame, and B).
#ifndef vtkShapeSimDeviationView_h
#define vtkShapeSimDeviationView_h

#include "ShapeSimVisualizationModule.h"
#include "vtkShapeSimPictureAlgorithm.h"

class SHAPESIMVISUALIZATION_EXPORT vtkShapeSimDeviationView : public vtkShapeSimPictureAlgorithm
{
public:
  static vtkShapeSimDeviationView* New();
  vtkTypeMacro(vtkShapeSimDeviationView, vtkShapeSimPictureAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  vtkSetStringMacro(ArrayName);
  vtkGetStringMacro(ArrayName);
  // Captions under the two surfaces, and the colour bar's title.
  vtkSetStringMacro(TitleA);
  vtkGetStringMacro(TitleA);
  vtkSetStringMacro(TitleB);
  vtkGetStringMacro(TitleB);
  vtkSetStringMacro(ColourBarTitle);
  vtkGetStringMacro(ColourBarTitle);
  // Colours span [-Range, Range]; <= 0 picks the 98th percentile of |value|
  // over both surfaces, so a few far points do not wash the map out.
  vtkSetMacro(Range, double);
  vtkGetMacro(Range, double);

protected:
  vtkShapeSimDeviationView();
  ~vtkShapeSimDeviationView() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

private:
  vtkShapeSimDeviationView(const vtkShapeSimDeviationView&) = delete;
  void operator=(const vtkShapeSimDeviationView&) = delete;

  char* ArrayName = nullptr;
  char* TitleA = nullptr;
  char* TitleB = nullptr;
  char* ColourBarTitle = nullptr;
  double Range = 0.0;
};

#endif
