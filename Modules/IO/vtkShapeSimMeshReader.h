// Reads a surface mesh (STL ascii/binary, PLY, OBJ, OFF, VTP, legacy VTK) into
// vtkPolyData: triangles only (polygons split, strips converted), points in
// double precision, coincident STL corners merged exactly.
//
// Every defect of the file is a clean failure, never a crash, a hang or a huge
// allocation: a VTK error (ErrorEvent) whose one-line message names the defect
// (the file is FileName), an empty output, RequestData returning 0 and an
// error code: VTK's (vtkErrorCode::NoFileNameError, FileNotFoundError,
// CannotOpenFileError for a directory or an unreadable file,
// UnrecognizedFileTypeError for an extension not below, PrematureEndOfFileError
// for an empty or truncated file, FileFormatError for any other malformed
// content), vtkShapeSimErrorCode::BadInput for a well-formed file without a
// usable surface (no faces, all faces degenerate, an extent too small for
// double precision) and InternalFailure when memory runs out. Counts declared
// in headers (binary STL, PLY, OFF, VTK, VTP) are checked against the file size
// before anything is allocated; coordinates must be finite numbers and face
// indices in range (OBJ negative indices are relative, as the format defines).
#ifndef vtkShapeSimMeshReader_h
#define vtkShapeSimMeshReader_h

#include "ShapeSimIOModule.h"
#include "vtkPolyDataAlgorithm.h"

#include <string>

class SHAPESIMIO_EXPORT vtkShapeSimMeshReader : public vtkPolyDataAlgorithm
{
public:
  static vtkShapeSimMeshReader* New();
  vtkTypeMacro(vtkShapeSimMeshReader, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);

  // Format detected by the last update: "stl-ascii", "stl-binary", "ply", "obj",
  // "off", "vtp", "vtk".
  const std::string& GetFormat() const { return this->Format; }

  // True when the extension (case-insensitive) is one this reader handles.
  static bool IsSupportedExtension(const std::string& path);

protected:
  vtkShapeSimMeshReader();
  ~vtkShapeSimMeshReader() override;

  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

private:
  vtkShapeSimMeshReader(const vtkShapeSimMeshReader&) = delete;
  void operator=(const vtkShapeSimMeshReader&) = delete;

  char* FileName = nullptr;
  std::string Format;
};

#endif
