// What a collection query needs of one shape, computed once (paper section 6,
// DESIGN "Collections"): polydata in, a vtkImageData out on the shape's part
// of one lattice shared by every shape.
//
// The lattice lives in the canonical frame of vtkShapeSimCanonicalPose (unit
// volume, so the histograms' d_max = cbrt(V) = 1): cubic voxels of side
// h = 1 / Resolution with centres at ((i + 1/2) h, (j + 1/2) h, (k + 1/2) h).
// It is symmetric about the origin, so the pose flips and axis permutations
// map it onto itself: no shape is ever re-voxelised for them.
//
// Output: the box of lattice voxels covering the shape's bounds plus d_max on
// every side (a voxel outside it is farther than d_max from the shape, in no
// offset hull), symmetric about the origin, with the point array
// "ExteriorBin" (unsigned char): 255 for a voxel inside the shape (exact
// signed distance < 0), otherwise the number of the n offset hulls
// (j + 1) d_max / n, j = 0..n-1, that do not contain the voxel, i.e.
// min(n, ceil(d / eps) - 1) for exterior distance d and eps = d_max / n. The
// mean of these numbers over another shape's voxels is that shape's half of
// the normalised volume error (vtkShapeSimDistanceHistogram's NVE_AB).
// Field data: "CanonicalMatrix" (16, row-major, input -> canonical),
// "Volume", "CanonicalMoments" (3, ascending), "Resolution", "NumberOfBins",
// "OccupiedVoxels".
//
// Distances come from the exact backend of vtkShapeSimSignedDistanceField.
// The box needs the canonical pose, computed once, in RequestData, which
// publishes it (whole and update extent); RequestInformation promises an
// empty box on the lattice's spacing and does not update the upstream.
#ifndef vtkShapeSimShapeDescriptor_h
#define vtkShapeSimShapeDescriptor_h

#include "ShapeSimCollectionsModule.h"
#include "vtkImageAlgorithm.h"

#include <string>

class vtkImageData;
class vtkMultiProcessController;
class vtkPolyData;

class SHAPESIMCOLLECTIONS_EXPORT vtkShapeSimShapeDescriptor : public vtkImageAlgorithm
{
public:
  static vtkShapeSimShapeDescriptor* New();
  vtkTypeMacro(vtkShapeSimShapeDescriptor, vtkImageAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // Lattice steps per cbrt(V) (= d_max of the unit-volume shape). A femur,
  // six times longer than wide, gets about 3.6 Resolution voxels along its
  // length and 0.6 Resolution across its shaft.
  vtkSetClampMacro(Resolution, int, 4, 1024);
  vtkGetMacro(Resolution, int);

  // Number of histogram bins n (the paper's 200; at most 254).
  vtkSetClampMacro(NumberOfBins, int, 1, 254);
  vtkGetMacro(NumberOfBins, int);

  // Upper bound on the lattice voxels of one descriptor, checked before
  // anything is allocated (default: the distance field's memory bound).
  vtkSetMacro(MaximumNumberOfPoints, double);
  vtkGetMacro(MaximumNumberOfPoints, double);

  // Describe only the z layers of piece Piece of NumberOfPieces
  // (vtkShapeSimExactDistance::PieceLayers of the box's layers): the other
  // codes are 0, "OccupiedVoxels" counts the piece's, and a piece may hold
  // none. Pieces joined layer by layer are the whole descriptor, byte for
  // byte (ranks of an MPI job split one query this way). Default: one piece.
  vtkSetClampMacro(Piece, int, 0, VTK_INT_MAX);
  vtkGetMacro(Piece, int);
  vtkSetClampMacro(NumberOfPieces, int, 1, VTK_INT_MAX);
  vtkGetMacro(NumberOfPieces, int);

  // With a controller of P > 1 processes (each given the same surface),
  // process r describes piece r of P and the pieces are joined on every
  // process: each holds the descriptor one process computes, byte for byte,
  // in about 1/P of the distance work (Piece and NumberOfPieces are then
  // not used). A failure on any process is every process's, with the
  // message of the lowest that failed.
  virtual void SetController(vtkMultiProcessController*);
  vtkGetObjectMacro(Controller, vtkMultiProcessController);

  static constexpr unsigned char InsideCode = 255;

protected:
  vtkShapeSimShapeDescriptor();
  ~vtkShapeSimShapeDescriptor() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  void RelayProgress(vtkObject* caller, unsigned long, void*);

  int Resolution = 32;
  int NumberOfBins = 200;
  double MaximumNumberOfPoints;
  int Piece = 0;
  int NumberOfPieces = 1;
  vtkMultiProcessController* Controller = nullptr;

private:
  // One piece into `output`; 0 with `code` and `message` on failure.
  int DescribePiece(vtkPolyData* input,
    vtkImageData* output,
    int piece,
    int pieces,
    unsigned long& code,
    std::string& message);
  // The pieces of every process joined; 0 with `code` and `message`.
  int JoinPieces(vtkImageData* output, unsigned long& code, std::string& message);

  vtkShapeSimShapeDescriptor(const vtkShapeSimShapeDescriptor&) = delete;
  void operator=(const vtkShapeSimShapeDescriptor&) = delete;
};

#endif
