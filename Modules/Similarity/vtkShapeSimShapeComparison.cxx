#include "vtkShapeSimShapeComparison.h"

#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMath.h"
#include "vtkMatrix3x3.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkReverseSense.h"
#include "vtkShapeSimCanonicalPose.h"
#include "vtkShapeSimDistanceGrid.h"
#include "vtkShapeSimDistanceHistogram.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimExactDistance.h"
#include "vtkShapeSimPoseAlignment.h"
#include "vtkShapeSimSignedDistanceField.h"
#include "vtkShapeSimWindingNumber.h"
#include "vtkStringArray.h"
#include "vtkTable.h"
#include "vtkTimerLog.h"
#include "vtkTransform.h"
#include "vtkTransformPolyDataFilter.h"
#include "vtkUnsignedCharArray.h"

#include <algorithm>
#include <cmath>

vtkStandardNewMacro(vtkShapeSimShapeComparison);

namespace
{
vtkSmartPointer<vtkPolyData> Transformed(vtkPolyData* surface, vtkMatrix4x4* matrix)
{
  vtkNew<vtkTransform> transform;
  transform->SetMatrix(matrix);
  vtkNew<vtkTransformPolyDataFilter> move;
  move->SetInputData(surface);
  move->SetTransform(transform);
  move->SetOutputPointsPrecision(vtkAlgorithm::DOUBLE_PRECISION);
  move->Update();
  vtkSmartPointer<vtkPolyData> moved = move->GetOutput();
  if (vtkShapeSimWindingNumber::IsFlagged(surface))
  {
    // Inside/outside by winding number: a mirror would turn it inside out.
    if (matrix->Determinant() < 0.0)
    {
      vtkNew<vtkReverseSense> reverse;
      reverse->SetInputData(moved);
      reverse->ReverseCellsOn();
      reverse->ReverseNormalsOff();
      reverse->Update();
      moved = reverse->GetOutput();
    }
    vtkShapeSimWindingNumber::SetFlag(moved);
  }
  return moved;
}

// Exact signed distance from every point of `points` to the surface `to`
// (negative inside), as a point array "SignedDistance" of a copy: the exact
// backend's distance and sign (vtkShapeSimExactDistance::ComputeAtPoints;
// winding number where `to` is flagged for it). Null when `to` has no
// triangles.
vtkSmartPointer<vtkPolyData> WithDistanceTo(vtkPolyData* points, vtkPolyData* to)
{
  vtkNew<vtkShapeSimExactDistance> exact;
  exact->SetSurface(to);
  exact->SetSignByWindingNumber(vtkShapeSimWindingNumber::IsFlagged(to));
  vtkNew<vtkDoubleArray> distance;
  distance->SetName("SignedDistance");
  if (!exact->ComputeAtPoints(points->GetPoints(), distance))
  {
    return nullptr;
  }
  auto result = vtkSmartPointer<vtkPolyData>::New();
  result->ShallowCopy(points);
  result->GetPointData()->AddArray(distance);
  result->GetPointData()->SetActiveScalars("SignedDistance");
  return result;
}
}

vtkShapeSimShapeComparison::vtkShapeSimShapeComparison()
{
  this->SetNumberOfInputPorts(2);
  this->SetNumberOfOutputPorts(4);
}

vtkShapeSimShapeComparison::~vtkShapeSimShapeComparison() = default;

int vtkShapeSimShapeComparison::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
  return 1;
}

int vtkShapeSimShapeComparison::FillOutputPortInformation(int port, vtkInformation* info)
{
  const char* types[4] = { "vtkPolyData", "vtkPolyData", "vtkImageData", "vtkTable" };
  info->Set(vtkDataObject::DATA_TYPE_NAME(), types[port]);
  return 1;
}

int vtkShapeSimShapeComparison::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  vtkPolyData* surfaceA = vtkPolyData::GetData(inputVector[0]);
  vtkPolyData* surfaceB = vtkPolyData::GetData(inputVector[1]);
  this->Timings.clear();
  this->Warnings.clear();
  vtkNew<vtkShapeSimErrorObserver> observer;
  vtkNew<vtkTimerLog> timer;
  auto step = [&](const char* name, vtkAlgorithm* algorithm) -> bool
  {
    observer->Clear();
    observer->ObserveErrorsOf(algorithm);
    timer->StartTimer();
    algorithm->Update();
    timer->StopTimer();
    this->Timings.emplace_back(name, timer->GetElapsedTime());
    for (const std::string& warning : observer->GetWarnings())
    {
      this->Warnings.push_back(
        warning.substr(warning.rfind("): ") == std::string::npos ? 0 : warning.rfind("): ") + 3));
    }
    if (observer->HasErrors() || algorithm->GetErrorCode() != 0)
    {
      const unsigned long code = algorithm->GetErrorCode();
      this->SetErrorCode(
        code >= vtkShapeSimErrorCode::BadInput ? code : vtkShapeSimErrorCode::InternalFailure);
      std::string message = observer->HasErrors() ? observer->GetFirstError() : "failed";
      // The alignment tells which surface failed structurally; name it here.
      auto* alignment = vtkShapeSimPoseAlignment::SafeDownCast(algorithm);
      if (alignment && alignment->GetFailedInputPort() >= 0)
      {
        message =
          (alignment->GetFailedInputPort() == 0 ? "moving surface: " : "fixed surface: ") + message;
      }
      vtkErrorMacro(<< name << ": " << message);
      return false;
    }
    return true;
  };

  // 1. Pose: A's input frame -> B's input frame.
  vtkNew<vtkShapeSimPoseAlignment> alignment;
  alignment->SetMovingData(surfaceA);
  alignment->SetFixedData(surfaceB);
  alignment->SetResolution(
    this->AlignmentResolution > 0 ? this->AlignmentResolution : std::min(this->Resolution, 64));
  alignment->SetAllowReflection(this->AllowReflection);
  if (this->SymmetryTolerance >= 0.0)
  {
    alignment->SetSymmetryTolerance(this->SymmetryTolerance);
  }
  if (this->SweepStep > 0.0)
  {
    alignment->SetSweepStep(this->SweepStep);
  }
  if (!step("alignment", alignment))
  {
    return 0;
  }
  // The alignment's own split (they add up to about "alignment").
  this->Timings.emplace_back("alignment_canonical_poses", alignment->GetCanonicalPoseSeconds());
  this->Timings.emplace_back("alignment_occupancies", alignment->GetOccupancySeconds());
  this->Timings.emplace_back("alignment_candidates", alignment->GetCandidatesSeconds());
  this->Timings.emplace_back("alignment_refinement", alignment->GetRefinementSeconds());
  this->Matrix->DeepCopy(alignment->GetMatrix());
  this->Scale = alignment->GetScale();
  this->SymmetricDifference = alignment->GetSymmetricDifference();
  this->AlignmentCase = alignment->GetCaseName();
  this->NumberOfCandidates = static_cast<int>(alignment->GetCandidates().size());
  this->Reflected = alignment->GetReflected();
  for (const std::string& warning : alignment->GetWarnings())
  {
    if (std::find(this->Warnings.begin(), this->Warnings.end(), warning) == this->Warnings.end())
    {
      this->Warnings.push_back(warning);
    }
  }

  // 2. Both shapes in B's canonical frame (unit volume).
  vtkNew<vtkShapeSimCanonicalPose> poseB;
  poseB->SetInputData(surfaceB);
  if (!step("canonical_pose", poseB))
  {
    return 0;
  }
  vtkNew<vtkMatrix4x4> toCanonical; // A input -> B canonical
  vtkMatrix4x4::Multiply4x4(poseB->GetMatrix(), this->Matrix, toCanonical);
  auto canonicalA = Transformed(surfaceA, toCanonical);
  vtkPolyData* canonicalB = poseB->GetOutput();

  // 3. One grid over both, two voxels beyond their union.
  double bounds[6], boundsB[6];
  canonicalA->GetBounds(bounds);
  canonicalB->GetBounds(boundsB);
  double longest = 0.0;
  for (int k = 0; k < 3; ++k)
  {
    bounds[2 * k] = std::min(bounds[2 * k], boundsB[2 * k]);
    bounds[2 * k + 1] = std::max(bounds[2 * k + 1], boundsB[2 * k + 1]);
    longest = std::max(longest, bounds[2 * k + 1] - bounds[2 * k]);
  }
  vtkNew<vtkShapeSimDistanceGrid> grid;
  grid->SetResolution(this->Resolution);
  grid->SetMargin(2.0 * longest / std::max(1, this->Resolution - 4));
  vtkNew<vtkShapeSimErrorObserver> gridErrors;
  gridErrors->ObserveErrorsOf(grid);
  if (!grid->ComputeFromBounds(bounds))
  {
    this->SetErrorCode(vtkShapeSimErrorCode::InternalFailure);
    vtkErrorMacro("grid: " << gridErrors->GetFirstError());
    return 0;
  }
  grid->GetDimensions(this->GridDimensions);
  vtkNew<vtkImageData> reference;
  grid->CopyGeometryTo(reference);

  // 4. The two signed distance fields.
  vtkNew<vtkShapeSimSignedDistanceField> fieldA, fieldB;
  for (auto* field : { fieldA.Get(), fieldB.Get() })
  {
    field->SetBackend(this->Backend);
    field->SetRenderBackend(this->RenderBackend.c_str());
    field->SetPropagation(this->ZBufferPropagation);
    field->SetReferenceGridData(reference);
  }
  fieldA->SetInputData(canonicalA);
  fieldB->SetInputData(canonicalB);
  if (!step("distance_field_a", fieldA) || !step("distance_field_b", fieldB))
  {
    return 0;
  }

  // 5. Histograms and the normalised volume error (d_max = 1: unit volume).
  vtkNew<vtkShapeSimDistanceHistogram> histogram;
  histogram->SetFieldA(fieldA->GetOutput());
  histogram->SetFieldB(fieldB->GetOutput());
  histogram->SetNumberOfBins(this->NumberOfBins);
  histogram->SetDMaximum(1.0);
  if (!step("histograms", histogram))
  {
    return 0;
  }
  this->Scores[0] = histogram->GetNormalizedVolumeError();
  this->Scores[1] = histogram->GetNormalizedVolumeErrorAB();
  this->Scores[2] = histogram->GetNormalizedVolumeErrorBA();
  this->Scores[3] = histogram->GetMeanExteriorDistanceAB();
  this->Scores[4] = histogram->GetMeanExteriorDistanceBA();

  // 6. Outputs in B's frame: deviation maps (when asked for), and the grid
  // mapped back by the inverse canonical pose (a rotation, a uniform scale
  // and a translation).
  timer->StartTimer();
  auto alignedA = Transformed(surfaceA, this->Matrix);
  vtkPolyData* outputA = vtkPolyData::GetData(outputVector, 0);
  vtkPolyData* outputB = vtkPolyData::GetData(outputVector, 1);
  if (this->ComputeDeviationMaps)
  {
    auto mapA = WithDistanceTo(alignedA, surfaceB);
    auto mapB = WithDistanceTo(surfaceB, alignedA);
    if (!mapA || !mapB)
    {
      this->SetErrorCode(vtkShapeSimErrorCode::BadInput);
      vtkErrorMacro("deviation_maps: a surface has no triangles");
      return 0;
    }
    outputA->ShallowCopy(mapA);
    outputB->ShallowCopy(mapB);
  }
  else
  {
    outputA->ShallowCopy(alignedA);
    outputB->ShallowCopy(surfaceB);
  }
  timer->StopTimer();
  this->Timings.emplace_back("deviation_maps", timer->GetElapsedTime());

  vtkImageData* fields = vtkImageData::GetData(outputVector, 2);
  fields->Initialize();
  fields->SetDimensions(this->GridDimensions);
  vtkMatrix4x4* fromCanonical = poseB->GetInverseMatrix();
  const double toUnitsOfB = 1.0 / poseB->GetScale();
  double canonicalOrigin[4] = { 0, 0, 0, 1 }, origin[4];
  reference->GetOrigin(canonicalOrigin);
  fromCanonical->MultiplyPoint(canonicalOrigin, origin);
  fields->SetOrigin(origin);
  const double spacing = reference->GetSpacing()[0] * toUnitsOfB;
  fields->SetSpacing(spacing, spacing, spacing);
  double direction[9];
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 3; ++c)
    {
      direction[3 * r + c] = fromCanonical->GetElement(r, c) * poseB->GetScale();
    }
  }
  fields->SetDirectionMatrix(direction);
  const char* names[2] = { "A", "B" };
  vtkShapeSimSignedDistanceField* sources[2] = { fieldA, fieldB };
  for (int s = 0; s < 2; ++s)
  {
    vtkDataArray* values = sources[s]->GetOutput()->GetPointData()->GetArray("SignedDistance");
    const vtkIdType n = values->GetNumberOfTuples();
    vtkNew<vtkFloatArray> distance;
    distance->SetName((std::string("SignedDistance") + names[s]).c_str());
    distance->SetNumberOfValues(n);
    vtkNew<vtkUnsignedCharArray> occupancy;
    occupancy->SetName((std::string("Occupancy") + names[s]).c_str());
    occupancy->SetNumberOfValues(n);
    for (vtkIdType i = 0; i < n; ++i)
    {
      const double d = values->GetComponent(i, 0);
      distance->SetValue(i, static_cast<float>(d * toUnitsOfB));
      occupancy->SetValue(i, d < 0.0 ? 1 : 0);
    }
    fields->GetPointData()->AddArray(distance);
    fields->GetPointData()->AddArray(occupancy);
  }
  vtkTable::GetData(outputVector, 3)->ShallowCopy(histogram->GetOutput());
  return 1;
}

void vtkShapeSimShapeComparison::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Resolution: " << this->Resolution << "\n";
  os << indent << "AlignmentResolution: " << this->AlignmentResolution << "\n";
  os << indent << "NumberOfBins: " << this->NumberOfBins << "\n";
  os << indent << "Backend: " << vtkShapeSimSignedDistanceField::GetBackendName(this->Backend)
     << "\n";
  os << indent << "RenderBackend: " << this->RenderBackend << "\n";
  os << indent << "AllowReflection: " << this->AllowReflection << "\n";
  os << indent << "ComputeDeviationMaps: " << this->ComputeDeviationMaps << "\n";
  os << indent << "NormalizedVolumeError: " << this->Scores[0] << "\n";
}

//------------------------------------------------------------------------------
void vtkShapeSimShapeComparison::GetTimingsTable(vtkTable* table) const
{
  if (!table)
  {
    return;
  }
  table->Initialize();
  vtkNew<vtkStringArray> steps;
  steps->SetName("step");
  vtkNew<vtkDoubleArray> seconds;
  seconds->SetName("seconds");
  for (const auto& timing : this->Timings)
  {
    steps->InsertNextValue(timing.first);
    seconds->InsertNextValue(timing.second);
  }
  table->AddColumn(steps);
  table->AddColumn(seconds);
}
