// The score of two shape descriptors (vtkShapeSimShapeDescriptor): the pose
// search of paper sections 3.2-3.3 and the normalised volume error of
// section 5, without re-voxelising either shape.
//
// Both descriptors live on one lattice in their canonical frames, so a
// candidate pose of A in B's canonical frame is a rotation R, and
//  - for the sign flips and axis permutations R maps lattice voxels onto
//    lattice voxels (index permutations: exact);
//  - for other rotations (the sweep about a symmetry axis, the refinement)
//    each rotated voxel centre takes the value of the voxel it falls into
//    (nearest lattice voxel, an error below half a voxel diagonal).
// For a pose, one pass over A's occupied voxels looks up B's "ExteriorBin"
// codes: the inside count gives the overlap, hence the symmetric difference
// dV, and the mean code is NVE_AB; the pass over B's voxels with R^T gives
// NVE_BA. NVE = NVE_AB + NVE_BA, as vtkShapeSimDistanceHistogram computes it
// from two fields on one grid.
//
// The pose is chosen as in vtkShapeSimPoseAlignment, among the candidates of
// a vtkShapeSimPoseCandidates in its SweepOutermost order (4 proper flips, 8
// with AllowReflection; axis permutations where principal moments are within
// SymmetryTolerance; a sweep about the distinct axis when two moments are
// close; SphericalSamples rotations of SO(3) when all three are), ranked by
// their outside fractions estimated on a fixed sample of each shape's voxels
// (both directions, so the choice does not depend on which shape is the
// query); the best is refined by small rotations about the three axes
// (RefinePose), and the chosen pose is scored on all voxels.
//
// Two knobs default differently from the alignment's, because the
// refinement (8 down to 1 degree about each axis) follows the ranking here:
// SweepStep 30 degrees (the refinement covers the 15 degrees either side)
// instead of 5, and SphericalSamples 0 (the refinement descends from the
// best axis permutation) instead of 512, which would multiply the ranking
// cost of a sphere-like pair by 20 in a collection search.
// The C++ form on prepared shapes (vtkShapeSimDescriptorMatching, a private
// header of the module) is const and thread-safe: scans call it from many
// threads at once.
#ifndef vtkShapeSimDescriptorMatcher_h
#define vtkShapeSimDescriptorMatcher_h

#include "ShapeSimCollectionsModule.h"
#include "vtkNew.h"
#include "vtkObject.h"
#include "vtkShapeSimPoseCandidates.h"

class vtkImageData;
class vtkTable;

class SHAPESIMCOLLECTIONS_EXPORT vtkShapeSimDescriptorMatcher : public vtkObject
{
public:
  static vtkShapeSimDescriptorMatcher* New();
  vtkTypeMacro(vtkShapeSimDescriptorMatcher, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;
  // Includes the pose candidates' knobs.
  vtkMTimeType GetMTime() override;

  // What ranks the candidate poses: the fractions of each shape's sample
  // outside the other, |A \ B| / |A| + |B \ A| / |B| (the paper's symmetric
  // difference, per shape), or the normalised volume error itself.
  enum Criterion
  {
    OutsideFractions = 0,
    VolumeError = 1
  };
  vtkSetClampMacro(PoseCriterion, int, OutsideFractions, VolumeError);
  vtkGetMacro(PoseCriterion, int);

  // The pose search's knobs (vtkShapeSimPoseCandidates), kept in its
  // generator. Also try improper rotations (default off).
  void SetAllowReflection(bool allow) { this->PoseCandidates->SetAllowReflection(allow); }
  bool GetAllowReflection() { return this->PoseCandidates->GetAllowReflection(); }
  void AllowReflectionOn() { this->SetAllowReflection(true); }
  void AllowReflectionOff() { this->SetAllowReflection(false); }
  // Relative difference of two principal moments below which their axes are
  // treated as interchangeable (default 0.05).
  void SetSymmetryTolerance(double tolerance)
  {
    this->PoseCandidates->SetSymmetryTolerance(tolerance);
  }
  double GetSymmetryTolerance() { return this->PoseCandidates->GetSymmetryTolerance(); }
  // Degrees between the rotations about the symmetry axis of a
  // near-cylindrical pair (default 30, see above).
  void SetSweepStep(double degrees) { this->PoseCandidates->SetSweepStep(degrees); }
  double GetSweepStep() { return this->PoseCandidates->GetSweepStep(); }
  // Rotations sampled from SO(3) for a sphere-like pair (default 0, see
  // above).
  void SetSphericalSamples(int samples) { this->PoseCandidates->SetSphericalSamples(samples); }
  int GetSphericalSamples() { return this->PoseCandidates->GetSphericalSamples(); }
  // Refine the best candidate by small rotations (default on).
  vtkSetMacro(RefinePose, bool);
  vtkGetMacro(RefinePose, bool);
  vtkBooleanMacro(RefinePose, bool);
  // Let the refinement shift A as well (the centroids of two different
  // shapes need not coincide at the best fit; default on).
  vtkSetMacro(RefineTranslation, bool);
  vtkGetMacro(RefineTranslation, bool);
  vtkBooleanMacro(RefineTranslation, bool);

  // The pose search and score of two descriptor images
  // (vtkShapeSimShapeDescriptor's output). Returns the NVE, or -1 after a
  // VTK error when either is not a descriptor or their lattices differ. With
  // `result`, its columns are replaced by one row: "nve", "nve_ab",
  // "nve_ba", "symmetric_difference", "scale" (doubles), "reflected",
  // "candidates_tried" (ints) and "transform" (16 components, A input ->
  // B input, row-major), the layout vtkShapeSimIndexScan uses for its hits.
  double CompareDescriptors(vtkImageData* query,
    vtkImageData* candidate,
    vtkTable* result = nullptr);
  // The score of one given pose instead of the search: q = R p + t in
  // canonical coordinates (R row-major, A canonical -> B canonical, t in
  // canonical units), on all voxels; returns and fills as above.
  double ScoreDescriptors(vtkImageData* query,
    vtkImageData* candidate,
    const double rotation[9],
    const double translation[3],
    vtkTable* result = nullptr);

protected:
  vtkShapeSimDescriptorMatcher();
  ~vtkShapeSimDescriptorMatcher() override;

  int PoseCriterion = OutsideFractions;
  vtkNew<vtkShapeSimPoseCandidates> PoseCandidates;
  bool RefinePose = true;
  bool RefineTranslation = true;

private:
  vtkShapeSimDescriptorMatcher(const vtkShapeSimDescriptorMatcher&) = delete;
  void operator=(const vtkShapeSimDescriptorMatcher&) = delete;
  // The search on prepared shapes reads the knobs (vtkShapeSimDescriptorMatching.h).
  friend class vtkShapeSimDescriptorMatching;
};

#endif
