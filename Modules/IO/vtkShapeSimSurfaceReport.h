// What vtkShapeSimSurfaceValidator found in a surface and what it repaired.
// Plain data, so programs can print it (shapesim props) without parsing the
// field data the validator also attaches to its output.
#ifndef vtkShapeSimSurfaceReport_h
#define vtkShapeSimSurfaceReport_h

#include "vtkType.h"

#include <string>
#include <vector>

struct vtkShapeSimSurfaceReport
{
  // One edge-connected piece of the repaired surface.
  struct Component
  {
    vtkIdType Faces = 0;
    double Volume = 0.0;      // signed; negative for a cavity
    double VolumeShare = 0.0; // Volume / total volume
    double Area = 0.0;
    bool Cavity = false; // nested inside another component, inward-facing
  };
  // A component the validator removed as debris (listed besides its defect note).
  struct RemovedComponent
  {
    vtkIdType Faces = 0;
    double Volume = 0.0;      // magnitude, of a closed piece
    double VolumeShare = 0.0; // Volume / total volume before the removal
    double Distance = 0.0;    // gap between its bounding box and the body's
    bool Closed = true;
  };
  // One kind of defect, how often it occurred and what was done about it.
  struct Defect
  {
    std::string Kind; // e.g. "boundary_edges", "inconsistent_orientation"
    vtkIdType Count = 0;
    std::string Action; // e.g. "filled 2 holes", "refused"
  };

  bool Watertight = false; // of the input as given: closed, manifold, consistently oriented
  bool Reoriented = false; // some faces or whole components were flipped
  // Not certified closed (holes left open, non-orientable or unpaired
  // non-manifold edges): inside/outside and Volume come from the generalised
  // winding number (w > 1/2), and downstream filters must use it too (the
  // output carries the field-data flag InsideOutsideByWindingNumber = 1).
  bool InsideOutsideByWindingNumber = false;
  vtkIdType InputPoints = 0;
  vtkIdType InputFaces = 0;
  vtkIdType Points = 0; // of the repaired surface
  vtkIdType Faces = 0;
  double Volume = 0.0; // signed, of the repaired surface (of {w > 1/2}: see above)
  double Area = 0.0;
  std::vector<Component> Components;
  std::vector<Defect> Defects;
  std::vector<RemovedComponent> Removed; // closed far debris (open debris: see Defects)
};

#endif
