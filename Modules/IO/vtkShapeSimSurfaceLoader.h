// Read + validate in one call: what every shapesim subcommand (props, align,
// sdf, compare) does with a mesh path before using it.
//
//   vtkNew<vtkShapeSimSurfaceLoader> loader;
//   vtkSmartPointer<vtkPolyData> surface = loader->Load("bone.ply");
//   if (!surface) { std::cerr << loader->GetErrorMessage(); } // "<file>: <defect>"
//
// The validator's settings are reachable through GetValidator() before Load().
#ifndef vtkShapeSimSurfaceLoader_h
#define vtkShapeSimSurfaceLoader_h

#include "ShapeSimIOModule.h"
#include "vtkNew.h"
#include "vtkObject.h"
#include "vtkShapeSimSurfaceReport.h"
#include "vtkSmartPointer.h"

#include <string>

class vtkPolyData;
class vtkShapeSimErrorObserver;
class vtkShapeSimMeshReader;
class vtkShapeSimSurfaceValidator;

class SHAPESIMIO_EXPORT vtkShapeSimSurfaceLoader : public vtkObject
{
public:
  static vtkShapeSimSurfaceLoader* New();
  vtkTypeMacro(vtkShapeSimSurfaceLoader, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // The validated, repaired surface, or nullptr when the file cannot be read or
  // does not describe a closed surface (then GetErrorMessage() says why).
  vtkSmartPointer<vtkPolyData> Load(const std::string& path);

  // "<file>: <defect>" after a failed Load(), empty otherwise.
  const std::string& GetErrorMessage() const { return this->ErrorMessage; }
  // The defect alone.
  const std::string& GetDefect() const { return this->Defect; }
  // Validation report of the last Load() (also filled as far as it got on failure).
  const vtkShapeSimSurfaceReport& GetReport() const;
  // Format the reader detected ("stl-binary", "ply", ...).
  const std::string& GetFormat() const;

  vtkShapeSimMeshReader* GetReader() { return this->Reader; }
  vtkShapeSimSurfaceValidator* GetValidator() { return this->Validator; }

protected:
  vtkShapeSimSurfaceLoader();
  ~vtkShapeSimSurfaceLoader() override;

private:
  vtkShapeSimSurfaceLoader(const vtkShapeSimSurfaceLoader&) = delete;
  void operator=(const vtkShapeSimSurfaceLoader&) = delete;

  vtkNew<vtkShapeSimMeshReader> Reader;
  vtkNew<vtkShapeSimSurfaceValidator> Validator;
  vtkNew<vtkShapeSimErrorObserver> Observer;
  std::string ErrorMessage;
  std::string Defect;
};

#endif
