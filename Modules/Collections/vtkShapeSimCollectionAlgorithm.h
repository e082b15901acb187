// What the collection algorithms (vtkShapeSimScoreMatrix,
// vtkShapeSimIndexSearch) share: shape descriptors in on port 0, each
// requested whole (every descriptor has a box of its own), a vtkTable out,
// the pose search and score of Matcher, and the processes of Controller that
// share the work (null or one process: this one does all of it).
// Errors: a VTK error, error code vtkShapeSimErrorCode::BadInput, empty
// output.
#ifndef vtkShapeSimCollectionAlgorithm_h
#define vtkShapeSimCollectionAlgorithm_h

#include "ShapeSimCollectionsModule.h"
#include "vtkTableAlgorithm.h"

#include <string>

class vtkMultiProcessController;
class vtkShapeSimDescriptorMatcher;

class SHAPESIMCOLLECTIONS_EXPORT vtkShapeSimCollectionAlgorithm : public vtkTableAlgorithm
{
public:
  vtkTypeMacro(vtkShapeSimCollectionAlgorithm, vtkTableAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // The pose search and score (a default matcher unless set).
  virtual void SetMatcher(vtkShapeSimDescriptorMatcher*);
  vtkGetObjectMacro(Matcher, vtkShapeSimDescriptorMatcher);

  virtual void SetController(vtkMultiProcessController*);
  vtkGetObjectMacro(Controller, vtkMultiProcessController);

  vtkMTimeType GetMTime() override;

protected:
  vtkShapeSimCollectionAlgorithm();
  ~vtkShapeSimCollectionAlgorithm() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestUpdateExtent(vtkInformation* request,
    vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  // This process and the number of processes (0 and 1 without a controller).
  int GetLocalProcess() const;
  int GetNumberOfProcesses() const;
  // vtkErrorMacro, error code BadInput, returns 0.
  int Fail(const std::string& message);

  vtkShapeSimDescriptorMatcher* Matcher = nullptr;
  vtkMultiProcessController* Controller = nullptr;

private:
  vtkShapeSimCollectionAlgorithm(const vtkShapeSimCollectionAlgorithm&) = delete;
  void operator=(const vtkShapeSimCollectionAlgorithm&) = delete;
};

#endif
