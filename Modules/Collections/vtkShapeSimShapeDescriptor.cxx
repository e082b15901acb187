#include "vtkShapeSimShapeDescriptor.h"

#include "vtkShapeSimCanonicalPose.h"
#include "vtkShapeSimDistanceGrid.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimExactDistance.h"
#include "vtkShapeSimSignedDistanceField.h"

#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkMatrix4x4.h"
#include "vtkMultiProcessController.h"
#include "vtkMultiProcessStream.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkUnsignedCharArray.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <sstream>
#include <vector>

vtkStandardNewMacro(vtkShapeSimShapeDescriptor);
vtkCxxSetObjectMacro(vtkShapeSimShapeDescriptor, Controller, vtkMultiProcessController);

namespace
{
// Half the number of lattice voxels along an axis whose points reach
// `halfExtent` from the origin: voxel centres (i + 1/2) h, i in [-m, m).
int HalfCount(double halfExtent, double h)
{
  return std::max(1, static_cast<int>(std::ceil(halfExtent / h - 0.5)));
}
}

//------------------------------------------------------------------------------
vtkShapeSimShapeDescriptor::vtkShapeSimShapeDescriptor()
  : MaximumNumberOfPoints(vtkShapeSimDistanceGrid::DefaultMaximumNumberOfPoints())
{
}

vtkShapeSimShapeDescriptor::~vtkShapeSimShapeDescriptor()
{
  this->SetController(nullptr);
}

int vtkShapeSimShapeDescriptor::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
  return 1;
}

//------------------------------------------------------------------------------
int vtkShapeSimShapeDescriptor::RequestInformation(vtkInformation*,
  vtkInformationVector**,
  vtkInformationVector* outputVector)
{
  // The box follows the canonical shape's bounds, which exist only once the
  // surface is produced and its pose computed: RequestData computes them
  // (once) and publishes the box. Until then the box is empty, on the
  // lattice's spacing.
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  const int extent[6] = { 0, -1, 0, -1, 0, -1 };
  const double h = 1.0 / this->Resolution;
  const double spacing[3] = { h, h, h }, origin[3] = { 0, 0, 0 };
  outInfo->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent, 6);
  outInfo->Set(vtkDataObject::SPACING(), spacing, 3);
  outInfo->Set(vtkDataObject::ORIGIN(), origin, 3);
  return 1;
}

//------------------------------------------------------------------------------
int vtkShapeSimShapeDescriptor::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  this->SetErrorCode(0);
  vtkPolyData* input = vtkPolyData::GetData(inputVector[0]);
  vtkImageData* output = vtkImageData::GetData(outputVector);
  const int size = this->Controller ? this->Controller->GetNumberOfProcesses() : 1;
  unsigned long code = 0;
  std::string message;
  int ok = 0;
  if (size <= 1)
  {
    ok = this->DescribePiece(input, output, this->Piece, this->NumberOfPieces, code, message);
  }
  else
  {
    // Every process learns whether any failed before the pieces travel.
    ok = this->DescribePiece(
      input, output, this->Controller->GetLocalProcessId(), size, code, message);
    vtkMultiProcessStream mine;
    mine << ok << static_cast<unsigned int>(code) << message;
    std::vector<vtkMultiProcessStream> all;
    this->Controller->AllGather(mine, all);
    ok = 1;
    for (vtkMultiProcessStream& part : all)
    {
      int partOk = 0;
      unsigned int partCode = 0;
      std::string partMessage;
      part >> partOk >> partCode >> partMessage;
      if (!partOk)
      {
        ok = 0;
        code = partCode;
        message = partMessage;
        break;
      }
    }
    ok = ok && this->JoinPieces(output, code, message);
  }
  if (!ok)
  {
    vtkErrorMacro(<< message);
    this->SetErrorCode(code);
    return 0;
  }
  // The box, now known, for the consumers of this output (also as the update
  // extent: one asked for before the box was known would crop it away).
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  outInfo->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), output->GetExtent(), 6);
  outInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(), output->GetExtent(), 6);
  outInfo->Set(vtkDataObject::SPACING(), output->GetSpacing(), 3);
  outInfo->Set(vtkDataObject::ORIGIN(), output->GetOrigin(), 3);
  return 1;
}

int vtkShapeSimShapeDescriptor::JoinPieces(vtkImageData* output,
  unsigned long& code,
  std::string& message)
{
  auto* codes = vtkUnsignedCharArray::SafeDownCast(output->GetPointData()->GetArray("ExteriorBin"));
  int dims[3];
  output->GetDimensions(dims);
  const int size = this->Controller->GetNumberOfProcesses();
  const vtkIdType layer = static_cast<vtkIdType>(dims[0]) * dims[1];
  std::vector<vtkIdType> lengths(size), offsets(size);
  for (int p = 0; p < size; ++p)
  {
    int first = 0, end = 0;
    vtkShapeSimExactDistance::PieceLayers(dims[2], p, size, first, end);
    lengths[p] = layer * (end - first);
    offsets[p] = layer * first;
  }
  // Layers are the slowest index: the pieces in process order are the box.
  const int rank = this->Controller->GetLocalProcessId();
  std::vector<unsigned char> piece(
    codes->GetPointer(offsets[rank]), codes->GetPointer(offsets[rank]) + lengths[rank]);
  this->Controller->AllGatherV(
    piece.data(), codes->GetPointer(0), lengths[rank], lengths.data(), offsets.data());
  codes->Modified();
  const unsigned char* c = codes->GetPointer(0);
  const auto occupied = std::count(c, c + codes->GetNumberOfValues(), InsideCode);
  output->GetFieldData()
    ->GetArray("OccupiedVoxels")
    ->SetComponent(0, 0, static_cast<double>(occupied));
  if (occupied == 0)
  {
    code = vtkShapeSimErrorCode::BadInput;
    message = "the shape occupies no voxel of the lattice at resolution " +
              std::to_string(this->Resolution);
    return 0;
  }
  return 1;
}

int vtkShapeSimShapeDescriptor::DescribePiece(vtkPolyData* input,
  vtkImageData* output,
  int piece,
  int pieces,
  unsigned long& code,
  std::string& message)
{
  const auto fail = [&](unsigned long failure, const std::string& text)
  {
    code = failure;
    message = text;
    return 0;
  };
  if (!input || input->GetNumberOfPolys() == 0)
  {
    return fail(vtkShapeSimErrorCode::BadInput, "the surface has no polygons");
  }

  vtkNew<vtkPolyData> copy;
  copy->ShallowCopy(input);
  vtkNew<vtkShapeSimCanonicalPose> pose;
  pose->SetInputData(copy);
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(pose);
  pose->Update();
  if (pose->GetErrorCode() != 0)
  {
    return fail(pose->GetErrorCode(), errors->GetFirstError());
  }
  vtkPolyData* canonical = pose->GetOutput();

  // The lattice box: the canonical bounds plus d_max = 1, symmetric.
  const double h = 1.0 / this->Resolution;
  double bounds[6];
  canonical->GetBounds(bounds);
  int dims[3];
  double origin[3];
  double points = 1.0;
  for (int a = 0; a < 3; ++a)
  {
    const int m = HalfCount(std::max(-bounds[2 * a], bounds[2 * a + 1]) + 1.0, h);
    dims[a] = 2 * m;
    origin[a] = (-m + 0.5) * h;
    points *= dims[a];
  }
  if (points > this->MaximumNumberOfPoints)
  {
    std::ostringstream text;
    text << "a descriptor at resolution " << this->Resolution << " needs " << points
         << " voxels, more than this machine's memory allows";
    return fail(vtkShapeSimErrorCode::BadInput, text.str());
  }

  vtkNew<vtkImageData> grid;
  grid->SetDimensions(dims);
  grid->SetOrigin(origin);
  grid->SetSpacing(h, h, h);
  vtkNew<vtkShapeSimSignedDistanceField> field;
  field->SetInputData(canonical);
  field->SetReferenceGridData(grid);
  field->SetBackendToExact();
  // Every distance beyond d_max = 1 has the same code (n): one bin past it,
  // distances are left uncomputed, which saves the costliest queries (those
  // far from the surface, where many triangles are about as near).
  field->SetMaximumDistance(1.0 + 1.0 / this->NumberOfBins);
  field->SetPiece(piece);
  field->SetNumberOfPieces(pieces);
  field->SetMaximumNumberOfPoints(this->MaximumNumberOfPoints);
  errors->Clear();
  errors->ObserveErrorsOf(field);
  // Progress of the one long step is this filter's progress.
  field->AddObserver(vtkCommand::ProgressEvent, this, &vtkShapeSimShapeDescriptor::RelayProgress);
  field->Update();
  if (field->GetErrorCode() != 0 || errors->HasErrors())
  {
    return fail(field->GetErrorCode()
                  ? field->GetErrorCode()
                  : static_cast<unsigned long>(vtkShapeSimErrorCode::InternalFailure),
      errors->GetFirstError());
  }
  auto* distances =
    vtkFloatArray::SafeDownCast(field->GetOutput()->GetPointData()->GetArray("SignedDistance"));
  if (!distances)
  {
    return fail(
      vtkShapeSimErrorCode::InternalFailure, "the distance field has no SignedDistance array");
  }

  const vtkIdType count = distances->GetNumberOfTuples();
  vtkNew<vtkUnsignedCharArray> codes;
  codes->SetName("ExteriorBin");
  codes->SetNumberOfTuples(count);
  const float* d = distances->GetPointer(0);
  unsigned char* c = codes->GetPointer(0);
  const int n = this->NumberOfBins;
  std::atomic<long long> occupied{ 0 };
  vtkSMPTools::For(0,
    count,
    [&](vtkIdType begin, vtkIdType end)
    {
      long long inside = 0;
      for (vtkIdType i = begin; i < end; ++i)
      {
        if (d[i] < 0.0f)
        {
          c[i] = InsideCode;
          ++inside;
        }
        else
        {
          // Hulls (j + 1) / n not containing the voxel: j + 1 < d n.
          const double missed = std::ceil(static_cast<double>(d[i]) * n) - 1.0;
          c[i] = static_cast<unsigned char>(std::clamp(missed, 0.0, static_cast<double>(n)));
        }
      }
      occupied += inside;
    });

  output->SetDimensions(dims);
  output->SetOrigin(origin);
  output->SetSpacing(h, h, h);
  output->GetPointData()->AddArray(codes);
  output->GetPointData()->SetActiveScalars("ExteriorBin");

  vtkFieldData* fd = output->GetFieldData();
  vtkNew<vtkDoubleArray> matrix;
  matrix->SetName("CanonicalMatrix");
  matrix->SetNumberOfValues(16);
  for (int i = 0; i < 16; ++i)
  {
    matrix->SetValue(i, pose->GetMatrix()->GetElement(i / 4, i % 4));
  }
  fd->AddArray(matrix);
  vtkNew<vtkDoubleArray> volume;
  volume->SetName("Volume");
  volume->InsertNextValue(pose->GetVolume());
  fd->AddArray(volume);
  vtkNew<vtkDoubleArray> moments;
  moments->SetName("CanonicalMoments");
  double canonicalMoments[3];
  pose->GetCanonicalMoments(canonicalMoments);
  for (double m : canonicalMoments)
  {
    moments->InsertNextValue(m);
  }
  fd->AddArray(moments);
  vtkNew<vtkIntArray> parameters;
  parameters->SetName("Resolution");
  parameters->InsertNextValue(this->Resolution);
  fd->AddArray(parameters);
  vtkNew<vtkIntArray> bins;
  bins->SetName("NumberOfBins");
  bins->InsertNextValue(this->NumberOfBins);
  fd->AddArray(bins);
  vtkNew<vtkDoubleArray> voxels;
  voxels->SetName("OccupiedVoxels");
  voxels->InsertNextValue(static_cast<double>(occupied.load()));
  fd->AddArray(voxels);
  if (occupied.load() == 0 && pieces == 1)
  {
    return fail(vtkShapeSimErrorCode::BadInput,
      "the shape occupies no voxel of the lattice at resolution " +
        std::to_string(this->Resolution));
  }
  return 1;
}

void vtkShapeSimShapeDescriptor::RelayProgress(vtkObject* caller, unsigned long, void*)
{
  if (auto* algorithm = vtkAlgorithm::SafeDownCast(caller))
  {
    this->UpdateProgress(algorithm->GetProgress());
  }
}

void vtkShapeSimShapeDescriptor::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Resolution: " << this->Resolution << "\n";
  os << indent << "NumberOfBins: " << this->NumberOfBins << "\n";
  os << indent << "MaximumNumberOfPoints: " << this->MaximumNumberOfPoints << "\n";
  os << indent << "Piece: " << this->Piece << " of " << this->NumberOfPieces << "\n";
  os << indent << "Controller: " << this->Controller << "\n";
}
