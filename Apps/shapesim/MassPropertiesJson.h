// The mass-properties block of `shapesim props --json` (paper section 3.1):
// centroid, inertia tensor about the centroid (unit density, 3x3),
// principal moments (ascending) and principal axes (one unit vector each).
#ifndef MassPropertiesJson_h
#define MassPropertiesJson_h

#include "ShapeSimApp.h"

#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkShapeSimMassProperties.h"

#include <string>

namespace shapesim
{
inline nlohmann::json MassPropertiesJson(const std::string& file, vtkPolyData* surface)
{
  vtkNew<vtkShapeSimMassProperties> mass;
  mass->SetInputData(surface);
  UpdateOrThrow(mass, file);
  auto rows = [](const double* m)
  {
    return nlohmann::json::array(
      { { m[0], m[1], m[2] }, { m[3], m[4], m[5] }, { m[6], m[7], m[8] } });
  };
  const double* c = mass->GetCentroid();
  const double* moments = mass->GetPrincipalMoments();
  nlohmann::json json;
  json["centroid"] = { c[0], c[1], c[2] };
  json["inertia"] = rows(mass->GetInertiaTensor());
  json["principal_moments"] = { moments[0], moments[1], moments[2] };
  json["principal_axes"] = rows(mass->GetPrincipalAxes());
  return json;
}
}

#endif
