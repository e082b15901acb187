#include "vtkShapeSimOpenGLSliceDepthRenderer.h"

#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimRenderWindowFactory.h"

#include "vtkActor.h"
#include "vtkCamera.h"
#include "vtkCellArray.h"
#include "vtkFloatArray.h"
#include "vtkIdTypeArray.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkPolyDataMapper.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSmartPointer.h"

#include <algorithm>
#include <vector>

vtkStandardNewMacro(vtkShapeSimOpenGLSliceDepthRenderer);

namespace
{
struct Tile
{
  vtkNew<vtkRenderer> Renderer;
  vtkNew<vtkActor> Actor;
  vtkNew<vtkPolyDataMapper> Mapper;
  vtkNew<vtkPolyData> Data;
};
}

struct vtkShapeSimOpenGLSliceDepthRenderer::Internals
{
  vtkSmartPointer<vtkRenderWindow> Window;
  std::vector<Tile> Tiles;
  int Width = 0;
  int Height = 0;
};

vtkShapeSimOpenGLSliceDepthRenderer::vtkShapeSimOpenGLSliceDepthRenderer()
  : Internal(new Internals)
{
}

vtkShapeSimOpenGLSliceDepthRenderer::~vtkShapeSimOpenGLSliceDepthRenderer()
{
  this->Finish();
}

bool vtkShapeSimOpenGLSliceDepthRenderer::Start(int tiles,
  int columns,
  int tileWidth,
  int tileHeight,
  double parallelScale,
  double nearPlane,
  double farPlane)
{
  this->Finish();
  this->ErrorCode = 0;
  this->BackendUsed.clear();
  if (tiles < 1 || columns < 1 || tileWidth < 1 || tileHeight < 1)
  {
    this->ErrorCode = vtkShapeSimErrorCode::InternalFailure;
    vtkErrorMacro("slice depth renderer: empty tile layout");
    return false;
  }
  auto& in = *this->Internal;
  vtkNew<vtkShapeSimRenderWindowFactory> factory;
  vtkNew<vtkShapeSimErrorObserver> factoryErrors;
  factoryErrors->ObserveErrorsOf(factory);
  in.Window = factory->CreateRenderWindow(this->RenderBackend);
  if (!in.Window)
  {
    this->ErrorCode = vtkShapeSimErrorCode::NoGraphicsContext;
    vtkErrorMacro("no OpenGL context for the zbuffer backend: " << factoryErrors->GetFirstError());
    return false;
  }
  this->BackendUsed = vtkShapeSimRenderWindowFactory::GetBackendOf(in.Window);
  columns = std::min(columns, tiles);
  const int rows = (tiles + columns - 1) / columns;
  in.Width = columns * tileWidth;
  in.Height = rows * tileHeight;
  in.Window->SetSize(in.Width, in.Height);
  // Depth must be the rasterised one, not a multisample resolve.
  in.Window->SetMultiSamples(0);

  in.Tiles = std::vector<Tile>(static_cast<size_t>(tiles));
  for (size_t t = 0; t < in.Tiles.size(); ++t)
  {
    Tile& tile = in.Tiles[t];
    const int column = static_cast<int>(t) % columns, row = static_cast<int>(t) / columns;
    tile.Renderer->SetViewport(static_cast<double>(column * tileWidth) / in.Width,
      static_cast<double>(row * tileHeight) / in.Height,
      static_cast<double>((column + 1) * tileWidth) / in.Width,
      static_cast<double>((row + 1) * tileHeight) / in.Height);
    tile.Renderer->SetBackground(0, 0, 0);
    tile.Mapper->SetInputData(tile.Data);
    tile.Mapper->ScalarVisibilityOff();
    tile.Actor->SetMapper(tile.Mapper);
    tile.Actor->SetVisibility(false);
    tile.Renderer->AddActor(tile.Actor);
    vtkCamera* camera = tile.Renderer->GetActiveCamera();
    camera->ParallelProjectionOn();
    camera->SetPosition(0.0, 0.0, 1.0);
    camera->SetFocalPoint(0.0, 0.0, 0.0);
    camera->SetViewUp(0.0, 1.0, 0.0);
    camera->SetParallelScale(parallelScale);
    camera->SetClippingRange(nearPlane, farPlane);
    in.Window->AddRenderer(tile.Renderer);
  }
  return true;
}

void vtkShapeSimOpenGLSliceDepthRenderer::SetTileTriangles(int tile,
  vtkIdType numberOfPoints,
  const float* coordinates)
{
  auto& in = *this->Internal;
  if (tile < 0 || static_cast<size_t>(tile) >= in.Tiles.size())
  {
    vtkErrorMacro("tile " << tile << " outside the " << in.Tiles.size() << " tiles of Start()");
    return;
  }
  Tile& target = in.Tiles[static_cast<size_t>(tile)];
  const vtkIdType n = coordinates ? std::max<vtkIdType>(0, numberOfPoints) : 0;
  vtkNew<vtkFloatArray> corners;
  corners->SetNumberOfComponents(3);
  corners->SetNumberOfTuples(n);
  std::copy_n(coordinates, 3 * n, corners->GetPointer(0));
  vtkNew<vtkPoints> points;
  points->SetData(corners);
  vtkNew<vtkIdTypeArray> connectivity;
  connectivity->SetNumberOfTuples(n);
  for (vtkIdType i = 0; i < n; ++i)
  {
    connectivity->SetValue(i, i);
  }
  vtkNew<vtkCellArray> triangles;
  triangles->SetData(3, connectivity);
  target.Data->SetPoints(points);
  target.Data->SetPolys(triangles);
  target.Data->Modified();
  target.Actor->SetVisibility(n > 0);
}

bool vtkShapeSimOpenGLSliceDepthRenderer::RenderDepth(float* depth)
{
  auto& in = *this->Internal;
  if (!in.Window || !depth)
  {
    this->ErrorCode = vtkShapeSimErrorCode::InternalFailure;
    vtkErrorMacro("slice depth renderer: RenderDepth before Start");
    return false;
  }
  in.Window->Render();
  in.Window->GetZbufferData(0, 0, in.Width - 1, in.Height - 1, depth);
  return true;
}

void vtkShapeSimOpenGLSliceDepthRenderer::Finish()
{
  auto& in = *this->Internal;
  if (!in.Window)
  {
    return;
  }
  for (Tile& tile : in.Tiles)
  {
    in.Window->RemoveRenderer(tile.Renderer);
  }
  in.Window->Finalize();
  in.Tiles.clear();
  in.Window = nullptr;
  in.Width = in.Height = 0;
}

void vtkShapeSimOpenGLSliceDepthRenderer::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Tiles: " << this->Internal->Tiles.size() << "\n";
  os << indent << "DepthBufferSize: " << this->Internal->Width << " x " << this->Internal->Height
     << "\n";
}
