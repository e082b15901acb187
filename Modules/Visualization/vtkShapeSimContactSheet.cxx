#include "vtkShapeSimContactSheet.h"

#include "vtkActor.h"
#include "vtkActor2D.h"
#include "vtkCamera.h"
#include "vtkCellArray.h"
#include "vtkDataArray.h"
#include "vtkErrorCode.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkLightKit.h"
#include "vtkMath.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkPolyDataMapper.h"
#include "vtkPolyDataMapper2D.h"
#include "vtkPolyDataNormals.h"
#include "vtkProperty.h"
#include "vtkProperty2D.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimSurfaceLoader.h"
#include "vtkSmartPointer.h"
#include "vtkStringArray.h"
#include "vtkTable.h"
#include "vtkTextActor.h"
#include "vtkTextProperty.h"
#include "vtkTextRenderer.h"
#include "vtkTransform.h"
#include "vtkTransformPolyDataFilter.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

vtkStandardNewMacro(vtkShapeSimContactSheet);

namespace
{
const double Ink[3] = { 0.12, 0.12, 0.12 };
const double SheetColour[3] = { 0.85, 0.86, 0.88 };
const double TileColour[3] = { 1.0, 1.0, 1.0 };
const double QueryTint[3] = { 0.92, 0.95, 1.0 };
const double QueryFrame[3] = { 0.16, 0.38, 0.72 };

void Style(vtkTextProperty* text, int size, bool bold, const double colour[3])
{
  text->SetFontFamilyToArial();
  text->SetFontSize(size);
  text->SetColor(colour[0], colour[1], colour[2]);
  text->SetBold(bold);
  text->ItalicOff();
  text->ShadowOff();
}

int TextWidth(vtkTextProperty* property, const std::string& text)
{
  if (text.empty())
  {
    return 0;
  }
  int box[4] = { 0, 0, 0, 0 };
  vtkTextRenderer::GetInstance()->GetBoundingBox(property, text, box, 72);
  return box[1] - box[0] + 1;
}

size_t CharacterBoundary(const std::string& s, size_t at)
{
  while (at > 0 && at < s.size() && (static_cast<unsigned char>(s[at]) & 0xC0) == 0x80)
  {
    --at;
  }
  return at;
}

// `line` shortened in the middle until it is at most `width` pixels wide.
std::string Fit(vtkTextProperty* property, const std::string& line, double width)
{
  if (TextWidth(property, line) <= width)
  {
    return line;
  }
  // The longest kept length that fits; the head keeps a little less than half
  // (a rank prefix), the tail the rest (a file name).
  size_t low = 0, high = line.size();
  std::string best = "\u2026";
  while (low < high)
  {
    const size_t keep = (low + high + 1) / 2;
    const size_t head = CharacterBoundary(line, keep * 2 / 5);
    const size_t tail = CharacterBoundary(line, line.size() - (keep - head));
    const std::string candidate = line.substr(0, head) + "\u2026" + line.substr(tail);
    if (TextWidth(property, candidate) <= width)
    {
      best = candidate;
      low = keep;
    }
    else
    {
      high = keep - 1;
    }
  }
  return best;
}

std::vector<std::string> Lines(const std::string& text)
{
  std::vector<std::string> lines;
  std::istringstream stream(text);
  std::string line;
  while (std::getline(stream, line))
  {
    lines.push_back(line);
  }
  return lines;
}

// A frame of `width` pixels just inside a viewport of w x h pixels.
vtkSmartPointer<vtkActor2D> Frame(double w, double h, double width, const double rgb[3])
{
  const double e = width / 2.0;
  vtkNew<vtkPoints> points;
  points->InsertNextPoint(e, e, 0.0);
  points->InsertNextPoint(w - e, e, 0.0);
  points->InsertNextPoint(w - e, h - e, 0.0);
  points->InsertNextPoint(e, h - e, 0.0);
  vtkNew<vtkCellArray> cells;
  const vtkIdType ids[5] = { 0, 1, 2, 3, 0 };
  cells->InsertNextCell(5, ids);
  vtkNew<vtkPolyData> outline;
  outline->SetPoints(points);
  outline->SetLines(cells);
  vtkNew<vtkPolyDataMapper2D> mapper;
  mapper->SetInputData(outline);
  auto actor = vtkSmartPointer<vtkActor2D>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(rgb[0], rgb[1], rgb[2]);
  actor->GetProperty()->SetLineWidth(static_cast<float>(width));
  return actor;
}
}

vtkShapeSimContactSheet::vtkShapeSimContactSheet()
{
  this->Width = 1500;
  this->Height = 1000;
}

vtkShapeSimContactSheet::~vtkShapeSimContactSheet()
{
  this->SetTitle(nullptr);
}

void vtkShapeSimContactSheet::SetCaption(int i, const char* caption)
{
  if (i < 0)
  {
    return;
  }
  if (size_t(i) >= this->Captions.size())
  {
    this->Captions.resize(size_t(i) + 1);
  }
  this->Captions[i] = caption ? caption : "";
  this->Modified();
}

const char* vtkShapeSimContactSheet::GetCaption(int i) const
{
  return i >= 0 && size_t(i) < this->Captions.size() ? this->Captions[i].c_str() : nullptr;
}

void vtkShapeSimContactSheet::SetCaptions(vtkStringArray* captions)
{
  this->Captions.clear();
  for (vtkIdType i = 0; captions && i < captions->GetNumberOfValues(); ++i)
  {
    this->Captions.push_back(captions->GetValue(i));
  }
  this->Modified();
}

void vtkShapeSimContactSheet::RemoveAllCaptions()
{
  this->Captions.clear();
  this->Modified();
}

std::string vtkShapeSimContactSheet::QueryCaption(const std::string& name)
{
  return "query: " + name;
}

std::string vtkShapeSimContactSheet::ResultCaption(int rank, const std::string& name, double nve)
{
  char score[32];
  std::snprintf(score, sizeof(score), "%.3g", nve);
  return std::to_string(rank) + ". " + name + "\nNVE " + score;
}

int vtkShapeSimContactSheet::SetSearchResults(vtkPolyData* query,
  const char* queryPath,
  vtkTable* results,
  vtkShapeSimSurfaceLoader* loader,
  vtkStringArray* leftOut,
  vtkStringArray* reasons)
{
  namespace fs = std::filesystem;
  this->RemoveAllCaptions();
  this->SetInputDataObject(0, query);
  this->SetCaption(
    0, QueryCaption(fs::path(queryPath ? queryPath : "").filename().string()).c_str());
  auto* paths = results ? vtkStringArray::SafeDownCast(results->GetColumnByName("path")) : nullptr;
  auto* scores = results ? vtkDataArray::SafeDownCast(results->GetColumnByName("nve")) : nullptr;
  auto* transforms =
    results ? vtkDataArray::SafeDownCast(results->GetColumnByName("transform")) : nullptr;
  if (!paths || !scores || !transforms || transforms->GetNumberOfComponents() != 16 || !loader)
  {
    return 0;
  }
  int tile = 1;
  for (vtkIdType r = 0; r < results->GetNumberOfRows(); ++r)
  {
    const std::string file = paths->GetValue(r);
    // The loader's errors are this result's reason, not the sheet's.
    vtkNew<vtkShapeSimErrorObserver> errors;
    errors->ObserveErrorsOf(loader);
    vtkSmartPointer<vtkPolyData> surface = loader->Load(file);
    loader->RemoveObserver(errors);
    if (!surface || loader->GetErrorCode() != vtkErrorCode::NoError || errors->HasErrors())
    {
      if (leftOut)
      {
        leftOut->InsertNextValue(file);
      }
      if (reasons)
      {
        reasons->InsertNextValue(
          file + ": " + (errors->HasErrors() ? errors->GetFirstError() : "failed"));
      }
      continue;
    }
    vtkNew<vtkMatrix4x4> toQuery;
    toQuery->DeepCopy(transforms->GetTuple(r));
    toQuery->Invert();
    vtkNew<vtkTransform> transform;
    transform->SetMatrix(toQuery);
    vtkNew<vtkTransformPolyDataFilter> mover;
    mover->SetInputData(surface);
    mover->SetTransform(transform);
    mover->Update();
    this->AddInputDataObject(0, mover->GetOutput());
    const std::string name =
      fs::path(file).parent_path().filename().string() + "/" + fs::path(file).filename().string();
    this->SetCaption(
      tile++, ResultCaption(static_cast<int>(r + 1), name, scores->GetTuple1(r)).c_str());
  }
  return tile - 1;
}

bool vtkShapeSimContactSheet::GetTileRectangle(int i, double rectangle[4]) const
{
  if (i < 0 || size_t(i) >= this->Tiles.size())
  {
    return false;
  }
  std::copy(this->Tiles[i].begin(), this->Tiles[i].end(), rectangle);
  return true;
}

bool vtkShapeSimContactSheet::GetSurfaceRectangle(int i, double rectangle[4]) const
{
  if (i < 0 || size_t(i) >= this->SurfaceAreas.size())
  {
    return false;
  }
  std::copy(this->SurfaceAreas[i].begin(), this->SurfaceAreas[i].end(), rectangle);
  return true;
}

int vtkShapeSimContactSheet::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
  info->Set(vtkAlgorithm::INPUT_IS_REPEATABLE(), 1);
  // No surface at all is the caller's error to report, not the executive's.
  info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
  return 1;
}

int vtkShapeSimContactSheet::Reject(const std::string& defect)
{
  this->SetErrorCode(vtkShapeSimErrorCode::BadInput);
  vtkErrorMacro("Cannot draw the contact sheet: " << defect);
  return 0;
}

int vtkShapeSimContactSheet::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  vtkImageData* output = vtkImageData::GetData(outputVector);
  this->Columns = this->Rows = 0;
  this->Tiles.clear();
  this->SurfaceAreas.clear();
  const int count = inputVector[0]->GetNumberOfInformationObjects();
  if (count == 0)
  {
    return this->Reject("no surfaces");
  }
  std::vector<vtkPolyData*> surfaces(count);
  for (int i = 0; i < count; ++i)
  {
    surfaces[i] = vtkPolyData::GetData(inputVector[0], i);
  }
  std::vector<std::string> captions(count);
  size_t lineCount = 2; // every caption band as tall, for a tidy grid
  for (int i = 0; i < count; ++i)
  {
    captions[i] = size_t(i) < this->Captions.size() && !this->Captions[i].empty()
                    ? this->Captions[i]
                    : (i == 0 ? std::string("query") : std::to_string(i) + ".");
    lineCount = std::max(lineCount, Lines(captions[i]).size());
  }

  // --- Grid: the column count that gives the largest square for a surface ---
  const double W = this->Width, H = this->Height;
  const bool hasTitle = this->Title && *this->Title;
  const double margin = 10, gap = 8, pad = 8;
  const double titleBand = hasTitle ? 40 : 0;
  const double availableWidth = W - 2 * margin, availableHeight = H - 2 * margin - titleBand;
  auto captionBand = [&](int font) { return lineCount * (font + 5.0) + 8.0; };
  int font = 15;
  double best = -1, tileWidth = 0, tileHeight = 0;
  for (int pass = 0; pass < 2; ++pass)
  {
    best = -1;
    for (int c = 1; c <= count; ++c)
    {
      const int r = (count + c - 1) / c;
      const double w = (availableWidth - (c - 1) * gap) / c;
      const double h = (availableHeight - (r - 1) * gap) / r;
      const double side = std::min(w - 2 * pad, h - pad - captionBand(font));
      if (side > best)
      {
        best = side;
        this->Columns = c;
        this->Rows = r;
        tileWidth = std::floor(w);
        tileHeight = std::floor(h);
      }
    }
    // Small tiles get smaller captions (down to 10 px) so they keep room.
    const int fit = std::clamp(int(tileWidth / 17), 10, 15);
    if (fit == font)
    {
      break;
    }
    font = fit;
  }
  if (best < 40)
  {
    this->Columns = this->Rows = 0;
    return this->Reject(std::to_string(count) + " surfaces do not fit a " +
                        std::to_string(this->Width) + " x " + std::to_string(this->Height) +
                        " picture");
  }
  const double band = captionBand(font);

  auto window = this->CreateRenderWindow("contact sheet");
  if (!window)
  {
    return 0;
  }
  vtkNew<vtkRenderer> sheet;
  sheet->SetBackground(SheetColour[0], SheetColour[1], SheetColour[2]);
  window->AddRenderer(sheet);
  if (hasTitle)
  {
    vtkNew<vtkTextActor> title;
    title->SetInput(this->Title);
    Style(title->GetTextProperty(), 20, true, Ink);
    title->GetTextProperty()->SetJustificationToCentered();
    title->GetTextProperty()->SetVerticalJustificationToCentered();
    title->GetPositionCoordinate()->SetCoordinateSystemToDisplay();
    title->SetPosition(W / 2, H - margin - titleBand / 2);
    sheet->AddActor2D(title);
  }

  // One view for every tile: look along the direction, up orthogonalised.
  double direction[3] = { this->ViewDirection[0], this->ViewDirection[1], this->ViewDirection[2] };
  if (vtkMath::Normalize(direction) == 0.0)
  {
    direction[1] = -1.0;
  }
  double up[3] = { this->ViewUp[0], this->ViewUp[1], this->ViewUp[2] };
  double right[3];
  vtkMath::Cross(direction, up, right);
  if (vtkMath::Normalize(right) < 1e-6)
  {
    // Up along the direction: take the world axis least aligned with it.
    const int axis = std::abs(direction[0]) < std::abs(direction[1])
                       ? (std::abs(direction[0]) < std::abs(direction[2]) ? 0 : 2)
                       : (std::abs(direction[1]) < std::abs(direction[2]) ? 1 : 2);
    up[0] = up[1] = up[2] = 0.0;
    up[axis] = 1.0;
    vtkMath::Cross(direction, up, right);
    vtkMath::Normalize(right);
  }
  vtkMath::Cross(right, direction, up);

  for (int i = 0; i < count; ++i)
  {
    const bool query = i == 0;
    const int row = i / this->Columns, column = i % this->Columns;
    const double tx0 = margin + column * (tileWidth + gap);
    const double ty1 = H - margin - titleBand - row * (tileHeight + gap);
    const double ty0 = ty1 - tileHeight;
    this->Tiles.push_back({ tx0, tx0 + tileWidth, ty0, ty1 });
    const double area[4] = { tx0 + pad, tx0 + tileWidth - pad, ty0 + band, ty1 - pad };
    this->SurfaceAreas.push_back({ area[0], area[1], area[2], area[3] });
    const double* background = query ? QueryTint : TileColour;

    vtkNew<vtkRenderer> tile;
    tile->SetViewport(tx0 / W, ty0 / H, (tx0 + tileWidth) / W, ty1 / H);
    tile->SetBackground(background[0], background[1], background[2]);
    window->AddRenderer(tile);
    if (query)
    {
      tile->AddActor2D(Frame(tileWidth, tileHeight, 3.0, QueryFrame));
    }
    vtkNew<vtkTextActor> caption;
    vtkTextProperty* text = caption->GetTextProperty();
    Style(text, font, query, query ? QueryFrame : Ink);
    text->SetJustificationToCentered();
    text->SetVerticalJustificationToTop();
    text->SetLineSpacing(1.1);
    std::string fitted;
    for (const std::string& line : Lines(captions[i]))
    {
      fitted += (fitted.empty() ? "" : "\n") + Fit(text, line, tileWidth - 2 * pad - 4);
    }
    caption->SetInput(fitted.c_str());
    caption->SetTextScaleModeToNone();
    caption->GetPositionCoordinate()->SetCoordinateSystemToViewport();
    caption->SetPosition(tileWidth / 2, band - 4);
    tile->AddActor2D(caption);

    vtkPolyData* surface = surfaces[i];
    if (!surface || surface->GetNumberOfPoints() == 0 || surface->GetNumberOfCells() == 0)
    {
      vtkNew<vtkTextActor> empty;
      empty->SetInput("(empty surface)");
      Style(empty->GetTextProperty(), font, false, Ink);
      empty->GetTextProperty()->SetJustificationToCentered();
      empty->GetTextProperty()->SetVerticalJustificationToCentered();
      empty->GetPositionCoordinate()->SetCoordinateSystemToViewport();
      empty->SetPosition(tileWidth / 2, (band + tileHeight) / 2);
      tile->AddActor2D(empty);
      continue;
    }

    vtkNew<vtkRenderer> view;
    view->SetViewport(area[0] / W, area[2] / H, area[1] / W, area[3] / H);
    view->SetBackground(background[0], background[1], background[2]);
    window->AddRenderer(view);
    vtkNew<vtkLightKit> lights;
    lights->AddLightsToRenderer(view);
    // Smooth shading needs point normals; scans come without them. Only
    // near-right-angle creases (a box's edges) stay sharp: a scan's small
    // facets must not show.
    vtkNew<vtkPolyDataNormals> normals;
    normals->SetInputData(surface);
    normals->SplittingOn();
    normals->SetFeatureAngle(75.0);
    normals->ConsistencyOff();
    normals->Update();
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputConnection(normals->GetOutputPort());
    mapper->ScalarVisibilityOff();
    vtkNew<vtkActor> actor;
    actor->SetMapper(mapper);
    const double* colour = query ? this->QueryColour : this->SurfaceColour;
    actor->GetProperty()->SetColor(colour[0], colour[1], colour[2]);
    actor->GetProperty()->SetInterpolationToGouraud();
    actor->GetProperty()->SetSpecular(0.15);
    actor->GetProperty()->SetSpecularPower(25.0);
    view->AddActor(actor);

    // Zoomed to this surface's own extent across and up the view.
    double low[3] = { VTK_DOUBLE_MAX, VTK_DOUBLE_MAX, VTK_DOUBLE_MAX };
    double high[3] = { -VTK_DOUBLE_MAX, -VTK_DOUBLE_MAX, -VTK_DOUBLE_MAX };
    const double* axes[3] = { right, up, direction };
    for (vtkIdType p = 0; p < surface->GetNumberOfPoints(); ++p)
    {
      double x[3];
      surface->GetPoint(p, x);
      for (int k = 0; k < 3; ++k)
      {
        const double t = vtkMath::Dot(x, axes[k]);
        low[k] = std::min(low[k], t);
        high[k] = std::max(high[k], t);
      }
    }
    double centre[3] = { 0.0, 0.0, 0.0 };
    for (int k = 0; k < 3; ++k)
    {
      const double middle = 0.5 * (low[k] + high[k]);
      for (int c = 0; c < 3; ++c)
      {
        centre[c] += middle * axes[k][c];
      }
    }
    const double across = high[0] - low[0], along = high[1] - low[1];
    const double depth = std::max({ high[2] - low[2], across, along, 1e-12 });
    const double aspect = (area[1] - area[0]) / (area[3] - area[2]);
    vtkCamera* camera = view->GetActiveCamera();
    camera->ParallelProjectionOn();
    camera->SetFocalPoint(centre);
    camera->SetPosition(centre[0] - 3.0 * depth * direction[0],
      centre[1] - 3.0 * depth * direction[1],
      centre[2] - 3.0 * depth * direction[2]);
    camera->SetViewUp(up);
    // Parallel scale: half the view's height in world units, 6% margin.
    camera->SetParallelScale(0.53 * std::max({ along, across / aspect, 1e-12 }));
    view->ResetCameraClippingRange();
  }

  CaptureInto(window, output);
  return 1;
}

void vtkShapeSimContactSheet::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Title: " << (this->Title ? this->Title : "(none)") << "\n";
  os << indent << "Captions: " << this->Captions.size() << "\n";
  os << indent << "ViewDirection: " << this->ViewDirection[0] << ", " << this->ViewDirection[1]
     << ", " << this->ViewDirection[2] << "\n";
  os << indent << "ViewUp: " << this->ViewUp[0] << ", " << this->ViewUp[1] << ", "
     << this->ViewUp[2] << "\n";
}
