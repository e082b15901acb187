// A compact vector per shape for an approximate nearest-neighbour pre-filter
// of collection search (issue 13), computed from its lattice descriptor
// (vtkShapeSimShapeDescriptor) alone: no mesh is read again.
//
// The descriptor's exterior-distance codes are sampled on a fixed coarse grid
// in the canonical frame: GridSize cells of CellSize (units of d_max =
// cbrt(V) = 1), symmetric about the origin, each sampled at
// SamplesPerCell^3 points. A cell's value is the mean over its points of the
// clamped exterior distance min(code, n) / n (0 inside the shape, 1 at d_max
// and beyond or outside the descriptor's box) and, with Channels = 2, also
// the inside fraction. The L2 distance of two such vectors tracks the
// normalised volume error of the pair in the pose they are sampled in.
//
// Output: a vtkTable with one row per pose of the input, column "embedding"
// (float, GetDimension() components), "proper" (1, 0 for a mirror) and
// "rotation" (9 doubles, row-major, canonical -> canonical). Row 0 is the
// identity: what an index stores. With QueryPoses on, the other rows are the
// pose candidates the exact matcher would try for this shape against itself
// (vtkShapeSimPoseCandidates in SweepOutermost order: the sign flips, with
// AllowReflection the mirrors too, and the permutations and sweep where the
// shape's moments are close), so a query searched with every row and the best
// distance kept finds entries in any pose the exact score allows, and none
// in a pose it does not (a right femur's mirror only with AllowReflection).
//
// Sign flips and axis permutations are exact: a point on a voxel face is
// taken into the voxel farther from the origin on both sides, so the sampling
// commutes with them.
#ifndef vtkShapeSimShapeEmbedding_h
#define vtkShapeSimShapeEmbedding_h

#include "ShapeSimCollectionsModule.h"
#include "vtkTableAlgorithm.h"

#include <string>

class vtkImageData;

class SHAPESIMCOLLECTIONS_EXPORT vtkShapeSimShapeEmbedding : public vtkTableAlgorithm
{
public:
  static vtkShapeSimShapeEmbedding* New();
  vtkTypeMacro(vtkShapeSimShapeEmbedding, vtkTableAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // Cells per axis (each even, so the grid is symmetric about the origin);
  // default 8 x 4 x 4 (x carries the longest extent in canonical pose): as
  // good a pre-filter as 10 x 6 x 6 of 0.5 at a third of the floats
  // (Documentation/scaling.md, "The embedding pre-filter").
  vtkSetVector3Macro(GridSize, int);
  vtkGetVector3Macro(GridSize, int);
  // Edge of a cell in units of d_max (default 0.75).
  vtkSetClampMacro(CellSize, double, 1e-3, 100.0);
  vtkGetMacro(CellSize, double);
  // Sample points per cell and axis (default 4).
  vtkSetClampMacro(SamplesPerCell, int, 1, 16);
  vtkGetMacro(SamplesPerCell, int);
  // 1: clamped exterior distance per cell; 2: also the inside fraction.
  vtkSetClampMacro(Channels, int, 1, 2);
  vtkGetMacro(Channels, int);
  // Floats per embedding: cells times channels.
  int GetDimension() const;
  // The parameters that decide the vectors, as one line (e.g. "grid 8 4 4
  // cell 0.75 samples 4 channels 1"): an index stores it with its
  // embeddings, and a search uses them only when it is its own.
  std::string GetSpecification() const;

  // Also emit the pose candidates (see above; default off: the identity only).
  vtkSetMacro(QueryPoses, bool);
  vtkGetMacro(QueryPoses, bool);
  vtkBooleanMacro(QueryPoses, bool);
  // The matcher's knobs that decide which poses count.
  vtkSetMacro(AllowReflection, bool);
  vtkGetMacro(AllowReflection, bool);
  vtkBooleanMacro(AllowReflection, bool);
  vtkSetClampMacro(SymmetryTolerance, double, 0.0, 1.0);
  vtkGetMacro(SymmetryTolerance, double);
  vtkSetClampMacro(SweepStep, double, 0.1, 90.0);
  vtkGetMacro(SweepStep, double);

protected:
  vtkShapeSimShapeEmbedding();
  ~vtkShapeSimShapeEmbedding() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  int GridSize[3] = { 8, 4, 4 };
  double CellSize = 0.75;
  int SamplesPerCell = 4;
  int Channels = 1;
  bool QueryPoses = false;
  bool AllowReflection = false;
  double SymmetryTolerance = 0.05;
  double SweepStep = 30.0;

private:
  vtkShapeSimShapeEmbedding(const vtkShapeSimShapeEmbedding&) = delete;
  void operator=(const vtkShapeSimShapeEmbedding&) = delete;
};

#endif
