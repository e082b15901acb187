// All-pairs normalised volume error of a collection of shape descriptors
// (vtkShapeSimShapeDescriptor's outputs on one lattice): input port 0 takes
// one connection per shape (AddInputData / AddInputConnection), the output
// is a vtkTable of N double columns, one per candidate, named by Names (or
// "0", "1", ...), and N rows, one per query: entry (i, j) is the NVE of
// shape i (query) against shape j (candidate), as
// vtkShapeSimDescriptorMatcher::Compare scores it (the Matcher's settings).
// The layout vtkShapeSimMatrixHeatMap draws.
//
// The pairs of a row are scored in parallel (vtkSMPTools); ProgressEvent
// after each row. With a Controller of P > 1 processes (every process given
// the same descriptors), process r scores rows r, r + P, ... and every
// process gets the whole matrix, the same numbers one process computes.
// A descriptor that is not one, or descriptors of different lattices: a VTK
// error, error code vtkShapeSimErrorCode::BadInput, empty output.
#ifndef vtkShapeSimScoreMatrix_h
#define vtkShapeSimScoreMatrix_h

#include "ShapeSimCollectionsModule.h"
#include "vtkShapeSimCollectionAlgorithm.h"

class vtkStringArray;

class SHAPESIMCOLLECTIONS_EXPORT vtkShapeSimScoreMatrix : public vtkShapeSimCollectionAlgorithm
{
public:
  static vtkShapeSimScoreMatrix* New();
  vtkTypeMacro(vtkShapeSimScoreMatrix, vtkShapeSimCollectionAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // Adds one shape's descriptor (AddInputDataObject on port 0).
  void AddInputData(vtkDataObject* descriptor) { this->AddInputDataObject(0, descriptor); }

  // One name per input (the column names); null: "0", "1", ...
  virtual void SetNames(vtkStringArray*);
  vtkGetObjectMacro(Names, vtkStringArray);

  // The rows this process scores (for a progress display).
  int GetNumberOfLocalRows();

  vtkMTimeType GetMTime() override;

protected:
  vtkShapeSimScoreMatrix();
  ~vtkShapeSimScoreMatrix() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation* request,
    vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  vtkStringArray* Names = nullptr;

private:
  vtkShapeSimScoreMatrix(const vtkShapeSimScoreMatrix&) = delete;
  void operator=(const vtkShapeSimScoreMatrix&) = delete;
};

#endif
