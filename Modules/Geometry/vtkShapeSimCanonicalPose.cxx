#include "vtkShapeSimCanonicalPose.h"

#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimMassProperties.h"

#include "vtkFieldData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMatrix4x4.h"
#include "vtkObjectFactory.h"
#include "vtkPolyData.h"
#include "vtkTransform.h"
#include "vtkTransformPolyDataFilter.h"

#include <cmath>

vtkStandardNewMacro(vtkShapeSimCanonicalPose);

//------------------------------------------------------------------------------
vtkShapeSimCanonicalPose::vtkShapeSimCanonicalPose() = default;
vtkShapeSimCanonicalPose::~vtkShapeSimCanonicalPose() = default;

//------------------------------------------------------------------------------
int vtkShapeSimCanonicalPose::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  vtkPolyData* input = vtkPolyData::GetData(inputVector[0], 0);
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);

  vtkNew<vtkPolyData> copy;
  copy->ShallowCopy(input);
  vtkNew<vtkShapeSimMassProperties> mass;
  mass->SetInputData(copy);
  // The inner filter's error is this filter's error: pass its message on.
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(mass);
  mass->Update();
  if (mass->GetErrorCode() != 0 || mass->GetVolume() <= 0.0)
  {
    vtkErrorMacro("no canonical pose: " << errors->GetFirstError());
    this->SetErrorCode(mass->GetErrorCode()
                         ? mass->GetErrorCode()
                         : static_cast<unsigned long>(vtkShapeSimErrorCode::BadInput));
    return 0;
  }

  this->Volume = mass->GetVolume();
  this->Scale = std::cbrt(1.0 / this->Volume);
  mass->GetCentroid(this->Centroid);
  mass->GetPrincipalMoments(this->PrincipalMoments);
  const double* axes = mass->GetPrincipalAxes();

  // Row k of the rotation is principal axis k; translation -Scale*Axes*c.
  this->Matrix->Identity();
  for (int k = 0; k < 3; ++k)
  {
    double t = 0.0;
    for (int i = 0; i < 3; ++i)
    {
      this->Matrix->SetElement(k, i, this->Scale * axes[3 * k + i]);
      t -= this->Scale * axes[3 * k + i] * this->Centroid[i];
    }
    this->Matrix->SetElement(k, 3, t);
  }
  // Exact inverse of a scaled rotation: p = Axes^T q / Scale + c.
  this->InverseMatrix->Identity();
  for (int i = 0; i < 3; ++i)
  {
    for (int k = 0; k < 3; ++k)
    {
      this->InverseMatrix->SetElement(i, k, axes[3 * k + i] / this->Scale);
    }
    this->InverseMatrix->SetElement(i, 3, this->Centroid[i]);
  }
  this->Transform->SetMatrix(this->Matrix);

  vtkNew<vtkTransformPolyDataFilter> transformer;
  transformer->SetInputData(copy);
  transformer->SetTransform(this->Transform);
  transformer->SetOutputPointsPrecision(vtkAlgorithm::DOUBLE_PRECISION);
  transformer->Update();
  output->ShallowCopy(transformer->GetOutput());
  // The input's mass properties stay with the output for the caller.
  output->GetFieldData()->ShallowCopy(mass->GetOutput()->GetFieldData());
  return 1;
}

//------------------------------------------------------------------------------
void vtkShapeSimCanonicalPose::GetCanonicalMoments(double moments[3]) const
{
  // Second moments scale with length^5, i.e. Volume^(5/3).
  const double factor = std::pow(this->Scale, 5.0);
  for (int k = 0; k < 3; ++k)
  {
    moments[k] = this->PrincipalMoments[k] * factor;
  }
}

//------------------------------------------------------------------------------
void vtkShapeSimCanonicalPose::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Volume: " << this->Volume << "\n";
  os << indent << "Scale: " << this->Scale << "\n";
  os << indent << "Matrix:\n";
  this->Matrix->PrintSelf(os, indent.GetNextIndent());
}
