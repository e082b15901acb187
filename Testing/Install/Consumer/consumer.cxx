// Uses installed ShapeSim modules from an outside project: a generated
// sphere, its exact and its z-buffer signed distance field (the renderer from
// ShapeSim::DistanceFieldOpenGL), and a depth rendering through an off-screen
// window of each backend this ShapeSim was built with.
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

  // The paper's z-buffer method agrees at the centre to about a voxel.
  field->SetBackendToZBuffer();
  field->Update();
  if (field->GetErrorCode() != 0)
  {
    std::cerr << "the zbuffer field failed (error code " << field->GetErrorCode() << ")"
              << std::endl;
    return 1;
  }
  const double zbufferCentre =
    field->GetOutput()->GetPointData()->GetArray("SignedDistance")->GetTuple1(centre);
  if (std::abs(zbufferCentre + 1.0) > 0.1)
  {
    std::cerr << "zbuffer signed distance at the centre: " << zbufferCentre << std::endl;
    return 1;
  }

  int rendered = 0;
  for (const char* backend : { "osmesa", "egl" })
  {
    if (!vtkShapeSimRenderWindowFactory::IsBackendBuilt(backend))
    {
      continue; // OSMesa is optional (SHAPESIM_ENABLE_OSMESA)
    }
    ++rendered;
    // A failure is a VTK error of the factory (printed by VTK's output window).
    vtkNew<vtkShapeSimRenderWindowFactory> factory;
    auto window = factory->CreateRenderWindow(backend);
    if (!window)
    {
      std::cerr << backend << ": no render window" << std::endl;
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
  std::cout << "ShapeSim found, linked, computed exact and zbuffer fields (" << zbufferCentre
            << " at the centre) and rendered with " << rendered << " backend(s)" << std::endl;
  return 0;
}
