#include "vtkShapeSimPoseCandidates.h"

#include "vtkDoubleArray.h"
#include "vtkIntArray.h"
#include "vtkMath.h"
#include "vtkObjectFactory.h"
#include "vtkTable.h"

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <limits>
#include <set>

vtkStandardNewMacro(vtkShapeSimPoseCandidates);

namespace
{
using Matrix3 = Eigen::Matrix3d;
using Flip = std::array<int, 3>;
using Key = std::array<long long, 9>;

// One candidate: its rotation, the base it flips and the sweep angle.
struct Row
{
  Matrix3 Rotation;
  int Base;
  Flip Signs;
  double Angle; // about the symmetry axis; NaN when not a sweep rotation
};

const double NotASweep = std::numeric_limits<double>::quiet_NaN();

double RelativeGap(double p, double q)
{
  const double larger = std::max(std::abs(p), std::abs(q));
  return larger > 0 ? std::abs(p - q) / larger : 0.0;
}

// Which adjacent moment pairs (0-1, 1-2) are close, in either shape.
std::array<bool, 2> ClosePairs(const double a[3], const double b[3], double tolerance)
{
  std::array<bool, 2> close{};
  for (int p = 0; p < 2; ++p)
  {
    close[p] = RelativeGap(a[p], a[p + 1]) < tolerance || RelativeGap(b[p], b[p + 1]) < tolerance;
  }
  return close;
}

Matrix3 AxisRotation(int axis, double radians)
{
  return Eigen::AngleAxisd(radians, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}

// A matrix whose entries are all within 1e-9 of -1, 0 or 1, snapped to them.
void SnapSignedPermutation(Matrix3& q)
{
  const Matrix3 snapped = q.array().round();
  if ((snapped - q).cwiseAbs().maxCoeff() > 1e-9 ||
      (snapped.cwiseAbs().rowwise().sum().array() != 1.0).any() ||
      (snapped.cwiseAbs().colwise().sum().array() != 1.0).any())
  {
    return;
  }
  q = snapped;
}

// Deterministic, uniform sampling of SO(3): super-Fibonacci spirals
// (M. Alexa, "Super-Fibonacci Spirals", CVPR 2022).
std::vector<Matrix3> SuperFibonacci(int n)
{
  constexpr double phi = 1.4142135623730950488; // sqrt(2)
  constexpr double psi = 1.533751168755204288118041;
  std::vector<Matrix3> rotations;
  rotations.reserve(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i)
  {
    const double s = i + 0.5;
    const double t = s / n;
    const double r = std::sqrt(t);
    const double R = std::sqrt(1.0 - t);
    const double alpha = 2.0 * M_PI * s / phi;
    const double beta = 2.0 * M_PI * s / psi;
    const Eigen::Quaterniond q(
      R * std::cos(beta), r * std::sin(alpha), r * std::cos(alpha), R * std::sin(beta));
    rotations.push_back(q.normalized().toRotationMatrix());
  }
  return rotations;
}

// Signed permutation matrix: row r has sign bit r of `signs` in column perm[r].
Matrix3 SignedPermutation(const int perm[3], int signs)
{
  Matrix3 q = Matrix3::Zero();
  for (int r = 0; r < 3; ++r)
  {
    q(r, perm[r]) = (signs >> r) & 1 ? -1.0 : 1.0;
  }
  return q;
}

// The 24 proper rotations that map the coordinate axes onto themselves,
// permutations in lexicographic order.
std::vector<Matrix3> AxisPermutations()
{
  std::vector<Matrix3> out;
  const int perms[6][3] = {
    { 0, 1, 2 }, { 0, 2, 1 }, { 1, 0, 2 }, { 1, 2, 0 }, { 2, 0, 1 }, { 2, 1, 0 }
  };
  for (const auto& p : perms)
  {
    for (int signs = 0; signs < 8; ++signs)
    {
      const Matrix3 q = SignedPermutation(p, signs);
      if (q.determinant() > 0)
      {
        out.push_back(q);
      }
    }
  }
  return out;
}

std::vector<Flip> Flips(bool allowReflection)
{
  std::vector<Flip> flips;
  for (int f = 0; f < 8; ++f)
  {
    const Flip s = { f & 1 ? -1 : 1, f & 2 ? -1 : 1, f & 4 ? -1 : 1 };
    if (s[0] * s[1] * s[2] > 0 || allowReflection)
    {
      flips.push_back(s);
    }
  }
  return flips;
}

Key KeyOf(const Matrix3& m)
{
  Key key;
  for (int i = 0; i < 9; ++i)
  {
    key[i] = std::llround(m(i / 3, i % 3) * 1e6);
  }
  return key;
}

Matrix3 Flipped(const Flip& s, const Matrix3& q)
{
  return Eigen::Vector3d(s[0], s[1], s[2]).asDiagonal() * q;
}

// Base q with each flip, as base number `base`, leaving out rotations in
// `seen`. The flips are on the left: diag(s) * q mirrors the rotated shape
// in the grid axes. Returns the rows added.
int AddFlipped(Matrix3 q,
  double angle,
  int base,
  const std::vector<Flip>& flips,
  std::set<Key>& seen,
  std::vector<Row>& rows)
{
  SnapSignedPermutation(q);
  int added = 0;
  for (const Flip& s : flips)
  {
    const Matrix3 m = Flipped(s, q);
    if (seen.insert(KeyOf(m)).second)
    {
      rows.push_back({ m, base, s, angle });
      ++added;
    }
  }
  return added;
}

std::vector<Row> FlipsInnermostRows(int poseCase,
  int symmetryAxis,
  double sweepStep,
  int sphericalSamples,
  const std::vector<Flip>& flips)
{
  std::vector<Row> rows;
  std::set<Key> seen;
  int base = 0;
  auto add = [&](const Matrix3& q, double angle)
  {
    if (AddFlipped(q, angle, base, flips, seen, rows) > 0)
    {
      ++base;
    }
  };
  if (poseCase == vtkShapeSimPoseCandidates::Distinct)
  {
    add(Matrix3::Identity(), NotASweep);
  }
  else if (poseCase == vtkShapeSimPoseCandidates::Cylindrical)
  {
    const double step = vtkMath::RadiansFromDegrees(sweepStep);
    const int count = std::max(1, static_cast<int>(std::lround(2.0 * M_PI / step)));
    for (int k = 0; k < count; ++k)
    {
      const double angle = 2.0 * M_PI * k / count;
      add(AxisRotation(symmetryAxis, angle), angle);
    }
    // The swap of the two close axes, whatever the step.
    add(AxisRotation(symmetryAxis, M_PI / 2), M_PI / 2);
  }
  else
  {
    for (const Matrix3& q : AxisPermutations())
    {
      add(q, NotASweep);
    }
    for (const Matrix3& q : SuperFibonacci(sphericalSamples))
    {
      add(q, NotASweep);
    }
  }
  return rows;
}

std::vector<Row> SweepOutermostRows(const std::array<bool, 2>& closePair,
  int symmetryAxis,
  double sweepStep,
  int sphericalSamples,
  bool allowReflection,
  const std::vector<Flip>& flips)
{
  std::vector<Row> rows;
  const bool cylindrical = closePair[0] != closePair[1];
  const double permutationAngle = cylindrical ? 0.0 : NotASweep;
  // Identity, the adjacent swaps, the far swap, the cycles: a permutation
  // is allowed when every axis moves across close pairs only.
  const int permutations[6][3] = {
    { 0, 1, 2 }, { 1, 0, 2 }, { 0, 2, 1 }, { 2, 1, 0 }, { 1, 2, 0 }, { 2, 0, 1 }
  };
  for (const auto& perm : permutations)
  {
    bool allowed = true;
    for (int axis = 0; axis < 3 && allowed; ++axis)
    {
      const int lo = std::min(axis, perm[axis]), hi = std::max(axis, perm[axis]);
      for (int p = lo; p < hi; ++p)
      {
        allowed = allowed && closePair[p];
      }
    }
    if (!allowed)
    {
      continue;
    }
    for (int signs = 0; signs < 8; ++signs)
    {
      const Matrix3 r = SignedPermutation(perm, signs);
      if (allowReflection || r.determinant() > 0.0)
      {
        rows.push_back({ r, static_cast<int>(rows.size()), { 1, 1, 1 }, permutationAngle });
      }
    }
  }
  if (cylindrical)
  {
    // Half a turn suffices: the flips supply the other half. The step in
    // radians and the running angle are the matcher's own arithmetic.
    const double step = sweepStep * M_PI / 180.0;
    const size_t permutationCount = rows.size();
    for (double angle = step; angle < M_PI - 1e-9; angle += step)
    {
      const Matrix3 turn = AxisRotation(symmetryAxis, angle);
      for (size_t c = 0; c < permutationCount; ++c)
      {
        rows.push_back(
          { turn * rows[c].Rotation, static_cast<int>(rows.size()), { 1, 1, 1 }, angle });
      }
    }
  }
  else if (closePair[0] && closePair[1] && sphericalSamples > 0)
  {
    std::set<Key> seen;
    for (const Row& row : rows)
    {
      seen.insert(KeyOf(row.Rotation));
    }
    int base = static_cast<int>(rows.size());
    for (const Matrix3& q : SuperFibonacci(sphericalSamples))
    {
      if (AddFlipped(q, NotASweep, base, flips, seen, rows) > 0)
      {
        ++base;
      }
    }
  }
  return rows;
}

std::vector<Row> Rows(const double movingMoments[3],
  const double fixedMoments[3],
  double tolerance,
  bool allowReflection,
  double sweepStep,
  int sphericalSamples,
  int order)
{
  const auto close = ClosePairs(movingMoments, fixedMoments, tolerance);
  const auto flips = Flips(allowReflection);
  const int axis = close[0] == close[1] ? -1 : (close[0] ? 2 : 0);
  if (order == vtkShapeSimPoseCandidates::SweepOutermost)
  {
    return SweepOutermostRows(close, axis, sweepStep, sphericalSamples, allowReflection, flips);
  }
  const int poseCase = close[0] && close[1]   ? vtkShapeSimPoseCandidates::Spherical
                       : close[0] || close[1] ? vtkShapeSimPoseCandidates::Cylindrical
                                              : vtkShapeSimPoseCandidates::Distinct;
  return FlipsInnermostRows(poseCase, axis, sweepStep, sphericalSamples, flips);
}

void AppendRows(const std::vector<Row>& rows, vtkTable* table)
{
  auto* rotation = vtkDoubleArray::SafeDownCast(table->GetColumnByName("rotation"));
  auto* proper = vtkIntArray::SafeDownCast(table->GetColumnByName("proper"));
  auto* base = vtkIntArray::SafeDownCast(table->GetColumnByName("base"));
  auto* flip = vtkIntArray::SafeDownCast(table->GetColumnByName("flip"));
  auto* angle = vtkDoubleArray::SafeDownCast(table->GetColumnByName("sweep_angle"));
  for (const Row& row : rows)
  {
    double r[9];
    for (int i = 0; i < 9; ++i)
    {
      r[i] = row.Rotation(i / 3, i % 3);
    }
    rotation->InsertNextTuple(r);
    proper->InsertNextValue(row.Rotation.determinant() > 0 ? 1 : 0);
    base->InsertNextValue(row.Base);
    flip->InsertNextTypedTuple(row.Signs.data());
    angle->InsertNextValue(row.Angle);
  }
}
}

//------------------------------------------------------------------------------
vtkShapeSimPoseCandidates::vtkShapeSimPoseCandidates() = default;
vtkShapeSimPoseCandidates::~vtkShapeSimPoseCandidates() = default;

//------------------------------------------------------------------------------
int vtkShapeSimPoseCandidates::GetCase(const double movingMoments[3],
  const double fixedMoments[3]) const
{
  const auto close = ClosePairs(movingMoments, fixedMoments, this->SymmetryTolerance);
  if (close[0] && close[1])
  {
    return Spherical;
  }
  return close[0] || close[1] ? Cylindrical : Distinct;
}

const char* vtkShapeSimPoseCandidates::GetCaseName(int poseCase)
{
  switch (poseCase)
  {
    case Distinct:
      return "distinct";
    case Cylindrical:
      return "cylindrical";
    case Spherical:
      return "spherical";
    default:
      return "";
  }
}

int vtkShapeSimPoseCandidates::GetSymmetryAxis(const double movingMoments[3],
  const double fixedMoments[3]) const
{
  const auto close = ClosePairs(movingMoments, fixedMoments, this->SymmetryTolerance);
  if (close[0] == close[1])
  {
    return -1;
  }
  return close[0] ? 2 : 0;
}

void vtkShapeSimPoseCandidates::Generate(const double movingMoments[3],
  const double fixedMoments[3],
  vtkTable* candidates) const
{
  if (!candidates)
  {
    return;
  }
  candidates->Initialize();
  vtkNew<vtkDoubleArray> rotation;
  rotation->SetName("rotation");
  rotation->SetNumberOfComponents(9);
  vtkNew<vtkIntArray> proper;
  proper->SetName("proper");
  vtkNew<vtkIntArray> base;
  base->SetName("base");
  vtkNew<vtkIntArray> flip;
  flip->SetName("flip");
  flip->SetNumberOfComponents(3);
  vtkNew<vtkDoubleArray> angle;
  angle->SetName("sweep_angle");
  for (vtkAbstractArray* column :
    std::initializer_list<vtkAbstractArray*>{ rotation, proper, base, flip, angle })
  {
    candidates->AddColumn(column);
  }
  AppendRows(Rows(movingMoments,
               fixedMoments,
               this->SymmetryTolerance,
               this->AllowReflection,
               this->SweepStep,
               this->SphericalSamples,
               this->Order),
    candidates);
}

void vtkShapeSimPoseCandidates::GenerateRotations(const double movingMoments[3],
  const double fixedMoments[3],
  std::vector<double>& rotations) const
{
  for (const Row& row : Rows(movingMoments,
         fixedMoments,
         this->SymmetryTolerance,
         this->AllowReflection,
         this->SweepStep,
         this->SphericalSamples,
         this->Order))
  {
    for (int i = 0; i < 9; ++i)
    {
      rotations.push_back(row.Rotation(i / 3, i % 3));
    }
  }
}

//------------------------------------------------------------------------------
int vtkShapeSimPoseCandidates::AppendSweepRotation(int axis, double radians, vtkTable* candidates)
{
  auto* rotation =
    candidates ? vtkDoubleArray::SafeDownCast(candidates->GetColumnByName("rotation")) : nullptr;
  auto* base =
    candidates ? vtkIntArray::SafeDownCast(candidates->GetColumnByName("base")) : nullptr;
  if (!rotation || !base || rotation->GetNumberOfComponents() != 9 || axis < 0 || axis > 2)
  {
    vtkErrorMacro("AppendSweepRotation needs a table from Generate and an axis 0, 1 or 2");
    return 0;
  }
  std::set<Key> seen;
  for (vtkIdType i = 0; i < rotation->GetNumberOfTuples(); ++i)
  {
    Matrix3 m;
    for (int k = 0; k < 9; ++k)
    {
      m(k / 3, k % 3) = rotation->GetComponent(i, k);
    }
    seen.insert(KeyOf(m));
  }
  const int next = base->GetNumberOfTuples() > 0 ? base->GetValue(base->GetMaxId()) + 1 : 0;
  std::vector<Row> rows;
  AddFlipped(AxisRotation(axis, radians), radians, next, Flips(this->AllowReflection), seen, rows);
  AppendRows(rows, candidates);
  return static_cast<int>(rows.size());
}

//------------------------------------------------------------------------------
void vtkShapeSimPoseCandidates::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "SymmetryTolerance: " << this->SymmetryTolerance << "\n";
  os << indent << "AllowReflection: " << this->AllowReflection << "\n";
  os << indent << "SweepStep: " << this->SweepStep << "\n";
  os << indent << "SphericalSamples: " << this->SphericalSamples << "\n";
  os << indent << "Order: " << (this->Order == SweepOutermost ? "SweepOutermost" : "FlipsInnermost")
     << "\n";
}
