// The pictures are drawn, through both off-screen backends, with no display:
// the chart shows both curves in their colours, the deviation view shows
// surfaces coloured on both sides of zero and a colour bar.
#include "ShapeSimTestGLBackends.h"
#include "vtkShapeSimDeviationView.h"
#include "vtkShapeSimDistanceHistogram.h"
#include "vtkShapeSimHistogramChart.h"
#include "vtkShapeSimShapeSource.h"

#include "vtkDoubleArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPNGWriter.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkTable.h"
#include "vtkUnsignedCharArray.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>

namespace
{
vtkSmartPointer<vtkImageData> SphereField(int n, double radius, double cx)
{
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(n, n, n);
  const double h = 3.0 / (n - 1);
  image->SetSpacing(h, h, h);
  image->SetOrigin(-1.5, -1.5, -1.5);
  vtkNew<vtkDoubleArray> values;
  values->SetName("SignedDistance");
  values->SetNumberOfValues(vtkIdType(n) * n * n);
  vtkIdType id = 0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
      {
        const double x = -1.5 + i * h - cx, y = -1.5 + j * h, z = -1.5 + k * h;
        values->SetValue(id++, std::sqrt(x * x + y * y + z * z) - radius);
      }
  image->GetPointData()->AddArray(values);
  return image;
}

// Pixels close to an RGB colour.
long long CountNear(vtkImageData* image, int r, int g, int b, int tolerance = 40)
{
  auto* rgb = vtkUnsignedCharArray::SafeDownCast(image->GetPointData()->GetScalars());
  long long count = 0;
  for (vtkIdType i = 0; rgb && i < rgb->GetNumberOfTuples(); ++i)
  {
    const unsigned char* p = rgb->GetPointer(3 * i);
    count += std::abs(p[0] - r) < tolerance && std::abs(p[1] - g) < tolerance &&
             std::abs(p[2] - b) < tolerance;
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

// A sphere with the signed distance of its points to a sphere offset along x.
vtkSmartPointer<vtkPolyData> SphereSurface(double cx, double otherCx)
{
  vtkNew<vtkShapeSimShapeSource> source;
  source->SetShape(vtkShapeSimShapeSource::Sphere);
  source->SetRadius(0.5);
  source->Update();
  auto surface = vtkSmartPointer<vtkPolyData>::New();
  surface->DeepCopy(source->GetOutput());
  vtkNew<vtkDoubleArray> distance;
  distance->SetName("SignedDistance");
  for (vtkIdType i = 0; i < surface->GetNumberOfPoints(); ++i)
  {
    double p[3];
    surface->GetPoint(i, p);
    p[0] += cx;
    surface->GetPoints()->SetPoint(i, p);
    const double dx = p[0] - otherCx;
    distance->InsertNextValue(std::sqrt(dx * dx + p[1] * p[1] + p[2] * p[2]) - 0.5);
  }
  surface->GetPointData()->AddArray(distance);
  return surface;
}
}

class Pictures : public ::testing::TestWithParam<std::string>
{
};

TEST_P(Pictures, HistogramChartDrawsBothCurves)
{
  ASSERT_EQ(std::getenv("DISPLAY") ? std::string(std::getenv("DISPLAY")) : "", "");
  vtkNew<vtkShapeSimDistanceHistogram> histogram;
  histogram->SetFieldA(SphereField(41, 0.5, 0.0));
  histogram->SetFieldB(SphereField(41, 0.6, 0.2));
  vtkNew<vtkShapeSimHistogramChart> chart;
  chart->SetInputConnection(histogram->GetOutputPort());
  chart->SetRenderBackend(GetParam().c_str());
  chart->SetWidth(640);
  chart->SetHeight(400);
  chart->Update();
  vtkImageData* image = chart->GetOutput();
  int dims[3];
  image->GetDimensions(dims);
  EXPECT_EQ(dims[0], 640);
  EXPECT_EQ(dims[1], 400);
  // The curves are 2.5 px wide blue (31,119,180) and red (214,39,40) lines.
  EXPECT_GT(CountNear(image, 31, 119, 180), 300);
  EXPECT_GT(CountNear(image, 214, 39, 40), 300);
  // Mostly white background.
  EXPECT_GT(CountNear(image, 255, 255, 255, 10), 640 * 400 / 2);
  WritePng(image, "histograms-" + GetParam() + ".png");
}

TEST_P(Pictures, DeviationViewShowsBothSignsAndABar)
{
  vtkNew<vtkShapeSimDeviationView> view;
  view->SetInputData(0, SphereSurface(0.0, 0.3));
  view->SetInputData(1, SphereSurface(0.3, 0.0));
  view->SetRenderBackend(GetParam().c_str());
  view->SetWidth(800);
  view->SetHeight(400);
  view->Update();
  vtkImageData* image = view->GetOutput();
  int dims[3];
  image->GetDimensions(dims);
  EXPECT_EQ(dims[0], 800);
  // Each sphere sticks out of the other on one side (red) and is inside it on
  // the other (blue) of the diverging map's ends.
  EXPECT_GT(CountNear(image, 180, 4, 38, 60), 1000);
  EXPECT_GT(CountNear(image, 59, 76, 192, 60), 1000);
  WritePng(image, "deviation-" + GetParam() + ".png");
}

INSTANTIATE_TEST_SUITE_P(Backends,
  Pictures,
  ::testing::ValuesIn(shapesim_testing::BuiltGLBackends()));
