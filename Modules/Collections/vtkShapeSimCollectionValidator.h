// Reads and validates every file of a collection before any of them is
// described, so a broken file is found in the seconds validation takes, not
// after minutes of describing the files before it (what `shapesim index` and
// `shapesim matrix` do first).
//
//   vtkNew<vtkShapeSimCollectionValidator> files;
//   files->GetValidator()->SetWindingNumberFallback(true); // settings of every file
//   files->SetFileNames(paths); // a vtkStringArray
//   vtkNew<vtkShapeSimErrorObserver> errors;
//   errors->ObserveErrorsOf(files);
//   if (!files->Validate()) // stopped at the first bad file (StopAtFirstBad)
//   {
//     std::cerr << errors->GetFirstError() << "\n"; // "<file>: <defect>"
//     // files->GetFirstBad() is the file, files->GetErrorCode() the kind
//   }
//   for (vtkIdType i = 0; i < files->GetNumberOfFiles(); ++i)
//     if (files->IsGood(i))
//       describe(files->GetSurface(i)); // the validated surface, kept or read again
//
// Progress: a vtkCommand::ProgressEvent (fraction done, a double*) after each
// file, GetCurrentFile() naming the one just validated.
//
// Files are validated one after the other in the order given (each
// validation is multithreaded where it needs to be); with StopAtFirstBad
// (default) validation stops at the first file that cannot be used, so
// GetFirstBad() is the first bad file in that order; with it off every file
// is validated and each bad one recorded (`--skip-bad`). A file is bad when
// vtkShapeSimSurfaceLoader refuses it (unreadable, malformed, or a surface
// the validator refuses with the settings of GetValidator()); a failure of
// the machine or of ShapeSim while reading (out of memory) is recorded as an
// internal failure and always stops validation.
//
// The validated surfaces are kept for GetSurface() while their total size
// stays within MaximumKeptMegabytes; the others are read and validated again
// when asked for (the same surface, as validation is deterministic), so a
// large collection does not have to fit in memory at once.
#ifndef vtkShapeSimCollectionValidator_h
#define vtkShapeSimCollectionValidator_h

#include "ShapeSimCollectionsModule.h"
#include "vtkNew.h"
#include "vtkObject.h"
#include "vtkShapeSimSurfaceReport.h"

#include <memory>
#include <string>

class vtkIdList;
class vtkPolyData;
class vtkShapeSimSurfaceValidator;
class vtkStringArray;

class SHAPESIMCOLLECTIONS_EXPORT vtkShapeSimCollectionValidator : public vtkObject
{
public:
  static vtkShapeSimCollectionValidator* New();
  vtkTypeMacro(vtkShapeSimCollectionValidator, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // The settings every file is validated with (this validator is never run
  // itself; its settings are copied into each file's). Defaults:
  // vtkShapeSimSurfaceValidator's.
  vtkShapeSimSurfaceValidator* GetValidator() { return this->Validator; }

  // Stop at the first file that cannot be used (default on); off: validate
  // every file and record each failure.
  vtkSetMacro(StopAtFirstBad, bool);
  vtkGetMacro(StopAtFirstBad, bool);
  vtkBooleanMacro(StopAtFirstBad, bool);

  // Validated surfaces are kept for GetSurface() up to this total size
  // (vtkDataObject::GetActualMemorySize); beyond it they are released and
  // read again on demand. Default 1024; 0 keeps none.
  vtkSetClampMacro(MaximumKeptMegabytes, double, 0.0, 1e9);
  vtkGetMacro(MaximumKeptMegabytes, double);

  // The files, in the order they are validated. Clears earlier results.
  void SetFileNames(vtkStringArray* files);
  vtkIdType GetNumberOfFiles() const;
  // File i as given (null outside the range).
  const char* GetFileName(vtkIdType i) const;

  // During Validate(): the file just validated, at each ProgressEvent (-1
  // outside Validate()).
  vtkGetMacro(CurrentFile, vtkIdType);

  // Validates the files. Returns false when it stopped early: at the first
  // bad file with StopAtFirstBad, or at an internal failure (see
  // GetErrorCode()); true otherwise, also when bad files were recorded with
  // StopAtFirstBad off.
  bool Validate();

  enum Status
  {
    NotValidated = 0, // validation stopped before this file
    Good,
    Bad,            // the file's own defect: GetDefect(i)
    InternalFailure // the reader or validator failed for another reason
  };
  int GetStatus(vtkIdType i) const;
  bool IsGood(vtkIdType i) const { return this->GetStatus(i) == Good; }
  // The defect alone, and "<file>: <defect>" (empty for a good file).
  std::string GetDefect(vtkIdType i) const;
  std::string GetFileErrorMessage(vtkIdType i) const;
  // The validation report of file i (what was repaired; as far as it got for
  // a bad file) and the format the reader detected.
  // (The report's C++ struct; its counts are in vtkShapeSimSurfaceLoader's
  // field data for wrapped languages.)
  VTK_WRAPEXCLUDE const vtkShapeSimSurfaceReport& GetReport(vtkIdType i) const;
  std::string GetFormat(vtkIdType i) const;
  // Seconds spent reading and validating file i.
  double GetSeconds(vtkIdType i) const;

  // The first bad file (Bad or InternalFailure; -1 when there is none), and
  // every one (ascending, `bad` emptied first). Files after a stop are
  // NotValidated, not bad.
  vtkIdType GetFirstBad() const;
  void GetBadFiles(vtkIdList* bad) const;
  vtkIdType GetNumberOfGoodFiles() const;

  // The validated surface of good file i: the one kept, or read and
  // validated again (then held until the next GetSurface() or
  // ReleaseSurface(); take a reference to keep it longer). Null for a file
  // that is not good, or when reading it again fails now (the file changed
  // since; a VTK error says why).
  vtkPolyData* GetSurface(vtkIdType i);
  // Drops the kept surface of file i (e.g. once it is described).
  void ReleaseSurface(vtkIdType i);
  // Megabytes of surfaces kept now.
  double GetKeptMegabytes() const { return this->KeptMegabytes; }

  // Validate() returning false and GetSurface() returning null raise a VTK
  // error ("<file>: <defect>", an ErrorEvent: observe it) and set this code:
  // a vtkShapeSimErrorCode (BadInput, InternalFailure); 0 otherwise. The file
  // is GetFirstBad() (Validate) or the one asked for (GetSurface).
  unsigned long GetErrorCode() const { return this->ErrorCode; }
  // Wall-clock seconds of the last Validate().
  double GetValidateSeconds() const { return this->ValidateSeconds; }

protected:
  vtkShapeSimCollectionValidator();
  ~vtkShapeSimCollectionValidator() override;

  bool StopAtFirstBad = true;
  double MaximumKeptMegabytes = 1024.0;

private:
  vtkShapeSimCollectionValidator(const vtkShapeSimCollectionValidator&) = delete;
  void operator=(const vtkShapeSimCollectionValidator&) = delete;

  struct Internals;
  std::unique_ptr<Internals> Internal;
  vtkNew<vtkShapeSimSurfaceValidator> Validator;
  vtkIdType CurrentFile = -1;
  double KeptMegabytes = 0.0;
  unsigned long ErrorCode = 0;
  double ValidateSeconds = 0.0;
};

#endif
