// Aligns a moving surface A (input port 0) onto a fixed surface B (input port
// 1) after paper sections 3.2-3.3: both are brought into their canonical poses
// (vtkShapeSimCanonicalPose), then the rotation Q of A's canonical frame that
// minimises the symmetric difference dV = |Q(A) xor B| of the two unit-volume
// solids is chosen among candidates. The output is A mapped into B's input
// frame by T = inverse(T_B) * Q * T_A (a similarity: rotation, translation and
// the uniform scale cbrt(V_B / V_A)).
//
// Candidates, by case (principal moments within SymmetryTolerance, relative,
// in A or in B):
//  - distinct: the 4 proper sign flips diag(+-1, +-1, +-1);
//  - cylindrical (two moments close): rotations about the remaining axis at
//    AngleStep degrees, plus the swap of the two close axes, each combined with
//    the sign flips (so both ends of the axis are tried); the best angle is
//    then refined by three halvings of the step (6 more rotations);
//  - spherical (all three close): SphericalSamples rotations from a
//    deterministic, uniform super-Fibonacci sampling of SO(3) (Alexa 2022) plus
//    the 24 rotations that permute the axes, each with the sign flips.
// AllowReflection adds the improper flips (a left bone may then match a
// right one).
//
// dV is measured on one grid shared by both solids, centred and symmetric
// about the origin with cubic voxels (Resolution voxels along its longest
// side; material beyond 6 standard deviations of the mass distribution, such
// as far debris, is left off the grid with a warning), so sign flips are
// index reversals and axis swaps are transposes of the occupancy (no
// re-voxelisation). Other rotations re-voxelise the rotated
// canonical mesh of A exactly rather than resampling A's occupancy: resampling
// a binary grid at an arbitrary angle misplaces a layer of boundary voxels,
// an error of the same size as the dV differences being compared and biased
// towards axis-aligned angles. Occupancies are bit sets; dV is an XOR
// popcount times the voxel volume (a fraction of the unit volume).
//
// Ambiguity (the best two candidates at least 30 degrees apart within
// AmbiguityTolerance, or the spherical case) is reported through GetWarnings()
// and a vtkWarningMacro; the result is still produced.
#ifndef vtkShapeSimPoseAlignment_h
#define vtkShapeSimPoseAlignment_h

#include "ShapeSimGeometryModule.h"
#include "vtkNew.h"
#include "vtkPolyDataAlgorithm.h"

#include <string>
#include <vector>

class vtkMatrix4x4;
class vtkTable;

class SHAPESIMGEOMETRY_EXPORT vtkShapeSimPoseAlignment : public vtkPolyDataAlgorithm
{
public:
  static vtkShapeSimPoseAlignment* New();
  vtkTypeMacro(vtkShapeSimPoseAlignment, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // Port 0: the moving surface A; port 1: the fixed surface B.
  void SetMovingData(vtkDataObject* input) { this->SetInputData(0, input); }
  void SetFixedData(vtkDataObject* input) { this->SetInputData(1, input); }
  void SetMovingConnection(vtkAlgorithmOutput* output) { this->SetInputConnection(0, output); }
  void SetFixedConnection(vtkAlgorithmOutput* output) { this->SetInputConnection(1, output); }

  // Voxels along the longest side of the common grid (default 64).
  vtkSetClampMacro(Resolution, int, 8, 1024);
  vtkGetMacro(Resolution, int);

  // Also try improper flips (mirror images). Default off.
  vtkSetMacro(AllowReflection, bool);
  vtkGetMacro(AllowReflection, bool);
  vtkBooleanMacro(AllowReflection, bool);

  // Two principal moments m_i < m_j count as close when (m_j - m_i) / m_j is
  // below this (default 0.05).
  vtkSetClampMacro(SymmetryTolerance, double, 0.0, 1.0);
  vtkGetMacro(SymmetryTolerance, double);

  // Angular step of the sweep about a near-symmetry axis, degrees (default 5).
  vtkSetClampMacro(AngleStep, double, 0.1, 90.0);
  vtkGetMacro(AngleStep, double);

  // Number of SO(3) samples in the spherical case (default 512).
  vtkSetClampMacro(SphericalSamples, int, 1, 100000);
  vtkGetMacro(SphericalSamples, int);

  // The best two candidates more than 30 degrees (and two angle steps) apart
  // are ambiguous when their dV differ by less than this fraction of the
  // larger (default 0.1).
  vtkSetClampMacro(AmbiguityTolerance, double, 0.0, 1.0);
  vtkGetMacro(AmbiguityTolerance, double);

  // Results of the last update.
  // A's input coordinates -> B's input coordinates.
  vtkMatrix4x4* GetMatrix() { return this->Matrix; }
  double GetScale() const { return this->Scale; }
  double GetSymmetricDifference() const { return this->SymmetricDifference; }
  // "distinct", "cylindrical" or "spherical".
  const std::string& GetCaseName() const { return this->CaseName; }
  // The rotation (row-major 3x3) chosen in the canonical frame; det -1 for a
  // reflection.
  void GetCanonicalRotation(double rotation[9]) const;
  bool GetReflected() const { return this->Reflected; }

  struct Candidate
  {
    double Rotation[9]; // canonical A -> canonical B, row-major
    double SymmetricDifference;
    bool Proper;
  };
  const std::vector<Candidate>& GetCandidates() const { return this->Candidates; }
  // The candidates as a table (emptied first), one row each in the order
  // above: "symmetric_difference", "proper" (1, or 0 for a reflection) and
  // "rotation" (9 components, row-major).
  void GetCandidatesTable(vtkTable* table) const;
  const std::vector<std::string>& GetWarnings() const { return this->Warnings; }
  // Grid actually used (voxels per axis) and the voxel edge in canonical units.
  const int* GetGridDimensions() const VTK_SIZEHINT(3) { return this->GridDimensions; }
  double GetVoxelSize() const { return this->VoxelSize; }

protected:
  vtkShapeSimPoseAlignment();
  ~vtkShapeSimPoseAlignment() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

private:
  vtkShapeSimPoseAlignment(const vtkShapeSimPoseAlignment&) = delete;
  void operator=(const vtkShapeSimPoseAlignment&) = delete;

  void Reset();

  int Resolution = 64;
  bool AllowReflection = false;
  double SymmetryTolerance = 0.05;
  double AngleStep = 5.0;
  int SphericalSamples = 512;
  double AmbiguityTolerance = 0.1;

  vtkNew<vtkMatrix4x4> Matrix;
  double Scale = 1.0;
  double SymmetricDifference = 0.0;
  std::string CaseName;
  double CanonicalRotation[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
  bool Reflected = false;
  std::vector<Candidate> Candidates;
  std::vector<std::string> Warnings;
  int GridDimensions[3] = { 0, 0, 0 };
  double VoxelSize = 0.0;
};

#endif
