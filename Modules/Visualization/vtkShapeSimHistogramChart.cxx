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
#include "vtkDataArray.h"
#include "vtkPen.h"
#include "vtkPointData.h"
#include "vtkPlot.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimRenderWindowFactory.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkTable.h"
#include "vtkTextProperty.h"
#include "vtkWindowToImageFilter.h"

// The chart needs the OpenGL 2D device and FreeType text whoever links us.
VTK_MODULE_INIT(vtkInteractionStyle); // vtkContextView makes an interactor
VTK_MODULE_INIT(vtkRenderingContextOpenGL2);
VTK_MODULE_INIT(vtkRenderingFreeType);
VTK_MODULE_INIT(vtkRenderingOpenGL2);

vtkStandardNewMacro(vtkShapeSimHistogramChart);

vtkShapeSimHistogramChart::vtkShapeSimHistogramChart()
{
  this->SetNumberOfInputPorts(1);
  this->SetTitle("Distance histograms");
  this->SetLabelA("h_A: B inside offset hulls of A");
  this->SetLabelB("h_B: A inside offset hulls of B");
}

vtkShapeSimHistogramChart::~vtkShapeSimHistogramChart()
{
  this->SetTitle(nullptr);
  this->SetLabelA(nullptr);
  this->SetLabelB(nullptr);
  this->SetRenderBackend(nullptr);
}

int vtkShapeSimHistogramChart::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkTable");
  return 1;
}

int vtkShapeSimHistogramChart::RequestInformation(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  int extent[6] = { 0, this->Width - 1, 0, this->Height - 1, 0, 0 };
  vtkInformation* info = outputVector->GetInformationObject(0);
  info->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent, 6);
  vtkDataObject::SetPointDataActiveScalarInfo(info, VTK_UNSIGNED_CHAR, 3);
  return 1;
}

int vtkShapeSimHistogramChart::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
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
  std::string error;
  auto window = vtkShapeSimRenderWindowFactory::CreateRenderWindow(
    this->RenderBackend ? this->RenderBackend : "", error);
  if (!window)
  {
    this->SetErrorCode(vtkShapeSimErrorCode::NoGraphicsContext);
    vtkErrorMacro("No off-screen OpenGL context for the chart: " << error);
    return 0;
  }
  window->SetSize(this->Width, this->Height);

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

  window->Render();
  vtkNew<vtkWindowToImageFilter> capture;
  capture->SetInput(window);
  capture->SetInputBufferTypeToRGB();
  capture->ReadFrontBufferOff();
  capture->Update();
  output->ShallowCopy(capture->GetOutput());
  output->GetPointData()->GetScalars()->SetName("RGB");
  return 1;
}

void vtkShapeSimHistogramChart::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Title: " << (this->Title ? this->Title : "(none)") << "\n";
  os << indent << "Size: " << this->Width << " x " << this->Height << "\n";
  os << indent << "RenderBackend: " << (this->RenderBackend ? this->RenderBackend : "") << "\n";
}
