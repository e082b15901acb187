#include "vtkShapeSimPoseAlignment.h"

#include "vtkShapeSimCanonicalPose.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimExactDistance.h"
#include "vtkShapeSimWindingNumber.h"

#include "vtkCellArray.h"
#include "vtkDoubleArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkMath.h"
#include "vtkMatrix4x4.h"
#include "vtkObjectFactory.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkReverseSense.h"
#include "vtkSMPTools.h"
#include "vtkTable.h"
#include "vtkTransform.h"
#include "vtkTransformPolyDataFilter.h"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>

vtkStandardNewMacro(vtkShapeSimPoseAlignment);

namespace
{
using Matrix3 = Eigen::Matrix3d;

// The common grid: voxel centres at (j - Half[d] + 0.5) * Spacing, j in
// [0, 2 * Half[d]), so index j <-> 2*Half[d]-1-j is the mirror x -> -x.
struct Grid
{
  int Half[3];
  double Spacing;
  int Size(int d) const { return 2 * this->Half[d]; }
};

// Occupancy as bits, one padded row of words per (y, z).
class BitGrid
{
public:
  BitGrid() = default;
  explicit BitGrid(const Grid& grid)
    : Nx(grid.Size(0))
    , Ny(grid.Size(1))
    , Nz(grid.Size(2))
    , Words((Nx + 63) / 64)
    , Bits(static_cast<size_t>(Words) * Ny * Nz, 0)
  {
  }

  uint64_t* Row(int j, int k)
  {
    return this->Bits.data() + (static_cast<size_t>(k) * Ny + j) * Words;
  }
  const uint64_t* Row(int j, int k) const
  {
    return this->Bits.data() + (static_cast<size_t>(k) * Ny + j) * Words;
  }
  bool Get(int i, int j, int k) const { return (this->Row(j, k)[i >> 6] >> (i & 63)) & 1u; }
  void Set(int i, int j, int k) { this->Row(j, k)[i >> 6] |= uint64_t(1) << (i & 63); }
  void SetRange(int j, int k, int first, int last)
  {
    uint64_t* row = this->Row(j, k);
    for (int i = first; i <= last;)
    {
      const int word = i >> 6;
      const int lo = i & 63;
      const int hi = std::min(63, lo + (last - i));
      const uint64_t mask =
        (hi == 63 ? ~uint64_t(0) : ((uint64_t(1) << (hi + 1)) - 1)) & ~((uint64_t(1) << lo) - 1);
      row[word] |= mask;
      i += hi - lo + 1;
    }
  }
  size_t Count() const
  {
    size_t n = 0;
    for (uint64_t w : this->Bits)
    {
      n += static_cast<size_t>(__builtin_popcountll(w));
    }
    return n;
  }

  int Nx = 0, Ny = 0, Nz = 0, Words = 0;
  std::vector<uint64_t> Bits;
};

// Scan-converts a closed surface onto the grid (voxel centres inside).
// `windingNumber`: the mesh is not closed, inside is w > 1/2 (times
// `orientation`, -1 for a mirrored copy, whose winding is reversed).
BitGrid Voxelise(vtkPolyData* mesh, const Grid& grid, bool windingNumber, double orientation = 1.0)
{
  BitGrid bits(grid);
  if (windingNumber)
  {
    vtkNew<vtkShapeSimWindingNumber> winding;
    winding->SetSurface(mesh);
    const int dims[3] = { bits.Nx, bits.Ny, bits.Nz };
    double origin[3];
    for (int d = 0; d < 3; ++d)
    {
      origin[d] = (0.5 - grid.Half[d]) * grid.Spacing;
    }
    std::vector<unsigned char> inside(static_cast<size_t>(dims[0]) * dims[1] * dims[2]);
    winding->ComputeOccupancy(dims, origin, grid.Spacing, inside.data(), orientation);
    size_t index = 0;
    for (int k = 0; k < bits.Nz; ++k)
    {
      for (int j = 0; j < bits.Ny; ++j)
      {
        for (int i = 0; i < bits.Nx; ++i, ++index)
        {
          if (inside[index])
          {
            bits.Set(i, j, k);
          }
        }
      }
    }
    return bits;
  }
  // Inside/outside exactly as the exact distance field decides it (parity of
  // the grid lines' crossings, counted watertight), votes only: a line
  // through a hole brings in the other two directions.
  vtkNew<vtkShapeSimExactDistance> parity;
  parity->SetSurface(mesh);
  parity->SurfaceClosedOn();
  const int dims[3] = { bits.Nx, bits.Ny, bits.Nz };
  double origin[3];
  for (int d = 0; d < 3; ++d)
  {
    origin[d] = (0.5 - grid.Half[d]) * grid.Spacing;
  }
  std::vector<unsigned char> inside(static_cast<size_t>(dims[0]) * dims[1] * dims[2]);
  if (!parity->ComputeOccupancy(dims, origin, grid.Spacing, inside.data()))
  {
    return bits; // no triangles: empty
  }
  size_t index = 0;
  for (int k = 0; k < bits.Nz; ++k)
  {
    for (int j = 0; j < bits.Ny; ++j)
    {
      for (int i = 0; i < bits.Nx; ++i, ++index)
      {
        if (inside[index])
        {
          bits.Set(i, j, k);
        }
      }
    }
  }
  return bits;
}

// The grid mirrored along x (bit order reversed within each row); mirrors
// along y and z are row reorderings done while counting.
BitGrid MirrorX(const BitGrid& src)
{
  BitGrid dst = src;
  std::fill(dst.Bits.begin(), dst.Bits.end(), 0);
  for (int k = 0; k < src.Nz; ++k)
  {
    for (int j = 0; j < src.Ny; ++j)
    {
      for (int i = 0; i < src.Nx; ++i)
      {
        if (src.Get(i, j, k))
        {
          dst.Set(src.Nx - 1 - i, j, k);
        }
      }
    }
  }
  return dst;
}

// |S(V) xor B| for the diagonal sign matrix S = diag(s): a popcount over rows.
size_t XorCount(const BitGrid& v, const BitGrid& vMirrorX, const BitGrid& b, const int s[3])
{
  const BitGrid& src = s[0] < 0 ? vMirrorX : v;
  size_t n = 0;
  for (int k = 0; k < b.Nz; ++k)
  {
    const int ks = s[2] < 0 ? b.Nz - 1 - k : k;
    for (int j = 0; j < b.Ny; ++j)
    {
      const int js = s[1] < 0 ? b.Ny - 1 - j : j;
      const uint64_t* x = src.Row(js, ks);
      const uint64_t* y = b.Row(j, k);
      for (int w = 0; w < b.Words; ++w)
      {
        n += static_cast<size_t>(__builtin_popcountll(x[w] ^ y[w]));
      }
    }
  }
  return n;
}

// Whether q is exactly a signed permutation (the candidates snap those).
bool IsSignedPermutation(const Matrix3& q)
{
  return (q.array().abs() == 1.0 || q.array() == 0.0).all() &&
         (q.cwiseAbs().rowwise().sum().array() == 1.0).all() &&
         (q.cwiseAbs().colwise().sum().array() == 1.0).all();
}

// occupancy of Q(A) from that of A, for a signed permutation Q whose permuted
// axes have equal sizes: (QA)(p) = A(Q^T p).
bool Permute(const BitGrid& src, const Matrix3& q, BitGrid& dst)
{
  const int n[3] = { src.Nx, src.Ny, src.Nz };
  int axis[3] = { 0, 1, 2 }; // source axis e is fed by destination axis axis[e]
  int sign[3] = { 1, 1, 1 };
  for (int e = 0; e < 3; ++e)
  {
    for (int d = 0; d < 3; ++d)
    {
      if (q(d, e) != 0.0)
      {
        axis[e] = d;
        sign[e] = q(d, e) > 0 ? 1 : -1;
      }
    }
    if (n[axis[e]] != n[e])
    {
      return false;
    }
  }
  dst = src;
  std::fill(dst.Bits.begin(), dst.Bits.end(), 0);
  int p[3];
  for (p[2] = 0; p[2] < n[2]; ++p[2])
  {
    for (p[1] = 0; p[1] < n[1]; ++p[1])
    {
      for (p[0] = 0; p[0] < n[0]; ++p[0])
      {
        int s[3];
        for (int e = 0; e < 3; ++e)
        {
          const int i = p[axis[e]];
          s[e] = sign[e] > 0 ? i : n[e] - 1 - i;
        }
        if (src.Get(s[0], s[1], s[2]))
        {
          dst.Set(p[0], p[1], p[2]);
        }
      }
    }
  }
  return true;
}

vtkSmartPointer<vtkPolyData> Rotated(vtkPolyData* mesh, const Matrix3& q)
{
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  const vtkIdType n = mesh->GetNumberOfPoints();
  points->SetNumberOfPoints(n);
  for (vtkIdType i = 0; i < n; ++i)
  {
    Eigen::Vector3d p;
    mesh->GetPoint(i, p.data());
    const Eigen::Vector3d r = q * p;
    points->SetPoint(i, r.data());
  }
  auto out = vtkSmartPointer<vtkPolyData>::New();
  out->SetPoints(points);
  // Own copies of the cells: rotations are voxelised concurrently, and
  // traversing a shared cell array is not thread-safe.
  vtkNew<vtkCellArray> polys, strips;
  polys->DeepCopy(mesh->GetPolys());
  strips->DeepCopy(mesh->GetStrips());
  out->SetPolys(polys);
  out->SetStrips(strips);
  return out;
}

}

//------------------------------------------------------------------------------
vtkShapeSimPoseAlignment::vtkShapeSimPoseAlignment()
{
  this->SetNumberOfInputPorts(2);
  // Rows of one base share a rotated occupancy (see RequestData).
  this->PoseCandidates->SetOrder(vtkShapeSimPoseCandidates::FlipsInnermost);
}

vtkShapeSimPoseAlignment::~vtkShapeSimPoseAlignment() = default;

//------------------------------------------------------------------------------
int vtkShapeSimPoseAlignment::FillInputPortInformation(int port, vtkInformation* info)
{
  (void)port;
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
  return 1;
}

//------------------------------------------------------------------------------
void vtkShapeSimPoseAlignment::Reset()
{
  this->Matrix->Identity();
  this->Scale = 1.0;
  this->SymmetricDifference = 0.0;
  this->CaseName.clear();
  std::fill(this->CanonicalRotation, this->CanonicalRotation + 9, 0.0);
  this->CanonicalRotation[0] = this->CanonicalRotation[4] = this->CanonicalRotation[8] = 1.0;
  this->Reflected = false;
  this->Candidates.clear();
  this->Warnings.clear();
  std::fill(this->GridDimensions, this->GridDimensions + 3, 0);
  this->VoxelSize = 0.0;
  this->CanonicalPoseSeconds = this->OccupancySeconds = 0.0;
  this->CandidatesSeconds = this->RefinementSeconds = 0.0;
  this->FailedInputPort = -1;
}

//------------------------------------------------------------------------------
int vtkShapeSimPoseAlignment::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  vtkPolyData* inputA = vtkPolyData::GetData(inputVector[0], 0);
  vtkPolyData* inputB = vtkPolyData::GetData(inputVector[1], 0);
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  this->Reset();
  if (!inputA || !inputB)
  {
    vtkErrorMacro("both the moving (port 0) and the fixed (port 1) surface are required");
    this->SetErrorCode(vtkShapeSimErrorCode::BadInput);
    return 0;
  }

  using Clock = std::chrono::steady_clock;
  auto secondsSince = [](Clock::time_point start)
  { return std::chrono::duration<double>(Clock::now() - start).count(); };
  auto stepStart = Clock::now();

  // Canonical poses of both.
  vtkNew<vtkShapeSimCanonicalPose> poseA;
  vtkNew<vtkShapeSimCanonicalPose> poseB;
  vtkShapeSimCanonicalPose* poses[2] = { poseA, poseB };
  vtkPolyData* inputs[2] = { inputA, inputB };
  for (int s = 0; s < 2; ++s)
  {
    vtkNew<vtkPolyData> copy;
    copy->ShallowCopy(inputs[s]);
    vtkNew<vtkShapeSimErrorObserver> errors;
    errors->ObserveErrorsOf(poses[s]);
    poses[s]->SetInputData(copy);
    poses[s]->Update();
    if (poses[s]->GetErrorCode() != 0)
    {
      // Which surface failed is FailedInputPort, not part of the message.
      this->FailedInputPort = s;
      vtkErrorMacro(<< errors->GetFirstError());
      this->SetErrorCode(poses[s]->GetErrorCode());
      return 0;
    }
  }
  vtkPolyData* canonicalA = poseA->GetOutput();
  vtkPolyData* canonicalB = poseB->GetOutput();
  this->CanonicalPoseSeconds = secondsSince(stepStart);
  stepStart = Clock::now();

  // Which moments are close (in either shape) decides the case.
  double mA[3], mB[3];
  poseA->GetCanonicalMoments(mA);
  poseB->GetCanonicalMoments(mB);
  const double tol = this->PoseCandidates->GetSymmetryTolerance();
  this->CaseName = vtkShapeSimPoseCandidates::GetCaseName(this->PoseCandidates->GetCase(mA, mB));
  const int symmetryAxis = this->PoseCandidates->GetSymmetryAxis(mA, mB);

  // Grid half-extents: what every candidate pose of A (and B) needs.
  double extent[3] = { 0, 0, 0 };
  for (vtkPolyData* mesh : { canonicalA, canonicalB })
  {
    for (vtkIdType i = 0; i < mesh->GetNumberOfPoints(); ++i)
    {
      double p[3];
      mesh->GetPoint(i, p);
      if (this->CaseName == "spherical")
      {
        const double r = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        extent[0] = extent[1] = extent[2] = std::max(extent[0], r);
      }
      else if (this->CaseName == "cylindrical")
      {
        const int a = symmetryAxis, b = (a + 1) % 3, c = (a + 2) % 3;
        const double r = std::sqrt(p[b] * p[b] + p[c] * p[c]);
        extent[a] = std::max(extent[a], std::abs(p[a]));
        extent[b] = extent[c] = std::max(extent[b], r);
      }
      else
      {
        for (int d = 0; d < 3; ++d)
        {
          extent[d] = std::max(extent[d], std::abs(p[d]));
        }
      }
    }
  }
  // Far, tiny pieces (scan debris) would stretch the grid until the shape
  // itself spans a few voxels. Material beyond 6 standard deviations of the
  // mass distribution along an axis (no convex body reaches 4) is left off
  // the grid, with a warning.
  double sigma[3];
  for (int d = 0; d < 3; ++d)
  {
    // Unit volume, diagonal inertia: int x_d^2 = (I_e + I_f - I_d) / 2.
    const int e = (d + 1) % 3, f = (d + 2) % 3;
    sigma[d] =
      std::sqrt(std::max(0.0, std::max(mA[e] + mA[f] - mA[d], mB[e] + mB[f] - mB[d]) / 2.0));
  }
  double limit[3];
  if (this->CaseName == "spherical")
  {
    limit[0] = limit[1] = limit[2] = 6.0 * std::max({ sigma[0], sigma[1], sigma[2] });
  }
  else if (this->CaseName == "cylindrical")
  {
    const int a = symmetryAxis, b = (a + 1) % 3, c = (a + 2) % 3;
    limit[a] = 6.0 * sigma[a];
    limit[b] = limit[c] = 6.0 * std::max(sigma[b], sigma[c]);
  }
  else
  {
    for (int d = 0; d < 3; ++d)
    {
      limit[d] = 6.0 * sigma[d];
    }
  }
  bool clipped = false;
  for (int d = 0; d < 3; ++d)
  {
    if (limit[d] > 0 && extent[d] > limit[d])
    {
      extent[d] = limit[d];
      clipped = true;
    }
  }
  if (clipped)
  {
    this->Warnings.push_back("material far from the bulk of a shape (more than 6 standard "
                             "deviations: debris?) lies outside the occupancy grid and does "
                             "not count in the symmetric difference");
  }

  const double longest = std::max({ extent[0], extent[1], extent[2] });
  if (!(longest > 0) || !std::isfinite(longest))
  {
    vtkErrorMacro("degenerate canonical extent");
    this->SetErrorCode(vtkShapeSimErrorCode::BadInput);
    return 0;
  }
  Grid grid;
  grid.Spacing = 2.0 * longest / this->Resolution;
  for (int d = 0; d < 3; ++d)
  {
    // One empty voxel of margin on each side.
    grid.Half[d] = static_cast<int>(std::ceil(extent[d] / grid.Spacing)) + 1;
    this->GridDimensions[d] = grid.Size(d);
  }
  this->VoxelSize = grid.Spacing;
  const double voxelVolume = std::pow(grid.Spacing, 3);

  const bool windingA = vtkShapeSimWindingNumber::IsFlagged(inputs[0]);
  const bool windingB = vtkShapeSimWindingNumber::IsFlagged(inputs[1]);
  const BitGrid occupancyB = Voxelise(canonicalB, grid, windingB);
  const BitGrid occupancyA = Voxelise(canonicalA, grid, windingA);
  if (occupancyA.Count() == 0 || occupancyB.Count() == 0)
  {
    vtkErrorMacro("a surface covers no voxel of the common grid");
    this->SetErrorCode(vtkShapeSimErrorCode::BadInput);
    return 0;
  }
  this->OccupancySeconds = secondsSince(stepStart);
  stepStart = Clock::now();

  // Candidates grouped by base rotation: one rotated occupancy of A per
  // base, its sign flips as index reversals.
  vtkNew<vtkTable> candidates;
  this->PoseCandidates->Generate(mA, mB, candidates);
  auto* rotations = vtkDoubleArray::SafeDownCast(candidates->GetColumnByName("rotation"));
  auto* baseIds = vtkIntArray::SafeDownCast(candidates->GetColumnByName("base"));
  auto* flipSigns = vtkIntArray::SafeDownCast(candidates->GetColumnByName("flip"));
  auto* sweepAngles = vtkDoubleArray::SafeDownCast(candidates->GetColumnByName("sweep_angle"));
  // The sweep angle of each candidate, for the refinement.
  std::vector<double> candidateAngles;
  // Scores the rows from `first` on, one base (group of rows) a task: the
  // re-voxelisations dominate and are independent. Each row's score goes to
  // its own slot, so the results do not depend on the threads.
  auto evaluate = [&](vtkIdType first)
  {
    const vtkIdType rows = candidates->GetNumberOfRows();
    std::vector<vtkIdType> groups;
    for (vtkIdType group = first; group < rows;)
    {
      groups.push_back(group);
      vtkIdType end = group + 1;
      while (end < rows && baseIds->GetValue(end) == baseIds->GetValue(group))
      {
        ++end;
      }
      group = end;
    }
    groups.push_back(rows);
    std::vector<Candidate> scored(rows - first);
    vtkSMPTools::For(0,
      static_cast<vtkIdType>(groups.size()) - 1,
      1,
      [&](vtkIdType gBegin, vtkIdType gEnd)
      {
        for (vtkIdType g = gBegin; g < gEnd; ++g)
        {
          const vtkIdType group = groups[g], end = groups[g + 1];
          // The base: the first row without its flip.
          Matrix3 q;
          int s[3];
          flipSigns->GetTypedTuple(group, s);
          for (int i = 0; i < 9; ++i)
          {
            q(i / 3, i % 3) = s[i / 3] * rotations->GetComponent(group, i);
          }
          BitGrid rotated;
          if (!(IsSignedPermutation(q) && Permute(occupancyA, q, rotated)))
          {
            rotated =
              Voxelise(Rotated(canonicalA, q), grid, windingA, q.determinant() < 0 ? -1.0 : 1.0);
          }
          const BitGrid rotatedMirror = MirrorX(rotated);
          for (vtkIdType row = group; row < end; ++row)
          {
            flipSigns->GetTypedTuple(row, s);
            Candidate& c = scored[row - first];
            rotations->GetTypedTuple(row, c.Rotation);
            c.SymmetricDifference =
              static_cast<double>(XorCount(rotated, rotatedMirror, occupancyB, s)) * voxelVolume;
            c.Proper = s[0] * s[1] * s[2] > 0;
          }
        }
      });
    for (vtkIdType row = first; row < rows; ++row)
    {
      this->Candidates.push_back(scored[row - first]);
      candidateAngles.push_back(sweepAngles->GetValue(row));
    }
  };
  auto bestIndex = [&]()
  {
    // First among equals: the unflipped pose wins ties.
    size_t best = 0;
    for (size_t i = 1; i < this->Candidates.size(); ++i)
    {
      if (this->Candidates[i].SymmetricDifference < this->Candidates[best].SymmetricDifference)
      {
        best = i;
      }
    }
    return best;
  };

  evaluate(0);
  this->CandidatesSeconds = secondsSince(stepStart);
  stepStart = Clock::now();
  // Cylindrical: refine the best sweep angle by halving the step three times,
  // so the result is not limited to the sweep's grid of angles.
  const double step = vtkMath::RadiansFromDegrees(this->PoseCandidates->GetSweepStep());
  if (symmetryAxis >= 0)
  {
    for (double delta = step / 2; delta > step / 16; delta /= 2)
    {
      const double angle = candidateAngles[bestIndex()];
      // Both neighbours at once (two bases, two tasks).
      const vtkIdType first = candidates->GetNumberOfRows();
      for (double a : { angle - delta, angle + delta })
      {
        this->PoseCandidates->AppendSweepRotation(symmetryAxis, a, candidates);
      }
      evaluate(first);
    }
  }

  this->RefinementSeconds = secondsSince(stepStart);

  const size_t best = bestIndex();
  const Candidate& chosen = this->Candidates[best];
  Matrix3 q;
  for (int i = 0; i < 9; ++i)
  {
    q(i / 3, i % 3) = chosen.Rotation[i];
    this->CanonicalRotation[i] = chosen.Rotation[i];
  }
  this->SymmetricDifference = chosen.SymmetricDifference;
  this->Reflected = !chosen.Proper;

  // Ambiguity: the runner-up among poses clearly different from the best.
  // Neighbours in the same basin of dV are not alternatives: only poses at
  // least 30 degrees (or two steps) away count.
  const double separation = std::max(2.0 * step, vtkMath::RadiansFromDegrees(30.0));
  double runnerUp = std::numeric_limits<double>::infinity();
  double runnerUpAngle = 0.0;
  for (const Candidate& c : this->Candidates)
  {
    Matrix3 m;
    for (int i = 0; i < 9; ++i)
    {
      m(i / 3, i % 3) = c.Rotation[i];
    }
    double angle = M_PI; // a reflection is a different pose from a rotation
    if (c.Proper == chosen.Proper)
    {
      angle = std::acos(std::clamp(((q.transpose() * m).trace() - 1.0) / 2.0, -1.0, 1.0));
    }
    if (angle > separation && c.SymmetricDifference < runnerUp)
    {
      runnerUp = c.SymmetricDifference;
      runnerUpAngle = angle;
    }
  }
  std::ostringstream warning;
  if (this->CaseName == "spherical")
  {
    warning << "ambiguous alignment: all three principal moments are within " << 100 * tol
            << "%, the pose was chosen among " << this->Candidates.size() << " sampled rotations";
    this->Warnings.push_back(warning.str());
  }
  if (std::isfinite(runnerUp) &&
      runnerUp - chosen.SymmetricDifference <= this->AmbiguityTolerance * runnerUp)
  {
    warning.str("");
    warning << "ambiguous alignment: a pose " << vtkMath::DegreesFromRadians(runnerUpAngle)
            << " degrees away has nearly the same symmetric difference (" << runnerUp << " vs "
            << chosen.SymmetricDifference << ")";
    this->Warnings.push_back(warning.str());
  }
  for (const std::string& w : this->Warnings)
  {
    vtkWarningMacro(<< w);
  }

  // T = inverse(T_B) * Q * T_A.
  vtkNew<vtkMatrix4x4> rotation;
  rotation->Identity();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      rotation->SetElement(i, j, q(i, j));
  vtkNew<vtkMatrix4x4> partial;
  vtkMatrix4x4::Multiply4x4(rotation, poseA->GetMatrix(), partial);
  vtkMatrix4x4::Multiply4x4(poseB->GetInverseMatrix(), partial, this->Matrix);
  this->Scale = poseA->GetScale() / poseB->GetScale();

  vtkNew<vtkTransform> transform;
  transform->SetMatrix(this->Matrix);
  vtkNew<vtkTransformPolyDataFilter> transformer;
  transformer->SetInputData(inputA);
  transformer->SetTransform(transform);
  transformer->SetOutputPointsPrecision(vtkAlgorithm::DOUBLE_PRECISION);
  transformer->Update();
  if (this->Reflected)
  {
    // A mirror turns the surface inside out: restore the outward winding.
    vtkNew<vtkReverseSense> reverse;
    reverse->SetInputConnection(transformer->GetOutputPort());
    reverse->ReverseCellsOn();
    reverse->ReverseNormalsOff();
    reverse->Update();
    output->ShallowCopy(reverse->GetOutput());
  }
  else
  {
    output->ShallowCopy(transformer->GetOutput());
  }
  return 1;
}

//------------------------------------------------------------------------------
void vtkShapeSimPoseAlignment::GetCanonicalRotation(double rotation[9]) const
{
  std::copy(this->CanonicalRotation, this->CanonicalRotation + 9, rotation);
}

//------------------------------------------------------------------------------
void vtkShapeSimPoseAlignment::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Resolution: " << this->Resolution << "\n";
  os << indent << "PoseCandidates:\n";
  this->PoseCandidates->PrintSelf(os, indent.GetNextIndent());
  os << indent << "AmbiguityTolerance: " << this->AmbiguityTolerance << "\n";
  os << indent << "Case: " << this->CaseName << "\n";
  os << indent << "FailedInputPort: " << this->FailedInputPort << "\n";
  os << indent << "SymmetricDifference: " << this->SymmetricDifference << "\n";
  os << indent << "Scale: " << this->Scale << "\n";
  os << indent << "Seconds: canonical poses " << this->CanonicalPoseSeconds << ", occupancies "
     << this->OccupancySeconds << ", candidates " << this->CandidatesSeconds << ", refinement "
     << this->RefinementSeconds << "\n";
}

//------------------------------------------------------------------------------
vtkMTimeType vtkShapeSimPoseAlignment::GetMTime()
{
  return std::max(this->Superclass::GetMTime(), this->PoseCandidates->GetMTime());
}

//------------------------------------------------------------------------------
void vtkShapeSimPoseAlignment::GetCandidatesTable(vtkTable* table) const
{
  if (!table)
  {
    return;
  }
  table->Initialize();
  vtkNew<vtkDoubleArray> difference;
  difference->SetName("symmetric_difference");
  vtkNew<vtkIntArray> proper;
  proper->SetName("proper");
  vtkNew<vtkDoubleArray> rotation;
  rotation->SetName("rotation");
  rotation->SetNumberOfComponents(9);
  for (const Candidate& candidate : this->Candidates)
  {
    difference->InsertNextValue(candidate.SymmetricDifference);
    proper->InsertNextValue(candidate.Proper ? 1 : 0);
    rotation->InsertNextTuple(candidate.Rotation);
  }
  table->AddColumn(difference);
  table->AddColumn(proper);
  table->AddColumn(rotation);
}
