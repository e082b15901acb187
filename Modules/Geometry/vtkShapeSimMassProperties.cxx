#include "vtkShapeSimMassProperties.h"

#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimWindingNumber.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

vtkStandardNewMacro(vtkShapeSimMassProperties);

namespace
{
// Neumaier's compensated sum: the tetrahedra of a closed surface cancel
// heavily, so plain summation would lose digits on large meshes.
struct CompensatedSum
{
  double Sum = 0.0;
  double Carry = 0.0;
  void Add(double x)
  {
    const double t = this->Sum + x;
    if (std::abs(this->Sum) >= std::abs(x))
    {
      this->Carry += (this->Sum - t) + x;
    }
    else
    {
      this->Carry += (x - t) + this->Sum;
    }
    this->Sum = t;
  }
  double Value() const { return this->Sum + this->Carry; }
};

// Integrals over the solid, relative to the local origin: 6V, 24 * first
// moments, 120 * second moments (xx, yy, zz, xy, xz, yz), and 2 * area.
struct MomentSums
{
  CompensatedSum SixVolume;
  CompensatedSum First[3];
  CompensatedSum Second[6];
  CompensatedSum TwiceArea;

  // Triangle (a, b, c) relative to the local origin: the signed tetrahedron
  // (0, a, b, c) has volume det/6, first moment det/24 (a+b+c) and second
  // moments det/120 (a a^T + b b^T + c c^T + s s^T), s = a + b + c.
  void AddTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c)
  {
    const double det = a.dot(b.cross(c));
    const Eigen::Vector3d s = a + b + c;
    this->SixVolume.Add(det);
    for (int i = 0; i < 3; ++i)
    {
      this->First[i].Add(det * s[i]);
    }
    static constexpr int pairs[6][2] = {
      { 0, 0 }, { 1, 1 }, { 2, 2 }, { 0, 1 }, { 0, 2 }, { 1, 2 }
    };
    for (int k = 0; k < 6; ++k)
    {
      const int i = pairs[k][0];
      const int j = pairs[k][1];
      this->Second[k].Add(det * (a[i] * a[j] + b[i] * b[j] + c[i] * c[j] + s[i] * s[j]));
    }
    this->TwiceArea.Add((b - a).cross(c - a).norm());
  }
};

vtkSmartPointer<vtkDoubleArray> MakeArray(const char* name, int components, const double* values)
{
  vtkNew<vtkDoubleArray> array;
  array->SetName(name);
  array->SetNumberOfComponents(components);
  array->InsertNextTuple(values);
  return array;
}
}

//------------------------------------------------------------------------------
vtkShapeSimMassProperties::vtkShapeSimMassProperties() = default;

//------------------------------------------------------------------------------
void vtkShapeSimMassProperties::Reset()
{
  this->Volume = 0.0;
  this->Area = 0.0;
  std::fill(this->Centroid, this->Centroid + 3, 0.0);
  std::fill(this->InertiaTensor, this->InertiaTensor + 9, 0.0);
  std::fill(this->PrincipalMoments, this->PrincipalMoments + 3, 0.0);
  std::fill(this->PrincipalAxes, this->PrincipalAxes + 9, 0.0);
  this->PrincipalAxes[0] = this->PrincipalAxes[4] = this->PrincipalAxes[8] = 1.0;
}

//------------------------------------------------------------------------------
int vtkShapeSimMassProperties::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  vtkPolyData* input = vtkPolyData::GetData(inputVector[0], 0);
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  this->Reset();
  output->ShallowCopy(input);

  vtkPoints* points = input->GetPoints();
  const vtkIdType numberOfCells = input->GetNumberOfPolys() + input->GetNumberOfStrips();
  if (!points || points->GetNumberOfPoints() == 0 || numberOfCells == 0)
  {
    vtkErrorMacro("the surface has no triangles");
    this->SetErrorCode(vtkShapeSimErrorCode::BadInput);
    return 0;
  }

  // Local origin: the first vertex of the first face (any point on the surface
  // keeps the summands small; this one moves rigidly with the surface).
  Eigen::Vector3d origin;
  bool haveOrigin = false;
  MomentSums sums;
  auto vertex = [&](vtkIdType id) -> Eigen::Vector3d
  {
    double p[3];
    points->GetPoint(id, p);
    return Eigen::Vector3d(p[0], p[1], p[2]) - origin;
  };
  auto setOrigin = [&](vtkIdType id)
  {
    if (!haveOrigin)
    {
      points->GetPoint(id, origin.data());
      haveOrigin = true;
    }
  };

  // Polygons as fans, strips with alternating winding.
  auto polys = vtk::TakeSmartPointer(input->GetPolys()->NewIterator());
  for (polys->GoToFirstCell(); !polys->IsDoneWithTraversal(); polys->GoToNextCell())
  {
    vtkIdType n;
    const vtkIdType* ids;
    polys->GetCurrentCell(n, ids);
    if (n < 3)
    {
      continue;
    }
    setOrigin(ids[0]);
    const Eigen::Vector3d a = vertex(ids[0]);
    for (vtkIdType k = 1; k + 1 < n; ++k)
    {
      sums.AddTriangle(a, vertex(ids[k]), vertex(ids[k + 1]));
    }
  }
  auto strips = vtk::TakeSmartPointer(input->GetStrips()->NewIterator());
  for (strips->GoToFirstCell(); !strips->IsDoneWithTraversal(); strips->GoToNextCell())
  {
    vtkIdType n;
    const vtkIdType* ids;
    strips->GetCurrentCell(n, ids);
    for (vtkIdType k = 0; k + 2 < n; ++k)
    {
      setOrigin(ids[k]);
      const vtkIdType i0 = (k % 2 == 0) ? ids[k] : ids[k + 1];
      const vtkIdType i1 = (k % 2 == 0) ? ids[k + 1] : ids[k];
      sums.AddTriangle(vertex(i0), vertex(i1), vertex(ids[k + 2]));
    }
  }
  if (!haveOrigin)
  {
    vtkErrorMacro("the surface has no triangles");
    this->SetErrorCode(vtkShapeSimErrorCode::BadInput);
    return 0;
  }

  double volume = sums.SixVolume.Value() / 6.0;
  this->Area = 0.5 * sums.TwiceArea.Value();
  if (vtkShapeSimWindingNumber::IsFlagged(input))
  {
    // Not a closed surface: the solid is {w > 1/2}, summed over a grid (or
    // as the validator summed it for this very surface).
    vtkNew<vtkShapeSimWindingNumber> winding;
    winding->SetSliverLength(1.0 / this->OccupancyResolution); // the grid's scale
    double c[3], tensor[9];
    if (!vtkShapeSimWindingNumber::FindOccupancyMoments(
          input, this->OccupancyResolution, volume, c, tensor) &&
        (!winding->SetSurface(input) ||
          !winding->ComputeOccupancyMoments(this->OccupancyResolution, volume, c, tensor)))
    {
      vtkErrorMacro("the surface encloses nothing (no point has a winding number above 1/2)");
      this->SetErrorCode(vtkShapeSimErrorCode::BadInput);
      return 0;
    }
    this->Volume = volume;
    return this->Finish(c, tensor, output) ? 1 : 0;
  }
  if (!(volume > 0.0) || !std::isfinite(volume))
  {
    vtkErrorMacro("the surface encloses no positive volume (volume "
                  << volume << "): it is open, inside-out or degenerate");
    this->SetErrorCode(vtkShapeSimErrorCode::BadInput);
    return 0;
  }
  this->Volume = volume;

  // Centroid relative to the local origin, then the second moments shifted to
  // the centroid (parallel axis theorem on the covariance).
  Eigen::Vector3d r;
  for (int i = 0; i < 3; ++i)
  {
    r[i] = sums.First[i].Value() / 24.0 / volume;
  }
  Eigen::Matrix3d covariance;
  const double c00 = sums.Second[0].Value() / 120.0;
  const double c11 = sums.Second[1].Value() / 120.0;
  const double c22 = sums.Second[2].Value() / 120.0;
  const double c01 = sums.Second[3].Value() / 120.0;
  const double c02 = sums.Second[4].Value() / 120.0;
  const double c12 = sums.Second[5].Value() / 120.0;
  covariance << c00, c01, c02, c01, c11, c12, c02, c12, c22;
  covariance -= volume * r * r.transpose();
  const Eigen::Matrix3d tensor = covariance.trace() * Eigen::Matrix3d::Identity() - covariance;
  const Eigen::Vector3d centre = origin + r;
  double c[3], t[9];
  for (int i = 0; i < 3; ++i)
  {
    c[i] = centre[i];
    for (int j = 0; j < 3; ++j)
    {
      t[3 * i + j] = tensor(i, j);
    }
  }
  return this->Finish(c, t, output) ? 1 : 0;
}

bool vtkShapeSimMassProperties::Finish(const double centroid[3],
  const double tensor[9],
  vtkPolyData* output)
{
  const Eigen::Matrix3d inertia =
    Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(tensor);
  for (int i = 0; i < 3; ++i)
  {
    this->Centroid[i] = centroid[i];
    for (int j = 0; j < 3; ++j)
    {
      this->InertiaTensor[3 * i + j] = inertia(i, j);
    }
  }

  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(inertia);
  if (solver.info() != Eigen::Success)
  {
    vtkErrorMacro("eigen decomposition of the inertia tensor failed");
    this->SetErrorCode(vtkShapeSimErrorCode::InternalFailure);
    return false;
  }
  // Eigen sorts eigenvalues ascending. Signs: the largest component of the
  // first two axes positive (deterministic), the third their cross product.
  Eigen::Matrix3d axes = solver.eigenvectors();
  for (int k = 0; k < 2; ++k)
  {
    Eigen::Index largest;
    axes.col(k).cwiseAbs().maxCoeff(&largest);
    if (axes(largest, k) < 0)
    {
      axes.col(k) = -axes.col(k);
    }
  }
  axes.col(2) = axes.col(0).cross(axes.col(1)).normalized();
  for (int k = 0; k < 3; ++k)
  {
    this->PrincipalMoments[k] = solver.eigenvalues()[k];
    for (int i = 0; i < 3; ++i)
    {
      this->PrincipalAxes[3 * k + i] = axes(i, k);
    }
  }

  vtkFieldData* fd = output->GetFieldData();
  fd->AddArray(MakeArray("Volume", 1, &this->Volume));
  fd->AddArray(MakeArray("Area", 1, &this->Area));
  fd->AddArray(MakeArray("Centroid", 3, this->Centroid));
  fd->AddArray(MakeArray("InertiaTensor", 9, this->InertiaTensor));
  fd->AddArray(MakeArray("PrincipalMoments", 3, this->PrincipalMoments));
  fd->AddArray(MakeArray("PrincipalAxes", 9, this->PrincipalAxes));
  return true;
}

//------------------------------------------------------------------------------
void vtkShapeSimMassProperties::GetCentroid(double c[3]) const
{
  std::copy(this->Centroid, this->Centroid + 3, c);
}

void vtkShapeSimMassProperties::GetInertiaTensor(double tensor[9]) const
{
  std::copy(this->InertiaTensor, this->InertiaTensor + 9, tensor);
}

void vtkShapeSimMassProperties::GetPrincipalMoments(double moments[3]) const
{
  std::copy(this->PrincipalMoments, this->PrincipalMoments + 3, moments);
}

void vtkShapeSimMassProperties::GetPrincipalAxes(double axes[9]) const
{
  std::copy(this->PrincipalAxes, this->PrincipalAxes + 9, axes);
}

void vtkShapeSimMassProperties::GetPrincipalAxis(int k, double axis[3]) const
{
  k = std::clamp(k, 0, 2);
  std::copy(this->PrincipalAxes + 3 * k, this->PrincipalAxes + 3 * k + 3, axis);
}

//------------------------------------------------------------------------------
void vtkShapeSimMassProperties::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "OccupancyResolution: " << this->OccupancyResolution << "\n";
  os << indent << "Volume: " << this->Volume << "\n";
  os << indent << "Area: " << this->Area << "\n";
  os << indent << "Centroid: (" << this->Centroid[0] << ", " << this->Centroid[1] << ", "
     << this->Centroid[2] << ")\n";
  os << indent << "PrincipalMoments: (" << this->PrincipalMoments[0] << ", "
     << this->PrincipalMoments[1] << ", " << this->PrincipalMoments[2] << ")\n";
}
