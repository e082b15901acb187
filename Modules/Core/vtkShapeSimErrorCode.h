// Error codes ShapeSim algorithms report through vtkAlgorithm::SetErrorCode,
// so a caller can tell a defect of the input (the user's to fix) from a
// failure of the machine or the program (ours to fix).
//
// The convention (Documentation/README.md, "Errors"): an algorithm fails with
// vtkErrorMacro (the message names the defect, raised as an ErrorEvent) +
// SetErrorCode(code) + return 0 from RequestData. Readers use VTK's own codes
// (vtkErrorCode::FileNotFoundError, CannotOpenFileError,
// UnrecognizedFileTypeError, PrematureEndOfFileError, FileFormatError,
// NoFileNameError); the codes below are ShapeSim's for what VTK has none.
#ifndef vtkShapeSimErrorCode_h
#define vtkShapeSimErrorCode_h

#include "vtkErrorCode.h"

namespace vtkShapeSimErrorCode
{
enum : unsigned long
{
  // The input data is unusable as a shape: a surface that does not enclose a
  // volume, an open sheet, no triangles, fields on different grids.
  BadInput = vtkErrorCode::UserError + 1,
  // No OpenGL context could be created (no OSMesa/EGL, or driver failure).
  NoGraphicsContext,
  // A bug or a resource failure inside ShapeSim.
  InternalFailure
};

#ifndef __VTK_WRAP__
// True for the codes that are the input's fault (a file that cannot be read or
// used, a shape with a geometric defect); false for NoError and for failures of
// the machine or the program (NoGraphicsContext, InternalFailure, VTK's
// OutOfDiskSpaceError and UnknownError).
inline bool IsInputDefect(unsigned long code)
{
  switch (code)
  {
    case vtkErrorCode::FileNotFoundError:
    case vtkErrorCode::CannotOpenFileError:
    case vtkErrorCode::UnrecognizedFileTypeError:
    case vtkErrorCode::PrematureEndOfFileError:
    case vtkErrorCode::FileFormatError:
    case vtkErrorCode::NoFileNameError:
    case BadInput:
      return true;
    default:
      return false;
  }
}
#endif
}

#endif
