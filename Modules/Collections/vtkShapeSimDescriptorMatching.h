// The pose search and score of vtkShapeSimDescriptorMatcher on descriptors
// made ready for matching (voxel lists decoded once, shared between threads),
// for the module's own scans (vtkShapeSimIndexScan, vtkShapeSimIndexSearch,
// vtkShapeSimScoreMatrix) and its tests: a private header, outside the
// wrapped and installed surface (the public one is the matcher's
// CompareDescriptors/ScoreDescriptors on vtkImageData).
#ifndef vtkShapeSimDescriptorMatching_h
#define vtkShapeSimDescriptorMatching_h

#include "ShapeSimCollectionsModule.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

class vtkImageData;
class vtkShapeSimDescriptorMatcher;
class vtkTable;

// The codes of an index entry (format version 4: tiles of the box coded
// independently, vtkShapeSimExteriorCodeCoding) that are decoded only when a
// score needs them exactly. The shape owns a copy of the blob.
struct vtkShapeSimPendingCodes
{
  std::string Blob;
  int Dims[3] = { 0, 0, 0 };        // the box
  int Shift[3] = { 0, 0, 0 };       // a tile is 2^Shift voxels per axis
  int Tiles[3] = { 0, 0, 0 };       // tiles per axis
  std::vector<uint32_t> Start;      // per tile: its zstd frame in Blob (coded tiles)
  std::vector<uint32_t> Size;       //   and the frame's size, 0 for a constant tile
  std::vector<unsigned char> Kind;  // per tile: vtkShapeSimExteriorCodeCoding::TileKind
  std::vector<unsigned char> Value; // the code of a constant tile
  std::vector<unsigned char> Ready; // per tile: its codes are in the shape's Codes
  size_t Remaining = 0;             // tiles not decoded; 0: Codes are all exact
  std::string Error;                // why a tile did not decode ("" if none did)
};

// A descriptor made ready for matching: immutable once prepared, except that
// the pending codes of an index entry unpacked by
// vtkShapeSimShapeIndexRows::Unpack are decoded into Codes when a score reads
// them (such a shape is used by one thread at a time, as the scans' buffers
// are).
struct vtkShapeSimPreparedShape
{
  int Half[3] = { 0, 0, 0 }; // lattice voxels i in [-Half, Half) per axis
  // ExteriorBin, x fastest. With Pending.Remaining > 0 only the inside codes
  // (vtkShapeSimShapeDescriptor::InsideCode) are all in place, and the tiles
  // marked Ready; every other code is the saturated bin count until its tile
  // is decoded. That is all a pose search ranking by OutsideFractions reads
  // (inside or not); the final score and VolumeError decode what they read.
  mutable std::vector<unsigned char> Codes;
  mutable vtkShapeSimPendingCodes Pending;
  std::vector<float> Voxels;     // occupied voxel centres, lattice units
  std::vector<float> Sample;     // a fixed subset of Voxels (ranks candidates)
  std::vector<float> FineSample; // a larger subset (refines the pose)
  double CanonicalMatrix[16];    // input -> canonical, row-major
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
  // one shape per thread). The inside codes are looked for in codes [from,
  // to) of the box (the caller knows there are none outside). False when no
  // voxel is occupied.
  static bool BuildVoxelLists(vtkShapeSimPreparedShape& shape,
    int sampleSize = 1024,
    int fineSampleSize = 2048,
    size_t from = 0,
    size_t to = static_cast<size_t>(-1));
  // Decodes every pending tile of `shape` (its Codes then all exact). False
  // (and Pending.Error) when a tile's frame is corrupt.
  static bool DecodePending(const vtkShapeSimPreparedShape& shape);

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
