#include "vtkShapeSimDeviationView.h"

#include "vtkActor.h"
#include "vtkCamera.h"
#include "vtkColorTransferFunction.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkLookupTable.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkPolyDataMapper.h"
#include "vtkPolyDataNormals.h"
#include "vtkProperty.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkScalarBarActor.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkTextActor.h"
#include "vtkTextProperty.h"

#include <algorithm>
#include <cmath>
#include <vector>

vtkStandardNewMacro(vtkShapeSimDeviationView);

vtkShapeSimDeviationView::vtkShapeSimDeviationView()
{
  this->SetNumberOfInputPorts(2);
  this->Width = 1200;
  this->Height = 600;
  this->SetArrayName("SignedDistance");
  this->SetTitleA("A");
  this->SetTitleB("B");
  this->SetColourBarTitle("distance");
}

vtkShapeSimDeviationView::~vtkShapeSimDeviationView()
{
  this->SetArrayName(nullptr);
  this->SetTitleA(nullptr);
  this->SetTitleB(nullptr);
  this->SetColourBarTitle(nullptr);
}

int vtkShapeSimDeviationView::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
  return 1;
}

int vtkShapeSimDeviationView::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  vtkPolyData* surfaces[2] = { vtkPolyData::GetData(inputVector[0]),
    vtkPolyData::GetData(inputVector[1]) };
  vtkImageData* output = vtkImageData::GetData(outputVector);
  const char* name = this->ArrayName ? this->ArrayName : "";
  std::vector<double> magnitudes;
  double bounds[6] = { VTK_DOUBLE_MAX,
    -VTK_DOUBLE_MAX,
    VTK_DOUBLE_MAX,
    -VTK_DOUBLE_MAX,
    VTK_DOUBLE_MAX,
    -VTK_DOUBLE_MAX };
  for (vtkPolyData* surface : surfaces)
  {
    vtkDataArray* values = surface ? surface->GetPointData()->GetArray(name) : nullptr;
    if (!values)
    {
      this->SetErrorCode(vtkShapeSimErrorCode::InternalFailure);
      vtkErrorMacro("Both surfaces need the point array '" << name << "'");
      return 0;
    }
    for (vtkIdType i = 0; i < values->GetNumberOfTuples(); ++i)
    {
      magnitudes.push_back(std::abs(values->GetComponent(i, 0)));
    }
    double b[6];
    surface->GetBounds(b);
    for (int k = 0; k < 3; ++k)
    {
      bounds[2 * k] = std::min(bounds[2 * k], b[2 * k]);
      bounds[2 * k + 1] = std::max(bounds[2 * k + 1], b[2 * k + 1]);
    }
  }
  double range = this->Range;
  if (range <= 0.0 && !magnitudes.empty())
  {
    const size_t at = std::min(magnitudes.size() - 1, size_t(0.98 * magnitudes.size()));
    std::nth_element(magnitudes.begin(), magnitudes.begin() + at, magnitudes.end());
    range = magnitudes[at];
  }
  if (!(range > 0.0))
  {
    range = 1e-6; // identical surfaces: every point at distance 0
  }

  auto window = this->CreateRenderWindow("deviation view");
  if (!window)
  {
    return 0;
  }

  // Blue (inside the other shape) - white (on it) - red (outside it).
  vtkNew<vtkColorTransferFunction> diverging;
  diverging->SetColorSpaceToDiverging();
  diverging->AddRGBPoint(-range, 0.230, 0.299, 0.754);
  diverging->AddRGBPoint(0.0, 0.865, 0.865, 0.865);
  diverging->AddRGBPoint(range, 0.706, 0.016, 0.150);
  vtkNew<vtkLookupTable> colours;
  colours->SetNumberOfTableValues(256);
  colours->SetRange(-range, range);
  for (int i = 0; i < 256; ++i)
  {
    double rgb[3];
    diverging->GetColor(-range + 2.0 * range * i / 255.0, rgb);
    colours->SetTableValue(i, rgb[0], rgb[1], rgb[2], 1.0);
  }
  colours->UseBelowRangeColorOn();
  colours->UseAboveRangeColorOn();
  colours->SetBelowRangeColor(0.1, 0.1, 0.5, 1.0);
  colours->SetAboveRangeColor(0.5, 0.0, 0.05, 1.0);

  // Look along the shortest extent of the pair, with the longest one across
  // the picture, so elongated shapes fill their half.
  int order[3] = { 0, 1, 2 };
  const double extent[3] = { bounds[1] - bounds[0], bounds[3] - bounds[2], bounds[5] - bounds[4] };
  std::sort(order, order + 3, [&](int a, int b) { return extent[a] < extent[b]; });
  double centre[3], direction[3] = { 0, 0, 0 }, up[3] = { 0, 0, 0 };
  for (int k = 0; k < 3; ++k)
  {
    centre[k] = 0.5 * (bounds[2 * k] + bounds[2 * k + 1]);
  }
  direction[order[0]] = 1.0;
  up[order[1]] = 1.0;
  const double size = std::max(extent[order[2]], 1e-12);

  const char* titles[2] = { this->TitleA ? this->TitleA : "", this->TitleB ? this->TitleB : "" };
  const double barShare = 0.15; // right strip for the colour bar
  for (int side = 0; side < 2; ++side)
  {
    vtkNew<vtkRenderer> renderer;
    const double width = (1.0 - barShare) / 2.0;
    renderer->SetViewport(side * width, 0.0, (side + 1) * width, 1.0);
    renderer->SetBackground(1.0, 1.0, 1.0);
    // Smooth shading needs point normals; scans come without them.
    vtkNew<vtkPolyDataNormals> normals;
    normals->SetInputData(surfaces[side]);
    normals->SplittingOff();
    normals->ConsistencyOff();
    normals->Update();
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputConnection(normals->GetOutputPort());
    mapper->SetLookupTable(colours);
    mapper->SetScalarModeToUsePointFieldData();
    mapper->SelectColorArray(name);
    mapper->SetColorModeToMapScalars();
    mapper->UseLookupTableScalarRangeOn();
    mapper->ScalarVisibilityOn();
    vtkNew<vtkActor> actor;
    actor->SetMapper(mapper);
    actor->GetProperty()->SetInterpolationToGouraud();
    renderer->AddActor(actor);
    vtkCamera* camera = renderer->GetActiveCamera();
    camera->SetFocalPoint(centre);
    camera->SetPosition(centre[0] + direction[0] * 4.0 * size,
      centre[1] + direction[1] * 4.0 * size,
      centre[2] + direction[2] * 4.0 * size);
    camera->SetViewUp(up);
    camera->ParallelProjectionOn();
    // Parallel scale is half the viewport's height in world units: fit the
    // longest extent across and the middle one up, with a 15% margin.
    const double aspect = this->Width * width / this->Height;
    camera->SetParallelScale(0.575 * std::max(size / aspect, extent[order[1]]));
    renderer->ResetCameraClippingRange();
    vtkNew<vtkTextActor> caption;
    caption->SetInput(titles[side]);
    caption->GetTextProperty()->SetColor(0.1, 0.1, 0.1);
    caption->GetTextProperty()->SetFontSize(16);
    caption->GetTextProperty()->SetJustificationToCentered();
    caption->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    caption->SetPosition(0.5, 0.03);
    renderer->AddActor2D(caption);
    window->AddRenderer(renderer);
  }
  vtkNew<vtkRenderer> barRenderer;
  barRenderer->SetViewport(1.0 - barShare, 0.0, 1.0, 1.0);
  barRenderer->SetBackground(1.0, 1.0, 1.0);
  vtkNew<vtkScalarBarActor> bar;
  bar->SetLookupTable(colours);
  bar->SetTitle(this->ColourBarTitle ? this->ColourBarTitle : "");
  bar->SetNumberOfLabels(5);
  bar->DrawBelowRangeSwatchOn();
  bar->DrawAboveRangeSwatchOn();
  bar->DrawAnnotationsOff(); // the swatches need no "Below"/"Above" captions
  bar->UnconstrainedFontSizeOn();
  bar->GetTitleTextProperty()->SetColor(0.1, 0.1, 0.1);
  bar->GetTitleTextProperty()->SetFontSize(14);
  bar->GetTitleTextProperty()->ItalicOff();
  bar->GetLabelTextProperty()->SetColor(0.1, 0.1, 0.1);
  bar->GetLabelTextProperty()->SetFontSize(13);
  bar->GetLabelTextProperty()->ItalicOff();
  bar->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  bar->SetPosition(0.1, 0.1);
  bar->SetWidth(0.6);
  bar->SetHeight(0.8);
  barRenderer->AddActor2D(bar);
  window->AddRenderer(barRenderer);

  CaptureInto(window, output);
  return 1;
}

void vtkShapeSimDeviationView::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "ArrayName: " << (this->ArrayName ? this->ArrayName : "") << "\n";
  os << indent << "Range: " << this->Range << "\n";
}
