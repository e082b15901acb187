#include "vtkShapeSimSliceDepthRenderer.h"

#include "vtkObjectFactory.h"
#include "vtkObjectFactoryCollection.h"

vtkAbstractObjectFactoryNewMacro(vtkShapeSimSliceDepthRenderer);

bool vtkShapeSimSliceDepthRenderer::HasImplementation()
{
  // Not vtkObjectFactory::HasOverrideAny: in VTK 9.1 it dereferences the
  // factory list before anything created it (a crash in a process that never
  // registered a factory); GetRegisteredFactories creates it.
  vtkObjectFactoryCollection* factories = vtkObjectFactory::GetRegisteredFactories();
  vtkCollectionSimpleIterator position;
  factories->InitTraversal(position);
  while (vtkObjectFactory* factory = factories->GetNextObjectFactory(position))
  {
    if (factory->HasOverride("vtkShapeSimSliceDepthRenderer"))
    {
      return true;
    }
  }
  return false;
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
  os << indent << "ErrorCode: " << this->ErrorCode << "\n";
}
