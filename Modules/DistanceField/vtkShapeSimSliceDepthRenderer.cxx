#include "vtkShapeSimSliceDepthRenderer.h"

#include "vtkObjectFactory.h"

vtkAbstractObjectFactoryNewMacro(vtkShapeSimSliceDepthRenderer);

bool vtkShapeSimSliceDepthRenderer::HasImplementation()
{
  return vtkObjectFactory::HasOverrideAny("vtkShapeSimSliceDepthRenderer") != 0;
}

std::string vtkShapeSimSliceDepthRenderer::GetMissingImplementationMessage()
{
  return "no z-buffer renderer: the module ShapeSim::DistanceFieldOpenGL "
         "(libShapeSimDistanceFieldOpenGL) is not loaded (C++: link it and name it in "
         "vtk_module_autoinit; Python: import shapesim)";
}

void vtkShapeSimSliceDepthRenderer::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "RenderBackend: " << this->RenderBackend << "\n";
  os << indent << "BackendUsed: " << this->BackendUsed << "\n";
  os << indent << "ErrorMessage: " << this->ErrorMessage << "\n";
  os << indent << "ErrorCode: " << this->ErrorCode << "\n";
}
