// Class labels of a collection's files from a CSV `file,<column>,...`: the
// first column names a file relative to the CSV's folder; a label is one or
// more columns (LabelBy, comma-separated, joined with '/': "class,side" gives
// "femur/left"). Files are matched by vtkShapeSimShardedIndex::CanonicalKey,
// so "bones/a.stl" and "./bones/../bones/a.stl" are one file.
//
//   vtkNew<vtkShapeSimCollectionLabels> labels;
//   labels->SetLabelBy("class");
//   if (!labels->ReadFile("labels.csv")) ... // the ErrorEvent's message says why
//   labels->GetLabel("bones/a.stl")          // "femur", or null
//
// With vtkShapeSimScoreMatrix's output and vtkShapeSimRetrievalMetrics this
// is the leave-one-out retrieval quality `shapesim matrix --labels` reports.
#ifndef vtkShapeSimCollectionLabels_h
#define vtkShapeSimCollectionLabels_h

#include "ShapeSimCollectionsModule.h"
#include "vtkObject.h"

#include <memory>
#include <string>

class vtkIdList;
class vtkStringArray;

class SHAPESIMCOLLECTIONS_EXPORT vtkShapeSimCollectionLabels : public vtkObject
{
public:
  static vtkShapeSimCollectionLabels* New();
  vtkTypeMacro(vtkShapeSimCollectionLabels, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // The label column(s), comma-separated (default "class").
  vtkSetStringMacro(LabelBy);
  vtkGetStringMacro(LabelBy);

  // Reads the CSV. 1, or 0 and a VTK error (ErrorEvent) "<csv>: <defect>".
  int ReadFile(const char* csv);
  const char* GetFileName() const { return this->FileName.c_str(); }

  // The label of `file`, or null when the CSV has none for it.
  const char* GetLabel(const char* file) const;
  int GetNumberOfLabelledFiles() const;
  // The labels of `files` in order (`labels` emptied first; "" for a file
  // without one) and the positions of the files without (`unlabelled`
  // emptied first; may be null). Returns how many have none.
  vtkIdType GetLabels(vtkStringArray* files,
    vtkStringArray* labels,
    vtkIdList* unlabelled = nullptr) const;

protected:
  vtkShapeSimCollectionLabels();
  ~vtkShapeSimCollectionLabels() override;

  char* LabelBy = nullptr;

private:
  vtkShapeSimCollectionLabels(const vtkShapeSimCollectionLabels&) = delete;
  void operator=(const vtkShapeSimCollectionLabels&) = delete;

  int Fail(const std::string& message);

  struct Internals;
  std::unique_ptr<Internals> Internal;
  std::string FileName;
};

#endif
