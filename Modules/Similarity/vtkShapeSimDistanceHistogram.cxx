#include "vtkShapeSimDistanceHistogram.h"

#include "vtkArrayDispatch.h"
#include "vtkDataArray.h"
#include "vtkDataArrayRange.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkSMPThreadLocal.h"
#include "vtkSMPTools.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkTable.h"
#include "vtkTypeInt64Array.h"

#include <algorithm>
#include <cmath>

vtkStandardNewMacro(vtkShapeSimDistanceHistogram);

namespace
{
// Per-thread tallies of one pass over the voxels.
struct Tally
{
  std::vector<long long> CountA; // B's voxels by their distance to A
  std::vector<long long> CountB; // A's voxels by their distance to B
  long long InsideA = 0, InsideB = 0, InsideBoth = 0;
  double ExteriorAB = 0.0, ExteriorBA = 0.0; // sums of positive distances
};

struct HistogramWorker
{
  int Bins = 0;
  double BinsPerUnit = 0.0;
  vtkSMPThreadLocal<Tally> Tallies;

  // Bin of a positive distance d: d in [j eps, (j+1) eps) -> j; beyond d_max none.
  int BinOf(double d) const
  {
    const double scaled = d * this->BinsPerUnit;
    return scaled < this->Bins ? static_cast<int>(scaled) : -1;
  }

  template<typename ArrayA, typename ArrayB>
  void operator()(ArrayA* fieldA, ArrayB* fieldB)
  {
    const auto a = vtk::DataArrayValueRange<1>(fieldA);
    const auto b = vtk::DataArrayValueRange<1>(fieldB);
    vtkSMPTools::For(0,
      static_cast<vtkIdType>(a.size()),
      [&](vtkIdType begin, vtkIdType end)
      {
        Tally& tally = this->Tallies.Local();
        if (tally.CountA.empty())
        {
          tally.CountA.assign(this->Bins, 0);
          tally.CountB.assign(this->Bins, 0);
        }
        for (vtkIdType p = begin; p < end; ++p)
        {
          const double da = static_cast<double>(a[p]);
          const double db = static_cast<double>(b[p]);
          const bool inA = da < 0.0;
          const bool inB = db < 0.0;
          if (inB)
          {
            ++tally.InsideB;
            if (inA)
            {
              ++tally.CountA[0];
            }
            else
            {
              tally.ExteriorBA += da;
              const int j = this->BinOf(da);
              if (j >= 0)
              {
                ++tally.CountA[j];
              }
            }
          }
          if (inA)
          {
            ++tally.InsideA;
            if (inB)
            {
              ++tally.CountB[0];
              ++tally.InsideBoth;
            }
            else
            {
              tally.ExteriorAB += db;
              const int j = this->BinOf(db);
              if (j >= 0)
              {
                ++tally.CountB[j];
              }
            }
          }
        }
      });
  }
};
}

vtkShapeSimDistanceHistogram::vtkShapeSimDistanceHistogram()
{
  this->SetNumberOfInputPorts(2);
  this->SetInputArrayToProcess(0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, "SignedDistance");
  this->SetInputArrayToProcess(1, 1, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, "SignedDistance");
}

int vtkShapeSimDistanceHistogram::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
  return 1;
}

int vtkShapeSimDistanceHistogram::RequestUpdateExtent(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector*)
{
  // Each field whole: the pipeline's default would give both inputs the first
  // one's extent and so hide a mismatch of the grids.
  for (int port = 0; port < 2; ++port)
  {
    vtkInformation* info = inputVector[port]->GetInformationObject(0);
    if (info && info->Has(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()))
    {
      info->Set(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(),
        info->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()),
        6);
    }
  }
  return 1;
}

int vtkShapeSimDistanceHistogram::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  vtkImageData* imageA = vtkImageData::GetData(inputVector[0]);
  vtkImageData* imageB = vtkImageData::GetData(inputVector[1]);
  vtkTable* output = vtkTable::GetData(outputVector);
  vtkDataArray* fieldA = this->GetInputArrayToProcess(0, inputVector);
  vtkDataArray* fieldB = this->GetInputArrayToProcess(1, inputVector);
  if (!imageA || !imageB || !fieldA || !fieldB)
  {
    this->SetErrorCode(vtkShapeSimErrorCode::InternalFailure);
    vtkErrorMacro("Both inputs need a signed distance point array");
    return 0;
  }
  int dimsA[3], dimsB[3];
  imageA->GetDimensions(dimsA);
  imageB->GetDimensions(dimsB);
  if (!std::equal(dimsA, dimsA + 3, dimsB) ||
      fieldA->GetNumberOfTuples() != fieldB->GetNumberOfTuples() ||
      fieldA->GetNumberOfComponents() != 1 || fieldB->GetNumberOfComponents() != 1)
  {
    this->SetErrorCode(vtkShapeSimErrorCode::InternalFailure);
    vtkErrorMacro("The two fields are not on one grid (" << dimsA[0] << "x" << dimsA[1] << "x"
                                                         << dimsA[2] << " vs " << dimsB[0] << "x"
                                                         << dimsB[1] << "x" << dimsB[2] << ")");
    return 0;
  }

  // d_max from the voxelised volumes needs the counts first; the counts do not
  // depend on d_max, so a cheap pre-pass is enough.
  const int bins = this->NumberOfBins;
  double dMax = this->DMaximum;
  if (dMax <= 0.0)
  {
    long long insideA = 0, insideB = 0;
    for (vtkIdType p = 0; p < fieldA->GetNumberOfTuples(); ++p)
    {
      insideA += fieldA->GetComponent(p, 0) < 0.0;
      insideB += fieldB->GetComponent(p, 0) < 0.0;
    }
    double spacing[3];
    imageA->GetSpacing(spacing);
    const double voxel = spacing[0] * spacing[1] * spacing[2];
    dMax = std::cbrt(0.5 * double(insideA + insideB) * voxel);
  }
  if (!(dMax > 0.0) || !std::isfinite(dMax))
  {
    this->SetErrorCode(vtkShapeSimErrorCode::BadInput);
    vtkErrorMacro("Both fields are empty: no voxel inside either shape");
    return 0;
  }
  this->DMaximumUsed = dMax;

  HistogramWorker worker;
  worker.Bins = bins;
  worker.BinsPerUnit = bins / dMax;
  if (!vtkArrayDispatch::Dispatch2ByValueType<vtkArrayDispatch::Reals,
        vtkArrayDispatch::Reals>::Execute(fieldA, fieldB, worker))
  {
    worker(fieldA, fieldB); // generic vtkDataArray path
  }

  Tally total;
  total.CountA.assign(bins, 0);
  total.CountB.assign(bins, 0);
  for (const Tally& tally : worker.Tallies)
  {
    if (tally.CountA.empty())
    {
      continue;
    }
    for (int j = 0; j < bins; ++j)
    {
      total.CountA[j] += tally.CountA[j];
      total.CountB[j] += tally.CountB[j];
    }
    total.InsideA += tally.InsideA;
    total.InsideB += tally.InsideB;
    total.InsideBoth += tally.InsideBoth;
    total.ExteriorAB += tally.ExteriorAB;
    total.ExteriorBA += tally.ExteriorBA;
  }
  if (total.InsideA == 0 || total.InsideB == 0)
  {
    this->SetErrorCode(vtkShapeSimErrorCode::BadInput);
    vtkErrorMacro("No voxel inside " << (total.InsideA == 0 ? "A" : "B")
                                     << ": the grid is too coarse for the shape");
    return 0;
  }

  this->HistogramA.assign(bins, 0.0);
  this->HistogramB.assign(bins, 0.0);
  long long runningA = 0, runningB = 0;
  double errorBA = 0.0, errorAB = 0.0;
  vtkNew<vtkDoubleArray> offsets, columnA, columnB;
  vtkNew<vtkTypeInt64Array> countA, countB;
  offsets->SetName("offset");
  columnA->SetName("h_A");
  columnB->SetName("h_B");
  countA->SetName("count_A");
  countB->SetName("count_B");
  for (auto* column : { offsets.Get(), columnA.Get(), columnB.Get() })
  {
    column->SetNumberOfValues(bins);
  }
  countA->SetNumberOfValues(bins);
  countB->SetNumberOfValues(bins);
  for (int j = 0; j < bins; ++j)
  {
    runningA += total.CountA[j];
    runningB += total.CountB[j];
    this->HistogramA[j] = double(runningA) / double(total.InsideB);
    this->HistogramB[j] = double(runningB) / double(total.InsideA);
    errorBA += 1.0 - this->HistogramA[j];
    errorAB += 1.0 - this->HistogramB[j];
    offsets->SetValue(j, (j + 1) * dMax / bins);
    columnA->SetValue(j, this->HistogramA[j]);
    columnB->SetValue(j, this->HistogramB[j]);
    countA->SetValue(j, total.CountA[j]);
    countB->SetValue(j, total.CountB[j]);
  }
  this->NormalizedVolumeErrorAB = errorAB;
  this->NormalizedVolumeErrorBA = errorBA;
  this->NormalizedVolumeError = errorAB + errorBA;
  this->MeanExteriorDistanceAB = total.ExteriorAB / double(total.InsideA);
  this->MeanExteriorDistanceBA = total.ExteriorBA / double(total.InsideB);
  this->VoxelsA = total.InsideA;
  this->VoxelsB = total.InsideB;
  this->VoxelsBoth = total.InsideBoth;

  output->Initialize();
  output->AddColumn(offsets);
  output->AddColumn(columnA);
  output->AddColumn(columnB);
  output->AddColumn(countA);
  output->AddColumn(countB);
  auto addScalar = [output](const char* name, double value)
  {
    vtkNew<vtkDoubleArray> array;
    array->SetName(name);
    array->InsertNextValue(value);
    output->GetFieldData()->AddArray(array);
  };
  addScalar("nve", this->NormalizedVolumeError);
  addScalar("nve_ab", this->NormalizedVolumeErrorAB);
  addScalar("nve_ba", this->NormalizedVolumeErrorBA);
  addScalar("mean_exterior_distance_ab", this->MeanExteriorDistanceAB);
  addScalar("mean_exterior_distance_ba", this->MeanExteriorDistanceBA);
  addScalar("d_max", dMax);
  return 1;
}

void vtkShapeSimDistanceHistogram::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "NumberOfBins: " << this->NumberOfBins << "\n";
  os << indent << "DMaximum: " << this->DMaximum << "\n";
  os << indent << "NormalizedVolumeError: " << this->NormalizedVolumeError << " (AB "
     << this->NormalizedVolumeErrorAB << ", BA " << this->NormalizedVolumeErrorBA << ")\n";
}
