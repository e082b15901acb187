// Aligns a moving surface A (input port 0) onto a fixed surface B (input port
// 1) after paper sections 3.2-3.3: both are brought into their canonical poses
// (vtkShapeSimCanonicalPose), then the rotation Q of A's canonical frame that
// minimises the symmetric difference dV = |Q(A) xor B| of the two unit-volume
// solids is chosen among candidates. The output is A mapped into B's input
// frame by T = inverse(T_B) * Q * T_A (a similarity: rotation, translation and
// the uniform scale cbrt(V_B / V_A)).
//
// Candidates (vtkShapeSimPoseCandidates, in its FlipsInnermost order), by
// case (principal moments within SymmetryTolerance, relative, in A or in B):
//  - distinct: the 4 proper sign flips diag(+-1, +-1, +-1);
//  - cylindrical (two moments close): rotations about the remaining axis at
//    SweepStep degrees over a full turn, plus the swap of the two close axes,
//    each combined with the sign flips (so both ends of the axis are tried);
//    the best angle is then refined by three halvings of the step (6 more
//    rotations);
//  - spherical (all three close): the 24 rotations that permute the axes
//    plus SphericalSamples rotations from a deterministic, uniform
//    super-Fibonacci sampling of SO(3) (Alexa 2022), each with the sign flips.
// AllowReflection adds the improper flips (a left bone may then match a
// right one). The knobs are those of vtkShapeSimPoseCandidates, with its
// defaults (0.05, 5 degrees, 512 samples).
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
// towards axis-aligned angles. A voxel is inside where the exact distance
// field would call its centre inside (vtkShapeSimExactDistance::
// ComputeOccupancy: parity of the grid line's crossings, counted watertight;
// the winding number for flagged surfaces), which costs a few milliseconds a
// rotation. Occupancies are bit sets; dV is an XOR popcount times the voxel
// volume (a fraction of the unit volume).
//
// Ambiguity (the best two candidates at least 30 degrees apart within
// AmbiguityTolerance, or the spherical case) is reported through GetWarnings()
// and a vtkWarningMacro; the result is still produced.
//
// The candidates' bases are scored concurrently (vtkSMPTools), each into its
// own slot: the result does not depend on the number of threads.
#ifndef vtkShapeSimPoseAlignment_h
#define vtkShapeSimPoseAlignment_h

#include "ShapeSimGeometryModule.h"
#include "vtkNew.h"
#include "vtkPolyDataAlgorithm.h"
#include "vtkShapeSimPoseCandidates.h"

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
  // Includes the pose candidates' knobs.
  vtkMTimeType GetMTime() override;

  // Port 0: the moving surface A; port 1: the fixed surface B.
  void SetMovingData(vtkDataObject* input) { this->SetInputData(0, input); }
  void SetFixedData(vtkDataObject* input) { this->SetInputData(1, input); }
  void SetMovingConnection(vtkAlgorithmOutput* output) { this->SetInputConnection(0, output); }
  void SetFixedConnection(vtkAlgorithmOutput* output) { this->SetInputConnection(1, output); }

  // Voxels along the longest side of the common grid (default 64).
  vtkSetClampMacro(Resolution, int, 8, 1024);
  vtkGetMacro(Resolution, int);

  // The pose search's knobs, kept in its vtkShapeSimPoseCandidates.
  // Also try improper flips (mirror images). Default off.
  void SetAllowReflection(bool allow) { this->PoseCandidates->SetAllowReflection(allow); }
  bool GetAllowReflection() { return this->PoseCandidates->GetAllowReflection(); }
  void AllowReflectionOn() { this->SetAllowReflection(true); }
  void AllowReflectionOff() { this->SetAllowReflection(false); }

  // Two principal moments count as close when their difference, relative
  // to the larger, is below this (default 0.05).
  void SetSymmetryTolerance(double tolerance)
  {
    this->PoseCandidates->SetSymmetryTolerance(tolerance);
  }
  double GetSymmetryTolerance() { return this->PoseCandidates->GetSymmetryTolerance(); }

  // Degrees between the rotations of the sweep about a near-symmetry axis
  // (default 5).
  void SetSweepStep(double degrees) { this->PoseCandidates->SetSweepStep(degrees); }
  double GetSweepStep() { return this->PoseCandidates->GetSweepStep(); }

  // Number of SO(3) samples in the spherical case (default 512).
  void SetSphericalSamples(int samples) { this->PoseCandidates->SetSphericalSamples(samples); }
  int GetSphericalSamples() { return this->PoseCandidates->GetSphericalSamples(); }

  // The best two candidates more than 30 degrees (and two sweep steps) apart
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
  // After a failure: the input port whose surface has no canonical pose (0
  // moving, 1 fixed); -1 when the failure is not one input's.
  vtkGetMacro(FailedInputPort, int);
  // Grid actually used (voxels per axis) and the voxel edge in canonical units.
  const int* GetGridDimensions() const VTK_SIZEHINT(3) { return this->GridDimensions; }
  double GetVoxelSize() const { return this->VoxelSize; }
  // Wall-clock seconds of the last update's steps: both canonical poses, the
  // grid and the occupancies of A and B, scoring the candidates (the
  // re-voxelisations of A's rotations), the refinement of the sweep angle.
  vtkGetMacro(CanonicalPoseSeconds, double);
  vtkGetMacro(OccupancySeconds, double);
  vtkGetMacro(CandidatesSeconds, double);
  vtkGetMacro(RefinementSeconds, double);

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
  double AmbiguityTolerance = 0.1;
  vtkNew<vtkShapeSimPoseCandidates> PoseCandidates;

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
  double CanonicalPoseSeconds = 0.0;
  double OccupancySeconds = 0.0;
  double CandidatesSeconds = 0.0;
  double RefinementSeconds = 0.0;
  int FailedInputPort = -1;
};

#endif
