// Error classes ShapeSim filters report through vtkAlgorithm::SetErrorCode, so
// a caller can tell a defect of the input (the user's to fix) from a failure of
// the machine or the program (ours to fix).
#ifndef vtkShapeSimErrorCode_h
#define vtkShapeSimErrorCode_h

#include "vtkErrorCode.h"

namespace vtkShapeSimErrorCode
{
enum : unsigned long
{
  // The input file or data is unusable: missing, unreadable, malformed, or a
  // surface that does not enclose a volume.
  BadInput = vtkErrorCode::UserError + 1,
  // No OpenGL context could be created (no OSMesa/EGL, or driver failure).
  NoGraphicsContext,
  // A bug or a resource failure inside ShapeSim.
  InternalFailure
};
}

#endif
