#include "vtkShapeSimShapeEmbedding.h"

#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimPoseCandidates.h"
#include "vtkTable.h"
#include "vtkUnsignedCharArray.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

vtkStandardNewMacro(vtkShapeSimShapeEmbedding);

vtkShapeSimShapeEmbedding::vtkShapeSimShapeEmbedding() = default;
vtkShapeSimShapeEmbedding::~vtkShapeSimShapeEmbedding() = default;

void vtkShapeSimShapeEmbedding::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "GridSize: " << this->GridSize[0] << " " << this->GridSize[1] << " "
     << this->GridSize[2] << "\n";
  os << indent << "CellSize: " << this->CellSize << "\n";
  os << indent << "SamplesPerCell: " << this->SamplesPerCell << "\n";
  os << indent << "Channels: " << this->Channels << "\n";
  os << indent << "QueryPoses: " << this->QueryPoses << "\n";
  os << indent << "AllowReflection: " << this->AllowReflection << "\n";
  os << indent << "SymmetryTolerance: " << this->SymmetryTolerance << "\n";
  os << indent << "SweepStep: " << this->SweepStep << "\n";
}

int vtkShapeSimShapeEmbedding::GetDimension() const
{
  return this->GridSize[0] * this->GridSize[1] * this->GridSize[2] * this->Channels;
}

std::string vtkShapeSimShapeEmbedding::GetSpecification() const
{
  std::ostringstream text;
  text << "grid " << this->GridSize[0] << " " << this->GridSize[1] << " " << this->GridSize[2]
       << " cell " << this->CellSize << " samples " << this->SamplesPerCell << " channels "
       << this->Channels;
  return text.str();
}

int vtkShapeSimShapeEmbedding::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
  return 1;
}

namespace
{
// The lattice voxel holding coordinate `x` (lattice units) on an axis of
// 2 half voxels: mirror-symmetric, a point on a face goes outwards on both
// sides. -1 when outside the box.
inline int VoxelOf(double x, int half)
{
  const int i = x >= 0.0 ? static_cast<int>(std::floor(x)) : -1 - static_cast<int>(std::floor(-x));
  return (i < -half || i >= half) ? -1 : i + half;
}
}

int vtkShapeSimShapeEmbedding::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  this->SetErrorCode(0);
  vtkImageData* descriptor = vtkImageData::GetData(inputVector[0]);
  vtkTable* output = vtkTable::GetData(outputVector);
  auto fail = [this](const char* message)
  {
    vtkErrorMacro(<< message);
    this->SetErrorCode(vtkShapeSimErrorCode::BadInput);
    return 0;
  };
  if (!descriptor)
  {
    return fail("no descriptor on the input");
  }
  auto* codes =
    vtkUnsignedCharArray::SafeDownCast(descriptor->GetPointData()->GetArray("ExteriorBin"));
  vtkDataArray* moments = descriptor->GetFieldData()->GetArray("CanonicalMoments");
  vtkDataArray* resolution = descriptor->GetFieldData()->GetArray("Resolution");
  vtkDataArray* bins = descriptor->GetFieldData()->GetArray("NumberOfBins");
  if (!codes || !moments || moments->GetNumberOfValues() != 3 || !resolution || !bins)
  {
    return fail("not a shape descriptor (ExteriorBin or its field data missing)");
  }
  int dims[3];
  descriptor->GetDimensions(dims);
  int half[3];
  for (int a = 0; a < 3; ++a)
  {
    if (dims[a] < 2 || dims[a] % 2 != 0)
    {
      return fail("descriptor box is not symmetric about the origin");
    }
    if (this->GridSize[a] < 2 || this->GridSize[a] % 2 != 0)
    {
      return fail("GridSize must be even and at least 2 on every axis");
    }
    half[a] = dims[a] / 2;
  }
  if (codes->GetNumberOfValues() != static_cast<vtkIdType>(dims[0]) * dims[1] * dims[2])
  {
    return fail("descriptor codes do not fill its box");
  }
  const double latticeSteps = resolution->GetComponent(0, 0);
  const int n = static_cast<int>(bins->GetComponent(0, 0));
  if (!(latticeSteps >= 1.0) || n < 1 || n > 254)
  {
    return fail("descriptor has an invalid resolution or number of bins");
  }
  const double shapeMoments[3] = {
    moments->GetComponent(0, 0), moments->GetComponent(1, 0), moments->GetComponent(2, 0)
  };

  // The poses: the identity, then (QueryPoses) the matcher's candidates.
  std::vector<double> rotations{ 1, 0, 0, 0, 1, 0, 0, 0, 1 };
  if (this->QueryPoses)
  {
    vtkNew<vtkShapeSimPoseCandidates> candidates;
    candidates->SetOrder(vtkShapeSimPoseCandidates::SweepOutermost);
    candidates->SetAllowReflection(this->AllowReflection);
    candidates->SetSymmetryTolerance(this->SymmetryTolerance);
    candidates->SetSweepStep(this->SweepStep);
    candidates->SetSphericalSamples(0);
    std::vector<double> all;
    candidates->GenerateRotations(shapeMoments, shapeMoments, all);
    for (size_t r = 0; r + 9 <= all.size(); r += 9)
    {
      const bool identity = all[r] == 1 && all[r + 4] == 1 && all[r + 8] == 1 && all[r + 1] == 0 &&
                            all[r + 2] == 0 && all[r + 3] == 0 && all[r + 5] == 0 &&
                            all[r + 6] == 0 && all[r + 7] == 0;
      if (!identity)
      {
        rotations.insert(rotations.end(), all.begin() + r, all.begin() + r + 9);
      }
    }
  }
  const int poses = static_cast<int>(rotations.size() / 9);

  const int cells = this->GridSize[0] * this->GridSize[1] * this->GridSize[2];
  const int channels = this->Channels;
  const int s = this->SamplesPerCell;
  const double sub = this->CellSize / s;
  const unsigned char* code = codes->GetPointer(0);
  const size_t row = static_cast<size_t>(dims[0]);
  const size_t slab = row * dims[1];

  vtkNew<vtkFloatArray> embedding;
  embedding->SetName("embedding");
  embedding->SetNumberOfComponents(cells * channels);
  embedding->SetNumberOfTuples(poses);
  vtkNew<vtkIntArray> proper;
  proper->SetName("proper");
  proper->SetNumberOfTuples(poses);
  vtkNew<vtkDoubleArray> rotation;
  rotation->SetName("rotation");
  rotation->SetNumberOfComponents(9);
  rotation->SetNumberOfTuples(poses);

  std::vector<float> values(static_cast<size_t>(cells) * channels);
  for (int pose = 0; pose < poses; ++pose)
  {
    const double* R = rotations.data() + 9 * pose;
    const double det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) +
                       R[2] * (R[3] * R[7] - R[4] * R[6]);
    std::fill(values.begin(), values.end(), 0.0f);
    int cell = 0;
    for (int cz = 0; cz < this->GridSize[2]; ++cz)
    {
      for (int cy = 0; cy < this->GridSize[1]; ++cy)
      {
        for (int cx = 0; cx < this->GridSize[0]; ++cx, ++cell)
        {
          const int c[3] = { cx, cy, cz };
          double distance = 0.0;
          int inside = 0;
          int pt[3];
          for (pt[2] = 0; pt[2] < s; ++pt[2])
          {
            for (pt[1] = 0; pt[1] < s; ++pt[1])
            {
              for (pt[0] = 0; pt[0] < s; ++pt[0])
              {
                // Sample point q in the output (target) frame; p = R^T q in
                // the shape's own canonical frame, in lattice units.
                double q[3];
                for (int a = 0; a < 3; ++a)
                {
                  q[a] = (c[a] - this->GridSize[a] / 2) * this->CellSize + (pt[a] + 0.5) * sub;
                }
                int index[3];
                bool within = true;
                for (int a = 0; a < 3 && within; ++a)
                {
                  const double p = R[a] * q[0] + R[3 + a] * q[1] + R[6 + a] * q[2];
                  index[a] = VoxelOf(p * latticeSteps, half[a]);
                  within = index[a] >= 0;
                }
                if (!within)
                {
                  distance += 1.0;
                  continue;
                }
                const unsigned char v = code[index[0] + row * index[1] + slab * index[2]];
                if (v == 255)
                {
                  ++inside;
                }
                else
                {
                  distance += std::min<int>(v, n) / static_cast<double>(n);
                }
              }
            }
          }
          const double points = static_cast<double>(s) * s * s;
          values[cell] = static_cast<float>(distance / points);
          if (channels == 2)
          {
            values[cells + cell] = static_cast<float>(inside / points);
          }
        }
      }
    }
    embedding->SetTypedTuple(pose, values.data());
    proper->SetValue(pose, det > 0.0 ? 1 : 0);
    rotation->SetTypedTuple(pose, R);
  }
  output->Initialize();
  output->AddColumn(embedding);
  output->AddColumn(proper);
  output->AddColumn(rotation);
  return 1;
}
