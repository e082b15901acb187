// The contact sheet of a query and its results, drawn through both off-screen
// backends with no display: every tile shows its surface, zoomed to it and in
// the common orientation, with its caption fitted under it; the query's tile
// is framed and tinted; between the tiles is the sheet's background; one
// input works, 25 fit, and impossible requests are refused.
#include "ShapeSimTestGLBackends.h"
#include "vtkShapeSimContactSheet.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimShapeSource.h"

#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPLYReader.h"
#include "vtkPNGWriter.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkTransform.h"
#include "vtkTransformPolyDataFilter.h"
#include "vtkUnsignedCharArray.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

namespace
{
using RGB = std::array<int, 3>;
const RGB Sheet = { 217, 219, 224 };
const RGB White = { 255, 255, 255 };
const RGB QueryTint = { 235, 242, 255 };
const RGB QueryFrame = { 41, 97, 184 };

RGB Pixel(vtkImageData* image, int x, int y)
{
  int dims[3];
  image->GetDimensions(dims);
  auto* rgb = vtkUnsignedCharArray::SafeDownCast(image->GetPointData()->GetScalars());
  if (!rgb || x < 0 || y < 0 || x >= dims[0] || y >= dims[1])
  {
    return { -1000, -1000, -1000 };
  }
  const unsigned char* p = rgb->GetPointer(3 * (vtkIdType(y) * dims[0] + x));
  return { p[0], p[1], p[2] };
}

bool Near(const RGB& a, const RGB& b, int tolerance)
{
  return std::abs(a[0] - b[0]) <= tolerance && std::abs(a[1] - b[1]) <= tolerance &&
         std::abs(a[2] - b[2]) <= tolerance;
}

// Pixels of rectangle r (x0, x1, y0, y1) that are not `background`, and
// their bounding box.
struct Coverage
{
  long long Count = 0;
  long long Bluish = 0; // blue above red: the query's colour, not the results'
  int X0 = 1 << 30, X1 = -1, Y0 = 1 << 30, Y1 = -1;
  int Width() const { return X1 - X0 + 1; }
  int Height() const { return Y1 - Y0 + 1; }
};

Coverage Cover(vtkImageData* image, const double r[4], const RGB& background, int tolerance = 12)
{
  Coverage c;
  for (int y = int(std::ceil(r[2])); y < int(r[3]); ++y)
    for (int x = int(std::ceil(r[0])); x < int(r[1]); ++x)
    {
      const RGB p = Pixel(image, x, y);
      if (!Near(p, background, tolerance))
      {
        ++c.Count;
        c.Bluish += p[2] > p[0];
        c.X0 = std::min(c.X0, x);
        c.X1 = std::max(c.X1, x);
        c.Y0 = std::min(c.Y0, y);
        c.Y1 = std::max(c.Y1, y);
      }
    }
  return c;
}

void WritePng(vtkImageData* image, const std::string& name)
{
  vtkNew<vtkPNGWriter> writer;
  writer->SetInputData(image);
  writer->SetFileName((std::string(SHAPESIM_TEST_OUTPUT) + "/" + name).c_str());
  writer->Write();
}

vtkSmartPointer<vtkPolyData> Shape(int kind, double scale, double dx)
{
  vtkNew<vtkShapeSimShapeSource> source;
  source->SetShape(kind);
  source->SetResolution(48);
  vtkNew<vtkTransform> transform;
  transform->Translate(dx, -3.0 * dx, 0.5 * dx);
  transform->Scale(scale, scale, scale);
  vtkNew<vtkTransformPolyDataFilter> moved;
  moved->SetInputConnection(source->GetOutputPort());
  moved->SetTransform(transform);
  moved->Update();
  return moved->GetOutput();
}

vtkSmartPointer<vtkPolyData> Box(double x, double y, double z)
{
  vtkNew<vtkShapeSimShapeSource> source;
  source->SetShape(vtkShapeSimShapeSource::Box);
  source->SetSize(x, y, z);
  source->Update();
  return source->GetOutput();
}

// Checks every tile of `sheet`: the surface fills its area without touching
// its border, the caption band has text, and the sheet shows between tiles.
void ExpectTiles(vtkShapeSimContactSheet* sheet, int count)
{
  vtkImageData* image = sheet->GetOutput();
  ASSERT_GE(sheet->GetNumberOfColumns() * sheet->GetNumberOfRows(), count);
  ASSERT_LT((sheet->GetNumberOfRows() - 1) * sheet->GetNumberOfColumns(), count);
  for (int i = 0; i < count; ++i)
  {
    double tile[4], area[4];
    ASSERT_TRUE(sheet->GetTileRectangle(i, tile));
    ASSERT_TRUE(sheet->GetSurfaceRectangle(i, area));
    const RGB background = i == 0 ? QueryTint : White;
    const Coverage surface = Cover(image, area, background);
    const double w = area[1] - area[0], h = area[3] - area[2];
    EXPECT_GT(surface.Count, 0.03 * w * h) << "tile " << i;
    // Zoomed to its own extent: spans most of the area one way, clear of the edges.
    EXPECT_GT(std::max(surface.Width() / w, surface.Height() / h), 0.8) << "tile " << i;
    EXPECT_GT(surface.X0, area[0] + 1) << "tile " << i;
    EXPECT_LT(surface.X1, area[1] - 2) << "tile " << i;
    EXPECT_GT(surface.Y0, area[2] + 1) << "tile " << i;
    EXPECT_LT(surface.Y1, area[3] - 2) << "tile " << i;
    // The query's surface is drawn blue, the results' ivory.
    if (i == 0)
      EXPECT_GT(surface.Bluish, 0.9 * surface.Count);
    else
      EXPECT_LT(surface.Bluish, 0.1 * surface.Count) << "tile " << i;
    // Caption text under the surface, inside the tile.
    const double band[4] = { tile[0] + 4, tile[1] - 4, tile[2] + 4, area[2] };
    EXPECT_GT(Cover(image, band, background, 60).Count, 40) << "caption " << i;
    // The sheet's background right of and below the tile.
    const int midY = int((tile[2] + tile[3]) / 2), midX = int((tile[0] + tile[1]) / 2);
    EXPECT_TRUE(Near(Pixel(image, int(tile[1]) + 3, midY), Sheet, 3)) << "tile " << i;
    EXPECT_TRUE(Near(Pixel(image, midX, int(tile[2]) - 4), Sheet, 3)) << "tile " << i;
  }
  double query[4];
  sheet->GetTileRectangle(0, query);
  EXPECT_TRUE(Near(Pixel(image, int(query[0]) + 1, int((query[2] + query[3]) / 2)), QueryFrame, 8))
    << "query frame";
}
}

class ContactSheet : public ::testing::TestWithParam<std::string>
{
};

TEST_P(ContactSheet, QueryAndTenResults)
{
  ASSERT_EQ(std::getenv("DISPLAY") ? std::string(std::getenv("DISPLAY")) : "", "");
  vtkNew<vtkShapeSimContactSheet> sheet;
  sheet->SetRenderBackend(GetParam().c_str());
  sheet->SetWidth(1300);
  sheet->SetHeight(900);
  sheet->SetTitle("Search results");
  const int kinds[] = { vtkShapeSimShapeSource::Banana,
    vtkShapeSimShapeSource::Apple,
    vtkShapeSimShapeSource::Box,
    vtkShapeSimShapeSource::Sphere,
    vtkShapeSimShapeSource::Ellipsoid,
    vtkShapeSimShapeSource::Torus,
    vtkShapeSimShapeSource::Capsule };
  const int count = 11;
  for (int i = 0; i < count; ++i)
  {
    // Sizes over four orders of magnitude and far-apart positions: each tile
    // is zoomed to its own surface.
    sheet->AddInputData(Shape(kinds[i % 7], std::pow(10.0, (i % 5) - 2.0), 50.0 * i));
    const std::string name = std::string(vtkShapeSimShapeSource::GetShapeName(kinds[i % 7])) + "_" +
                             std::to_string(i) + ".ply";
    sheet->SetCaption(i,
      (i == 0 ? vtkShapeSimContactSheet::QueryCaption(name)
              : vtkShapeSimContactSheet::ResultCaption(i, name, 0.37 * i))
        .c_str());
  }
  sheet->Update();
  ASSERT_EQ(sheet->GetErrorCode(), 0u);
  int dims[3];
  sheet->GetOutput()->GetDimensions(dims);
  EXPECT_EQ(dims[0], 1300);
  EXPECT_EQ(dims[1], 900);
  EXPECT_EQ(sheet->GetNumberOfColumns(), 4);
  ExpectTiles(sheet, count);
  WritePng(sheet->GetOutput(), "contact-sheet-" + GetParam() + ".png");
}

TEST_P(ContactSheet, QueryOnly)
{
  vtkNew<vtkShapeSimContactSheet> sheet;
  sheet->SetRenderBackend(GetParam().c_str());
  sheet->SetWidth(500);
  sheet->SetHeight(400);
  sheet->AddInputData(Shape(vtkShapeSimShapeSource::Banana, 1.0, 0.0));
  sheet->SetCaption(0, vtkShapeSimContactSheet::QueryCaption("banana.ply").c_str());
  sheet->Update();
  ASSERT_EQ(sheet->GetErrorCode(), 0u);
  EXPECT_EQ(sheet->GetNumberOfColumns(), 1);
  EXPECT_EQ(sheet->GetNumberOfRows(), 1);
  ExpectTiles(sheet, 1);
  WritePng(sheet->GetOutput(), "contact-sheet-query-" + GetParam() + ".png");
}

INSTANTIATE_TEST_SUITE_P(Backends,
  ContactSheet,
  ::testing::ValuesIn(shapesim_testing::BuiltGLBackends()));

TEST(ContactSheetLayout, TwentyFiveTiles)
{
  vtkNew<vtkShapeSimContactSheet> sheet;
  for (int i = 0; i < 25; ++i)
  {
    sheet->AddInputData(Shape(i % 7, 1.0 + 0.1 * i, 0.0));
    sheet->SetCaption(i,
      vtkShapeSimContactSheet::ResultCaption(i, "shape_" + std::to_string(i) + ".ply", 1.5 + i)
        .c_str());
  }
  sheet->Update();
  ASSERT_EQ(sheet->GetErrorCode(), 0u);
  ExpectTiles(sheet, 25);
  WritePng(sheet->GetOutput(), "contact-sheet-25.png");
}

TEST(ContactSheetLayout, EveryTileLooksAlongTheSameDirection)
{
  // Looking down -y with z up: a box long in z stands, long in x lies, long
  // in y (towards the camera) shows its square end.
  vtkNew<vtkShapeSimContactSheet> sheet;
  sheet->SetWidth(900);
  sheet->SetHeight(400);
  sheet->AddInputData(Box(1, 1, 4));
  sheet->AddInputData(Box(4, 1, 1));
  sheet->AddInputData(Box(1, 4, 1));
  sheet->Update();
  ASSERT_EQ(sheet->GetErrorCode(), 0u);
  EXPECT_EQ(sheet->GetNumberOfColumns(), 3);
  const double expected[3] = { 0.25, 4.0, 1.0 }; // width / height
  for (int i = 0; i < 3; ++i)
  {
    double area[4];
    sheet->GetSurfaceRectangle(i, area);
    const Coverage c = Cover(sheet->GetOutput(), area, i == 0 ? QueryTint : White);
    EXPECT_NEAR(double(c.Width()) / c.Height(), expected[i], 0.15 * expected[i]) << "box " << i;
  }
  // Another direction: along x with y up, the first box lies and the second
  // shows its end.
  sheet->SetViewDirection(1, 0, 0);
  sheet->SetViewUp(0, 1, 0);
  sheet->Update();
  const double along[3] = { 4.0, 1.0, 0.25 };
  for (int i = 0; i < 3; ++i)
  {
    double area[4];
    sheet->GetSurfaceRectangle(i, area);
    const Coverage c = Cover(sheet->GetOutput(), area, i == 0 ? QueryTint : White);
    EXPECT_NEAR(double(c.Width()) / c.Height(), along[i], 0.15 * along[i]) << "box " << i;
  }
  WritePng(sheet->GetOutput(), "contact-sheet-boxes.png");
}

TEST(ContactSheetLayout, LongCaptionsAreFittedAndEmptySurfacesNamed)
{
  vtkNew<vtkShapeSimContactSheet> sheet;
  sheet->SetWidth(800);
  sheet->SetHeight(360);
  sheet->AddInputData(Shape(vtkShapeSimShapeSource::Apple, 1.0, 0.0));
  sheet->AddInputData(vtkNew<vtkPolyData>());
  sheet->AddInputData(Shape(vtkShapeSimShapeSource::Torus, 1.0, 0.0));
  std::string path = "/a";
  while (path.size() < 200)
    path += "/very_long_directory_name";
  sheet->SetCaption(0, vtkShapeSimContactSheet::QueryCaption(path + "/apple.ply").c_str());
  sheet->SetCaption(1, vtkShapeSimContactSheet::ResultCaption(1, "empty.ply", 0.5).c_str());
  sheet->SetCaption(
    2, vtkShapeSimContactSheet::ResultCaption(2, path + "/torus.ply", 2.25).c_str());
  sheet->Update();
  ASSERT_EQ(sheet->GetErrorCode(), 0u);
  vtkImageData* image = sheet->GetOutput();
  for (int i : { 0, 2 })
  {
    double tile[4], area[4];
    sheet->GetTileRectangle(i, tile);
    sheet->GetSurfaceRectangle(i, area);
    // Inside the query's frame; a caption cut off at the tile's edge would
    // reach the band's edge.
    const double band[4] = { tile[0] + 5, tile[1] - 5, tile[2] + 5, area[2] };
    const Coverage text = Cover(image, band, i == 0 ? QueryTint : White, 60);
    EXPECT_GT(text.Width(), 0.6 * (tile[1] - tile[0])) << "caption " << i;
    EXPECT_GT(text.X0, band[0] + 2) << "caption " << i;
    EXPECT_LT(text.X1, band[1] - 3) << "caption " << i;
  }
  double area[4];
  sheet->GetSurfaceRectangle(1, area);
  EXPECT_GT(Cover(image, area, White, 60).Count, 50) << "(empty surface) note";
  WritePng(image, "contact-sheet-captions.png");
}

TEST(ContactSheetErrors, NothingOrTooMuchIsRefused)
{
  {
    vtkNew<vtkShapeSimContactSheet> sheet;
    vtkNew<vtkShapeSimErrorObserver> errors;
    errors->ObserveErrorsOf(sheet);
    sheet->Update();
    EXPECT_EQ(sheet->GetErrorCode(), vtkShapeSimErrorCode::BadInput);
    EXPECT_NE(errors->GetFirstError().find("no surfaces"), std::string::npos)
      << errors->GetFirstError();
    EXPECT_EQ(sheet->GetOutput()->GetPointData()->GetScalars(), nullptr);
  }
  {
    vtkNew<vtkShapeSimContactSheet> sheet;
    vtkNew<vtkShapeSimErrorObserver> errors;
    errors->ObserveErrorsOf(sheet);
    auto box = Box(1, 1, 1);
    for (int i = 0; i < 25; ++i)
      sheet->AddInputData(box);
    sheet->SetWidth(200);
    sheet->SetHeight(150);
    sheet->Update();
    EXPECT_EQ(sheet->GetErrorCode(), vtkShapeSimErrorCode::BadInput);
    EXPECT_NE(
      errors->GetFirstError().find("25 surfaces do not fit a 200 x 150 picture"), std::string::npos)
      << errors->GetFirstError();
    EXPECT_EQ(sheet->GetOutput()->GetPointData()->GetScalars(), nullptr);
  }
}

// The kind of picture `shapesim search --out` draws, on real scans: a femur
// and the other femurs and tibias of the shared bones (in their scanners'
// frames, so not aligned; captions name the files).
TEST(ContactSheetLayout, SharedBones)
{
  const std::string root = std::string(SHAPESIM_SHARED_DATA) + "/bones/";
  if (!std::ifstream(root + "labels.csv"))
  {
    GTEST_SKIP() << "no shared bones";
  }
  const char* files[] = { "JIA_MRI/femur_l.ply",
    "JIA_MRI/femur_r.ply",
    "MC22/femur_l.ply",
    "MC22/femur_r.ply",
    "TLEM2_MRI/femur_l.ply",
    "TLEM2_MRI/femur_r.ply",
    "LHDL_CT/femur_r.ply",
    "JIA_MRI/tibia_l.ply",
    "MC22/tibia_l.ply",
    "TLEM2_MRI/tibia_l.ply",
    "JIA_MRI/patella_l.ply" };
  vtkNew<vtkShapeSimContactSheet> sheet;
  int i = 0;
  for (const char* file : files)
  {
    vtkNew<vtkPLYReader> reader;
    reader->SetFileName((root + file).c_str());
    reader->Update();
    ASSERT_GT(reader->GetOutput()->GetNumberOfPolys(), 0) << file;
    auto surface = vtkSmartPointer<vtkPolyData>::New();
    surface->ShallowCopy(reader->GetOutput());
    sheet->AddInputData(surface);
    sheet->SetCaption(i,
      (i == 0 ? vtkShapeSimContactSheet::QueryCaption(file)
              : std::to_string(i) + ". " + file + "\n(layout only: not ranked)")
        .c_str());
    ++i;
  }
  sheet->Update();
  ASSERT_EQ(sheet->GetErrorCode(), 0u);
  ExpectTiles(sheet, i);
  WritePng(sheet->GetOutput(), "contact-sheet-bones.png");
}
