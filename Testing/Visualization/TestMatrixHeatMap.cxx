// The matrix heat map, drawn through both off-screen backends with no display:
// the cell at each row and column shows the score's colour (0 on the diagonal
// is viridis' dark end, the robust maximum its bright end), groups reorder
// rows and columns and are separated by lines, classes colour the strips,
// names appear for small matrices only, and bad tables are refused.
#include "ShapeSimTestGLBackends.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimMatrixHeatMap.h"

#include "vtkDoubleArray.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkLookupTable.h"
#include "vtkNew.h"
#include "vtkPNGWriter.h"
#include "vtkPointData.h"
#include "vtkStringArray.h"
#include "vtkTable.h"
#include "vtkUnsignedCharArray.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace
{
using Matrix = std::vector<std::vector<double>>;
using RGB = std::array<int, 3>;

vtkSmartPointer<vtkTable> MakeTable(const Matrix& m)
{
  auto table = vtkSmartPointer<vtkTable>::New();
  const size_t columns = m.empty() ? 0 : m[0].size();
  for (size_t j = 0; j < columns; ++j)
  {
    vtkNew<vtkDoubleArray> column;
    column->SetName(("shape" + std::to_string(j)).c_str());
    for (const auto& row : m)
    {
      column->InsertNextValue(row[j]);
    }
    table->AddColumn(column);
  }
  return table;
}

Matrix MakeMatrix(int n, const std::function<double(int, int)>& value)
{
  Matrix m(n, std::vector<double>(n, 0.0));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      m[i][j] = i == j ? 0.0 : value(i, j);
  return m;
}

RGB Pixel(vtkImageData* image, double x, double y)
{
  int dims[3];
  image->GetDimensions(dims);
  auto* rgb = vtkUnsignedCharArray::SafeDownCast(image->GetPointData()->GetScalars());
  const int ix = int(std::floor(x)), iy = int(std::floor(y));
  if (!rgb || ix < 0 || iy < 0 || ix >= dims[0] || iy >= dims[1])
  {
    return { -1000, -1000, -1000 };
  }
  const unsigned char* p = rgb->GetPointer(3 * (vtkIdType(iy) * dims[0] + ix));
  return { p[0], p[1], p[2] };
}

RGB Expected(vtkLookupTable* table, double value)
{
  const unsigned char* c = table->MapValue(value);
  return { c[0], c[1], c[2] };
}

::testing::AssertionResult Near(const RGB& actual, const RGB& expected, int tolerance = 4)
{
  for (int k = 0; k < 3; ++k)
  {
    if (std::abs(actual[k] - expected[k]) > tolerance)
    {
      return ::testing::AssertionFailure()
             << "(" << actual[0] << "," << actual[1] << "," << actual[2] << ") vs expected ("
             << expected[0] << "," << expected[1] << "," << expected[2] << ")";
    }
  }
  return ::testing::AssertionSuccess();
}

// Centre of the cell drawn at display row k (from the top), column c.
struct Cells
{
  double X0, Y1, Size;
  explicit Cells(vtkShapeSimMatrixHeatMap* map, int n)
  {
    double r[4];
    map->GetMatrixRectangle(r);
    X0 = r[0];
    Y1 = r[3];
    Size = (r[1] - r[0]) / n;
    EXPECT_NEAR(r[1] - r[0], r[3] - r[2], 1e-9) << "cells are square";
  }
  double X(int c) const { return X0 + (c + 0.5) * Size; }
  double Y(int k) const { return Y1 - (k + 0.5) * Size; }
};

// Dark (text) pixels in [x0, x1) x [y0, y1).
long long Ink(vtkImageData* image, double x0, double x1, double y0, double y1)
{
  long long count = 0;
  for (int y = int(y0); y < int(y1); ++y)
    for (int x = int(x0); x < int(x1); ++x)
    {
      const RGB p = Pixel(image, x, y);
      count += p[0] >= 0 && p[0] < 120 && p[1] < 120 && p[2] < 120;
    }
  return count;
}

void WritePng(vtkImageData* image, const std::string& name)
{
  vtkNew<vtkPNGWriter> writer;
  writer->SetInputData(image);
  writer->SetFileName((std::string(SHAPESIM_TEST_OUTPUT) + "/" + name).c_str());
  writer->Write();
}

const RGB ViridisLow = { 0x44, 0x01, 0x54 };
const RGB ViridisMiddle = { 0x21, 0x90, 0x8d };
const RGB ViridisHigh = { 0xfd, 0xe7, 0x25 };
}

class HeatMap : public ::testing::TestWithParam<std::string>
{
};

TEST_P(HeatMap, CellsShowTheirScoresAndTheDiagonalIsZero)
{
  ASSERT_EQ(std::getenv("DISPLAY") ? std::string(std::getenv("DISPLAY")) : "", "");
  const int n = 6;
  // Non-symmetric: row i, column j differs from row j, column i.
  const Matrix m = MakeMatrix(n, [](int i, int j) { return 0.04 + 0.15 * i + 0.012 * j; });
  vtkNew<vtkShapeSimMatrixHeatMap> map;
  map->SetInputData(MakeTable(m));
  map->SetRenderBackend(GetParam().c_str());
  map->SetWidth(900);
  map->SetHeight(760);
  map->SetColourRange(0.0, 1.0);
  map->SetTitle("six shapes");
  map->Update();
  ASSERT_EQ(map->GetErrorCode(), 0u);
  vtkImageData* image = map->GetOutput();
  int dims[3];
  image->GetDimensions(dims);
  EXPECT_EQ(dims[0], 900);
  EXPECT_EQ(dims[1], 760);
  double range[2];
  map->GetAppliedColourRange(range);
  EXPECT_EQ(range[0], 0.0);
  EXPECT_EQ(range[1], 1.0);

  const Cells cells(map, n);
  EXPECT_GT(cells.Size, 50.0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
    {
      EXPECT_TRUE(
        Near(Pixel(image, cells.X(j), cells.Y(i)), Expected(map->GetLookupTable(), m[i][j])))
        << "cell " << i << ", " << j;
      // Nearest-neighbour: the cell is flat up to near its border.
      EXPECT_TRUE(Near(Pixel(image, cells.X(j) - 0.4 * cells.Size, cells.Y(i) + 0.4 * cells.Size),
        Pixel(image, cells.X(j), cells.Y(i)),
        1))
        << "cell " << i << ", " << j;
    }
  for (int i = 0; i < n; ++i)
  {
    EXPECT_TRUE(Near(Pixel(image, cells.X(i), cells.Y(i)), ViridisLow)) << "diagonal " << i;
  }
  // The rectangle is where the cells are: just outside it is the white page.
  EXPECT_TRUE(Near(Pixel(image, cells.X(2), cells.Y1 + 2), { 255, 255, 255 }));
  EXPECT_TRUE(Near(Pixel(image, cells.X0 - 2, cells.Y(2)), { 255, 255, 255 }));
  EXPECT_TRUE(Near(Pixel(image, cells.X0 + 1, cells.Y1 - 1), ViridisLow));
  WritePng(image, "heatmap-cells-" + GetParam() + ".png");
}

TEST_P(HeatMap, DefaultRangeIsTheRobustMaximum)
{
  const int n = 20;
  unsigned state = 12345;
  auto next = [&state]
  {
    state = state * 1664525u + 1013904223u;
    return (state >> 8) / double(1u << 24);
  };
  Matrix m = MakeMatrix(n, [&](int, int) { return 0.5 + 4.0 * next(); });
  m[3][7] = 100.0; // one failed alignment must not wash the map out
  std::vector<double> offDiagonal;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (i != j)
        offDiagonal.push_back(m[i][j]);
  std::sort(offDiagonal.begin(), offDiagonal.end());
  const double p95 = offDiagonal[size_t(std::ceil(0.95 * offDiagonal.size())) - 1];
  m[5][9] = p95 / 2; // does not change the 95th percentile (both below it)
  m[9][5] = 0.0;     // off-diagonal zero: the colour of the diagonal

  vtkNew<vtkShapeSimMatrixHeatMap> map;
  map->SetInputData(MakeTable(m));
  map->SetRenderBackend(GetParam().c_str());
  map->Update();
  vtkImageData* image = map->GetOutput();
  int dims[3];
  image->GetDimensions(dims);
  EXPECT_EQ(dims[0], 1400);
  EXPECT_EQ(dims[1], 1200);
  double range[2];
  map->GetAppliedColourRange(range);
  EXPECT_EQ(range[0], 0.0);
  EXPECT_DOUBLE_EQ(range[1], p95);

  const Cells cells(map, n);
  EXPECT_TRUE(Near(Pixel(image, cells.X(7), cells.Y(3)), ViridisHigh)) << "outlier";
  EXPECT_TRUE(Near(Pixel(image, cells.X(5), cells.Y(9)), ViridisLow)) << "zero";
  EXPECT_TRUE(Near(Pixel(image, cells.X(9), cells.Y(5)), ViridisMiddle, 6)) << "half range";
  WritePng(image, "heatmap-range-" + GetParam() + ".png");
}

TEST_P(HeatMap, GroupsReorderRowsAndColumns)
{
  const int n = 5;
  const Matrix m = MakeMatrix(n, [](int i, int j) { return 0.1 + 0.17 * i + 0.03 * j; });
  vtkNew<vtkIntArray> groups;
  for (int g : { 2, 1, 2, 1, 0 })
    groups->InsertNextValue(g);
  const std::vector<int> expected = { 4, 1, 3, 0, 2 }; // by group, then as given
  vtkNew<vtkShapeSimMatrixHeatMap> map;
  map->SetInputData(MakeTable(m));
  map->SetGroups(groups);
  map->SetColourRange(0.0, 1.0);
  map->SetRenderBackend(GetParam().c_str());
  map->SetWidth(800);
  map->SetHeight(700);
  map->Update();
  ASSERT_EQ(map->GetErrorCode(), 0u);
  EXPECT_EQ(map->GetDisplayOrder(), expected);
  vtkImageData* image = map->GetOutput();
  const Cells cells(map, n);
  for (int k = 0; k < n; ++k)
    for (int c = 0; c < n; ++c)
      EXPECT_TRUE(Near(Pixel(image, cells.X(c), cells.Y(k)),
        Expected(map->GetLookupTable(), m[expected[k]][expected[c]])))
        << "drawn at " << k << ", " << c;
  // White lines between groups {4} | {1, 3} | {0, 2}, none inside a group.
  auto isLine = [&](double x, double y)
  {
    const RGB p = Pixel(image, x, y);
    return p[0] > 235 && p[1] > 235 && p[2] > 235;
  };
  EXPECT_TRUE(isLine(cells.X0 + 1 * cells.Size, cells.Y(2)));
  EXPECT_TRUE(isLine(cells.X0 + 3 * cells.Size, cells.Y(2)));
  EXPECT_FALSE(isLine(cells.X0 + 2 * cells.Size, cells.Y(2)));
  EXPECT_FALSE(isLine(cells.X0 + 4 * cells.Size, cells.Y(2)));
  EXPECT_TRUE(isLine(cells.X(2), cells.Y1 - 1 * cells.Size));
  EXPECT_TRUE(isLine(cells.X(2), cells.Y1 - 3 * cells.Size));
  EXPECT_FALSE(isLine(cells.X(2), cells.Y1 - 2 * cells.Size));
  // The group ids beside the rows: ink right of the matrix at each block.
  for (double middle : { 0.5, 2.0, 4.0 }) // of the blocks, in cells from the top
  {
    const double y = cells.Y1 - middle * cells.Size;
    EXPECT_GT(
      Ink(image, cells.X0 + n * cells.Size + 2, cells.X0 + n * cells.Size + 30, y - 6, y + 6), 3)
      << "group id at " << middle;
  }
  WritePng(image, "heatmap-groups-" + GetParam() + ".png");
}

INSTANTIATE_TEST_SUITE_P(Backends,
  HeatMap,
  ::testing::ValuesIn(shapesim_testing::BuiltGLBackends()));

TEST(HeatMapLayout, ClassStripsShowEachShapesClass)
{
  const int n = 6;
  const Matrix m = MakeMatrix(n, [](int i, int j) { return 0.2 * (i + j); });
  vtkNew<vtkStringArray> classes;
  for (const char* c : { "b", "a", "b", "c", "a", "c" })
    classes->InsertNextValue(c);
  vtkNew<vtkShapeSimMatrixHeatMap> map;
  map->SetInputData(MakeTable(m));
  map->SetClassLabels(classes);
  map->SetWidth(800);
  map->SetHeight(700);
  map->Update();
  ASSERT_EQ(map->GetErrorCode(), 0u);
  vtkImageData* image = map->GetOutput();
  const Cells cells(map, n);
  double r[4];
  map->GetMatrixRectangle(r);
  // ColorBrewer Set1 in alphabetical order of the classes: a red, b blue, c green.
  const std::map<std::string, RGB> colour = {
    { "a", { 228, 26, 28 } }, { "b", { 55, 126, 184 } }, { "c", { 77, 175, 74 } }
  };
  for (int k = 0; k < n; ++k)
  {
    const RGB expected = colour.at(classes->GetValue(k));
    EXPECT_TRUE(Near(Pixel(image, r[0] - 9, cells.Y(k)), expected)) << "row strip " << k;
    EXPECT_TRUE(Near(Pixel(image, cells.X(k), r[2] - 9), expected)) << "column strip " << k;
  }
  WritePng(image, "heatmap-classes.png");
}

TEST(HeatMapLayout, NamesAreDrawnForSmallMatricesOnly)
{
  for (int n : { 10, 80, 100 })
  {
    const Matrix m = MakeMatrix(n, [](int i, int j) { return 1.0 + ((i * 7 + j * 3) % 11); });
    vtkNew<vtkStringArray> names;
    for (int i = 0; i < n; ++i)
      names->InsertNextValue("/data/set/subject_" + std::to_string(i / 12) + "/shape_" +
                             std::to_string(i) +
                             (n == 80 ? "_with_a_rather_long_name.ply" : ".ply"));
    vtkNew<vtkShapeSimMatrixHeatMap> map;
    map->SetInputData(MakeTable(m));
    map->SetNames(names);
    vtkNew<vtkIntArray> groups; // many small groups: ids must not pile up
    for (int i = 0; i < n; ++i)
      groups->InsertNextValue((i * 7) % 37);
    if (n == 100)
      map->SetGroups(groups);
    map->Update();
    ASSERT_EQ(map->GetErrorCode(), 0u);
    if (n == 100)
    {
      const std::vector<int>& order = map->GetDisplayOrder();
      ASSERT_EQ(order.size(), size_t(n));
      for (int k = 1; k < n; ++k)
        EXPECT_TRUE(
          groups->GetValue(order[k - 1]) < groups->GetValue(order[k]) ||
          (groups->GetValue(order[k - 1]) == groups->GetValue(order[k]) && order[k - 1] < order[k]))
          << k;
    }
    double r[4];
    map->GetMatrixRectangle(r);
    // The top fifth of the rows, left of the matrix (clear of the axis title).
    const long long ink =
      Ink(map->GetOutput(), r[0] - 45, r[0] - 4, r[3] - 0.2 * (r[3] - r[2]), r[3]);
    if (n <= 80)
    {
      EXPECT_GT(ink, 50) << "names of " << n << " shapes";
    }
    else
    {
      EXPECT_EQ(ink, 0) << "names of " << n << " shapes";
    }
    WritePng(map->GetOutput(), "heatmap-names-" + std::to_string(n) + ".png");
  }
}

TEST(HeatMapLayout, NaNCellsAreGrey)
{
  Matrix m = MakeMatrix(4, [](int i, int j) { return 0.3 * (i + 1) + 0.1 * j; });
  m[1][2] = std::nan("");
  vtkNew<vtkShapeSimMatrixHeatMap> map;
  map->SetInputData(MakeTable(m));
  map->SetWidth(700);
  map->SetHeight(600);
  map->Update();
  ASSERT_EQ(map->GetErrorCode(), 0u);
  const Cells cells(map, 4);
  EXPECT_TRUE(Near(Pixel(map->GetOutput(), cells.X(2), cells.Y(1)), { 184, 184, 184 }));
  WritePng(map->GetOutput(), "heatmap-nan.png");
}

TEST(HeatMapLayout, OneShape)
{
  vtkNew<vtkShapeSimMatrixHeatMap> map;
  map->SetInputData(MakeTable({ { 0.0 } }));
  map->SetWidth(400);
  map->SetHeight(300);
  map->Update();
  ASSERT_EQ(map->GetErrorCode(), 0u);
  double range[2];
  map->GetAppliedColourRange(range);
  EXPECT_EQ(range[0], 0.0);
  EXPECT_EQ(range[1], 1.0); // nothing to spread
  const Cells cells(map, 1);
  EXPECT_GT(cells.Size, 100.0);
  EXPECT_TRUE(Near(Pixel(map->GetOutput(), cells.X(0), cells.Y(0)), ViridisLow));
}

// The kind of picture `shapesim matrix` draws: the shared bones' 45 names and
// classes, grouped by class, scores made up (low within a class).
TEST(HeatMapLayout, FortyFiveBonesAreReadable)
{
  std::ifstream labels(std::string(SHAPESIM_SHARED_DATA) + "/bones/labels.csv");
  if (!labels)
  {
    GTEST_SKIP() << "no shared bones";
  }
  std::vector<std::string> files, kinds;
  std::string line;
  std::getline(labels, line);
  while (std::getline(labels, line))
  {
    std::vector<std::string> fields;
    std::stringstream stream(line);
    std::string field;
    while (std::getline(stream, field, ','))
      fields.push_back(field);
    ASSERT_EQ(fields.size(), 4u) << line;
    files.push_back(std::string(SHAPESIM_SHARED_DATA) + "/bones/" + fields[0]);
    kinds.push_back(fields[3]);
  }
  const int n = int(files.size());
  ASSERT_GE(n, 40);
  std::map<std::string, int> groupOf;
  for (const auto& kind : kinds)
    groupOf.emplace(kind, int(groupOf.size()) + 1);
  vtkNew<vtkStringArray> names, classes;
  vtkNew<vtkIntArray> groups;
  for (int i = 0; i < n; ++i)
  {
    names->InsertNextValue(files[i]);
    classes->InsertNextValue(kinds[i]);
    groups->InsertNextValue(groupOf[kinds[i]]);
  }
  const Matrix m = MakeMatrix(n,
    [&](int i, int j)
    {
      const double noise = ((i * 37 + j * 11) % 17) / 17.0;
      return kinds[i] == kinds[j] ? 0.3 + 0.6 * noise : 1.2 + 2.5 * noise;
    });
  vtkNew<vtkShapeSimMatrixHeatMap> map;
  map->SetInputData(MakeTable(m));
  map->SetNames(names);
  map->SetGroups(groups);
  map->SetClassLabels(classes);
  map->SetTitle("NVE, all pairs of the shared bones (grouped by class)");
  map->Update();
  ASSERT_EQ(map->GetErrorCode(), 0u);
  const Cells cells(map, n);
  // Readable: cells of at least 16 pixels, names beside every row.
  EXPECT_GE(cells.Size, 16.0);
  for (int k = 0; k < n; ++k)
    EXPECT_GT(
      Ink(map->GetOutput(), cells.X0 - 60, cells.X0 - 18, cells.Y(k) - 5, cells.Y(k) + 5), 5)
      << "row " << k;
  WritePng(map->GetOutput(), "heatmap-bones.png");
}

TEST(HeatMapErrors, BadTablesAreRefused)
{
  struct Case
  {
    const char* What;
    std::function<void(vtkShapeSimMatrixHeatMap*)> Setup;
    const char* Message;
  };
  const Matrix three = MakeMatrix(3, [](int i, int j) { return i + j; });
  const std::vector<Case> cases = {
    { "empty table",
      [](vtkShapeSimMatrixHeatMap* map) { map->SetInputData(vtkNew<vtkTable>()); },
      "empty" },
    { "3 columns, 2 rows",
      [&](vtkShapeSimMatrixHeatMap* map)
      {
        Matrix m = three;
        m.pop_back();
        map->SetInputData(MakeTable(m));
      },
      "square" },
    { "text column",
      [&](vtkShapeSimMatrixHeatMap* map)
      {
        auto table = MakeTable(MakeMatrix(2, [](int, int) { return 1.0; }));
        vtkNew<vtkStringArray> text;
        text->SetName("name");
        text->InsertNextValue("a");
        text->InsertNextValue("b");
        table->AddColumn(text);
        table->InsertNextBlankRow();
        map->SetInputData(table);
      },
      "not a numeric column" },
    { "two names for three shapes",
      [&](vtkShapeSimMatrixHeatMap* map)
      {
        map->SetInputData(MakeTable(three));
        vtkNew<vtkStringArray> names;
        names->InsertNextValue("a");
        names->InsertNextValue("b");
        map->SetNames(names);
      },
      "names: 2 given for 3 shapes" },
    { "four groups for three shapes",
      [&](vtkShapeSimMatrixHeatMap* map)
      {
        map->SetInputData(MakeTable(three));
        vtkNew<vtkIntArray> groups;
        for (int g : { 1, 1, 2, 2 })
          groups->InsertNextValue(g);
        map->SetGroups(groups);
      },
      "group ids: 4 given for 3 shapes" },
    { "one class for three shapes",
      [&](vtkShapeSimMatrixHeatMap* map)
      {
        map->SetInputData(MakeTable(three));
        vtkNew<vtkStringArray> classes;
        classes->InsertNextValue("a");
        map->SetClassLabels(classes);
      },
      "class labels: 1 given for 3 shapes" },
  };
  for (const Case& c : cases)
  {
    vtkNew<vtkShapeSimMatrixHeatMap> map;
    vtkNew<vtkShapeSimErrorObserver> errors;
    errors->ObserveErrorsOf(map);
    c.Setup(map);
    map->Update();
    EXPECT_EQ(map->GetErrorCode(), vtkShapeSimErrorCode::BadInput) << c.What;
    EXPECT_NE(errors->GetFirstError().find(c.Message), std::string::npos)
      << c.What << ": " << errors->GetFirstError();
    EXPECT_EQ(map->GetOutput()->GetPointData()->GetScalars(), nullptr) << c.What;
  }
}
