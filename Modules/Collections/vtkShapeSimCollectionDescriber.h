// A collection's mesh files turned into shape descriptors on one lattice
// (what `shapesim index`, `matrix` and `search` do before they score): every
// file is read and validated first (vtkShapeSimCollectionValidator), so a bad
// file stops the run in the seconds validation takes, then the usable ones
// are described (vtkShapeSimShapeDescriptor at Resolution and NumberOfBins).
//
//   vtkNew<vtkShapeSimCollectionDescriber> describer;
//   describer->SetFileNames(paths);    // vtkStringArray, the same on every process
//   describer->SetSkipBad(true);       // leave the bad files out instead of failing
//   describer->SetController(controller); // optional: share the files
//   describer->Update();
//   vtkTable* files = describer->GetStatusTable(); // one row per file, in input order
//   vtkImageData* d = vtkImageData::SafeDownCast(describer->GetOutput()->GetBlock(i));
//
// Outputs. Port 0: a vtkMultiBlockDataSet of one block per file (named by its
// path): the descriptor, or null for a file left out or not held here. Port
// 1 (GetStatusTable): one row per file, the same on every process, columns
// "path", "owner" (the process that read it; -1: none), "status" (Status),
// "ok" (1 when described), "error" ("<file>: <defect>", "" when none),
// "error_code" (0, vtkShapeSimErrorCode::BadInput or InternalFailure),
// "format" (as the reader detected it), "defects" (number of repairs made
// while loading), "notes" (the repairs, "kind (count): action" lines),
// "validate_seconds", "describe_seconds"; field data "FirstFailure" (the
// file that stopped the run, -1), "ValidateSeconds" and "DescribeSeconds"
// (this process's wall-clock seconds). Port 2 (GetSurfaces, with
// KeepSurfaces): the validated surface of each file described here.
//
// Processes. With a Controller of P > 1 processes each file is read and
// described by one process: the Owners given (each process needs its own
// entries right: the files it owns; the others' ownership is learned from
// them), or else dealt by cost, largest first to the least-loaded process
// (cost: file size plus 300 KB of lattice work). With GatherDescriptors
// (default) every process then receives every descriptor from its owner.
// With ShareEachFile every process reads every file and the processes
// describe each one together, each a piece of its lattice (the same bytes
// as one process; a query of `shapesim search`).
//
// Failures. A file the validator or the descriptor refuses is its own
// defect: with SkipBad it is left out (status Invalid or Undescribable);
// without, the run stops. A failure of the machine or of ShapeSim always
// stops it. On a stop every process reports the same failure, the first in
// input order (what one process would have met first), as a VTK error with
// the table's message, error code BadInput or InternalFailure, FirstFailure
// naming its row, and no descriptors.
//
// Progress: ProgressEvent after each file validated and each described
// (fraction of this process's work), with GetPhase() and GetCurrentFile()
// telling which; ValidatedEvent once every process's files are validated
// and the table holds every validation result (before any is described).
#ifndef vtkShapeSimCollectionDescriber_h
#define vtkShapeSimCollectionDescriber_h

#include "ShapeSimCollectionsModule.h"
#include "vtkCommand.h"
#include "vtkMultiBlockDataSetAlgorithm.h"

#include <memory>

class vtkDoubleArray;
class vtkIdList;
class vtkIntArray;
class vtkMultiProcessController;
class vtkShapeSimSurfaceValidator;
class vtkStringArray;
class vtkTable;

class SHAPESIMCOLLECTIONS_EXPORT vtkShapeSimCollectionDescriber
  : public vtkMultiBlockDataSetAlgorithm
{
public:
  static vtkShapeSimCollectionDescriber* New();
  vtkTypeMacro(vtkShapeSimCollectionDescriber, vtkMultiBlockDataSetAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // The mesh files, in input order.
  virtual void SetFileNames(vtkStringArray*);
  vtkGetObjectMacro(FileNames, vtkStringArray);

  // Optional: the process that reads and describes each file (-1: none).
  virtual void SetOwners(vtkIntArray*);
  vtkGetObjectMacro(Owners, vtkIntArray);

  // The lattice: voxels per cbrt(volume) and histogram bins.
  vtkSetClampMacro(Resolution, int, 4, 1024);
  vtkGetMacro(Resolution, int);
  vtkSetClampMacro(NumberOfBins, int, 1, 254);
  vtkGetMacro(NumberOfBins, int);

  // Leave out the files that cannot be used instead of stopping (default off).
  vtkSetMacro(SkipBad, bool);
  vtkGetMacro(SkipBad, bool);
  vtkBooleanMacro(SkipBad, bool);

  // Every process receives every descriptor (default on); off: each holds
  // the descriptors it made.
  vtkSetMacro(GatherDescriptors, bool);
  vtkGetMacro(GatherDescriptors, bool);
  vtkBooleanMacro(GatherDescriptors, bool);

  // Every process reads every file and all describe each together (default off).
  vtkSetMacro(ShareEachFile, bool);
  vtkGetMacro(ShareEachFile, bool);
  vtkBooleanMacro(ShareEachFile, bool);

  // Output port 2 holds the validated surfaces of the files described here
  // (default off: each surface is released once described).
  vtkSetMacro(KeepSurfaces, bool);
  vtkGetMacro(KeepSurfaces, bool);
  vtkBooleanMacro(KeepSurfaces, bool);

  // Validated surfaces kept in memory between validation and description
  // (vtkShapeSimCollectionValidator); past it they are read again.
  vtkSetClampMacro(MaximumKeptMegabytes, double, 0.0, 1e9);
  vtkGetMacro(MaximumKeptMegabytes, double);

  // The settings every file is validated with (this validator is not run).
  vtkShapeSimSurfaceValidator* GetValidator();

  virtual void SetController(vtkMultiProcessController*);
  vtkGetObjectMacro(Controller, vtkMultiProcessController);

  // Port 1 and port 2 (GetOutput() is port 0).
  vtkTable* GetStatusTable();
  vtkMultiBlockDataSet* GetSurfaces();
  // The described files, in input order: their descriptors as the blocks of
  // `descriptors` and their input positions in `positions` (each emptied
  // first; either may be null). What a collection is scored on, the files
  // SkipBad left out not among them.
  void GetDescribed(vtkMultiBlockDataSet* descriptors, vtkIdList* positions);

  enum Status
  {
    NotProcessed = 0, // owned by no process, or the run stopped before it
    Described,
    Invalid,         // refused by the validator (the file's defect)
    Undescribable,   // refused by the descriptor (e.g. a lattice too large)
    InternalFailure  // the machine or ShapeSim failed on it
  };

  enum Phase
  {
    Validating = 0,
    Describing
  };
  enum Events
  {
    ValidatedEvent = vtkCommand::UserEvent + 7701
  };
  // While running: the phase, the input position of the file just done, and
  // how many files this process handles in the phase.
  vtkGetMacro(Phase, int);
  vtkGetMacro(CurrentFile, vtkIdType);
  vtkGetMacro(PhaseSize, vtkIdType);

  // The process of each item when items of these costs are dealt largest
  // first to the least-loaded of `processes` (ties: lower item, lower
  // process); what the describer does without Owners.
  static void DealByCost(vtkDoubleArray* costs, int processes, vtkIntArray* owners);

  vtkMTimeType GetMTime() override;

protected:
  vtkShapeSimCollectionDescriber();
  ~vtkShapeSimCollectionDescriber() override;

  int FillOutputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation* request,
    vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  vtkStringArray* FileNames = nullptr;
  vtkIntArray* Owners = nullptr;
  int Resolution = 32;
  int NumberOfBins = 200;
  bool SkipBad = false;
  bool GatherDescriptors = true;
  bool ShareEachFile = false;
  bool KeepSurfaces = false;
  double MaximumKeptMegabytes = 1024.0;
  vtkMultiProcessController* Controller = nullptr;
  int Phase = Validating;
  vtkIdType CurrentFile = -1;
  vtkIdType PhaseSize = 0;

private:
  vtkShapeSimCollectionDescriber(const vtkShapeSimCollectionDescriber&) = delete;
  void operator=(const vtkShapeSimCollectionDescriber&) = delete;

  struct Internals;
  std::unique_ptr<Internals> Internal;
};

#endif
