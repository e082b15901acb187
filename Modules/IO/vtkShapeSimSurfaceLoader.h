// Read + validate in one call: what every shapesim subcommand (props, align,
// sdf, compare) does with a mesh path before using it.
//
//   vtkNew<vtkShapeSimSurfaceLoader> loader;
//   vtkNew<vtkShapeSimErrorObserver> errors;
//   errors->ObserveErrorsOf(loader);
//   vtkSmartPointer<vtkPolyData> surface = loader->Load("bone.ply");
//   if (!surface) { std::cerr << "bone.ply: " << errors->GetFirstError(); }
//
// It is also a source (a vtkPolyDataAlgorithm without inputs), which is how
// wrapped languages use it:
//
//   loader = shapesim.vtkShapeSimSurfaceLoader()
//   loader.SetFileName("bone.ply")
//   loader.Update()          # on failure: a VTK error, GetErrorCode() != 0
//   surface = loader.GetOutput()
//
// The output is the validated, repaired surface with the validator's field
// data. Failures (of Load() as of Update()): a VTK error (ErrorEvent) whose
// message is the reader's or the validator's, naming the defect (the file is
// the one given), GetErrorCode() theirs (VTK's file codes from
// vtkShapeSimMeshReader, vtkShapeSimErrorCode::BadInput for a surface that
// encloses nothing; vtkErrorCode::NoFileNameError without a FileName), and an
// empty output.
//
// The validator's settings are reachable through GetValidator() before Load().
#ifndef vtkShapeSimSurfaceLoader_h
#define vtkShapeSimSurfaceLoader_h

#include "ShapeSimIOModule.h"
#include "vtkNew.h"
#include "vtkPolyDataAlgorithm.h"
#include "vtkShapeSimSurfaceReport.h"
#include "vtkSmartPointer.h"

#include <string>

class vtkPolyData;
class vtkShapeSimErrorObserver;
class vtkShapeSimMeshReader;
class vtkShapeSimSurfaceValidator;

class SHAPESIMIO_EXPORT vtkShapeSimSurfaceLoader : public vtkPolyDataAlgorithm
{
public:
  static vtkShapeSimSurfaceLoader* New();
  vtkTypeMacro(vtkShapeSimSurfaceLoader, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // The file the pipeline reads (Update()).
  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);

  // The validated, repaired surface, or nullptr (with a VTK error and error
  // code as above) when the file cannot be read or does not describe a closed
  // surface. Does not touch FileName or the output. (Not wrapped: wrapped
  // languages use the pipeline.)
  VTK_WRAPEXCLUDE vtkSmartPointer<vtkPolyData> Load(const std::string& path);
  // Validation report of the last Load() (also filled as far as it got on failure).
  // (Not wrapped: the report is also the output's field data.)
  VTK_WRAPEXCLUDE const vtkShapeSimSurfaceReport& GetReport() const;
  // Format the reader detected ("stl-binary", "ply", ...).
  const std::string& GetFormat() const;

  vtkShapeSimMeshReader* GetReader() { return this->Reader; }
  vtkShapeSimSurfaceValidator* GetValidator() { return this->Validator; }

protected:
  vtkShapeSimSurfaceLoader();
  ~vtkShapeSimSurfaceLoader() override;

  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

private:
  vtkShapeSimSurfaceLoader(const vtkShapeSimSurfaceLoader&) = delete;
  void operator=(const vtkShapeSimSurfaceLoader&) = delete;

  vtkNew<vtkShapeSimMeshReader> Reader;
  vtkNew<vtkShapeSimSurfaceValidator> Validator;
  vtkNew<vtkShapeSimErrorObserver> Observer;
  // Reads and validates `path`; the surface into `surface`. False after a VTK
  // error with the error code set.
  bool Run(const std::string& path, vtkPolyData* surface);

  char* FileName = nullptr;
};

#endif
