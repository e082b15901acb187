#include "vtkShapeSimHistogramChart.h"

#include "vtkAutoInit.h"
#include "vtkAxis.h"
#include "vtkChartLegend.h"
#include "vtkChartXY.h"
#include "vtkContextScene.h"
#include "vtkContextView.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPen.h"
#include "vtkPlot.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkTable.h"
#include "vtkTextProperty.h"

// The chart needs the OpenGL 2D device whoever links us.
VTK_MODULE_INIT(vtkInteractionStyle); // vtkContextView makes an interactor
VTK_MODULE_INIT(vtkRenderingContextOpenGL2);

vtkStandardNewMacro(vtkShapeSimHistogramChart);

vtkShapeSimHistogramChart::vtkShapeSimHistogramChart()
{
  this->SetTitle("Distance histograms");
  this->SetLabelA("h_A: B inside offset hulls of A");
  this->SetLabelB("h_B: A inside offset hulls of B");
}

vtkShapeSimHistogramChart::~vtkShapeSimHistogramChart()
{
  this->SetTitle(nullptr);
  this->SetLabelA(nullptr);
  this->SetLabelB(nullptr);
}

int vtkShapeSimHistogramChart::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkTable");
  return 1;
}

int vtkShapeSimHistogramChart::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  vtkTable* table = vtkTable::GetData(inputVector[0]);
  vtkImageData* output = vtkImageData::GetData(outputVector);
  if (!table || !table->GetColumnByName("offset") || !table->GetColumnByName("h_A") ||
      !table->GetColumnByName("h_B"))
  {
    this->SetErrorCode(vtkShapeSimErrorCode::InternalFailure);
    vtkErrorMacro("The input is not a distance histogram table (offset, h_A, h_B)");
    return 0;
  }
  auto window = this->CreateRenderWindow("chart");
  if (!window)
  {
    return 0;
  }

  vtkNew<vtkContextView> view;
  view->SetRenderWindow(window);
  view->GetRenderer()->SetBackground(1.0, 1.0, 1.0);
  vtkNew<vtkChartXY> chart;
  view->GetScene()->AddItem(chart);
  chart->SetTitle(this->Title ? this->Title : "");
  chart->GetTitleProperties()->SetFontSize(18);
  chart->SetShowLegend(true);
  chart->GetLegend()->SetHorizontalAlignment(vtkChartLegend::RIGHT);
  chart->GetLegend()->SetVerticalAlignment(vtkChartLegend::BOTTOM);

  struct Curve
  {
    const char* Column;
    const char* Label;
    unsigned char Colour[3];
  };
  const Curve curves[] = { { "h_A", this->LabelA, { 31, 119, 180 } },
    { "h_B", this->LabelB, { 214, 39, 40 } } };
  for (const Curve& curve : curves)
  {
    vtkPlot* line = chart->AddPlot(vtkChart::LINE);
    line->SetInputData(table, "offset", curve.Column);
    line->SetColor(curve.Colour[0], curve.Colour[1], curve.Colour[2], 255);
    line->SetWidth(2.5);
    line->SetLabel(curve.Label ? curve.Label : curve.Column);
  }
  vtkAxis* x = chart->GetAxis(vtkAxis::BOTTOM);
  x->SetTitle("offset of the hull (fraction of d_max = cbrt(V))");
  vtkAxis* y = chart->GetAxis(vtkAxis::LEFT);
  y->SetTitle("fraction of the other volume inside the hull");
  y->SetBehavior(vtkAxis::FIXED);
  y->SetRange(0.0, 1.02);
  for (vtkAxis* axis : { x, y })
  {
    axis->GetTitleProperties()->SetFontSize(14);
    axis->GetLabelProperties()->SetFontSize(12);
  }

  CaptureInto(window, output);
  return 1;
}

void vtkShapeSimHistogramChart::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Title: " << (this->Title ? this->Title : "(none)") << "\n";
}
