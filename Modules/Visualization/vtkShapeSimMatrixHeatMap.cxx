#include "vtkShapeSimMatrixHeatMap.h"

#include "vtkActor2D.h"
#include "vtkCamera.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkColorSeries.h"
#include "vtkColorTransferFunction.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkImageData.h"
#include "vtkImageProperty.h"
#include "vtkImageSlice.h"
#include "vtkImageSliceMapper.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkLookupTable.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkPolyDataMapper2D.h"
#include "vtkProperty2D.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkScalarBarActor.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkStringArray.h"
#include "vtkTable.h"
#include "vtkTextActor.h"
#include "vtkTextProperty.h"
#include "vtkTextRenderer.h"
#include "vtkUnsignedCharArray.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>
#include <sstream>
#include <string>

vtkStandardNewMacro(vtkShapeSimMatrixHeatMap);
vtkCxxSetObjectMacro(vtkShapeSimMatrixHeatMap, Names, vtkStringArray);

void vtkShapeSimMatrixHeatMap::FolderAndStemNames(vtkStringArray* paths, vtkStringArray* names)
{
  if (!names)
  {
    return;
  }
  names->Reset();
  for (vtkIdType i = 0; paths && i < paths->GetNumberOfValues(); ++i)
  {
    const std::filesystem::path path(std::string(paths->GetValue(i)));
    names->InsertNextValue(path.parent_path().filename().string() + "/" + path.stem().string());
  }
}
vtkCxxSetObjectMacro(vtkShapeSimMatrixHeatMap, Groups, vtkIntArray);
vtkCxxSetObjectMacro(vtkShapeSimMatrixHeatMap, ClassLabels, vtkStringArray);

namespace
{
const double Ink[3] = { 0.12, 0.12, 0.12 };

// matplotlib's viridis at nine evenly spaced points; between them the map is
// interpolated in RGB, which stays within a few levels of the full table.
const unsigned char Viridis[9][3] = { { 0x44, 0x01, 0x54 },
  { 0x47, 0x2c, 0x7a },
  { 0x3b, 0x51, 0x8b },
  { 0x2c, 0x71, 0x8e },
  { 0x21, 0x90, 0x8d },
  { 0x27, 0xad, 0x81 },
  { 0x5c, 0xc8, 0x63 },
  { 0xaa, 0xdc, 0x32 },
  { 0xfd, 0xe7, 0x25 } };

void Style(vtkTextProperty* text, int size, bool bold = false)
{
  text->SetFontFamilyToArial();
  text->SetFontSize(size);
  text->SetColor(Ink[0], Ink[1], Ink[2]);
  text->SetBold(bold);
  text->ItalicOff();
  text->ShadowOff();
}

// Width and height in pixels of `text` drawn with `property` (unrotated).
std::pair<int, int> Measure(vtkTextProperty* property, const std::string& text)
{
  if (text.empty())
  {
    return { 0, 0 };
  }
  int box[4] = { 0, 0, 0, 0 };
  vtkNew<vtkTextProperty> flat;
  flat->ShallowCopy(property);
  flat->SetOrientation(0.0);
  vtkTextRenderer::GetInstance()->GetBoundingBox(flat, text, box, 72);
  return { box[1] - box[0] + 1, box[3] - box[2] + 1 };
}

// A text actor anchored at display pixel (x, y), VTK's y up.
vtkSmartPointer<vtkTextActor> Text(const std::string& text,
  int size,
  double x,
  double y,
  int horizontal,
  int vertical,
  double orientation = 0.0,
  bool bold = false)
{
  auto actor = vtkSmartPointer<vtkTextActor>::New();
  actor->SetInput(text.c_str());
  vtkTextProperty* property = actor->GetTextProperty();
  Style(property, size, bold);
  property->SetJustification(horizontal);
  property->SetVerticalJustification(vertical);
  property->SetOrientation(orientation);
  actor->SetTextScaleModeToNone();
  actor->GetPositionCoordinate()->SetCoordinateSystemToDisplay();
  actor->SetPosition(x, y);
  return actor;
}

// Cut position that does not split a UTF-8 sequence.
size_t CharacterBoundary(const std::string& s, size_t at)
{
  while (at > 0 && at < s.size() && (static_cast<unsigned char>(s[at]) & 0xC0) == 0x80)
  {
    --at;
  }
  return at;
}

bool IsSeparator(char c)
{
  return c == '.' || c == '_' || c == '-' || c == ' ';
}

// Names as drawn: without the directory prefix and the ending (from a '.',
// '_', '-' or ' ', e.g. ".ply") all of them share, and shortened in the
// middle when longer than `maximum` bytes.
std::vector<std::string> ShortNames(std::vector<std::string> names, size_t maximum)
{
  if (names.size() > 1)
  {
    size_t shortest = names[0].size();
    for (const std::string& name : names)
    {
      shortest = std::min(shortest, name.size());
    }
    size_t suffix = 0; // length of the common ending
    while (suffix < shortest)
    {
      const char c = names[0][names[0].size() - 1 - suffix];
      bool same = true;
      for (const std::string& name : names)
      {
        same = same && name[name.size() - 1 - suffix] == c;
      }
      if (!same)
      {
        break;
      }
      ++suffix;
    }
    // Cut at the first separator of the common ending, leaving something.
    for (size_t k = names[0].size() - suffix; k < names[0].size(); ++k)
    {
      if (IsSeparator(names[0][k]) && names[0].size() - k < shortest)
      {
        const size_t cut = names[0].size() - k;
        for (std::string& name : names)
        {
          name.erase(name.size() - cut);
        }
        break;
      }
    }
  }
  if (names.size() > 1)
  {
    size_t common = names[0].size();
    for (const std::string& name : names)
    {
      common = std::min(common, name.size());
      for (size_t i = 0; i < common; ++i)
      {
        if (name[i] != names[0][i])
        {
          common = i;
          break;
        }
      }
    }
    const size_t slash = names[0].rfind('/', common == 0 ? 0 : common - 1);
    if (common > 0 && slash != std::string::npos)
    {
      for (std::string& name : names)
      {
        name.erase(0, slash + 1);
      }
    }
  }
  for (std::string& name : names)
  {
    if (name.size() > maximum)
    {
      const size_t head = CharacterBoundary(name, (maximum - 1) / 2);
      const size_t tail = CharacterBoundary(name, name.size() - (maximum - 1 - head));
      name = name.substr(0, head) + "\u2026" + name.substr(tail);
    }
  }
  return names;
}

// Quads (x0, y0, x1, y1 in display pixels) with one RGB colour each.
class Quads
{
public:
  void Add(double x0, double y0, double x1, double y1, const unsigned char rgb[3])
  {
    const vtkIdType first = this->Points->GetNumberOfPoints();
    this->Points->InsertNextPoint(x0, y0, 0.0);
    this->Points->InsertNextPoint(x1, y0, 0.0);
    this->Points->InsertNextPoint(x1, y1, 0.0);
    this->Points->InsertNextPoint(x0, y1, 0.0);
    const vtkIdType ids[4] = { first, first + 1, first + 2, first + 3 };
    this->Cells->InsertNextCell(4, ids);
    this->Colours->InsertNextTypedTuple(rgb);
  }
  vtkSmartPointer<vtkActor2D> Actor()
  {
    vtkNew<vtkPolyData> polys;
    polys->SetPoints(this->Points);
    polys->SetPolys(this->Cells);
    this->Colours->SetNumberOfComponents(3);
    polys->GetCellData()->SetScalars(this->Colours);
    vtkNew<vtkPolyDataMapper2D> mapper;
    mapper->SetInputData(polys);
    mapper->SetScalarModeToUseCellData();
    mapper->SetColorModeToDirectScalars();
    auto actor = vtkSmartPointer<vtkActor2D>::New();
    actor->SetMapper(mapper);
    return actor;
  }

private:
  vtkNew<vtkPoints> Points;
  vtkNew<vtkCellArray> Cells;
  vtkSmartPointer<vtkUnsignedCharArray> Colours = []
  {
    auto colours = vtkSmartPointer<vtkUnsignedCharArray>::New();
    colours->SetNumberOfComponents(3);
    return colours;
  }();
};

// Line segments in display pixels, one colour and width.
vtkSmartPointer<vtkActor2D> Lines(const std::vector<std::array<double, 4>>& segments,
  const double rgb[3],
  double width)
{
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> cells;
  for (const auto& s : segments)
  {
    const vtkIdType ids[2] = { points->InsertNextPoint(s[0], s[1], 0.0),
      points->InsertNextPoint(s[2], s[3], 0.0) };
    cells->InsertNextCell(2, ids);
  }
  vtkNew<vtkPolyData> lines;
  lines->SetPoints(points);
  lines->SetLines(cells);
  vtkNew<vtkPolyDataMapper2D> mapper;
  mapper->SetInputData(lines);
  auto actor = vtkSmartPointer<vtkActor2D>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(rgb[0], rgb[1], rgb[2]);
  actor->GetProperty()->SetLineWidth(static_cast<float>(width));
  return actor;
}
}

vtkShapeSimMatrixHeatMap::vtkShapeSimMatrixHeatMap()
{
  this->Width = 1400;
  this->Height = 1200;
  this->SetTitle("Normalised volume error, all pairs");
}

vtkShapeSimMatrixHeatMap::~vtkShapeSimMatrixHeatMap()
{
  this->SetTitle(nullptr);
  this->SetNames(nullptr);
  this->SetGroups(nullptr);
  this->SetClassLabels(nullptr);
}

void vtkShapeSimMatrixHeatMap::GetAppliedColourRange(double range[2]) const
{
  range[0] = this->AppliedColourRange[0];
  range[1] = this->AppliedColourRange[1];
}

vtkLookupTable* vtkShapeSimMatrixHeatMap::GetLookupTable()
{
  return this->LookupTable;
}

void vtkShapeSimMatrixHeatMap::GetMatrixRectangle(double rectangle[4]) const
{
  std::copy(this->MatrixRectangle, this->MatrixRectangle + 4, rectangle);
}

int vtkShapeSimMatrixHeatMap::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkTable");
  return 1;
}

int vtkShapeSimMatrixHeatMap::Reject(const std::string& defect)
{
  this->SetErrorCode(vtkShapeSimErrorCode::BadInput);
  vtkErrorMacro("Cannot draw the matrix heat map: " << defect);
  return 0;
}

int vtkShapeSimMatrixHeatMap::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  vtkTable* table = vtkTable::GetData(inputVector[0]);
  vtkImageData* output = vtkImageData::GetData(outputVector);
  this->DisplayOrder.clear();

  // --- The matrix and its annotations -------------------------------------
  if (!table || table->GetNumberOfColumns() == 0 || table->GetNumberOfRows() == 0)
  {
    return this->Reject("the table is empty");
  }
  const int n = static_cast<int>(table->GetNumberOfColumns());
  if (table->GetNumberOfRows() != n)
  {
    return this->Reject("the table has " + std::to_string(table->GetNumberOfRows()) + " rows and " +
                        std::to_string(n) + " columns; an all-pairs matrix is square");
  }
  std::vector<double> scores(size_t(n) * n);
  for (int j = 0; j < n; ++j)
  {
    auto* column = vtkArrayDownCast<vtkDataArray>(table->GetColumn(j));
    if (!column || column->GetNumberOfComponents() != 1)
    {
      return this->Reject("column " + std::to_string(j) + " is not a numeric column");
    }
    for (int i = 0; i < n; ++i)
    {
      scores[size_t(i) * n + j] = column->GetComponent(i, 0);
    }
  }
  auto checkLength = [&](vtkAbstractArray* array, const char* what)
  {
    if (array && array->GetNumberOfValues() != n)
    {
      this->Reject(std::string(what) + ": " + std::to_string(array->GetNumberOfValues()) +
                   " given for " + std::to_string(n) + " shapes");
      return false;
    }
    return true;
  };
  if (!checkLength(this->Names, "names") || !checkLength(this->Groups, "group ids") ||
      !checkLength(this->ClassLabels, "class labels"))
  {
    return 0;
  }
  std::vector<std::string> names(n);
  for (int i = 0; i < n; ++i)
  {
    const char* columnName = table->GetColumnName(i);
    names[i] = this->Names ? this->Names->GetValue(i)
                           : (columnName && *columnName ? columnName : std::to_string(i));
  }
  names = ShortNames(names, size_t(this->MaximumLabelLength));

  // Ordered by group, then as given.
  this->DisplayOrder.resize(n);
  std::iota(this->DisplayOrder.begin(), this->DisplayOrder.end(), 0);
  if (this->Groups)
  {
    std::stable_sort(this->DisplayOrder.begin(),
      this->DisplayOrder.end(),
      [&](int a, int b) { return this->Groups->GetValue(a) < this->Groups->GetValue(b); });
  }
  const std::vector<int>& order = this->DisplayOrder;

  // Classes in alphabetical order, one qualitative colour each.
  std::map<std::string, int> classIndex;
  if (this->ClassLabels)
  {
    for (int i = 0; i < n; ++i)
    {
      classIndex.emplace(this->ClassLabels->GetValue(i), 0);
    }
    int next = 0;
    for (auto& entry : classIndex)
    {
      entry.second = next++;
    }
  }
  // ColorBrewer's Set1 without its yellow (too close to the map's top end),
  // then Dark2, repeating.
  std::vector<vtkColor3ub> palette;
  {
    vtkNew<vtkColorSeries> series;
    for (int scheme :
      { vtkColorSeries::BREWER_QUALITATIVE_SET1, vtkColorSeries::BREWER_QUALITATIVE_DARK2 })
    {
      series->SetColorScheme(scheme);
      for (int c = 0; c < series->GetNumberOfColors(); ++c)
      {
        const vtkColor3ub colour = series->GetColor(c);
        if (!(colour.GetRed() > 200 && colour.GetGreen() > 200 && colour.GetBlue() < 100))
        {
          palette.push_back(colour);
        }
      }
    }
  }
  auto classColour = [&palette](int index) { return palette[size_t(index) % palette.size()]; };

  // --- Colour map ------------------------------------------------------------
  double range[2] = { this->ColourRange[0], this->ColourRange[1] };
  bool hasNaN = false;
  if (!(range[1] > range[0]) || !std::isfinite(range[0]) || !std::isfinite(range[1]))
  {
    std::vector<double> offDiagonal;
    for (int i = 0; i < n; ++i)
    {
      for (int j = 0; j < n; ++j)
      {
        const double value = scores[size_t(i) * n + j];
        if (i != j && std::isfinite(value))
        {
          offDiagonal.push_back(value);
        }
      }
    }
    range[0] = 0.0;
    range[1] = 0.0;
    if (!offDiagonal.empty())
    {
      // Nearest-rank 95th percentile.
      const size_t rank = size_t(std::ceil(0.95 * offDiagonal.size())) - 1;
      std::nth_element(offDiagonal.begin(), offDiagonal.begin() + rank, offDiagonal.end());
      range[1] = offDiagonal[rank];
      if (!(range[1] > range[0]))
      {
        range[1] = *std::max_element(offDiagonal.begin(), offDiagonal.end());
      }
    }
    if (!(range[1] > range[0]))
    {
      range[1] = range[0] + 1.0; // nothing to spread: all pairs identical
    }
  }
  for (double value : scores)
  {
    hasNaN = hasNaN || std::isnan(value);
  }
  std::copy(range, range + 2, this->AppliedColourRange);

  vtkNew<vtkColorTransferFunction> viridis;
  for (int k = 0; k < 9; ++k)
  {
    viridis->AddRGBPoint(range[0] + (range[1] - range[0]) * k / 8.0,
      Viridis[k][0] / 255.0,
      Viridis[k][1] / 255.0,
      Viridis[k][2] / 255.0);
  }
  this->LookupTable = vtkSmartPointer<vtkLookupTable>::New();
  vtkLookupTable* colours = this->LookupTable;
  colours->SetNumberOfTableValues(256);
  colours->SetRange(range);
  for (int i = 0; i < 256; ++i)
  {
    double rgb[3];
    viridis->GetColor(range[0] + (range[1] - range[0]) * i / 255.0, rgb);
    colours->SetTableValue(i, rgb[0], rgb[1], rgb[2], 1.0);
  }
  colours->SetNanColor(0.72, 0.72, 0.72, 1.0);
  colours->BuildSpecialColors();

  // --- Layout (pixels from the top-left corner; flipped to VTK's y at the end)
  const int W = this->Width, H = this->Height;
  const bool hasTitle = this->Title && *this->Title;
  const bool hasClasses = !classIndex.empty();
  const bool hasGroups = this->Groups != nullptr;
  bool showLabels = n <= this->MaximumLabelledShapes;
  const double margin = 16, gap = 5;
  const int titleFont = 22, axisFont = 15, legendFont = 13;
  const double titleBand = hasTitle ? 48 : 12;
  const double axisBand = 26;
  const double strip = hasClasses ? 12 : 0, stripGap = hasClasses ? 3 : 0;

  vtkNew<vtkTextProperty> probe;
  Style(probe, legendFont);
  // Right band: the colour bar and the class legend under it.
  double legendWidth = 0;
  for (const auto& entry : classIndex)
  {
    legendWidth = std::max(legendWidth, 20.0 + Measure(probe, entry.first).first);
  }
  const double rightBand = std::max(110.0, legendWidth) + gap;

  int labelFont = 13;
  double labelWidth = 0, groupBand = 0, size = 0, cell = 0;
  for (int pass = 0; pass < 3; ++pass)
  {
    Style(probe, labelFont);
    labelWidth = 0;
    if (showLabels)
    {
      for (const std::string& name : names)
      {
        labelWidth = std::max(labelWidth, double(Measure(probe, name).first));
      }
    }
    groupBand = 0;
    if (hasGroups)
    {
      Style(probe, showLabels ? labelFont : 11, true);
      for (int i = 0; i < n; ++i)
      {
        groupBand = std::max(
          groupBand, double(Measure(probe, std::to_string(this->Groups->GetValue(i))).first));
      }
      Style(probe, legendFont);
      groupBand = std::max(groupBand, double(Measure(probe, "group").first)) + 2 * gap;
      Style(probe, labelFont);
    }
    const double fixedWidth =
      2 * margin + axisBand + labelWidth + gap + strip + stripGap + groupBand + 3 * gap + rightBand;
    const double fixedHeight =
      margin + titleBand + stripGap + strip + gap + labelWidth + axisBand + margin;
    size = std::min(W - fixedWidth, H - fixedHeight);
    cell = size / n;
    if (cell >= 2)
    {
      cell = std::floor(cell); // whole pixels: every cell the same size
    }
    size = cell * n;
    if (showLabels && cell < 7)
    {
      showLabels = false; // labels would be unreadable; leave them out
      continue;
    }
    // The font only ever shrinks, so the widths measured stay an upper bound.
    const int fit = std::min(labelFont, std::clamp(int(std::floor(cell * 0.85)), 7, 13));
    if (fit == labelFont)
    {
      break;
    }
    labelFont = fit;
  }
  if (!(size >= 32) || !(cell > 0.5))
  {
    return this->Reject("a " + std::to_string(W) + " x " + std::to_string(H) +
                        " picture is too small for a matrix of " + std::to_string(n) + " shapes");
  }
  // Without names beside them, the group ids need not be as small as the rows.
  const int groupFont = showLabels ? labelFont : 11;
  const double usedWidth = 2 * margin + axisBand + labelWidth + gap + strip + stripGap + size +
                           groupBand + 3 * gap + rightBand;
  const double usedHeight =
    margin + titleBand + size + stripGap + strip + gap + labelWidth + axisBand + margin;
  const double left = std::floor(std::max(0.0, (W - usedWidth) / 2));
  const double top = std::floor(std::max(0.0, (H - usedHeight) / 2));

  const double axisX = left + margin + axisBand / 2;
  const double labelRight = left + margin + axisBand + labelWidth;
  const double stripX0 = labelRight + gap;
  const double x0 = stripX0 + strip + stripGap;
  const double x1 = x0 + size;
  const double groupX = x1 + gap;
  const double rightX0 = x1 + groupBand + 3 * gap;
  const double y0 = top + margin + titleBand;
  const double y1 = y0 + size;
  const double stripY0 = y1 + stripGap;
  const double labelTop = stripY0 + strip + gap;
  const double axisY = labelTop + labelWidth + axisBand / 2;
  auto Y = [H](double fromTop) { return H - fromTop; };
  this->MatrixRectangle[0] = x0;
  this->MatrixRectangle[1] = x1;
  this->MatrixRectangle[2] = Y(y1);
  this->MatrixRectangle[3] = Y(y0);

  auto window = this->CreateRenderWindow("matrix heat map");
  if (!window)
  {
    return 0;
  }
  vtkNew<vtkRenderer> renderer;
  renderer->SetBackground(1.0, 1.0, 1.0);
  window->AddRenderer(renderer);
  // World units are output pixels: the camera looks down -z at the window.
  vtkCamera* camera = renderer->GetActiveCamera();
  camera->ParallelProjectionOn();
  camera->SetFocalPoint(W / 2.0, H / 2.0, 0.0);
  camera->SetPosition(W / 2.0, H / 2.0, 10.0);
  camera->SetViewUp(0.0, 1.0, 0.0);
  camera->SetParallelScale(H / 2.0);
  camera->SetClippingRange(1.0, 100.0);

  // --- Cells: one image pixel per pair, top row first -----------------------
  vtkNew<vtkImageData> cells;
  cells->SetDimensions(n, n, 1);
  cells->SetSpacing(cell, cell, 1.0);
  cells->SetOrigin(x0 + cell / 2, Y(y1) + cell / 2, 0.0);
  vtkNew<vtkDoubleArray> values;
  values->SetName("NVE");
  values->SetNumberOfValues(vtkIdType(n) * n);
  for (int k = 0; k < n; ++k)
  {
    for (int c = 0; c < n; ++c)
    {
      values->SetValue(vtkIdType(n - 1 - k) * n + c, scores[size_t(order[k]) * n + order[c]]);
    }
  }
  cells->GetPointData()->SetScalars(values);
  vtkNew<vtkImageSliceMapper> cellMapper;
  cellMapper->SetInputData(cells);
  cellMapper->BorderOn(); // the edge cells are whole cells too
  vtkNew<vtkImageSlice> cellSlice;
  cellSlice->SetMapper(cellMapper);
  cellSlice->GetProperty()->SetLookupTable(colours);
  cellSlice->GetProperty()->UseLookupTableScalarRangeOn();
  cellSlice->GetProperty()->SetInterpolationTypeToNearest();
  renderer->AddViewProp(cellSlice);

  // --- Groups: separating lines and ids --------------------------------------
  if (hasGroups)
  {
    std::vector<std::array<double, 4>> separators;
    int start = 0;
    double freeFrom = y0; // ids of small groups that would overlap are left out
    for (int k = 1; k <= n; ++k)
    {
      const int group = this->Groups->GetValue(order[start]);
      if (k < n && this->Groups->GetValue(order[k]) == group)
      {
        continue;
      }
      if (k < n)
      {
        separators.push_back({ x0 + k * cell, Y(y0), x0 + k * cell, Y(y1) });
        separators.push_back({ x0, Y(y0 + k * cell), x1, Y(y0 + k * cell) });
      }
      const double middle = y0 + (start + k) * cell / 2;
      if (middle - 0.6 * groupFont >= freeFrom)
      {
        renderer->AddActor2D(Text(std::to_string(group),
          groupFont,
          groupX,
          Y(middle),
          VTK_TEXT_LEFT,
          VTK_TEXT_CENTERED,
          0.0,
          true));
        freeFrom = middle + 0.6 * groupFont;
      }
      start = k;
    }
    const double white[3] = { 1.0, 1.0, 1.0 };
    renderer->AddActor2D(Lines(separators, white, cell >= 6 ? 2.0 : 1.0));
    renderer->AddActor2D(
      Text("group", legendFont, groupX, Y(y0 - 4), VTK_TEXT_LEFT, VTK_TEXT_BOTTOM));
  }

  // --- Classes: strips beside the rows and under the columns -----------------
  Quads swatches;
  if (hasClasses)
  {
    for (int k = 0; k < n; ++k)
    {
      const vtkColor3ub colour = classColour(classIndex[this->ClassLabels->GetValue(order[k])]);
      swatches.Add(
        stripX0, Y(y0 + (k + 1) * cell), stripX0 + strip, Y(y0 + k * cell), colour.GetData());
      swatches.Add(
        x0 + k * cell, Y(stripY0 + strip), x0 + (k + 1) * cell, Y(stripY0), colour.GetData());
    }
  }

  // --- Names ----------------------------------------------------------------
  if (showLabels)
  {
    for (int k = 0; k < n; ++k)
    {
      const std::string& name = names[order[k]];
      renderer->AddActor2D(Text(
        name, labelFont, labelRight, Y(y0 + (k + 0.5) * cell), VTK_TEXT_RIGHT, VTK_TEXT_CENTERED));
      // Read bottom to top, ending just under the column.
      renderer->AddActor2D(Text(name,
        labelFont,
        x0 + (k + 0.5) * cell,
        Y(labelTop),
        VTK_TEXT_RIGHT,
        VTK_TEXT_CENTERED,
        90.0));
    }
  }
  renderer->AddActor2D(Text(
    "query (row)", axisFont, axisX, Y((y0 + y1) / 2), VTK_TEXT_CENTERED, VTK_TEXT_CENTERED, 90.0));
  renderer->AddActor2D(Text(
    "candidate (column)", axisFont, (x0 + x1) / 2, Y(axisY), VTK_TEXT_CENTERED, VTK_TEXT_CENTERED));
  if (hasTitle)
  {
    renderer->AddActor2D(Text(this->Title,
      titleFont,
      (x0 + x1) / 2,
      Y(top + margin + 4),
      VTK_TEXT_CENTERED,
      VTK_TEXT_TOP,
      0.0,
      true));
  }

  // --- Colour bar and class legend -------------------------------------------
  const double barHeight = std::min(std::max(size * 0.45, 200.0), 420.0);
  vtkNew<vtkScalarBarActor> bar;
  bar->SetLookupTable(colours);
  bar->SetTitle("NVE");
  // Round tick values (1, 2 or 5 x 10^k apart, at least ~45 pixels) rather
  // than equal fractions of the range.
  {
    const double raw = (range[1] - range[0]) / std::clamp(barHeight / 45.0, 3.0, 6.0);
    const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
    const double f = raw / magnitude;
    const double step = (f < 1.5 ? 1.0 : f < 3.0 ? 2.0 : f < 7.0 ? 5.0 : 10.0) * magnitude;
    vtkNew<vtkDoubleArray> ticks;
    for (double v = std::ceil(range[0] / step) * step; v <= range[1] + 1e-9 * step; v += step)
    {
      ticks->InsertNextValue(std::abs(v) < 1e-9 * step ? 0.0 : v);
    }
    const int decimals = std::max(0, int(-std::floor(std::log10(step) + 1e-9)));
    bar->SetCustomLabels(ticks);
    bar->UseCustomLabelsOn();
    bar->SetLabelFormat(("%." + std::to_string(decimals) + "f").c_str());
  }
  bar->SetVerticalTitleSeparation(10);
  bar->UnconstrainedFontSizeOn();
  bar->SetBarRatio(0.3);
  Style(bar->GetTitleTextProperty(), 16, true);
  Style(bar->GetLabelTextProperty(), 13);
  bar->GetPositionCoordinate()->SetCoordinateSystemToDisplay();
  bar->GetPosition2Coordinate()->SetCoordinateSystemToDisplay();
  bar->SetPosition(rightX0, Y(y0 + barHeight));
  bar->SetPosition2(100.0, barHeight); // Position2 is relative to Position
  renderer->AddActor2D(bar);
  // Legend under the bar: the NaN colour when used, then the classes.
  const double lineHeight = legendFont + 7;
  double y = y0 + barHeight + 24;
  if (hasNaN)
  {
    swatches.Add(
      rightX0, Y(y + legendFont), rightX0 + 13, Y(y), colours->GetNanColorAsUnsignedChars());
    renderer->AddActor2D(
      Text("no score", legendFont, rightX0 + 20, Y(y), VTK_TEXT_LEFT, VTK_TEXT_TOP));
    y += lineHeight + 12;
  }
  if (hasClasses)
  {
    renderer->AddActor2D(
      Text("class", legendFont, rightX0, Y(y), VTK_TEXT_LEFT, VTK_TEXT_TOP, 0.0, true));
    y += lineHeight + 2;
    const int room = std::max(1, int((H - margin - y) / lineHeight));
    int shown = 0;
    for (const auto& entry : classIndex)
    {
      if (shown + 1 == room && int(classIndex.size()) > room)
      {
        renderer->AddActor2D(Text("+" + std::to_string(classIndex.size() - shown) + " more",
          legendFont,
          rightX0,
          Y(y),
          VTK_TEXT_LEFT,
          VTK_TEXT_TOP));
        break;
      }
      const vtkColor3ub colour = classColour(entry.second);
      swatches.Add(rightX0, Y(y + legendFont), rightX0 + 13, Y(y), colour.GetData());
      renderer->AddActor2D(
        Text(entry.first, legendFont, rightX0 + 20, Y(y), VTK_TEXT_LEFT, VTK_TEXT_TOP));
      y += lineHeight;
      ++shown;
    }
  }
  if (hasNaN || hasClasses)
  {
    renderer->AddActor2D(swatches.Actor());
  }

  CaptureInto(window, output);
  return 1;
}

void vtkShapeSimMatrixHeatMap::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Title: " << (this->Title ? this->Title : "(none)") << "\n";
  os << indent << "Names: " << (this->Names ? this->Names->GetNumberOfValues() : 0) << "\n";
  os << indent << "Groups: " << (this->Groups ? "set" : "(none)") << "\n";
  os << indent << "ClassLabels: " << (this->ClassLabels ? "set" : "(none)") << "\n";
  os << indent << "ColourRange: " << this->ColourRange[0] << ", " << this->ColourRange[1] << "\n";
  os << indent << "MaximumLabelledShapes: " << this->MaximumLabelledShapes << "\n";
  os << indent << "MaximumLabelLength: " << this->MaximumLabelLength << "\n";
}
