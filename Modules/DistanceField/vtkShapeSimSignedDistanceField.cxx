#include "vtkShapeSimSignedDistanceField.h"

#include "vtkShapeSimDistanceGrid.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimExactDistance.h"
#include "vtkShapeSimWindingNumber.h"
#include "vtkShapeSimZBufferDistance.h"

#include "vtkCallbackCommand.h"
#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkCleanPolyData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkTriangleFilter.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

vtkStandardNewMacro(vtkShapeSimSignedDistanceField);

namespace
{
// Signed volume by the divergence theorem (for the default margin).
double SignedVolume(vtkPolyData* surface)
{
  double volume = 0.0;
  vtkPoints* points = surface->GetPoints();
  if (!points || !surface->GetPolys())
  {
    return 0.0;
  }
  auto cells = vtk::TakeSmartPointer(surface->GetPolys()->NewIterator());
  for (cells->GoToFirstCell(); !cells->IsDoneWithTraversal(); cells->GoToNextCell())
  {
    vtkIdType n;
    const vtkIdType* ids;
    cells->GetCurrentCell(n, ids);
    double a[3], b[3], c[3];
    points->GetPoint(ids[0], a);
    for (vtkIdType k = 1; k + 1 < n; ++k)
    {
      points->GetPoint(ids[k], b);
      points->GetPoint(ids[k + 1], c);
      volume += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
                  a[2] * (b[0] * c[1] - b[1] * c[0])) /
                6.0;
    }
  }
  return volume;
}

// Edges used by other than exactly two triangles (holes, non-manifold).
// Edges are grouped by their lower vertex (counting sort), so each group is a
// handful of entries: linear time, no hashing.
vtkIdType CountOpenEdges(vtkPolyData* triangles)
{
  const vtkIdType points = triangles->GetNumberOfPoints();
  std::vector<vtkIdType> first(points + 1, 0);
  auto forEachEdge = [&](auto&& visit)
  {
    auto cells = vtk::TakeSmartPointer(triangles->GetPolys()->NewIterator());
    for (cells->GoToFirstCell(); !cells->IsDoneWithTraversal(); cells->GoToNextCell())
    {
      vtkIdType n;
      const vtkIdType* ids;
      cells->GetCurrentCell(n, ids);
      for (vtkIdType k = 0; k < n; ++k)
      {
        const vtkIdType a = ids[k], b = ids[(k + 1) % n];
        visit(std::min(a, b), std::max(a, b));
      }
    }
  };
  forEachEdge([&](vtkIdType a, vtkIdType) { ++first[a + 1]; });
  for (vtkIdType i = 0; i < points; ++i)
  {
    first[i + 1] += first[i];
  }
  std::vector<vtkIdType> other(first[points]);
  std::vector<vtkIdType> next(first.begin(), first.end() - 1);
  forEachEdge([&](vtkIdType a, vtkIdType b) { other[next[a]++] = b; });
  vtkIdType open = 0;
  for (vtkIdType i = 0; i < points; ++i)
  {
    auto begin = other.begin() + first[i], end = other.begin() + first[i + 1];
    std::sort(begin, end);
    for (auto run = begin; run != end;)
    {
      const auto stop = std::upper_bound(run, end, *run);
      open += (stop - run) != 2;
      run = stop;
    }
  }
  return open;
}
}

vtkShapeSimSignedDistanceField::vtkShapeSimSignedDistanceField()
  : MaximumNumberOfPoints(vtkShapeSimDistanceGrid::DefaultMaximumNumberOfPoints())
{
  this->SetNumberOfInputPorts(2);
}

const char* vtkShapeSimSignedDistanceField::GetBackendName(int backend)
{
  return backend == ZBuffer ? "zbuffer" : "exact";
}

const char* vtkShapeSimSignedDistanceField::GetPropagationName(int propagation)
{
  return propagation == Euclidean ? "euclidean" : "d3d";
}

void vtkShapeSimSignedDistanceField::SetReferenceGridData(vtkImageData* grid)
{
  this->SetInputData(1, grid);
}

void vtkShapeSimSignedDistanceField::SetReferenceGridConnection(vtkAlgorithmOutput* output)
{
  this->SetInputConnection(1, output);
}

int vtkShapeSimSignedDistanceField::FillInputPortInformation(int port, vtkInformation* info)
{
  if (port == 0)
  {
    info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
  }
  else
  {
    info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
    info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
  }
  return 1;
}

int vtkShapeSimSignedDistanceField::RequestInformation(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  // Defects found here are reported by RequestData (error code + ErrorEvent on
  // this filter), not by failing the request, so callers see one message.
  this->GridError.clear();
  auto refuse = [&](const std::string& message)
  {
    this->GridError = message;
    const int empty[6] = { 0, -1, 0, -1, 0, -1 };
    const double unit[3] = { 1.0, 1.0, 1.0 }, zero[3] = { 0.0, 0.0, 0.0 };
    outInfo->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), empty, 6);
    outInfo->Set(vtkDataObject::SPACING(), unit, 3);
    outInfo->Set(vtkDataObject::ORIGIN(), zero, 3);
    return 1;
  };
  int extent[6];
  double spacing[3], origin[3];
  if (this->GetNumberOfInputConnections(1) > 0)
  {
    vtkInformation* gridInfo = inputVector[1]->GetInformationObject(0);
    gridInfo->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent);
    gridInfo->Get(vtkDataObject::SPACING(), spacing);
    gridInfo->Get(vtkDataObject::ORIGIN(), origin);
    if (!(spacing[0] > 0.0) || std::abs(spacing[1] - spacing[0]) > 1e-9 * spacing[0] ||
        std::abs(spacing[2] - spacing[0]) > 1e-9 * spacing[0])
    {
      return refuse("the reference grid must have cubic voxels (equal positive spacing)");
    }
    const double points = static_cast<double>(extent[1] - extent[0] + 1) *
                          (extent[3] - extent[2] + 1) * (extent[5] - extent[4] + 1);
    if (points > this->MaximumNumberOfPoints)
    {
      return refuse("the reference grid has more points than this machine's memory allows");
    }
  }
  else if (!this->ComputeSurfaceGrid(vtkPolyData::GetData(inputVector[0]), extent, spacing, origin)
              .empty())
  {
    // The grid follows the surface's bounds, known here only when the surface
    // already is (given data, or an upstream that has run): the upstream is
    // not updated from here. RequestData computes the grid from the surface
    // it gets, reports its defects and publishes it.
    return refuse(std::string());
  }
  outInfo->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent, 6);
  outInfo->Set(vtkDataObject::SPACING(), spacing, 3);
  outInfo->Set(vtkDataObject::ORIGIN(), origin, 3);
  vtkDataObject::SetPointDataActiveScalarInfo(outInfo, VTK_FLOAT, 1);
  return 1;
}

std::string vtkShapeSimSignedDistanceField::ComputeSurfaceGrid(vtkPolyData* surface,
  int extent[6],
  double spacing[3],
  double origin[3]) const
{
  if (!surface || surface->GetNumberOfPoints() == 0 || surface->GetNumberOfPolys() == 0)
  {
    return "the surface has no polygons";
  }
  double bounds[6];
  surface->GetBounds(bounds);
  vtkNew<vtkShapeSimDistanceGrid> grid;
  grid->SetResolution(this->Resolution);
  grid->SetMargin(this->Margin >= 0.0
                    ? this->Margin
                    : vtkShapeSimDistanceGrid::DefaultMarginForVolume(SignedVolume(surface)));
  grid->SetSymmetricAboutOrigin(this->SymmetricAboutOrigin);
  grid->SetMaximumNumberOfPoints(this->MaximumNumberOfPoints);
  vtkNew<vtkShapeSimErrorObserver> gridErrors;
  gridErrors->ObserveErrorsOf(grid);
  if (!grid->ComputeFromBounds(bounds))
  {
    return gridErrors->GetFirstError();
  }
  const int* dims = grid->GetDimensions();
  for (int a = 0; a < 3; ++a)
  {
    extent[2 * a] = 0;
    extent[2 * a + 1] = dims[a] - 1;
    spacing[a] = grid->GetSpacing();
    origin[a] = grid->GetOrigin()[a];
  }
  return std::string();
}

int vtkShapeSimSignedDistanceField::RequestUpdateExtent(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector*)
{
  // The whole surface, always; of the reference grid only its geometry is
  // used, but asking for less than its whole extent would be unusual.
  vtkInformation* surfaceInfo = inputVector[0]->GetInformationObject(0);
  surfaceInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER(), 0);
  surfaceInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES(), 1);
  surfaceInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_GHOST_LEVELS(), 0);
  if (this->GetNumberOfInputConnections(1) > 0)
  {
    vtkInformation* gridInfo = inputVector[1]->GetInformationObject(0);
    int extent[6];
    gridInfo->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent);
    gridInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(), extent, 6);
  }
  return 1;
}

int vtkShapeSimSignedDistanceField::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  vtkPolyData* input = vtkPolyData::GetData(inputVector[0]);
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  vtkImageData* output = vtkImageData::GetData(outInfo);
  this->SetErrorCode(0);
  if (!this->GridError.empty())
  {
    vtkErrorMacro(<< this->GridError);
    this->SetErrorCode(vtkShapeSimErrorCode::BadInput);
    return 0;
  }
  if (!input || input->GetNumberOfPolys() == 0)
  {
    vtkErrorMacro("the surface has no polygons");
    this->SetErrorCode(vtkShapeSimErrorCode::BadInput);
    return 0;
  }

  int extent[6];
  double spacing[3], origin[3];
  if (this->GetNumberOfInputConnections(1) > 0)
  {
    outInfo->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent);
    outInfo->Get(vtkDataObject::SPACING(), spacing);
    outInfo->Get(vtkDataObject::ORIGIN(), origin);
  }
  else
  {
    // The surface's own grid, published for the consumers of this output
    // (also as the update extent: one asked for before the grid was known
    // would crop the field away).
    const std::string gridError = this->ComputeSurfaceGrid(input, extent, spacing, origin);
    if (!gridError.empty())
    {
      vtkErrorMacro(<< gridError);
      this->SetErrorCode(vtkShapeSimErrorCode::BadInput);
      return 0;
    }
    outInfo->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent, 6);
    outInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(), extent, 6);
    outInfo->Set(vtkDataObject::SPACING(), spacing, 3);
    outInfo->Set(vtkDataObject::ORIGIN(), origin, 3);
  }
  // Extents start at 0 here so indices and the output's points agree.
  const int dims[3] = {
    extent[1] - extent[0] + 1, extent[3] - extent[2] + 1, extent[5] - extent[4] + 1
  };
  const double first[3] = { origin[0] + extent[0] * spacing[0],
    origin[1] + extent[2] * spacing[1],
    origin[2] + extent[4] * spacing[2] };
  output->SetExtent(extent);
  output->SetSpacing(spacing);
  output->SetOrigin(origin);

  // Surfaces the validator could not certify closed are signed by winding
  // number (the flag is read before triangulating, which drops field data).
  const bool windingNumber = vtkShapeSimWindingNumber::IsFlagged(input);
  // Triangles only; polygons and strips are split.
  vtkSmartPointer<vtkPolyData> triangles = input;
  if (input->GetNumberOfStrips() > 0 || input->GetPolys()->IsHomogeneous() != 3)
  {
    vtkNew<vtkTriangleFilter> triangulate;
    triangulate->SetInputData(input);
    triangulate->PassVertsOff();
    triangulate->PassLinesOff();
    triangulate->Update();
    triangles = triangulate->GetOutput();
  }
  if (triangles->GetNumberOfPolys() == 0)
  {
    vtkErrorMacro("the surface has no triangles");
    this->SetErrorCode(vtkShapeSimErrorCode::BadInput);
    return 0;
  }
  vtkIdType openEdges = CountOpenEdges(triangles);
  if (openEdges > 0)
  {
    // Unmerged duplicate points (triangle soup) are not holes.
    vtkNew<vtkCleanPolyData> merge;
    merge->SetInputData(triangles);
    merge->PointMergingOn();
    merge->SetTolerance(0.0);
    merge->Update();
    triangles = merge->GetOutput();
    openEdges = CountOpenEdges(triangles);
  }
  if (openEdges > 0 && !windingNumber)
  {
    if (this->Backend == ZBuffer)
    {
      vtkErrorMacro("the surface is not closed (" << openEdges
                                                  << " edges not shared by exactly two "
                                                     "triangles); the zbuffer backend needs a "
                                                     "closed surface or one validated with "
                                                     "inside/outside by winding number");
      this->SetErrorCode(vtkShapeSimErrorCode::BadInput);
      return 0;
    }
    vtkWarningMacro("the surface is not closed (" << openEdges
                                                  << " edges not shared by exactly two "
                                                     "triangles); signs near its holes are "
                                                     "decided by a vote of grid-line windings");
  }

  if (this->NumberOfPieces > 1 && this->Backend != Exact)
  {
    vtkErrorMacro("pieces of a field are computed by the exact backend only");
    this->SetErrorCode(vtkShapeSimErrorCode::BadInput);
    return 0;
  }
  vtkNew<vtkFloatArray> field;
  field->SetName("SignedDistance");
  field->SetNumberOfComponents(1);
  field->SetNumberOfTuples(static_cast<vtkIdType>(dims[0]) * dims[1] * dims[2]);
  float* values = field->GetPointer(0);
  if (this->NumberOfPieces > 1)
  {
    field->FillValue(0.0f); // outside the piece
  }

  this->RenderBackendUsed.clear();
  this->NumberOfRenders = 0;
  this->SlicesPerRenderUsed = 0;
  this->NumberOfInconsistentLines = 0;
  const auto start = std::chrono::steady_clock::now();
  // The backends' ProgressEvent (fraction done) as this filter's progress.
  vtkNew<vtkCallbackCommand> forwardProgress;
  forwardProgress->SetClientData(this);
  forwardProgress->SetCallback([](vtkObject*, unsigned long, void* filter, void* fraction)
    { static_cast<vtkAlgorithm*>(filter)->UpdateProgress(*static_cast<double*>(fraction)); });
  if (this->Backend == Exact)
  {
    vtkNew<vtkShapeSimExactDistance> exact;
    exact->SetSurface(triangles);
    exact->SetSurfaceClosed(openEdges == 0);
    exact->SetSignByWindingNumber(windingNumber);
    exact->SetMaximumDistance(this->MaximumDistance);
    exact->SetPiece(this->Piece);
    exact->SetNumberOfPieces(this->NumberOfPieces);
    exact->AddObserver(vtkCommand::ProgressEvent, forwardProgress);
    if (!exact->Compute(dims, first, spacing[0], values))
    {
      vtkErrorMacro("the surface has no triangles");
      this->SetErrorCode(vtkShapeSimErrorCode::BadInput);
      return 0;
    }
    this->NumberOfInconsistentLines = exact->GetNumberOfInconsistentLines();
  }
  else
  {
    vtkNew<vtkShapeSimZBufferDistance> zbuffer;
    vtkNew<vtkShapeSimErrorObserver> zbufferErrors;
    zbufferErrors->ObserveErrorsOf(zbuffer);
    zbuffer->SetSurface(triangles);
    zbuffer->SetRenderBackend(this->RenderBackend);
    zbuffer->SetSlicesPerRender(this->SlicesPerRender);
    zbuffer->SetPropagation(this->Propagation == Euclidean ? vtkShapeSimZBufferDistance::Euclidean
                                                           : vtkShapeSimZBufferDistance::PaperD3D);
    zbuffer->SetSignByWindingNumber(windingNumber);
    zbuffer->AddObserver(vtkCommand::ProgressEvent, forwardProgress);
    const bool computed = zbuffer->Compute(dims, first, spacing[0], values);
    this->RenderBackendUsed = zbuffer->GetBackendUsed();
    this->NumberOfRenders = zbuffer->GetNumberOfRenders();
    this->SlicesPerRenderUsed = zbuffer->GetSlicesPerRenderUsed();
    if (!computed)
    {
      vtkErrorMacro(<< zbufferErrors->GetFirstError());
      this->SetErrorCode(zbuffer->GetErrorCode());
      return 0;
    }
  }
  this->ComputeSeconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  output->GetPointData()->SetScalars(field);
  return 1;
}

void vtkShapeSimSignedDistanceField::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Backend: " << GetBackendName(this->Backend) << "\n";
  os << indent << "Resolution: " << this->Resolution << "\n";
  os << indent << "Margin: " << this->Margin << "\n";
  os << indent << "MaximumDistance: " << this->MaximumDistance << "\n";
  os << indent << "Piece: " << this->Piece << " of " << this->NumberOfPieces << "\n";
  os << indent << "SymmetricAboutOrigin: " << this->SymmetricAboutOrigin << "\n";
  os << indent << "MaximumNumberOfPoints: " << this->MaximumNumberOfPoints << "\n";
  os << indent << "RenderBackend: " << this->RenderBackend << "\n";
  os << indent << "SlicesPerRender: " << this->SlicesPerRender << "\n";
  os << indent << "Propagation: " << GetPropagationName(this->Propagation) << "\n";
  os << indent << "ComputeSeconds: " << this->ComputeSeconds << "\n";
}
