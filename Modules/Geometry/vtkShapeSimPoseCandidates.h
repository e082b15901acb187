// The candidate rotations of the pose search of paper sections 3.2-3.3, for
// both searches that use it: vtkShapeSimPoseAlignment (exact occupancies of
// meshes) and vtkShapeSimDescriptorMatcher (descriptor lattices). A candidate
// is a rotation R (det +1, or det -1 for a reflection) taking shape A's
// canonical frame onto shape B's; the caller scores the candidates.
//
// The case follows from the principal moments of both shapes in canonical
// pose (ascending, as vtkShapeSimCanonicalPose gives them): two moments m, n
// are close when |m - n| / max(m, n) < SymmetryTolerance, in A or in B.
//  - distinct (no close pair): the sign flips diag(+-1, +-1, +-1), 4 proper
//    ones, 8 with AllowReflection;
//  - cylindrical (one close pair): the signed permutations of the close axes
//    and their rotations about the remaining axis (the symmetry axis: z when
//    the first two moments are close, x when the last two are) at SweepStep
//    degrees;
//  - spherical (both pairs close): the 24 signed axis permutations (48 with
//    reflections) and SphericalSamples rotations from a deterministic uniform
//    sampling of SO(3) (super-Fibonacci spirals, Alexa 2022), each with the
//    sign flips.
// Order decides how the candidates are laid out (both cover the same
// rotations when SweepStep divides 90 degrees):
//  - FlipsInnermost (default; vtkShapeSimPoseAlignment): base rotations
//    (the identity; or the sweep over a full turn plus the swap of the close
//    axes; or the 24 axis permutations in lexicographic order, then the
//    samples), each followed by its left sign flips diag(s) * base, rotations
//    already listed (to 1e-6) left out. Rows of one base share a rotated
//    occupancy of A, and the flips of it are index reversals.
//  - SweepOutermost (vtkShapeSimDescriptorMatcher): the signed permutations
//    allowed by moment closeness (identity, adjacent swaps, the far swap,
//    the cycles, each with its signs in binary order), then, cylindrical,
//    each turned about the symmetry axis by step, 2 step, ... below a half
//    turn (the flips supply the other half); then the samples with their
//    flips. Nothing is left out: a sweep angle that is a multiple of 90
//    degrees repeats a permutation.
// Rotations within 1e-9 of a signed permutation are snapped to it exactly.
//
// Candidates are a vtkTable rather than a scoring callback: the two scoring
// loops differ (one re-voxelisation per base rotation against sampled,
// early-aborting passes from many threads), the table wraps for Python, and
// the one search that feeds back, the alignment's refinement of the best
// sweep angle, asks for more rotations with AppendSweepRotation.
#ifndef vtkShapeSimPoseCandidates_h
#define vtkShapeSimPoseCandidates_h

#include "ShapeSimGeometryModule.h"
#include "vtkObject.h"

#include <vector>

class vtkTable;

class SHAPESIMGEOMETRY_EXPORT vtkShapeSimPoseCandidates : public vtkObject
{
public:
  static vtkShapeSimPoseCandidates* New();
  vtkTypeMacro(vtkShapeSimPoseCandidates, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // Two principal moments count as close when their difference, relative
  // to the larger, is below this (default 0.05).
  vtkSetClampMacro(SymmetryTolerance, double, 0.0, 1.0);
  vtkGetMacro(SymmetryTolerance, double);

  // Also list improper rotations (mirror images; a left bone may then match
  // a right one). Default off.
  vtkSetMacro(AllowReflection, bool);
  vtkGetMacro(AllowReflection, bool);
  vtkBooleanMacro(AllowReflection, bool);

  // Degrees between the rotations about the symmetry axis in the
  // cylindrical case (default 5).
  vtkSetClampMacro(SweepStep, double, 0.1, 90.0);
  vtkGetMacro(SweepStep, double);

  // Rotations sampled from SO(3) in the spherical case (default 512; 0 for
  // the axis permutations alone).
  vtkSetClampMacro(SphericalSamples, int, 0, 100000);
  vtkGetMacro(SphericalSamples, int);

  enum Layout
  {
    FlipsInnermost = 0,
    SweepOutermost = 1
  };
  vtkSetClampMacro(Order, int, FlipsInnermost, SweepOutermost);
  vtkGetMacro(Order, int);

  enum Case
  {
    Distinct = 0,
    Cylindrical = 1,
    Spherical = 2
  };
  // The case of two shapes with these canonical moments.
  int GetCase(const double movingMoments[3], const double fixedMoments[3]) const;
  // "distinct", "cylindrical" or "spherical".
  static const char* GetCaseName(int poseCase);
  // The axis of the sweep (2 or 0) in the cylindrical case, -1 otherwise.
  int GetSymmetryAxis(const double movingMoments[3], const double fixedMoments[3]) const;

  // The candidates on an emptied table, one row each: "rotation" (9
  // components, row-major), "proper" (1, or 0 for a reflection), "base"
  // (rows with one base differ only by their left sign flip), "flip" (3
  // components, +-1; FlipsInnermost only, else 1 1 1 and every row its own
  // base) and "sweep_angle" (radians about the symmetry axis, NaN for a
  // rotation that is not a sweep). Const: one generator serves many threads.
  void Generate(const double movingMoments[3],
    const double fixedMoments[3],
    vtkTable* candidates) const;

  // Appends the rotation by `radians` about `axis` with each sign flip, as
  // a new base, leaving out rotations already in `candidates` (a table from
  // Generate). Returns the number of rows added.
  int AppendSweepRotation(int axis, double radians, vtkTable* candidates);

  // Generate()'s rotations alone, 9 doubles each, appended to `rotations`.
  VTK_WRAPEXCLUDE void GenerateRotations(const double movingMoments[3],
    const double fixedMoments[3],
    std::vector<double>& rotations) const;

protected:
  vtkShapeSimPoseCandidates();
  ~vtkShapeSimPoseCandidates() override;

  double SymmetryTolerance = 0.05;
  bool AllowReflection = false;
  double SweepStep = 5.0;
  int SphericalSamples = 512;
  int Order = FlipsInnermost;

private:
  vtkShapeSimPoseCandidates(const vtkShapeSimPoseCandidates&) = delete;
  void operator=(const vtkShapeSimPoseCandidates&) = delete;
};

#endif
