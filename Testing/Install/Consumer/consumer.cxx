// Uses installed ShapeSim modules from an outside project: a generated
// sphere, its exact signed distance field, and a depth rendering through an
// off-screen window of each backend.
#include "vtkActor.h"
#include "vtkCamera.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPolyDataMapper.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkShapeSimRenderWindowFactory.h"
#include "vtkShapeSimShapeSource.h"
#include "vtkShapeSimSignedDistanceField.h"

#include <cmath>
#include <iostream>

int main()
{
  vtkNew<vtkShapeSimShapeSource> sphere;
  sphere->SetShape(vtkShapeSimShapeSource::Sphere);
  sphere->SetRadius(1.0);
  sphere->SetResolution(128);

  // The exact field at the centre of a unit sphere is -1 (to tessellation).
  vtkNew<vtkShapeSimSignedDistanceField> field;
  field->SetInputConnection(sphere->GetOutputPort());
  field->SetResolution(33);
  field->SymmetricAboutOriginOn();
  field->Update();
  vtkImageData* image = field->GetOutput();
  int dims[3];
  image->GetDimensions(dims);
  const vtkIdType centre = (dims[2] / 2 * dims[1] + dims[1] / 2) * dims[0] + dims[0] / 2;
  const double atCentre = image->GetPointData()->GetArray("SignedDistance")->GetTuple1(centre);
  if (std::abs(atCentre + 1.0) > 1e-3)
  {
    std::cerr << "signed distance at the centre: " << atCentre << std::endl;
    return 1;
  }

  for (const char* backend : { "osmesa", "egl" })
  {
    std::string error;
    auto window = vtkShapeSimRenderWindowFactory::CreateRenderWindow(backend, error);
    if (!window)
    {
      std::cerr << backend << ": " << error << std::endl;
      return 1;
    }
    window->SetSize(64, 64);
    vtkNew<vtkRenderer> renderer;
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputConnection(sphere->GetOutputPort());
    vtkNew<vtkActor> actor;
    actor->SetMapper(mapper);
    renderer->AddActor(actor);
    window->AddRenderer(renderer);
    vtkCamera* camera = renderer->GetActiveCamera();
    camera->ParallelProjectionOn();
    camera->SetParallelScale(1.5);
    camera->SetPosition(0, 0, 5);
    camera->SetFocalPoint(0, 0, 0);
    camera->SetClippingRange(3, 7);
    window->Render();
    vtkNew<vtkFloatArray> depth;
    window->GetZbufferData(0, 0, 63, 63, depth);
    // The middle pixel sees the sphere's front at distance 4 of [3, 7]: 0.25.
    const double middle = depth->GetValue(32 * 64 + 32);
    if (std::abs(middle - 0.25) > 0.01)
    {
      std::cerr << backend << ": depth at the middle " << middle << std::endl;
      return 1;
    }
  }
  std::cout << "ShapeSim found, linked, computed a field and rendered with both backends"
            << std::endl;
  return 0;
}
