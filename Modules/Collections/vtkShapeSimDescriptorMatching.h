// The pose search and score of vtkShapeSimDescriptorMatcher on descriptors
// made ready for matching (voxel lists decoded once, shared between threads),
// for the module's own scans (vtkShapeSimIndexScan, vtkShapeSimIndexSearch,
// vtkShapeSimScoreMatrix) and its tests: a private header, outside the
// wrapped and installed surface (the public one is the matcher's
// CompareDescriptors/ScoreDescriptors on vtkImageData).
#ifndef vtkShapeSimDescriptorMatching_h
#define vtkShapeSimDescriptorMatching_h

#include "ShapeSimCollectionsModule.h"

#include <memory>
#include <string>
#include <vector>

class vtkImageData;
class vtkShapeSimDescriptorMatcher;
class vtkTable;

// A descriptor made ready for matching: immutable once prepared.
struct vtkShapeSimPreparedShape
{
  int Half[3] = { 0, 0, 0 };        // lattice voxels i in [-Half, Half) per axis
  std::vector<unsigned char> Codes; // ExteriorBin, x fastest
  std::vector<float> Voxels;        // occupied voxel centres, lattice units
  std::vector<float> Sample;        // a fixed subset of Voxels (ranks candidates)
  std::vector<float> FineSample;    // a larger subset (refines the pose)
  double CanonicalMatrix[16];       // input -> canonical, row-major
  double Volume = 0.0;
  double Moments[3] = { 0, 0, 0 };
  int Resolution = 0;
  int NumberOfBins = 0;
  size_t CountOccupied() const { return this->Voxels.size() / 3; }
};

// The score of A (the query) against B in one pose.
struct vtkShapeSimMatchResult
{
  double NVE = 0.0;
  double NVEAB = 0.0; // A's volume outside B's offset hulls
  double NVEBA = 0.0;
  // |A xor B| / mean(|A|, |B|) in lattice voxels: the symmetric difference
  // as a fraction of the (unit) volume, as vtkShapeSimPoseAlignment's.
  double SymmetricDifference = 0.0;
  double Rotation[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 }; // A canonical -> B canonical
  double Translation[3] = { 0, 0, 0 };                // after it, canonical units
  double Transform[16];                               // A input -> B input, row-major
  double Scale = 1.0;                                 // cbrt(V_B / V_A)
  bool Reflected = false;
  int CandidatesTried = 0;
};

class SHAPESIMCOLLECTIONS_EXPORT vtkShapeSimDescriptorMatching
{
public:
  // Null (and `error` set) when the image is not a descriptor. The sample
  // that ranks candidates is every k-th occupied voxel, k chosen so that
  // about `sampleSize` remain (the final score uses all).
  static std::shared_ptr<const vtkShapeSimPreparedShape> Prepare(vtkImageData* descriptor,
    std::string* error,
    int sampleSize = 1024,
    int fineSampleSize = 2048);
  // Fills Voxels, Sample and FineSample of a shape whose Codes and Half are
  // set, reusing the vectors' memory (for scans that decode entries into
  // one shape per thread). False when no voxel is occupied.
  static bool BuildVoxelLists(vtkShapeSimPreparedShape& shape,
    int sampleSize = 1024,
    int fineSampleSize = 2048);

  // Pose search (with the knobs of `matcher`) and score of `a` (the query)
  // against `b`. The shapes must share Resolution and NumberOfBins.
  // Thread-safe.
  static vtkShapeSimMatchResult Compare(const vtkShapeSimDescriptorMatcher* matcher,
    const vtkShapeSimPreparedShape& a,
    const vtkShapeSimPreparedShape& b);
  // The score of one given pose (q = R p + t in canonical coordinates; t may
  // be null), on all voxels.
  static vtkShapeSimMatchResult Score(const vtkShapeSimPreparedShape& a,
    const vtkShapeSimPreparedShape& b,
    const double rotation[9],
    const double translation[3] = nullptr);

  // How many voxels the passes take at a time: 16 (AVX-512F), 8 (AVX2) or
  // 1 (the scalar loop); by default the widest this build and CPU have
  // (GetWidestPasses). Every width gives the same counts bit for bit
  // (TestCollections checks it). SetPassWidth takes the widest available
  // loop not wider than `lanes`; for tests and benchmarks: it applies to
  // every matcher of the process.
  static int GetWidestPasses();
  static void SetPassWidth(int lanes);
  static int GetPassWidth();

  // The result columns of CompareDescriptors on an emptied `table` (after
  // `leading` string columns named in it, e.g. { "path", "key" }), and one
  // row of them per result.
  static void InitializeResultTable(vtkTable* table, const std::vector<std::string>& leading = {});
  static void AppendResult(vtkTable* table, const vtkShapeSimMatchResult& result);
};

#endif
